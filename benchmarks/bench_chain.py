"""Benchmark: wall time of the Paper A default chain run (100 Al particles, 1 J/g, 10 m/s) and
where the time goes (YADE's per-engine timing). Goal: <= 10 s on this 2-core machine.

    bin/yade -n -x benchmarks/bench_chain.py [repeats=2]
"""
import time
import types

from yade import O
from yade_ext import params, runner
from yade_ext.scenarios import chain

b = params.read_params(dict(repeats=2))
p = types.SimpleNamespace(**chain.DEFAULTS)
best = None
for r in range(b.repeats):
    O.reset()
    t0 = time.perf_counter()
    h, s, e, summary = chain.run(p)
    total = time.perf_counter() - t0
    print(f"  repeat {r}: {total:.2f} s total ({summary['wall_clock_s']:.2f} s stepping, {summary['steps']} steps, "
          f"{summary['steps_per_second']:.0f} steps/s)")
    best = total if best is None else min(best, total)
# profile one run with YADE's engine timers
O.reset()
chain_p = types.SimpleNamespace(**dict(chain.DEFAULTS, stopCriterion="time", maxTime=30e-6))
hh = chain.build(chain_p)
O.timingEnabled = True
t0 = time.perf_counter()
runner.run_steps(int(chain_p.maxTime / O.dt))
wall = time.perf_counter() - t0
print(f"bench_chain: Paper A default, best of {b.repeats}: {best:.2f} s (goal <= 10 s), {O.numThreads} thread(s)")
print(f"  profile over {O.iter} steps ({wall:.2f} s):")
for eng in O.engines:
    print(f"    {eng.__class__.__name__:34s} {eng.execTime * 1e-9:6.2f} s  ({100 * eng.execTime * 1e-9 / wall:5.1f} %)")
