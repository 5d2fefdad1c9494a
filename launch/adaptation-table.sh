#!/usr/bin/env bash
# Adaptation table: `swellcast skill` of a moderate -> rough change of sea state (Hs 2.5 ->
# 5 m, Tp 8 -> 11 s) at 200 s and at 250 s, seeds 1-6, the direct model scored on the
# 60-120 s after the change (the issue's "within 1.2x the new limit in <= 60 s"). Prints
# a markdown table per change time: angle/limit at 0.5/1.0 s per channel and seed, of the
# direct model and (in brackets) of the oracle, the new sea's own Wiener predictor from
# the 55 s after the change's fade (`--model oracle`: how far the window's luck moves
# even the ideal predictor), and how many of the 12 ratios per channel are within 1.2 of
# the limit, and within 1.2 of the oracle's. About 5 minutes on 2 cores.
#
#   launch/adaptation-table.sh
#   SEEDS="1 2" TUNE=family_s=0 launch/adaptation-table.sh   # the family bank off
#   SWELLCAST_BIN=/path/to/swellcast launch/adaptation-table.sh
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${SEEDS:-1 2 3 4 5 6}
bin=${SWELLCAST_BIN:-}
if [[ -z "$bin" ]]; then
  export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
  cargo build --release -q -p swellcast
  bin="$CARGO_TARGET_DIR/release/swellcast"
fi
tune=()
if [[ -n "${TUNE:-}" ]]; then tune=(--tune "$TUNE"); fi
for at in 200 250; do
  echo "### change at $at s (60-120 s after it; angle/limit at 0.5/1.0 s, direct (oracle))"
  echo
  for s in $seeds; do
    "$bin" skill --sea moderate --change-to rough --change-at "$at" --skip 60 --window 60 \
      --duration $((at + 120)) --horizon 0.5,1.0 --model direct,oracle --seed "$s" "${tune[@]}" |
      awk -v s="$s" '$1 == "direct" || $1 == "oracle" { print $1, s, $2, $3, $10 }'
  done | awk -v seeds="$seeds" '
    { r[$1, $3, $2, $4] = $5; if (!($3 in seen)) { seen[$3] = 1; order[++n] = $3 } }
    END {
      k = split(seeds, sd, " ")
      printf "| channel |"; for (i = 1; i <= k; i++) printf " seed %s |", sd[i]
      print " direct within 1.2 | oracle within 1.2 | direct within 1.2x oracle |"
      printf "|---|"; for (i = 1; i <= k; i++) printf "---|"; print "---|---|---|"
      for (c = 1; c <= n; c++) {
        ch = order[c]; ok = 0; oo = 0; rel = 0; printf "| %s |", ch
        for (i = 1; i <= k; i++) {
          a = r["direct", ch, sd[i], "0.5"]; b = r["direct", ch, sd[i], "1"]
          oa = r["oracle", ch, sd[i], "0.5"]; ob = r["oracle", ch, sd[i], "1"]
          ok += (a <= 1.2) + (b <= 1.2); oo += (oa <= 1.2) + (ob <= 1.2)
          rel += (a <= 1.2 * oa) + (b <= 1.2 * ob)
          printf " %.2f/%.2f (%.2f/%.2f) |", a, b, oa, ob
        }
        printf " %d/%d | %d/%d | %d/%d |\n", ok, 2 * k, oo, 2 * k, rel, 2 * k
      }
    }'
  echo
done
