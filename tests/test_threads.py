"""The law with 2 OpenMP threads: the energy-balance and regression tests run again in a separate
process with OMP_NUM_THREADS=2 (libgomp reads it at start, so it cannot change inside this
process), and the law's energy slots are registered once whatever the number of threads."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: Tests that run again with 2 threads: every energy balance (collisions with and without friction,
#: chains, piston-die, 2D assemblies) and the fast regression cases of a chain and of the hex
#: lattice, compared with the 1-thread references within regression.THREADS_RTOL, and the small 3D
#: die (qs_small), compared with its reference's measured bands (the order in which 2 threads sum the
#: forces is one more last-bit perturbation of a chaotic run). Not re-run, for the default run's
#: time: the prescribed-path audits (two bodies: one thread does all the work), the 3D energy tests
#: and random_small: a small random assembly under friction is chaotic, and without measured bands
#: the order in which 2 threads sum the forces on a body (not even repeatable from run to run) moves
#: its outcome beyond any fixed tolerance that would still test something (3.5 % seen on its
#: near-zero final hammer velocity).
TWO_THREAD_SELECTION = "(energy_balance and not die3d) or test_bulk_response or test_sphere_contact_loop or (test_fast_subset and (paperA_default or hex_small or qs_small))"


def _env(threads, budget_off=False):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), YADE_EXT_TEST_THREADS=str(threads))
    if budget_off:
        env["YADE_EXT_MIN_BODIES_PER_THREAD"] = "0"  # small test scenes really run with 2 threads
    env.pop("PYTEST_ADDOPTS", None)
    return env


def test_energy_slots_are_registered_once_with_two_threads():
    """A 2D assembly with friction and adhesion stepped with 2 threads from its first step (when all
    threads meet new contacts at once): each energy name has exactly one slot and the balance holds."""
    code = f"""
import sys; sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / 'tests')!r}]
import conftest  # sets up YADE from this clone's prefix
from yade import O
import types
from yade_ext.scenarios import assembly2d
from yade_ext import energy, runner
p = types.SimpleNamespace(description='t', **dict(assembly2d.DEFAULTS, case='random', nParticles=40, friction=True, adhesion=True,
                          vtkInterval=0.0, maxTime=20e-6))
h = assembly2d.build(p)
assert O.numThreads == 2, O.numThreads
runner.run_steps(50)
names = [k for k, v in O.energy.items()]
print('NAMES', sorted(names))
assert len(names) == len(set(names)), names
per_thread = O.energy._perThreadData
budget = O.engines[0]
print('BUDGET', budget.threadsRequested, budget.threadsUsed)
print('OK', len(per_thread['plasticDissipation']))
"""
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=_env(2), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "OK 2" in r.stdout
    # 40 particles + walls + hammer: too few for 2 threads (ThreadBudget keeps 1 of the 2)
    assert "BUDGET 2 1" in r.stdout


def test_thread_budget_keeps_the_threads_of_a_large_scene():
    """ThreadBudget: 1200 spheres with 2 threads requested keep both; 0 = no limit keeps both too."""
    code = f"""
import sys; sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / 'tests')!r}]
import conftest
from yade import O, utils
from yade_ext import engines, materials, runner
m = materials.aluminium()
O.materials.append(m)
O.bodies.append([utils.sphere((3e-4 * i, 0, 0), 50e-6, material=m) for i in range(1200)])
O.engines = engines.standard_engines()
O.dt = 1e-9
runner.run_steps(3)
print('BUDGET', O.engines[0].threadsRequested, O.engines[0].threadsUsed)
"""
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=_env(2), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "BUDGET 2 2" in r.stdout


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("YADE_EXT_TEST_THREADS", "1") != "1", reason="already the 2-thread run")
def test_energy_balance_and_regression_tests_pass_with_two_threads():
    """Re-run the energy-balance, energy-audit and fast regression tests in a process with 2 threads."""
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-x", str(ROOT / "tests"),
                        "-k", TWO_THREAD_SELECTION, "--deselect", "tests/test_threads.py"],
                       cwd=ROOT, env=_env(2, budget_off=True), capture_output=True, text=True, timeout=900)
    tail = (r.stdout + r.stderr)[-4000:]
    assert r.returncode == 0, tail
    assert " passed" in tail


def test_thread_budget_gives_interaction_loop_the_threads_its_interactions_can_use():
    """ThreadBudget and InteractionLoop.ompThreads with 2 threads: 1200 separate spheres (no
    interaction) give InteractionLoop 1 thread; a chain of 1200 touching spheres (1199 contacts,
    more than 2 x minInteractionsPerThread) gives it YADE's default (-1: every thread); an ompThreads
    the user set is kept; minInteractionsPerThread = 0 lifts the limit; O.save writes the value the
    budget set as YADE's default (a loaded scene would otherwise take it for the user's and keep it)."""
    code = f"""
import sys; sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / 'tests')!r}]
import conftest
from yade import O, utils
from yade_ext import engines, materials, runner
def scene(spacing, user_threads=None, per_thread=None):
    O.reset()
    m = materials.aluminium()
    O.materials.append(m)
    O.bodies.append([utils.sphere((spacing * i, 0, 0), 50e-6, material=m) for i in range(1200)])
    O.engines = engines.standard_engines()
    loop = [e for e in O.engines if e.__class__.__name__ == 'InteractionLoop'][0]
    if user_threads is not None: loop.ompThreads = user_threads
    if per_thread is not None: O.engines[0].minInteractionsPerThread = per_thread
    O.dt = 1e-12
    runner.run_steps(3)
    real = sum(1 for i in O.interactions if i.isReal)
    print('CASE', spacing, user_threads, per_thread, real, O.engines[0].threadsUsed, O.engines[0].interactionLoopThreads, loop.ompThreads)
scene(3e-4)
scene(99e-6)
scene(3e-4, user_threads=2)
scene(3e-4, per_thread=0)
# O.save writes the value the budget set as YADE's default, so that the loaded scene's budget keeps it
import tempfile, os
scene(3e-4)
f = os.path.join(tempfile.mkdtemp(), 's.yade')
O.save(f)
O.load(f)
loop = [e for e in O.engines if e.__class__.__name__ == 'InteractionLoop'][0]
print('LOADED', loop.ompThreads)
runner.run_steps(1)
print('STEPPED', loop.ompThreads)
"""
    env = _env(2)
    env.pop("YADE_EXT_MIN_BODIES_PER_THREAD", None)  # ThreadBudget's own limits
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    cases = [line.split()[1:] for line in r.stdout.splitlines() if line.startswith("CASE")]
    assert len(cases) == 5, r.stdout[-3000:]
    # (real contacts, threads used, interactionLoopThreads, ompThreads)
    assert cases[0][3:] == ["0", "2", "1", "1"]
    assert cases[1][3:] == ["1199", "2", "0", "-1"]
    assert cases[2][3:] == ["0", "2", "1", "2"]   # the user's 2 stays
    assert cases[3][3:] == ["0", "2", "0", "-1"]
    assert "LOADED -1" in r.stdout and "STEPPED 1" in r.stdout, r.stdout[-2000:]
