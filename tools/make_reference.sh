#!/usr/bin/env bash
# Regenerate the stored references of one scenario (explicit command only; explain changes in the commit):
#   bash tools/make_reference.sh chain_1d
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ $# -ge 1 ]] || { echo "usage: $0 SCENARIO [DESCRIPTION ...] [--from-out]" >&2; exit 2; }
bash "$ROOT/tools/build.sh"
OMP_NUM_THREADS=1 exec "$ROOT/bin/yade" -n -j1 -x "$ROOT/tools/make_reference.py" "$@"
