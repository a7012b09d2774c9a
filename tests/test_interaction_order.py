"""InteractionOrder (cpp/InteractionOrder.{hpp,cpp}): the interaction container reordered along a
Morton curve of the pairs' positions. Checked against an independent Python Morton code (bit loop,
not the C++'s bit spreading), through YADE's container (every pair found by its ids), and on the
bodies' forces and positions of a compaction run against the same run in the collider's order: the
collider erases pairs through their back-index (linIx), so a reorder that did not move linIx with
its interaction, or lost a pair, fails there (both mutations tried). The 2-thread defaults are
checked in a process with 2 threads."""
import math
import os
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from scenes import morton_bit_loop as morton
from yade_ext import runner
from yade_ext.scenarios import die3d

ROOT = Path(__file__).resolve().parent.parent
R = 50e-6


def params(**kw):
    # the generic path: InteractionOrder sorts the interaction container, which then holds every contact
    return types.SimpleNamespace(**dict(die3d.DEFAULTS, quiet=True, vtkSnapshots=False, nParticles=200, dieRadius=5.0, contactLoop="generic",
                                        punchSpeed=10.0, unload=False, **kw))


def python_keys():
    """(low key, high key, id1, id2) of every real interaction in container order, as InteractionOrder defines them."""
    from yade import O
    from yade.wrapper import Sphere
    spheres = [b for b in O.bodies if b is not None and isinstance(b.shape, Sphere)]
    lo = np.min([tuple(b.state.pos) for b in spheres], axis=0)
    cell = 2 * min(b.shape.radius for b in spheres)
    key = {}
    for b in spheres:
        c = [min(0x1FFFFF, max(0, math.floor((b.state.pos[k] - lo[k]) / cell))) for k in range(3)]
        key[b.id] = morton(c)
    big = 2 ** 64 - 1
    out = []
    for i in O.interactions:
        a, b = key.get(i.id1, big), key.get(i.id2, big)
        out.append((min(a, b), max(a, b), i.id1, i.id2))
    return out


def pressed_scene(steps=3000):
    """200 particles in a 5 R die pressed at 10 m/s from the settled fill: 370 real contacts, 1577 pairs."""
    h = die3d.build(params())
    runner.run_steps(steps)
    return h


@pytest.mark.slow
def test_sorted_container_follows_the_morton_curve_and_keeps_every_pair():
    from yade import O
    from yade.wrapper import InteractionOrder
    pressed_scene()
    before = python_keys()
    assert len(before) > 300
    assert before != sorted(before), "the collider's order is already sorted: the test would not see a sort"
    order = InteractionOrder()
    order.sortNow()
    assert order.sorts == 1
    after = python_keys()
    assert after == sorted(before)  # the same pairs, in the key order computed independently
    # YADE's container finds every pair by its ids
    assert all(O.interactions.has(k[2], k[3]) for k in after)


def test_the_physics_is_that_of_the_collider_order_to_rounding():
    """The same pressing (3000 + 2000 steps) with the container reordered every 100 steps and in the
    collider's order: every particle's position within 1e-9 R and the upper punch force within 1e-8
    relative (observed 4e-11 R and 4e-10: only the order of the force sums differs). A reorder that
    lost or duplicated a pair would move the forces at once."""
    from yade import O
    from yade.wrapper import InteractionOrder

    def run(reorder):
        h = die3d.build(params())
        if reorder:
            for e in O.engines:
                if isinstance(e, InteractionOrder):
                    e.minBodies, e.onlyWithThreads, e.iterPeriod = 0, False, 100
        runner.run_steps(5000)
        order = [e for e in O.engines if isinstance(e, InteractionOrder)][0]
        pos = np.array([tuple(O.bodies[i].state.pos) for i in h["ids"]])
        force = O.forces.f(h["upper"]["id"])[2]
        return pos, force, order.sorts, [(i.id1, i.id2) for i in O.interactions]

    pos0, f0, sorts0, order0 = run(False)
    pos1, f1, sorts1, order1 = run(True)
    assert sorts0 == 0 and sorts1 == 50
    assert order0 != order1 and sorted(order0) == sorted(order1)
    assert abs(f0) > 0
    assert_allclose(pos1, pos0, rtol=0, atol=1e-9 * R)
    assert_allclose(f1, f0, rtol=1e-8)


def test_defaults_reorder_only_large_scenes_run_with_two_threads():
    """In a process with 2 threads: the standard engines' InteractionOrder leaves a 200-particle
    scene alone (minBodies 1000) and reorders it with minBodies = 0; on one thread (this process)
    it never reorders."""
    from yade import O
    pressed_scene(200)
    assert O.engines[[type(e).__name__ for e in O.engines].index("InteractionOrder")].sorts == 0
    code = f"""
import sys, types; sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / 'tests')!r}]
import conftest
from yade import O
from yade_ext import runner
from yade_ext.scenarios import die3d
from yade.wrapper import InteractionOrder
for min_bodies in (1000, 0):
    p = types.SimpleNamespace(**dict(die3d.DEFAULTS, quiet=True, vtkSnapshots=False, nParticles=200, dieRadius=5.0, unload=False,
                                     contactLoop="generic"))
    die3d.build(p)
    order = [e for e in O.engines if isinstance(e, InteractionOrder)][0]
    order.minBodies, order.iterPeriod = min_bodies, 100
    runner.run_steps(1000)
    print('SORTS', min_bodies, O.numThreads, order.sorts)
"""
    env = dict(os.environ, OMP_NUM_THREADS="2", YADE_EXT_MIN_BODIES_PER_THREAD="0")
    env.pop("PYTEST_ADDOPTS", None)
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "SORTS 1000 2 0" in r.stdout and "SORTS 0 2 10" in r.stdout, r.stdout[-2000:]
