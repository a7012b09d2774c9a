"""Cost of the high-density bulk response in the 3D die, where the particle contacts are SphereContactLoop's
(issue 21's goal: <= 1.3x the pairwise law per dense step; benchmarks/bench_bulk.py measures the generic
path in a periodic cell, which the loop cannot run).

    bin/yade -n -j1 -x benchmarks/bench_bulk_die.py [nParticles=1000] [density=0.9] [steps=100] [rounds=21]

The scene: the 3D die's settled fill (yade_ext.scenarios.die3d defaults, ``nParticles`` Al spheres, the
die's radius scaled to keep the default fill height), pressed with the bulk response at 10 m/s to relative
density ``density`` and saved (once, cached in out/bench_bulk_die/, not timed). Then that state is loaded
twice, side by side (O.switchScene), with highDensity = 'none' and 'bulk', 50 warm-up steps each, the punch
held; the two scenes take turns of ``steps`` steps, ``rounds`` times, 1 thread, energy tracking on (as the
rows run). The result is the median over the rounds of each round's bulk/none ratio (turns seconds apart
see the same host); per-engine times (O.timingEnabled) say where the difference goes.

Not a test: numbers only. Say what else was running when you quote them.
"""
import math
import time
import types

from yade import O
from yade_ext import engines, output, params, runner
from yade_ext.scenarios import die3d

b = params.read_params(dict(nParticles=1000, density=0.9, steps=100, rounds=21))
p = types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, dieRadius=die3d.DEFAULTS["dieRadius"] * math.sqrt(b.nParticles / 3000),
                                 quiet=True, vtkSnapshots=False, punchSpeed=10.0, unload=False, highDensity="bulk"))
STATE = output.out_root() / "bench_bulk_die" / f"dense_N{b.nParticles}_{b.density}.yade.bz2"


def make_state():
    die3d.pressed(p, b.density)
    # saved on the generic path: the file then holds no SphereContactLoop, whose saved attributes change
    # with the plugin (a state saved by session 16's loop could not be read by session 19's: MemoryError)
    engines.replace_engines(engines.standard_engines(contact_loop="generic"))
    STATE.parent.mkdir(parents=True, exist_ok=True)
    O.save(str(STATE))


def load_state():
    """The saved state, remade first if this build cannot read it (saved by an older one)."""
    try:
        O.load(str(STATE))
    except Exception as e:  # a misread archive: boost raises what it meets (MemoryError, an archive error)
        print(f"bench_bulk_die: {STATE} cannot be read by this build ({type(e).__name__}: {e}): made again", flush=True)
        make_state()
        O.load(str(STATE))
    engines.replace_engines(engines.standard_engines(contact_loop="own"))


def prepare(mode):
    """The saved state in the current scene with the option set to ``mode``, on our contact loop, warmed
    up by 50 steps."""
    load_state()
    for m in O.materials:
        if hasattr(m, "highDensity"):
            m.highDensity = mode
    runner.run_steps(50)
    for e in O.engines:
        e.execTime = 0


def engine_times():
    return {e.__class__.__name__: e.execTime for e in O.engines if e.execTime > 0}


if not STATE.exists():
    t0 = time.time()
    make_state()
    print(f"bench_bulk_die: state made in {time.time() - t0:.0f} s (not timed): {STATE}", flush=True)
# Both modes live side by side (O.switchScene) and take turns of ``steps`` steps, ``rounds`` times, the first
# mode alternating: each round's two turns are seconds apart, so the host's slower minutes slow both and the
# round's ratio keeps its meaning; the median of the rounds' ratios is the result (the host moved a
# mode's step by 25 % between runs a minute apart, which a best-of over separate runs cannot undo).
prepare("none")
O.switchScene()
prepare("bulk")
O.switchScene()
scene_of = {"none": 0, "bulk": 1}
current = 0
walls = {"none": [], "bulk": []}
totals = {"none": {}, "bulk": {}}
O.timingEnabled = True
for r in range(b.rounds):
    for mode in (("none", "bulk") if r % 2 == 0 else ("bulk", "none")):
        if scene_of[mode] != current:
            O.switchScene()
            current = scene_of[mode]
        t = time.perf_counter()
        runner.run_steps(b.steps)
        walls[mode].append((time.perf_counter() - t) / b.steps)
counts = {}
for mode in ("none", "bulk"):
    if scene_of[mode] != current:
        O.switchScene()
        current = scene_of[mode]
    totals[mode] = engine_times()
    bulk = next(e for e in O.engines if e.label == engines.BULK_LABEL)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    counts[mode] = (bulk.nActivated, loop.contactCount)
O.timingEnabled = False
ratios = sorted(bb / nn for nn, bb in zip(walls["none"], walls["bulk"]))
median = ratios[len(ratios) // 2] if len(ratios) % 2 else 0.5 * (ratios[len(ratios) // 2 - 1] + ratios[len(ratios) // 2])
print(f"bench_bulk_die: {b.nParticles} particles in the die at D = {b.density}, {b.rounds} rounds of {b.steps} steps per mode "
      f"taking turns, 1 thread")
for mode in ("none", "bulk"):
    w = sorted(walls[mode])
    n_steps = b.rounds * b.steps
    top = ", ".join(f"{k} {v * 1e-3 / n_steps:.0f}" for k, v in sorted(totals[mode].items(), key=lambda kv: -kv[1])[:5])
    nact, contacts = counts[mode]
    print(f"  highDensity={mode!r}: median {w[len(w) // 2] * 1e6:.0f} us/step (fastest round {w[0] * 1e6:.0f}, slowest {w[-1] * 1e6:.0f}) = "
          f"{w[len(w) // 2] / b.nParticles * 1e6:.3f} us/particle-step ({contacts} particle contacts, {nact} confined); "
          f"engines [us/step, mean]: {top}")
print(f"bench_bulk_die: rounds' bulk/none ratios: quartiles {ratios[len(ratios) // 4]:.3f} / {median:.3f} / {ratios[(3 * len(ratios)) // 4]:.3f}, "
      f"fastest-round ratio {min(walls['bulk']) / min(walls['none']):.3f}")
print(f"bench_bulk_die: bulk / none = {median:.3f} (median of the rounds; goal <= 1.3)")
