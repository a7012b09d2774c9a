"""SphereContactLoop (issue 22) against YADE's generic path, and LIGGGHTS 3.8, on the dense 3D die.

    bin/yade -n -x benchmarks/bench_contact_loop.py [nParticles=3000] [density=0.72] [steps=1000] [repeats=2] [threads='1,2']

The scene: the 3D die's settled fill (yade_ext.scenarios.die3d defaults, ``nParticles`` Al spheres)
pressed by the generic path at 10 m/s to relative density ``density`` and saved (once, cached in
out/bench_contact_loop/, not timed). Each thread count runs in its own ``bin/yade -jN`` worker, which
from fresh loads of that state, alternating the two paths ``repeats`` times, best of each:

1. **moving**: the rows' dense step, the upper punch at 1 m/s, energy tracking on (as the rows run),
   ``steps`` steps after 100 warm-up: the generic path (InteractionLoop for every contact) and ours
   (``standard_engines(contact_loop='own')``, which takes the saved contacts over), µs per step and
   per particle-step, where the time goes (O.timingEnabled);
2. **frozen**: every particle blocked and the punch stopped, energy tracking off: the cost of the
   contact forces on a packing that does not move, for both paths and for LIGGGHTS (``gran model hertz
   tangential history``, the same positions and radii, the punches as planes and the die as a cylinder,
   no integration: ``fix nve/sphere`` left out, so nothing moves and its neighbour list is built once)
   in the same worker; LIGGGHTS's elastic Hertz on these overlaps is not our law, but both compute every
   contact of the same packing every step; and LIGGGHTS's ``thornton_ning``, an elastic-plastic law with
   a history of its own (yield, unloading from the flattened contact), closer to ours in its work;
3. **relaxing**: the punch stopped, the particles free, energy tracking off: the packing relaxes from
   its load, both codes integrating it (LIGGGHTS with ``fix nve/sphere``, rebuilding its neighbour
   list as it needs): the like-for-like comparison of a whole step, which the frozen one is not (there
   our step still runs NewtonIntegrator over the blocked bodies, LIGGGHTS integrates nothing);
4. the **memory-bandwidth floor** of our contact loop: the bytes it touches per contact-step (the pair
   and its record, both bodies' gathered state, the force buffers) times the contacts, over this
   machine's copy bandwidth (numpy, 256 MB); printed beside the measured step.

Each LIGGGHTS run follows one of ours at once, and ours / LIGGGHTS is the median of those adjacent pairs
(this host's speed changes by up to 2x from one minute to the next, so runs minutes apart compare
nothing). Prints the ratios (generic / ours, ours / LIGGGHTS per particle-step; 2 threads / 1 thread); not a test.
Say what else ran on the machine when you quote its numbers.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import yade_ext
from yade import O
from yade_ext import dense_state, params, runner
from yade_ext.peers import liggghts

ROOT = Path(yade_ext.__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "bench_contact_loop.py"
b = params.read_params(dict(nParticles=3000, density=0.72, steps=1000, repeats=2, threads="1,2", worker=0))
STATE, META = dense_state.paths(b.nParticles, b.density)
KINDS = dense_state.KINDS


def contacts(loop):
    # O.interactions lists the loop's contacts too (yade_ext/interactions_view.py); until session 18 this added
    # its contactCount to them, counting them twice
    return sum(1 for i in O.interactions if i.isReal)


def timed(steps):
    """(wall seconds per step, {engine: seconds per step} of the engines above 1 % of the step)."""
    wall, per_engine = runner.timed_steps(steps, list(O.engines))
    return wall, {e.__class__.__name__: t for e, t in zip(O.engines, per_engine) if t > 0.01 * wall}


def liggghts_time(meta, steps, integrate, model):
    """Seconds per step of LIGGGHTS (normal ``model``, one of liggghts.MODELS) computing the contact forces
    of the saved packing, not moving (``integrate`` False) or relaxing from it (True)."""
    if not liggghts.available():
        return None
    # the saved packing, not the state our run left: relaxing, that one has relaxed for 100 + steps steps
    O.load(str(STATE))
    with tempfile.TemporaryDirectory() as tmp:
        n = dense_state.write_liggghts_input(tmp, meta, steps, integrate, 100, "bench_contact_loop", model)
        return liggghts.loop_time(tmp, steps, n, "bench_contact_loop")[0]


def bandwidth():
    """Bytes per second of a numpy copy of 256 MB (read + write), best of 3."""
    a = np.ones(32 * 1024 * 1024)
    c = np.empty_like(a)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        np.copyto(c, a)
        best = min(best, time.perf_counter() - t0)
    return 2 * a.nbytes / best


def worker():
    meta = json.loads(META.read_text())
    out = dict(threads=O.numThreads, n=len(meta["ids"]), density=meta["density"])
    peer = O.numThreads == 1 and liggghts.available()
    for kind in KINDS:
        best, pairs = {}, []
        for _ in range(b.repeats):
            for loop in ("generic", "own"):
                dense_state.load(b.nParticles, b.density, kind, contact_loop=loop)
                runner.run_steps(100)
                wall, prof = timed(b.steps)
                if loop not in best or wall < best[loop]["s"]:
                    best[loop] = dict(s=wall, profile=prof, contacts=contacts(loop))
                if loop == "own" and peer and kind != "moving":
                    # LIGGGHTS right after ours, from the same packing: this host's speed changes by up to 2x
                    # between minutes, so only runs next to each other are compared
                    pairs.append((wall, {m: liggghts_time(meta, b.steps, kind == "relaxing", m) for m in liggghts.MODELS}))
        out[kind] = best
        if pairs:
            out[f"liggghts_{kind}"] = pairs
    if O.numThreads == 1:
        out["bandwidth_Bps"] = bandwidth()
    print("BENCH " + json.dumps(out))


def main():
    dense_state.ensure(b.nParticles, b.density, "bench_contact_loop")
    results = {}
    for n in [int(x) for x in str(b.threads).split(",")]:
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", f"-j{n}", "-x", str(SCRIPT), "worker=1", f"nParticles={b.nParticles}",
                            f"density={b.density}", f"steps={b.steps}", f"repeats={b.repeats}"],
                           env=dict(os.environ, OMP_NUM_THREADS=str(n)), capture_output=True, text=True)
        lines = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH ")]
        if r.returncode != 0 or not lines:
            sys.exit(f"worker with {n} threads failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        results[n] = res = json.loads(lines[-1][6:])
        N = res["n"]
        print(f"{n} thread(s), {N} particles at relative density {res['density']:.3f}, {b.steps} steps, best of {b.repeats}:")
        for kind in KINDS:
            g, o = res[kind]["generic"], res[kind]["own"]
            print(f"  {kind:6s}: generic {g['s'] * 1e6:8.1f} µs/step ({g['s'] / N * 1e6:.3f} µs per particle-step, {g['contacts']} contacts), "
                  f"ours {o['s'] * 1e6:8.1f} µs/step ({o['s'] / N * 1e6:.3f}, {o['contacts']} contacts): generic / ours {g['s'] / o['s']:.2f}")
            for name, v in o["profile"].items():
                print(f"          ours: {name:32s} {v * 1e6:8.1f} µs/step")
        if "liggghts_frozen" in res:
            for kind in ("frozen", "relaxing"):
                for model in liggghts.MODELS:
                    pairs = [(o, lg[model]) for o, lg in res[f"liggghts_{kind}"]]
                    ratios = sorted(o / lg for o, lg in pairs)
                    print(f"  LIGGGHTS 3.8 {model:13s} {kind:8s}: " + ", ".join(f"{lg * 1e6:.0f}" for _, lg in pairs)
                          + " µs/step, each right after ours (" + ", ".join(f"{o * 1e6:.0f}" for o, _ in pairs)
                          + f"): ours / LIGGGHTS {statistics.median(ratios):.2f} (median; {ratios[0]:.2f}-{ratios[-1]:.2f}; goal <= 1.5)")
        if "bandwidth_Bps" in res:
            o = res["frozen"]["own"]
            # per contact-step: the pair (24 B) and its record (184 B since session 22, 248 B before: R0 and a material-pair index, the
            # law's variables, normal, contact point, bulk force; 328 B with the whole pair constants, before
            # session 11), two bodies' gathered state (3 x 72 B) read, and the force buffers of both bodies (2 x 48 B) read and written; per particle-step the
            # gather (state, ~200 B) and the reduction (~100 B)
            per_contact, per_particle = 24 + 184 + 2 * 72 + 2 * 2 * 48, 300
            floor = (per_contact * o["contacts"] + per_particle * N) / res["bandwidth_Bps"]
            print(f"  memory-bandwidth floor of our loop: {floor * 1e6:.1f} µs/step ({res['bandwidth_Bps'] / 1e9:.1f} GB/s copy bandwidth; "
                  f"{per_contact} B per contact-step, {per_particle} B per particle-step) against {o['s'] * 1e6:.1f} µs measured (frozen)")
    if 1 in results and 2 in results:
        for kind in KINDS:
            print(f"  2 threads / 1 thread, ours {kind}: {results[1][kind]['own']['s'] / results[2][kind]['own']['s']:.2f}x faster "
                  f"(goal >= 1.8); generic {results[1][kind]['generic']['s'] / results[2][kind]['generic']['s']:.2f}x")


if b.worker == -1:
    dense_state.make(b.nParticles, b.density)
elif b.worker:
    worker()
else:
    main()
