#!/usr/bin/env bash
# Starts an installed swellcast pipeline on the tracking computer.
#
#   swellcast-launch.sh CONFIG.toml [PREFIX] [-- extra `swellcast run` options]
#
# Expects `swellcast` and the swellcast-* service binaries in one directory
# ($SWELLCAST_BIN_DIR, default: the directory of this script, else /usr/local/bin).
# Logs go to stderr (set RUST_LOG=info for more); the status lines to stdout.
# Under systemd set RemoveIPC=no, or the shared memory vanishes at logout.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
config="${1:?usage: swellcast-launch.sh CONFIG.toml [PREFIX] [-- options]}"
shift
prefix="${1:-swellcast_}"
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
bin="${SWELLCAST_BIN_DIR:-}"
if [ -z "$bin" ]; then
  if [ -x "$here/swellcast" ]; then bin="$here"; else bin=/usr/local/bin; fi
fi
[ -x "$bin/swellcast" ] || { echo "swellcast-launch: no swellcast in $bin" >&2; exit 1; }
[ -r "$config" ] || { echo "swellcast-launch: cannot read $config" >&2; exit 2; }
# stale shared memory of a previous run with this prefix (killed -9, power loss) is
# cleaned by iceoryx2 when the first node starts; nothing to do here
exec "$bin/swellcast" run --config "$config" --prefix "$prefix" --bin-dir "$bin" "$@"
