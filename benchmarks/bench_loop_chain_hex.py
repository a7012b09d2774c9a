"""SphereContactLoop against YADE's generic path on the thesis's small scenes (issue 22: "the chain and hex
benefit too"): the Paper A chain (100 Al particles, 2 contacts each) and Paper D's hex assembly (992
particles, 6 contacts each), each built twice, with contactLoop='generic' and 'own',
and warmed up by ``warmup`` steps (the shock under way), then taking turns of ``steps`` steps from that
state (O.loadTmp before each turn) ``rounds`` times, 1 thread, energy tracking on (as the scenarios run).
A third path runs ours with NewtonIntegrator's reads ahead off (``prefetchDistance`` 0,
tools/yade-patches/0004).

    bin/yade -n -j1 -x benchmarks/bench_loop_chain_hex.py [steps=2000] [rounds=11] [warmup=2000]

Prints, per scene, each path's median us per step and per particle-step over the rounds and the median of
the rounds' generic/own ratios (turns a second apart see the same host; the VM's own speed drifts by
20-45 % between runs minutes apart). Not a test: numbers only. Say what else was running when you quote them.
"""
import statistics
import time
import types

from yade import O
from yade_ext import engines, params, runner
from yade_ext.scenarios import assembly2d, chain

b = params.read_params(dict(steps=2000, rounds=11, warmup=2000))
LOOPS = ("generic", "own")
INTEGRATOR_BASE = "own, no reads ahead"
SCENES = {
    "chain (Paper A, 100 particles)": (chain.build, chain.DEFAULTS, {}),
    "hex (Paper D, 992 particles)": (assembly2d.build, assembly2d.DEFAULTS, {}),
}


def particles():
    from yade import Sphere
    return sum(1 for x in O.bodies if isinstance(x.shape, Sphere) and x.isStandalone)


for name, (build, defaults, overrides) in SCENES.items():
    # each path built and warmed up once, kept in memory (O.saveTmp); every turn starts from that state
    # (the scenarios' build calls O.reset, which rules out O.switchScene), so both do the same work each round
    n = {}
    for loop in LOOPS:
        build(types.SimpleNamespace(**dict(defaults, contactLoop=loop, **overrides)))
        runner.run_steps(b.warmup)
        n[loop] = particles()
        O.saveTmp(loop)
    # the third path: ours with the integrator's reads ahead off (patch 0004's NewtonIntegrator.prefetchDistance 0)
    paths = {"generic": ("generic", None), "own": ("own", None), INTEGRATOR_BASE: ("own", 0)}
    times = {path: [] for path in paths}
    for r in range(b.rounds):
        for path in (list(paths) if r % 2 == 0 else list(paths)[::-1]):
            loop, distance = paths[path]
            O.loadTmp(loop)
            if distance is not None:  # (prefetchDistance is not saved: loadTmp restores the default)
                next(e for e in O.engines if e.label == engines.INTEGRATOR_LABEL).prefetchDistance = distance
            t0 = time.perf_counter()
            runner.run_steps(b.steps)
            times[path].append((time.perf_counter() - t0) / b.steps * 1e6)
    print(f"bench_loop_chain_hex: {name}, {b.rounds} rounds of {b.steps} steps per path taking turns, 1 thread")
    for path, (loop, _) in paths.items():
        med = statistics.median(times[path])
        print(f"  {path:8s}: median {med:8.1f} us/step = {med / n[loop]:.3f} us/particle-step")
    for slower, faster in (("generic", "own"), (INTEGRATOR_BASE, "own")):
        ratios = [g / o for g, o in zip(times[slower], times[faster])]
        q = statistics.quantiles(ratios, n=4)
        print(f"  {slower} / {faster} = {statistics.median(ratios):.3f} (median of the rounds; quartiles {q[0]:.3f} / {q[2]:.3f})",
              flush=True)
