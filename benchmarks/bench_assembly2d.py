"""Benchmark: the whole `hex` run of Paper D (992 Al particles, R = 50 µm, container 32 radii, hammer
5 m/s, 0.3 J/g; yade_ext.scenarios.assembly2d.DEFAULTS) with 1 and 2 OpenMP threads, and where the time goes.
Goal: the whole hex run <= 3 min with 2 threads on this 2-core machine.

    bin/yade -n -x benchmarks/bench_assembly2d.py [threads='1,2'] [profileSteps=5000]

YADE fixes its OpenMP thread count when it starts (``-j``), so each thread count runs in its own
``bin/yade -n -jN`` process (this script re-launches itself with ``worker=N``). Each worker runs
the full hex case as the scenario script does (without ParaView files and figures), prints wall
time and steps/s, then profiles ``profileSteps`` steps from a fresh build with O.timingEnabled
(time per engine). The parent prints the table and the speed-up t(1)/t(2), and each worker's CPU
time / wall time: about N for N threads on an idle machine; less means another process held a core
(the machine is shared), which hurts 2 threads badly since OpenMP threads meet at every step.
"""
import json
import os
import subprocess
import sys
import time
import types
from pathlib import Path

import yade_ext
from yade import O
from yade_ext import params, runner
from yade_ext.scenarios import assembly2d

ROOT = Path(yade_ext.__file__).resolve().parent.parent  # __file__ of a YADE script is the launcher's
SCRIPT = ROOT / "benchmarks" / "bench_assembly2d.py"

b = params.read_params(dict(threads="1,2", profileSteps=5000, worker=0))

if b.worker:
    p = types.SimpleNamespace(**dict(assembly2d.DEFAULTS, vtkInterval=0.0))
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    h, s, e, summary = assembly2d.run(p)
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    O.reset()
    h = assembly2d.build(p)
    runner.run_steps(200)
    O.timingEnabled = True
    t1 = time.perf_counter()
    runner.run_steps(b.profileSteps)
    wall = time.perf_counter() - t1
    prof = {f"{i}:{eng.__class__.__name__}": eng.execTime * 1e-9 for i, eng in enumerate(O.engines)}
    O.timingEnabled = False
    print("BENCH " + json.dumps(dict(threads=O.numThreads, total_s=total, cpu_s=cpu, load_before=load0, load_after=os.getloadavg()[0], stepping_s=summary["wall_clock_s"], steps=summary["steps"],
                                     steps_per_second=summary["steps_per_second"], profile_steps=b.profileSteps, profile_wall_s=wall,
                                     profile=prof, n_particles=summary["n_particles"],
                                     contacts=sum(1 for i in O.interactions if i.isReal))))
else:
    results = {}
    for n in [int(x) for x in str(b.threads).split(",")]:
        env = dict(os.environ, OMP_NUM_THREADS=str(n))
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", f"-j{n}", "-x", str(SCRIPT), f"worker={n}",
                            f"profileSteps={b.profileSteps}"], env=env, capture_output=True, text=True)
        lines = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH ")]
        if r.returncode != 0 or not lines:
            sys.exit(f"worker with {n} thread(s) failed:\n{r.stdout}\n{r.stderr}")
        res = json.loads(lines[-1][6:])
        results[n] = res
        print(f"  {n} thread(s) (O.numThreads={res['threads']}): whole hex run {res['total_s']:.1f} s "
              f"({res['stepping_s']:.1f} s stepping, {res['steps']} steps, {res['steps_per_second']:.0f} steps/s, "
              f"{res['n_particles']} particles)")
        # CPU time / wall time of the worker: ~N for N threads on an otherwise idle machine; less means
        # another process took a core (OpenMP threads then wait for each other at every step)
        print(f"    CPU/wall {res['cpu_s'] / res['total_s']:.2f} (load average {res['load_before']:.2f} before, "
              f"{res['load_after']:.2f} after)")
        print(f"    profile over {res['profile_steps']} steps ({res['profile_wall_s']:.2f} s, {res['contacts']} contacts at the end):")
        for k, v in res["profile"].items():
            print(f"      {k:40s} {v:7.3f} s ({100 * v / res['profile_wall_s']:5.1f} %)")
    print("bench_assembly2d: hex case (goal <= 180 s with 2 threads)")
    for n, res in results.items():
        print(f"  {n} thread(s): {res['total_s']:.1f} s, {res['steps_per_second']:.0f} steps/s")
    if 1 in results and 2 in results:
        print(f"  speed-up 2 threads / 1 thread: {results[1]['total_s'] / results[2]['total_s']:.2f}")
