#!/usr/bin/env bash
# Regenerate reference_data/integrator/ (explicit command only; explain changes in the commit):
#   bash tools/make_integrator_reference.sh
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/build.sh"
OMP_NUM_THREADS=1 exec "$ROOT/bin/yade" -n -j1 -x "$ROOT/tools/make_integrator_reference.py"
