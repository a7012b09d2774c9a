"""Cost of the high-density bulk response in the 3D die, where the particle contacts are SphereContactLoop's
(issue 21's goal: <= 1.3x the pairwise law per dense step; benchmarks/bench_bulk.py measures the generic
path in a periodic cell, which the loop cannot run).

    bin/yade -n -j1 -x benchmarks/bench_bulk_die.py [nParticles=1000] [density=0.9] [steps=500] [repeats=3]

The scene: the 3D die's settled fill (yade_ext.scenarios.die3d defaults, ``nParticles`` Al spheres, the
die's radius scaled to keep the default fill height), pressed with the bulk response at 10 m/s to relative
density ``density`` and saved (once, cached in out/bench_bulk_die/, not timed). Then, from that saved
state each time, the punch held, ``steps`` steps after 50 warm-up are timed with highDensity = 'none' and
'bulk' alternately, ``repeats`` times, best of each, 1 thread, energy tracking on (as the rows run);
per-engine times (O.timingEnabled) say where the difference goes.

Not a test: numbers only. Say what else was running when you quote them.
"""
import math
import time
import types

from yade import O
from yade_ext import engines, output, params, runner
from yade_ext.scenarios import die3d

b = params.read_params(dict(nParticles=1000, density=0.9, steps=500, repeats=3))
p = types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, dieRadius=die3d.DEFAULTS["dieRadius"] * math.sqrt(b.nParticles / 3000),
                                 quiet=True, vtkSnapshots=False, punchSpeed=10.0, unload=False, highDensity="bulk"))
STATE = output.out_root() / "bench_bulk_die" / f"dense_N{b.nParticles}_{b.density}.yade.bz2"


def make_state():
    die3d.pressed(p, b.density)
    STATE.parent.mkdir(parents=True, exist_ok=True)
    O.save(str(STATE))


def timed(mode):
    O.load(str(STATE))
    for m in O.materials:
        if hasattr(m, "highDensity"):
            m.highDensity = mode
    runner.run_steps(50)
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    t = time.perf_counter()
    runner.run_steps(b.steps)
    wall = (time.perf_counter() - t) / b.steps
    per_engine = {e.__class__.__name__: e.execTime * 1e-9 / b.steps for e in O.engines if e.execTime > 0}
    O.timingEnabled = False
    bulk = next(e for e in O.engines if e.label == engines.BULK_LABEL)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    return wall, per_engine, bulk.nActivated, loop.contactCount


if not STATE.exists():
    t0 = time.time()
    make_state()
    print(f"bench_bulk_die: state made in {time.time() - t0:.0f} s (not timed): {STATE}", flush=True)
best = {}
for _ in range(b.repeats):
    for mode in ("none", "bulk"):
        r = timed(mode)
        if mode not in best or r[0] < best[mode][0]:
            best[mode] = r
print(f"bench_bulk_die: {b.nParticles} particles in the die at D = {b.density}, best of {b.repeats} x {b.steps} steps, 1 thread")
for mode in ("none", "bulk"):
    wall, per, nact, contacts = best[mode]
    top = ", ".join(f"{k} {v * 1e6:.0f}" for k, v in sorted(per.items(), key=lambda kv: -kv[1])[:5])
    print(f"  highDensity={mode!r}: {wall * 1e6:.0f} us/step = {wall / b.nParticles * 1e6:.3f} us/particle-step ({contacts} particle contacts, "
          f"{nact} confined); engines [us/step]: {top}")
print(f"bench_bulk_die: bulk / none = {best['bulk'][0] / best['none'][0]:.3f} (goal <= 1.3)")
