"""pytest under Debian's /usr/bin/python3 driving the built YADE (tools/test.sh builds it first).

YADE's Python package lives in this clone's prefix (build/prefix, made by tools/build.sh); setting
YADE_PREFIX before ``import yade`` makes YADE load the plugins found there, ours included."""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PREFIX = ROOT / "build" / "prefix"
_libdirs = sorted((PREFIX / "lib").glob("yade-*")) if (PREFIX / "lib").is_dir() else []
if not _libdirs:
    raise pytest.UsageError(f"no built YADE prefix in {PREFIX}: run tools/build.sh (or tools/test.sh)")
os.environ["YADE_PREFIX"] = str(PREFIX)
os.environ.setdefault("OMP_NUM_THREADS", "1")


def libgomp_loaded():
    """Whether libgomp is mapped into this process (it reads its OMP_* variables when loaded)."""
    return "libgomp" in Path("/proc/self/maps").read_text()


# Idle OpenMP threads sleep instead of spinning (busy-waiting threads crawl on a shared machine),
# unless the user chose. tools/test.sh exports the same default; setting it here is enough for a plain
# `pytest` only if libgomp is not loaded yet, which the `import yade` below is the first to do
# (tests/test_launchers.py checks that the policy takes effect).
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = "passive"
LIBGOMP_LOADED_BEFORE_YADE = libgomp_loaded()
sys.path.insert(0, str(_libdirs[-1] / "py"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import yade  # noqa: E402,F401  (loads the plugins)
from yade import O  # noqa: E402


@pytest.fixture(autouse=True)
def fresh_scene():
    """Every test starts from an empty scene and leaves none behind."""
    O.reset()
    yield
    O.reset()


def pytest_addoption(parser):
    parser.addoption("--full-regression", action="store_true", default=False,
                     help="compare every stored reference (reference_data/), not only the fast subset")
    parser.addoption("--slow", action="store_true", default=False,
                     help="also run the slow tests (Dask sweeps, the 2-thread re-run, the longest regressions; CI runs them)")
    parser.addoption("--table-regression", action="store_true", default=False,
                     help="also re-run the stored table rows of the 3D die (hours; tests/test_regression_die3d.py)")


def pytest_configure(config):
    config.addinivalue_line("markers", "full_regression: part of the full regression set (run with --full-regression)")
    config.addinivalue_line("markers", "table_regression: a 3D table row, hours (run with --table-regression)")
    config.addinivalue_line("markers", "slow: longer than ~20 s on the project's machine (run with --slow; CI does)")


def pytest_collection_modifyitems(config, items):
    # the default run stays within 5 minutes on the project's 2-core machine; --slow (CI) runs everything
    if not config.getoption("--slow"):
        skip_slow = pytest.mark.skip(reason="slow test: run with --slow (CI does)")
        for item in items:
            if "slow" in item.keywords:
                item.add_marker(skip_slow)
    if not config.getoption("--table-regression"):
        skip_table = pytest.mark.skip(reason="3D table row (hours): run with --table-regression")
        for item in items:
            if "table_regression" in item.keywords:
                item.add_marker(skip_table)
    if config.getoption("--full-regression"):
        return
    skip = pytest.mark.skip(reason="full regression set: run with --full-regression")
    for item in items:
        if "full_regression" in item.keywords:
            item.add_marker(skip)
