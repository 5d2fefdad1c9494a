#!/usr/bin/env bash
# Prints the carried channels' gains of a sea in `--carry` form, fitted as a ship would
# fit them: `swellcast fit --carry` on an hour's recording of normal operation, here an
# hour of the sea simulated with a seed no table scores (1001). The pattern is the
# couplings a ship's channels have (the yaw holds a share of the roll, def_bow of the
# pitch, def_transverse of the roll, def_mast of def_transverse and the roll), each kept
# only if the sea has its channels. Prints nothing if none applies.
#
#   launch/carry-gains.sh SEA [BIN]     # SEA: a preset name or a SEA.toml path
set -euo pipefail
sea=$1
bin=${2:-${SWELLCAST_BIN:-swellcast}}
seed=${CARRY_SEED:-1001}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate --sea "$sea" --duration 3600 --seed "$seed" --output "$tmp/rec.csv" 2>/dev/null
header=$(head -1 "$tmp/rec.csv")
has() { [[ ",$header," == *",$1,"* ]]; }
pattern=()
for entry in yaw=roll def_bow=pitch def_transverse=roll def_mast=def_transverse+roll; do
  ok=1
  for name in ${entry//[=+]/ }; do has "$name" || ok=0; done
  if ((ok)); then pattern+=("$entry"); fi
done
if ((${#pattern[@]} == 0)); then exit 0; fi
"$bin" fit --input "$tmp/rec.csv" --carry "$(IFS=,; echo "${pattern[*]}")" 2>/dev/null |
  sed -n 's/^carry: //p'
