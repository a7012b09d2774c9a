#!/usr/bin/env bash
# Build the documentation site into docs/_build/html (open docs/_build/html/index.html) with
# Debian's Sphinx (python3-sphinx, tools/apt-packages.txt). Warnings are errors (-W), and
# --keep-going reports all of them before failing, so that a broken reference or a missing page
# fails CI (.ci/run). Extra arguments go to sphinx-build (e.g. -E to rebuild every page).
# Needs neither YADE nor the plugin: the pages generated from the code read the scenario modules
# (which import YADE only inside their functions) and the C++ headers.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Debian's interpreter, not the first python3 on PATH (a pyenv build without numpy or Sphinx)
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
unset PYTHONPATH PYTHONHOME PYENV_VERSION || true
if ! /usr/bin/python3 -c "import sphinx" 2>/dev/null; then
    echo "docs.sh: Debian's python3-sphinx is missing: run 'bash tools/build.sh' (it installs tools/apt-packages.txt)" >&2
    exit 1
fi
cd "$ROOT"
/usr/bin/python3 -m sphinx -b html -W --keep-going -q -j 1 "$@" docs docs/_build/html
echo "docs.sh: built $ROOT/docs/_build/html/index.html"
