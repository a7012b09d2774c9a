#!/usr/bin/env bash
# The main job, end to end: build what is needed (no-op when up to date), then run Paper A's
# default 1D chain (100 aluminium particles, 1 J/g, 10 m/s), writing out/chain_1d/default/ and
# printing where its figures are and the shock speed. Extra name=value arguments go to the script.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/build.sh"
cd "$ROOT"
exec "$ROOT/bin/yade" -n -x "$ROOT/scripts/chain_1d.py" "$@"
