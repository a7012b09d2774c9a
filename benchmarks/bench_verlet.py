"""Benchmark: the collider's Verlet distance (InsertionSortCollider.verletDist, set here on the
die3d scene's collider; die3d has no parameter for it) against the cost of a 3D die step. YADE enlarges every sphere's bounding box by up
to verletDist (default 0.5 x the smallest radius) so that the collider runs only every few hundred
steps; every pair of overlapping boxes is a potential interaction that InteractionLoop visits, and
whose Ig2 it calls, at every step. A smaller distance means fewer pairs per step and more collider
runs.

    bin/yade -n -x benchmarks/bench_verlet.py [verletDists='-0.5,-0.3,-0.15'] [steps=1500] [repeats=2]
        [states='fill,dense']

Each (state, verletDist) runs in its own ``bin/yade -n -j1`` process (the script re-launches
itself with ``worker=1``), the values alternating ``repeats`` times. ``fill``: the quasi-static
scene of die3d's defaults built from the cached fill (made first if missing, not timed). ``dense``:
the state pressed to relative density 0.72 that ``benchmarks/bench_die3d.py`` saves in
out/bench_die3d/ (run that first), the punch at the rows' 1 m/s. A worker sets the distance, forces
the collider to re-sort with it, runs 300 warm-up steps, then times ``steps`` steps and prints
µs/step, the pairs YADE visits, the real contacts and the collider runs. Ratios are against
verletDist = -0.5 (YADE's default, what the stored rows ran with) of the same state in the same
invocation. Not a test: numbers only.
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
from yade_ext import output, params, runner
from yade_ext.scenarios import die3d

ROOT = Path(yade_ext.__file__).resolve().parent.parent  # __file__ of a YADE script is the launcher's
SCRIPT = ROOT / "benchmarks" / "bench_verlet.py"

b = params.read_params(dict(verletDists="-0.5,-0.3,-0.15", steps=1500, repeats=2, states="fill,dense", worker=0,
                            state="fill", verletDist=-0.5, nParticles=3000, denseDensity=0.72, denseSpeed=10.0))


def scenario():
    return types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, quiet=True, vtkSnapshots=False, contactLoop="generic"))


def dense_state():
    """bench_die3d.py's saved dense state (its dense_state_path) and its metadata."""
    stem = f"dense_{die3d.fill_key(scenario())}_{b.denseDensity}_{b.denseSpeed}"
    d = output.out_root() / "bench_die3d"
    return d / f"{stem}.yade.bz2", d / f"{stem}.json"


def collider():
    from yade.wrapper import InsertionSortCollider
    return [e for e in O.engines if isinstance(e, InsertionSortCollider)][0]


def worker():
    p = scenario()
    if b.state == "fill":
        h = die3d.build(p, die3d.fill(p))
        radius_min = float(h["radii"].min())
    else:
        state, meta = dense_state()
        info = json.loads(meta.read_text())
        O.load(str(state))
        O.bodies[info["upper"]].state.vel = (0, 0, -die3d.DEFAULTS["punchSpeed"])
        radius_min = min(O.bodies[i].shape.radius for i in info["ids"])
    col = collider()
    # the absolute distance (a loaded scene's collider holds its initialised positive value)
    col.verletDist = -b.verletDist * radius_min if b.verletDist < 0 else b.verletDist
    col.doSort = True
    runner.run_steps(300)
    runs0 = col.numAction
    t0 = time.perf_counter()
    runner.run_steps(b.steps)
    wall = (time.perf_counter() - t0) / b.steps
    pairs = len(O.interactions)
    real = sum(1 for i in O.interactions if i.isReal)
    print("RESULT " + json.dumps(dict(state=b.state, verletDist=b.verletDist, us_per_step=wall * 1e6, pairs=pairs,
                                      contacts=real, collider_runs=col.numAction - runs0, steps=b.steps)), flush=True)


def parent():
    dists = [float(x) for x in b.verletDists.split(",")]
    states = [s for s in b.states.split(",") if s]
    if "dense" in states and not dense_state()[0].is_file():
        sys.exit(f"bench_verlet: no dense state {dense_state()[0]}: run benchmarks/bench_die3d.py first (it makes it)")
    if "fill" in states:
        die3d.fill(scenario())  # cached before anything is timed
    rows = []
    for state in states:
        for _ in range(b.repeats):
            for v in dists:
                cmd = [str(ROOT / "bin" / "yade"), "-n", "-j1", "-x", str(SCRIPT), "worker=1", f"state='{state}'",
                       f"verletDist={v}", f"steps={b.steps}", f"nParticles={b.nParticles}"]
                r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"),
                                   stdin=subprocess.DEVNULL)
                line = [x for x in r.stdout.splitlines() if x.startswith("RESULT ")]
                if r.returncode != 0 or not line:
                    sys.exit(f"bench_verlet: worker failed ({' '.join(cmd)}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
                rows.append(json.loads(line[0][len("RESULT "):]))
                print(f"  {state:5s} verletDist {v:+.2f}: {rows[-1]['us_per_step']:8.1f} µs/step, {rows[-1]['pairs']:6d} pairs, "
                      f"{rows[-1]['contacts']:6d} contacts, collider {rows[-1]['collider_runs']} runs", flush=True)
    print(f"\nbench_verlet: {b.nParticles} particles, 1 thread, best of {b.repeats}; ratio = µs/step / that at verletDist -0.5")
    for state in states:
        base = min(r["us_per_step"] for r in rows if r["state"] == state and r["verletDist"] == -0.5) if -0.5 in dists else None
        for v in dists:
            sel = [r for r in rows if r["state"] == state and r["verletDist"] == v]
            best = min(r["us_per_step"] for r in sel)
            spread = f"{min(r['us_per_step'] for r in sel):.0f}-{max(r['us_per_step'] for r in sel):.0f}"
            ratio = f"{best / base:.3f}" if base else "-"
            runs = sel[0]["collider_runs"]
            every = f"collider every {b.steps / runs:.0f} steps" if runs else f"collider not run in {b.steps} steps"
            print(f"{state:5s} verletDist {v:+.2f}: {best:8.1f} µs/step ({spread}), ratio {ratio}, {sel[0]['pairs']} pairs, "
                  f"{sel[0]['contacts']} contacts, {every}")


if b.worker:
    worker()
else:
    parent()
