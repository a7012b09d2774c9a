#!/usr/bin/env bash
# The main job, end to end: build what is needed (no-op when up to date), then run the current
# main scenario: the contact law's load-unload-reload demonstration (aluminium, with and without
# adhesion), writing out/law_demo/default/{force_overlap.png,force_overlap.csv,summary.json}.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/build.sh"
cd "$ROOT"
exec "$ROOT/bin/yade" -n -x "$ROOT/scripts/law_demo.py" "$@"
