"""What reading O.interactions costs on our contact loop (SphereContactLoop puts the contacts read into the
container until the next step: cpp/SphereContactLoopMirror.cpp) against YADE's generic path, which keeps
them there. Paper D's hex assembly (992 particles, 6 contacts each), built on each path and warmed up by
``warmup`` steps, 1 thread; then ``rounds`` rounds, taking turns between the paths, each timing:

- a full read: ``[I.phys.normalForce for I in O.interactions if I.isReal]`` (one Python object per
  interaction on both paths; on ours the contacts are put in first);
- ``pairs`` pair reads of particle contacts (the pairs in contact a step before): ``has(i, j)``, then
  ``[i, j].isReal`` and ``.phys.normalForce``;
- the step after a full read (on ours it takes them out again) against a step after none.

    bin/yade -n -j1 -x benchmarks/bench_interactions_read.py [warmup=2000] [rounds=7] [pairs=1000]

Prints medians over the rounds in µs per contact (full read), per call (pair reads) and per step, and
own/generic ratios measured in the same run. Not a test: numbers only; say what else was running.
"""
import statistics
import time
import types

from yade import O
from yade_ext import params, runner
from yade_ext.scenarios import assembly2d

b = params.read_params(dict(warmup=2000, rounds=7, pairs=1000))
LOOPS = ("generic", "own")


def particle_pairs():
    from yade import Sphere
    ids = {x.id for x in O.bodies if isinstance(x.shape, Sphere) and x.isStandalone}
    return [(I.id1, I.id2) for I in O.interactions if I.isReal and I.id1 in ids and I.id2 in ids]


for loop in LOOPS:
    assembly2d.build(types.SimpleNamespace(**dict(assembly2d.DEFAULTS, contactLoop=loop)))
    runner.run_steps(b.warmup)
    O.saveTmp(loop)

res = {loop: dict(full=[], pair=[], step=[], step_after_read=[]) for loop in LOOPS}
contacts = {}
for r in range(b.rounds):
    for loop in (LOOPS if r % 2 == 0 else LOOPS[::-1]):
        O.loadTmp(loop)
        runner.run_steps(10)  # the loaded scene's first steps (the loop restores its state) out of the timing
        t0 = time.perf_counter()
        runner.run_steps(1)
        res[loop]["step"].append((time.perf_counter() - t0) * 1e6)
        t0 = time.perf_counter()
        forces = [I.phys.normalForce for I in O.interactions if I.isReal]
        res[loop]["full"].append((time.perf_counter() - t0) * 1e6 / len(forces))
        contacts[loop] = len(forces)
        t0 = time.perf_counter()
        runner.run_steps(1)
        res[loop]["step_after_read"].append((time.perf_counter() - t0) * 1e6)
        pairs = particle_pairs()[:b.pairs]
        runner.run_steps(1)  # (on ours: the contacts put in by that read taken out again)
        t0 = time.perf_counter()
        for a, c in pairs:
            if O.interactions.has(a, c):
                I = O.interactions[a, c]
                if I.isReal:
                    I.phys.normalForce
        res[loop]["pair"].append((time.perf_counter() - t0) * 1e6 / len(pairs))

print(f"bench_interactions_read: hex (Paper D, 992 particles), {b.rounds} rounds taking turns, 1 thread; "
      f"real contacts: {contacts}")
med = {loop: {k: statistics.median(v) for k, v in res[loop].items()} for loop in LOOPS}
for key, what in (("full", "us per contact, full read"), ("pair", "us per pair read (has, [])"), ("step", "us per step"),
                  ("step_after_read", "us, step after a full read")):
    print(f"  {what:28s}: generic {med['generic'][key]:9.2f}   own {med['own'][key]:9.2f}   own/generic "
          f"{med['own'][key] / med['generic'][key]:.2f}")
print(f"  own: the step after a full read costs {med['own']['step_after_read'] / med['own']['step']:.2f}x a step "
      f"(generic {med['generic']['step_after_read'] / med['generic']['step']:.2f}x)", flush=True)
