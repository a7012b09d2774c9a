"""Benchmark: 1 vs 2 OpenMP threads, on an idle core pair and next to one competing busy process,
with the default wait policy (OMP_WAIT_POLICY=passive, set by the launchers) and with
OMP_WAIT_POLICY=active (libgomp's spinning), for the Paper A default chain and the 2D `random`
and `hex` cases (yade_ext.scenarios.*.DEFAULTS).

    bin/yade -n -x benchmarks/bench_threads.py [cases='chain,random,hex'] [threads='1,2']
        [policies='passive,active'] [loads='idle,busy'] [steps=0] [quick=False]

Each configuration runs in its own ``bin/yade -n -jN`` process (libgomp fixes the thread count and
the wait policy when it is loaded; this script re-launches itself with ``worker=1``). A worker
builds the case, runs 100 warm-up steps, then times ``steps`` steps (0 = the case's default count
below) and prints wall time, steps/s and CPU/wall. For ``busy`` the parent starts one
``nice -n 0`` Python busy loop before the worker and kills it after. Ratios are against the
1-thread, idle, passive run of the same case measured in the same invocation.

Why: OpenMP threads meet at a barrier in every step. Spinning threads (active policy) take a core
each while they wait, so with a busy neighbour on a 2-core machine a 2-thread run was seen 65x
slower than 1 thread; passive waiting was 7x faster than the default in such a run.

``quick=True``: tiny scenes (chain of 20, random 16, hex 8x8) and 200 steps, a smoke run of the
script itself (its timings mean little: too few steps). Other subsets, e.g.
``cases=chain threads=2 loads=busy`` (the 1-thread idle passive baseline always runs first).
Per row also µs per particle-step (dynamic spheres) and per contact-step (real interactions at the
end of the timed steps).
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
from yade_ext.scenarios import assembly2d, chain

ROOT = Path(yade_ext.__file__).resolve().parent.parent  # __file__ of a YADE script is the launcher's
SCRIPT = ROOT / "benchmarks" / "bench_threads.py"

# steps timed per case by default, meant to take a few seconds each with 1 thread on an idle machine
# (estimated from the goals: Paper A's 114000 steps <= 10 s, hex's 66000 steps <= 3 min)
DEFAULT_STEPS = dict(chain=30000, random=40000, hex=3000)
QUICK_STEPS = 200
QUICK_SIZES = dict(chain=dict(nParticles=20), random=dict(nParticles=16, widthRadii=8.0), hex=dict(nRows=8, widthRadii=8.0))
WARMUP_STEPS = 100

b = params.read_params(dict(cases="chain,random,hex", threads="1,2", policies="passive,active", loads="idle,busy",
                            steps=0, quick=False, worker=False, case="chain"))


def scenario_parameters(case, quick):
    if case == "chain":
        base = dict(chain.DEFAULTS)
    elif case in ("random", "hex"):
        base = dict(assembly2d.DEFAULTS, case=case, vtkInterval=0.0)
    else:
        raise ValueError(f"case={case!r} must be one of chain, random, hex")
    if quick:
        base.update(QUICK_SIZES[case])
    return types.SimpleNamespace(**base)


def split(text, allowed, name):
    items = [x.strip() for x in str(text).split(",") if x.strip()]
    bad = [x for x in items if x not in allowed]
    if not items or bad:
        raise ValueError(f"{name}={text!r}: each entry must be one of {allowed}")
    return items


def run_worker():
    p = scenario_parameters(b.case, b.quick)
    (chain if b.case == "chain" else assembly2d).build(p)
    steps = b.steps or (QUICK_STEPS if b.quick else DEFAULT_STEPS[b.case])
    runner.run_steps(WARMUP_STEPS)
    t0, c0 = time.perf_counter(), time.process_time()
    runner.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    from yade.wrapper import Sphere
    particles = sum(1 for body in O.bodies if body is not None and isinstance(body.shape, Sphere) and body.dynamic)
    contacts = O.interactions.countReal()
    print("BENCH " + json.dumps(dict(threads=O.numThreads, steps=steps, wall_s=wall, cpu_s=cpu, bodies=len(O.bodies),
                                     particles=particles, contacts_at_end=contacts,
                                     wait_policy=os.environ.get("OMP_WAIT_POLICY"), load=os.getloadavg()[0])))


def run_configuration(case, threads, policy, load):
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    if policy == "active":
        env["OMP_WAIT_POLICY"] = "active"  # else the launcher's default (passive) applies
    env["OMP_NUM_THREADS"] = str(threads)
    busy = None
    if load == "busy":
        busy = subprocess.Popen(["nice", "-n", "0", sys.executable, "-c", "while True: pass"])
    try:
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", f"-j{threads}", "-x", str(SCRIPT), "worker=True",
                            f"case='{case}'", f"steps={b.steps}", f"quick={b.quick}"],
                           env=env, capture_output=True, text=True)
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH ")]
    if r.returncode != 0 or not lines:
        sys.exit(f"bench_threads: {case} with {threads} thread(s), {policy}, {load} failed:\n{r.stdout}\n{r.stderr}")
    return json.loads(lines[-1][6:])


def run_parent():
    cases = split(b.cases, ("chain", "random", "hex"), "cases")
    threads = [int(t) for t in split(b.threads, ("1", "2", "3", "4"), "threads")]
    policies = split(b.policies, ("passive", "active"), "policies")
    loads = split(b.loads, ("idle", "busy"), "loads")
    print(f"bench_threads: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start"
          + (" (quick: tiny scenes, timings meaningless)" if b.quick else ""))
    for case in cases:
        print(f"\n{case}:")
        print(f"  {'threads':>7} {'load':>5} {'policy':>8} {'wall s':>8} {'steps/s':>9} {'µs/p-step':>9} {'µs/c-step':>9} "
              f"{'CPU/wall':>8} {'wall/base':>9}")
        # the baseline first, so every other row can be compared with it as soon as it is printed
        configs = [(1, "idle", "passive")] + [(n, ld, pol) for n in threads for ld in loads for pol in policies
                                              if (n, ld, pol) != (1, "idle", "passive")]
        base = None
        for n, ld, pol in configs:
            res = run_configuration(case, n, pol, ld)
            if base is None:
                base = res
            # CPU/wall: ~N for N threads on an idle machine (spinning counts as CPU time too)
            per_step = res["wall_s"] / res["steps"] * 1e6
            print(f"  {res['threads']:>7} {ld:>5} {pol:>8} {res['wall_s']:8.3f} {res['steps'] / res['wall_s']:9.0f} "
                  f"{per_step / max(res['particles'], 1):9.3f} {per_step / max(res['contacts_at_end'], 1):9.3f} "
                  f"{res['cpu_s'] / res['wall_s']:8.2f} {res['wall_s'] / base['wall_s']:9.2f}"
                  f"   ({res['bodies']} bodies, OMP_WAIT_POLICY={res['wait_policy']}, load {res['load']:.2f})")


if b.worker:
    run_worker()
else:
    run_parent()
