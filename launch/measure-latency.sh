#!/usr/bin/env bash
# Measure the pipeline at 20 Hz in real time with the default (direct) model:
# end-to-end latency (source stamp -> pointing receive) p50/p99 excluding the first 5 s
# (the start-up transient; the pointing service also logs the all-samples figures), and
# the CPU of every service (utime + stime from /proc/<pid>/stat, sampled after a settle
# period and again DURATION seconds later, so start-up is excluded too).
#
#   launch/measure-latency.sh [DURATION_S=60] [SETTLE_S=150] [CONFIG.toml]
#
# The default settle covers the direct model's start: its long bank joins once its
# 100 s kernels are filled and it has learnt 30 s (~126 s); an earlier window would time
# the short bank alone.
#
# It also prints the services' exit logs: the pointing service's per-hop breakdown
# (source -> ingest -> predictor -> pointing, from the Stamps chain) and the predictor's
# split of its hop at the frame's arrival (wake / queued), to pin a tail on its hop.
#
# CONFIG defaults to the embedded simulator config (moderate sea, 6 channels, 20 Hz,
# direct model); e.g. launch/config/simulator-paper.toml gives the paper-model baseline.
#
# Needs the release binaries: cargo build --release --workspace --bins
# (or SWELLCAST_BIN_DIR / CARGO_TARGET_DIR pointing at them). Prints the machine load
# at start and end: on a shared machine the figures depend on it.
set -euo pipefail
DURATION=${1:-60}
SETTLE=${2:-150}
CONFIG=()
[ -n "${3:-}" ] && CONFIG=(--config "$3")
BIN=${SWELLCAST_BIN_DIR:-${CARGO_TARGET_DIR:-$(dirname "$0")/../target}/release}
[ -x "$BIN/swellcast" ] || { echo "no $BIN/swellcast: build first" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
TOTAL=$((SETTLE + DURATION + 2))
echo "load at start: $(cat /proc/loadavg)"
# info from the pointing service only: its exit log has the per-hop breakdown
RUST_LOG=${RUST_LOG:-warn,swellcast_pointing=info,swellcast_predictor=info} SWELLCAST_BIN_DIR=$BIN "$BIN/swellcast" run --json --duration "$TOTAL" "${CONFIG[@]}" >"$OUT/run.jsonl" 2>"$OUT/run.log" &
RUN=$!
tick=$(getconf CLK_TCK)
cpu() { # total utime+stime (ticks) of the services of this run (children of RUN)
  local sum=0 p
  for p in $(pgrep -P "$RUN"); do
    # fields 14 and 15 after the ")" of the command name
    sum=$((sum + $(sed 's/.*) //' "/proc/$p/stat" | awk '{print $12 + $13}')))
  done
  echo "$sum"
}
sleep "$SETTLE"   # start-up (simulator filter build, warm-up of the connections)
c0=$(cpu); n0=$(pgrep -P "$RUN" | wc -l)
sleep "$DURATION"
c1=$(cpu); n1=$(pgrep -P "$RUN" | wc -l)
wait "$RUN" || true
echo "load at end:   $(cat /proc/loadavg)"
# the pointing service's exit log: per-hop breakdown (source -> ingest -> predictor ->
# pointing) and the end-to-end figures, so a tail can be pinned on its hop
grep -a -E "hop latency|end-to-end latency|frame timing|stale" "$OUT/run.log" | sed 's/^/  /' || true
python3 - "$OUT/run.jsonl" "$c0" "$c1" "$tick" "$DURATION" "$n0" "$n1" <<'PY'
import json, sys
path, c0, c1, tick, dur, n0, n1 = sys.argv[1:]
lines = [json.loads(l) for l in open(path) if l.strip().startswith("{")]
summary = [l for l in lines if l.get("summary")]
status = [l for l in lines if not l.get("summary")]
s = summary[-1] if summary else {}
cpu_s = (int(c1) - int(c0)) / int(tick)
print(f"services: {n0} at start of the window, {n1} at its end; restarts {s.get('restarts')}")
print(f"frames: {s.get('frames')} in {s.get('wall_s', 0):.1f} s")
print(f"end-to-end latency (after the first 5 s): p50 {s.get('latency_p50_us', 0):.0f} us, "
      f"p99 {s.get('latency_p99_us', 0):.0f} us, max {s.get('latency_max_us', 0):.0f} us "
      f"({s.get('latency_samples')} samples)")
print(f"stale channel forecasts: {s.get('stale', status[-1].get('stale') if status else None)}")
print(f"services CPU over {dur} s: {cpu_s:.2f} s = {100 * cpu_s / float(dur):.2f} % of one core")
if status:
    ch = status[-1].get("channels", [])
    print("last status:", ", ".join(f"{c['name']} {c['model']} rel {c['reliable_s']} s" for c in ch))
PY
