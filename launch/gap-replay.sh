#!/usr/bin/env bash
# A sensor's dropout through the whole pipeline: simulates the moderate sea (400 s, seed
# 5), blanks GAP samples of CHANNEL from AT seconds (NaN, as a dead sensor's frames),
# replays the file through `swellcast run` (the shipped simulator config's carried
# channels, the real services over iceoryx2) with `swellcast record`, and prints, per 5 s
# window of origins from 280 s, the 0.5 s prediction's rms error against the file's own
# later samples and the mean published sd ("rms/sd"), for CHANNEL and the channels it
# carries. The windows of the gap itself hold the predictions repeated from before it.
# Measured with it: docs/skill.md, *Missing samples*.
#
#   launch/gap-replay.sh 20                # 1 s of the roll missing from 300 s
#   launch/gap-replay.sh 200 roll 300 "roll yaw def_mast"
#   SWELLCAST_BIN=/path/to/swellcast launch/gap-replay.sh 5   # the services beside it
set -euo pipefail
cd "$(dirname "$0")/.."
gap=${1:?usage: launch/gap-replay.sh GAP_SAMPLES [CHANNEL] [AT_S] [CHANNELS_SHOWN]}
channel=${2:-roll}
at=${3:-300}
shown=${4:-$channel}
bin=${SWELLCAST_BIN:-}
if [[ -z "$bin" ]]; then
  export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
  cargo build --release -q --workspace --bins
  bin="$CARGO_TARGET_DIR/release/swellcast"
fi
tmp=$(mktemp -d)
prefix="gap$$_"
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate --sea moderate --duration 400 --seed 5 --output "$tmp/clean.csv" 2>/dev/null
awk -F, -v OFS=, -v ch="$channel" -v at="$at" -v gap="$gap" '
  NR == 1 { for (i = 1; i <= NF; i++) if ($i == ch) c = i; if (!c) { print "no channel " ch > "/dev/stderr"; exit 2 }; print; next }
  { k = NR - 2; if (k >= at * 20 && k < at * 20 + gap) $c = "NaN"; print }
' "$tmp/clean.csv" > "$tmp/ship.csv"
{
  grep '^carry = ' launch/config/simulator.toml
  printf 'horizons = [0.1, 0.5, 1.0]\nwait_for_recorders = 1\n\n[source]\nkind = "csv"\npath = "ship.csv"\nspeed = "max"\n'
} > "$tmp/replay.toml"
"$bin" record --until-end --prefix "$prefix" --output "$tmp/rec.csv" > "$tmp/record.log" 2>&1 &
rec=$!
if ! "$bin" run --exit-at-end --prefix "$prefix" --config "$tmp/replay.toml" > "$tmp/run.log" 2>&1; then
  echo "swellcast run failed:" >&2
  tail -5 "$tmp/run.log" >&2
  kill "$rec" 2>/dev/null || true
  exit 1
fi
wait "$rec"
echo "moderate sea, seed 5: $channel missing for $gap samples from $at s; 0.5 s rms error / mean sd per 5 s of origins"
awk -F, -v shown="$shown" '
  FNR == 1 { file++ }
  file == 1 && FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  file == 1 { k = FNR - 2; for (name in col) v[name, k] = $col[name]; next }
  file == 2 && FNR == 1 { n = split(shown, want, " "); for (i = 1; i <= n; i++) keep[want[i]] = 1; next }
  file == 2 && $3 + 0 == 0.5 && ($2 in keep) {
    k = int($1 * 20 + 0.5) + 10; x = v[$2, k]
    if (x == "" || x == "NaN") next
    e = $4 - x; if ($2 == "yaw" || $2 == "heading") { while (e > 180) e -= 360; while (e < -180) e += 360 }
    w = int($1 / 5) * 5; if (w < 280) next
    se[$2, w] += e * e; sd[$2, w] += ($8 - $7) / 3.92; cnt[$2, w]++
  }
  END {
    for (i = 1; i <= n; i++) {
      line = want[i]
      for (w = 280; w < 400; w += 5) if (cnt[want[i], w]) line = line sprintf(" %d:%.3f/%.3f", w, sqrt(se[want[i], w] / cnt[want[i], w]), sd[want[i], w] / cnt[want[i], w])
      print line
    }
  }
' "$tmp/ship.csv" "$tmp/rec.csv"
grep -a "swellcast run:" "$tmp/run.log" | tail -1 || true
