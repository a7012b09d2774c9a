"""The launchers' OpenMP wait policy: idle OpenMP threads sleep (OMP_WAIT_POLICY=passive) unless the
user set OMP_WAIT_POLICY or GOMP_SPINCOUNT, in which case both are left alone.

libgomp reads the policy once, when it is loaded, so the environment alone proves little: the
effective value is read from libgomp itself (OMP_DISPLAY_ENV=verbose makes it print its ICVs
to stderr when it is loaded). libgomp prints OMP_WAIT_POLICY = 'PASSIVE' also when no policy is set,
so the spin count tells them apart: 0 passive, 300000 libgomp's default (spin, then sleep),
30000000000 active."""
PASSIVE_SPINS = "0"
ACTIVE_SPINS = "30000000000"
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ENV_PROBE = ('import json, os\n'
             'print("ENV " + json.dumps({k: os.environ.get(k) for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}))\n')


def libgomp_icvs(stderr):
    """{name: value} from libgomp's OMP_DISPLAY_ENV block."""
    block = stderr.split("OPENMP DISPLAY ENVIRONMENT BEGIN", 1)
    assert len(block) == 2, f"libgomp printed no OMP_DISPLAY_ENV block:\n{stderr}"
    return dict(re.findall(r"^\s*(\w+)\s*=\s*'([^']*)'", block[1].split("OPENMP DISPLAY ENVIRONMENT END")[0], re.M))


def user_env(**chosen):
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(chosen, OMP_DISPLAY_ENV="verbose")
    return env


@pytest.mark.parametrize("chosen, expected_env, expected_icvs", [
    ({}, {"OMP_WAIT_POLICY": "passive", "GOMP_SPINCOUNT": None}, ("PASSIVE", PASSIVE_SPINS)),
    ({"OMP_WAIT_POLICY": "active"}, {"OMP_WAIT_POLICY": "active", "GOMP_SPINCOUNT": None}, ("ACTIVE", ACTIVE_SPINS)),
    # a spin count alone is a choice too: no policy is added (the spin count is the user's)
    ({"GOMP_SPINCOUNT": "1000"}, {"OMP_WAIT_POLICY": None, "GOMP_SPINCOUNT": "1000"}, ("PASSIVE", "1000")),
], ids=["default", "user_active", "user_spincount"])
def test_bin_yade_wait_policy(tmp_path, chosen, expected_env, expected_icvs):
    script = tmp_path / "env_probe.py"
    script.write_text(ENV_PROBE)
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-j2", "-x", str(script)], env=user_env(**chosen),
                       capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, r.stdout + r.stderr
    seen = json.loads([ln for ln in r.stdout.splitlines() if ln.startswith("ENV ")][-1][4:])
    assert seen == expected_env
    icvs = libgomp_icvs(r.stderr)
    assert icvs["OMP_NUM_THREADS"] == "2"  # the block is really this YADE's (-j2)
    assert (icvs["OMP_WAIT_POLICY"], icvs["GOMP_SPINCOUNT"]) == expected_icvs


def test_conftest_policy_reaches_libgomp():
    """A plain `pytest` (no tools/test.sh) gets the passive default too: conftest sets it before its
    `import yade` is the first to load libgomp. Checked in a fresh interpreter importing conftest."""
    code = f"import sys; sys.path.insert(0, {str(ROOT / 'tests')!r}); import conftest; print('LOADED_BEFORE', conftest.LIBGOMP_LOADED_BEFORE_YADE)"
    r = subprocess.run([sys.executable, "-c", code], env=user_env(), capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "LOADED_BEFORE False" in r.stdout
    icvs = libgomp_icvs(r.stderr)
    assert (icvs["OMP_WAIT_POLICY"], icvs["GOMP_SPINCOUNT"]) == ("PASSIVE", PASSIVE_SPINS)


def test_this_pytest_process_has_the_policy_it_shows():
    """In this process, libgomp saw os.environ's policy: either it was in the environment the process
    started with (tools/test.sh exports it), or conftest set it before libgomp was loaded."""
    import conftest
    started_with = dict(kv.split("=", 1) for kv in Path("/proc/self/environ").read_text().split("\0") if "=" in kv)
    user_chose = "OMP_WAIT_POLICY" in started_with or "GOMP_SPINCOUNT" in started_with
    if not user_chose:
        assert not conftest.LIBGOMP_LOADED_BEFORE_YADE
        assert os.environ["OMP_WAIT_POLICY"] == "passive"
    else:
        assert os.environ.get("OMP_WAIT_POLICY") == started_with.get("OMP_WAIT_POLICY")


def test_bin_yade_runs_under_the_wrapper_it_is_given(tmp_path):
    """YADE_EXT_WRAPPER (a profiler's or debugger's command line, e.g. benchmarks/bench_instructions.py's
    valgrind) is put in front of YADE's interpreter, split into words: here ``env`` with a variable,
    which the script must then see; without it the variable is not there."""
    script = tmp_path / "probe.py"
    script.write_text('import os\nprint("PROBE " + str(os.environ.get("YADE_EXT_PROBE")))\n')
    for wrapper, expected in (("env YADE_EXT_PROBE=wrapped", "wrapped"), ("", "None")):
        env = dict(os.environ, YADE_EXT_WRAPPER=wrapper)
        env.pop("YADE_EXT_PROBE", None)
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-x", str(script)], env=env, capture_output=True, text=True, timeout=120,
                           stdin=subprocess.DEVNULL)
        assert r.returncode == 0, r.stdout + r.stderr
        assert [ln for ln in r.stdout.splitlines() if ln.startswith("PROBE ")][-1] == f"PROBE {expected}"
