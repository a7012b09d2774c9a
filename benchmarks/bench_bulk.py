"""Cost of the high-density bulk response (cpp/BulkResponse.hpp) per dense step, against the thesis's
pairwise law alone on the same state (issue 21's goal: <= 1.3x).

A random packing of ``n`` aluminium spheres (a simple cubic lattice jittered by 0.2 R in a periodic
cell) is pressed isotropically to relative density ``density`` (damped, not timed) and saved; then,
from that saved state each time, ``steps`` steps are timed with highDensity = 'none' and 'bulk'
alternately, ``repeats`` times, best of each, 1 thread; per-engine times (O.timingEnabled) say
where the difference goes.

    bin/yade -n -j1 -x benchmarks/bench_bulk.py [n=1000] [density=0.85] [steps=1000] [repeats=3]

Not a test: numbers only. Say what else was running when you quote them.
"""
import math
import random
import time

from yade import Matrix3, O, utils
from yade_ext import engines, materials, params, runner, timestep

b = params.read_params(dict(n=1000, density=0.85, steps=1000, repeats=3, seed=1))
R = 50e-6
cells = round(b.n ** (1 / 3))
O.periodic = True
a = 2.2 * R
O.cell.hSize = Matrix3(cells * a, 0, 0, 0, cells * a, 0, 0, 0, cells * a)
mat = materials.aluminium(adhesion=False, friction=True)
O.materials.append(mat)
rng = random.Random(b.seed)
for i in range(cells):
    for j in range(cells):
        for k in range(cells):
            c = [(x + 0.5) * a + rng.uniform(-0.1, 0.1) * R for x in (i, j, k)]
            O.bodies.append(utils.sphere(c, R, material=mat))
O.engines = engines.standard_engines(damping=0.3)
O.dt = 0.2 * timestep.critical_time_step()
solid = len(O.bodies) * 4 * math.pi * R ** 3 / 3
press = 15000
rate = math.log(b.density / (solid / O.cell.volume)) / 3 / (press * O.dt)
O.cell.velGrad = Matrix3(-rate, 0, 0, 0, -rate, 0, 0, 0, -rate)
t0 = time.time()
while solid / O.cell.volume < b.density:
    runner.run_steps(500)
O.cell.velGrad = Matrix3.Zero
contacts = sum(1 for i in O.interactions if i.isReal)
print(f"bench_bulk: {len(O.bodies)} particles pressed to D = {solid / O.cell.volume:.4f} in {time.time() - t0:.0f} s "
      f"(not timed), {contacts} contacts", flush=True)
O.saveTmp("dense")


def timed(mode):
    O.loadTmp("dense")
    for m in O.materials:
        m.highDensity = mode
    runner.run_steps(50)  # the bulk state is made (apparent radii grow) before the clock starts
    wall, times = runner.timed_steps(b.steps, list(O.engines))
    per_engine = {e.__class__.__name__: t * 1e6 for e, t in zip(O.engines, times)}
    bulk = next(e for e in O.engines if e.label == engines.BULK_LABEL)
    return wall * 1e6, per_engine, bulk.nActivated


best = {}
for r in range(b.repeats):
    for mode in ("none", "bulk"):
        us, per, nact = timed(mode)
        if mode not in best or us < best[mode][0]:
            best[mode] = (us, per, nact)
print(f"bench_bulk: best of {b.repeats} x {b.steps} steps, 1 thread")
for mode in ("none", "bulk"):
    us, per, nact = best[mode]
    top = ", ".join(f"{k} {v:.0f}" for k, v in sorted(per.items(), key=lambda kv: -kv[1])[:4])
    print(f"  highDensity={mode!r}: {us:.0f} us/step = {us / len(O.bodies):.3f} us/particle-step ({nact} confined); "
          f"engines [us/step]: {top}")
print(f"bench_bulk: bulk / none = {best['bulk'][0] / best['none'][0]:.3f} (goal <= 1.3)")
