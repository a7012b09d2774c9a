#!/usr/bin/env bash
# The test command: build what is needed (no-op when up to date), then run the test suite under
# Debian's python3 (the interpreter YADE is built against). Extra arguments go to pytest, e.g.
#   tools/test.sh -k friction        tools/test.sh --full-regression
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/build.sh"
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
unset PYTHONPATH PYTHONHOME PYENV_VERSION || true
# pytest's own process loads YADE (tests/conftest.py), and libgomp reads its wait policy once at load:
# idle OpenMP threads sleep unless the user chose otherwise (conftest sets the same default)
[[ -n "${OMP_WAIT_POLICY+set}${GOMP_SPINCOUNT+set}" ]] || export OMP_WAIT_POLICY=passive
cd "$ROOT"
exec /usr/bin/python3 -m pytest -p no:cacheprovider "$ROOT/tests" "$@"
