#!/usr/bin/env bash
# Measure what an estimator crash costs the predictions: a simulated sea (with its
# noise-free truth) is replayed through the pipeline at 4x real time, one channel's
# estimator is killed (SIGKILL) once the models have settled, the supervisor restarts
# it, and the recorded predictions of that channel are scored against the truth in
# 10 s bins of sea time (RMS error of the angle at 0.5 s and 1.0 s).
#
#   launch/measure-restart.sh [CHANNEL=roll] [KILL_AT_S=88] [SEA=moderate] [SEED=3]
#
# KILL_AT_S is sea time (the kill is sent after KILL_AT_S/4 s of wall time, so it lands
# within a second or so of it). Bins without rows are predictions the recorder did not
# write (it skips a channel while its forecasts are flagged warming up).
#
# Needs the release binaries: cargo build --release --workspace --bins (or
# SWELLCAST_BIN_DIR / CARGO_TARGET_DIR pointing at them).
set -euo pipefail
CHANNEL=${1:-roll}
KILL_AT=${2:-88}
SEA=${3:-moderate}
SEED=${4:-3}
DURATION=200
BIN=${SWELLCAST_BIN_DIR:-${CARGO_TARGET_DIR:-$(dirname "$0")/../target}/release}
[ -x "$BIN/swellcast" ] || { echo "no $BIN/swellcast: build first" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
"$BIN/swellcast" simulate --sea "$SEA" --duration "$DURATION" --seed "$SEED" \
  --output "$OUT/sea.csv" --truth "$OUT/truth.csv" 2>/dev/null
# the channel's index in the plan = its column in the CSV (after t)
index=$(head -1 "$OUT/sea.csv" | tr ',' '\n' | tail -n +2 | grep -n -x "$CHANNEL" | cut -d: -f1)
[ -n "$index" ] || { echo "no channel $CHANNEL in the sea" >&2; exit 2; }
index=$((index - 1))
cat >"$OUT/run.toml" <<EOF
horizons = [0.5, 1.0]
wait_for_recorders = 1
[source]
kind = "csv"
path = "$OUT/sea.csv"
speed = 4.0
[supervisor]
heartbeat_ms = 200
restart_backoff_ms = 50
EOF
prefix="restart$$_"
SWELLCAST_BIN_DIR=$BIN RUST_LOG=${RUST_LOG:-warn} "$BIN/swellcast" run --prefix "$prefix" \
  --config "$OUT/run.toml" --exit-at-end >"$OUT/run.log" 2>&1 &
RUN=$!
"$BIN/swellcast" record --prefix "$prefix" --until-end --output "$OUT/pred.csv" >"$OUT/record.log" 2>&1 &
REC=$!
sleep "$(python3 -c "print($KILL_AT / 4)")"
victim=$(pgrep -P "$RUN" -f "swellcast-estimator.*--channel $index\$" | head -1 || true)
[ -n "$victim" ] || { echo "no estimator for channel $index under the run" >&2; kill "$RUN"; exit 1; }
kill -9 "$victim"
echo "killed the $CHANNEL estimator (pid $victim) at about $KILL_AT s of sea time"
wait "$REC" || true
wait "$RUN" || true
grep -a -o 'restarts [0-9]*' "$OUT/run.log" | tail -1 | sed 's/^/supervisor: /' || true
python3 - "$OUT/pred.csv" "$OUT/truth.csv" "$CHANNEL" "$KILL_AT" <<'PY'
import csv, math, sys
pred, truth, channel, kill = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
x = {round(float(r["t"]), 2): float(r["angle"]) for r in csv.DictReader(open(truth)) if r["channel"] == channel}
bins = {}
for r in csv.DictReader(open(pred)):
    if r["channel"] != channel:
        continue
    t, h = float(r["t"]), float(r["horizon"])
    target = x.get(round(t + h, 2))
    if target is None:
        continue
    b = bins.setdefault(int(t // 10) * 10, {})
    b.setdefault(h, []).append((float(r["angle"]) - target) ** 2)
print(f"{channel}: RMS angle error against the truth (deg), per 10 s of sea time; kill at ~{kill:.0f} s")
print("   sea time    0.5 s    1.0 s   rows")
for start in range(0, 200, 10):
    b = bins.get(start, {})
    cells = [f"{math.sqrt(sum(v) / len(v)):8.4f}" if (v := b.get(h)) else "       -" for h in (0.5, 1.0)]
    n = len(b.get(0.5, []))
    mark = "  <- kill" if start <= kill < start + 10 else ""
    print(f"  {start:3d}-{start + 10:3d} s {cells[0]} {cells[1]} {n:6d}{mark}")
PY
