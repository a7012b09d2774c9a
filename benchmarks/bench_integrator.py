"""NewtonIntegrator with and without its reads ahead (tools/yade-patches/0004), on the dense 3D die (issue 22).

    bin/yade -n -j1 -x benchmarks/bench_integrator.py [nParticles=3000] [density=0.72] [steps=200] [blocks=8]

The scene is bench_contact_loop.py's dense state (yade_ext.dense_state, made if missing: 13 min to most of an hour), on the
standard engines with SphereContactLoop, the upper punch at 1 m/s and energy tracking on, as the rows run.
One process, one scene: blocks of ``steps`` steps alternate between ``prefetchDistance`` 0 (nothing
requested ahead) and the default 8, so that both see the same host (on this machine whole processes
differ by 30 % from run to run, while blocks in one process differ by a few %). The patch's other
change, the energy terms added by index, is in both. Prints the integrator's µs per step of every
block, the medians and their ratio, and the whole step's. Not a test; say what else ran on the machine.
"""
import statistics
import sys

from yade import O
from yade_ext import dense_state, params, runner

b = params.read_params(dict(nParticles=3000, density=0.72, steps=200, blocks=8))
meta = dense_state.ensure(b.nParticles, b.density, "bench_integrator")
dense_state.load(b.nParticles, b.density, "moving")
integrator = O.engines[-1]
if not hasattr(integrator, "prefetchDistance"):
    sys.exit(f"the standard engines end with {integrator.__class__.__name__}, without prefetchDistance (patch 0004)")
distance = integrator.prefetchDistance
runner.run_steps(100)
times = {False: [], True: []}
walls = {False: [], True: []}
for block in range(2 * b.blocks):
    base = block % 2 == 1
    integrator.prefetchDistance = 0 if base else distance
    wall, (t,) = runner.timed_steps(b.steps, [integrator])
    walls[base].append(wall)
    times[base].append(t)
N = len(meta["ids"])
print(f"{len(O.bodies)} bodies ({N} particles at relative density {meta['density']:.3f}), {O.numThreads} thread(s), "
      f"{b.blocks} blocks of {b.steps} steps per code, alternating:")
for base, name in ((True, "prefetchDistance 0"), (False, f"prefetchDistance {distance}")):
    print(f"  {name:20s} integrator µs/step: " + " ".join(f"{t * 1e6:.0f}" for t in times[base])
          + f"   median {statistics.median(times[base]) * 1e6:.0f} ({statistics.median(times[base]) / N * 1e9:.0f} ns per particle);"
          f" whole step median {statistics.median(walls[base]) * 1e6:.0f}")
print(f"  without / with the reads ahead: integrator {statistics.median(times[True]) / statistics.median(times[False]):.2f}, "
      f"whole step {statistics.median(walls[True]) / statistics.median(walls[False]):.2f}")
