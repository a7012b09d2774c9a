"""NewtonIntegrator with and without its reads ahead (tools/yade-patches/0004), on the dense 3D die (issue 22).

    bin/yade -n -j1 -x benchmarks/bench_integrator.py [nParticles=3000] [density=0.72] [steps=200] [blocks=8]

The scene is bench_contact_loop.py's dense state (made by it if missing: most of an hour), on the
standard engines with SphereContactLoop, the upper punch at 1 m/s and energy tracking on, as the rows run.
One process, one scene: blocks of ``steps`` steps alternate between ``prefetchDistance`` 0 (nothing
requested ahead) and the default 8, so that both see the same host (on this machine whole processes
differ by 30 % from run to run, while blocks in one process differ by a few %). The patch's other
change, the energy terms added by index, is in both. Prints the integrator's µs per step of every
block, the medians and their ratio, and the whole step's. Not a test; say what else ran on the machine.
"""
import json
import statistics
import subprocess
import sys
from pathlib import Path

import yade_ext
from yade import O
from yade_ext import engines, output, params, runner

ROOT = Path(yade_ext.__file__).resolve().parent.parent
b = params.read_params(dict(nParticles=3000, density=0.72, steps=200, blocks=8))
STATE = output.out_root() / "bench_contact_loop" / f"dense_N{b.nParticles}_{b.density}.yade.bz2"
META = STATE.with_suffix(".json")

if not META.is_file():
    print("making the dense state with bench_contact_loop.py (not timed) ...", flush=True)
    subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-j1", "-x", str(ROOT / "benchmarks" / "bench_contact_loop.py"), "worker=-1",
                    f"nParticles={b.nParticles}", f"density={b.density}"], check=True)
meta = json.loads(META.read_text())
O.load(str(STATE))
engines.replace_engines(engines.standard_engines(contact_loop="own"))
O.bodies[meta["upper"]].state.vel = (0, 0, -1.0)
O.trackEnergy = True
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
