"""Benchmark of the 3D die compaction (yade_ext.scenarios.die3d): steps/s and µs per particle-step
of the quasi-static and impact scenes with 1 and 2 OpenMP threads, where the time goes
(O.timingEnabled per engine: collider, InteractionLoop, NewtonIntegrator, recorder, the per-step
punch-work engine KinematicWork; plus the Python state sampling of the run loop), our law against YADE's
Hertz-Mindlin on the same scene, and the peak resident memory.

    bin/yade -n -x benchmarks/bench_die3d.py [nParticles=3000] [steps=3000] [threads='1,2'] [denseDensity=0.72] [denseOnly=True]

Each thread count runs in its own ``bin/yade -n -jN`` process (YADE fixes the thread count at
start; the script re-launches itself with ``worker=N``). A worker: (1) the fill of the scenario's
defaults with ``nParticles`` (from the cache if present, else it is made and cached first, not
timed); (2) the quasi-static scene: ``steps`` steps after 200 warm-up steps, per-engine times;
(3) the impact scene likewise (the hammer strikes during the measured steps); (4) the
quasi-static scene with Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin in
place of our Ip2/Law2 (same geometry, collider, integrator, recorder; our materials are FrictMats),
alternating with ours ``repeats`` times, best of each; (5) the cost of one Python state sample
(density, overlaps, slice stresses) times the samples per step of each mode. Unless
``denseDensity=0``, a second worker per thread count measures the step at compaction density
(:func:`dense`, from a state pressed once and cached in out/bench_die3d/). The parent prints
the projected time of ``qs_cylinder`` to relative density 0.85 (goal <= 10 min) and of one impact
stroke of ``strokeSteps`` steps (goal <= 5 min) from the measured step rates. Not a test: numbers only.
"""
import json
import os
import resource
import subprocess
import sys
import time
import types
from pathlib import Path

import yade_ext
from yade import O
from yade_ext import engines, output, params, runner
from yade_ext.scenarios import die3d

ROOT = Path(yade_ext.__file__).resolve().parent.parent  # __file__ of a YADE script is the launcher's
SCRIPT = ROOT / "benchmarks" / "bench_die3d.py"

b = params.read_params(dict(nParticles=3000, steps=3000, repeats=2, threads="1,2", strokeSteps=60000, worker=0,
                             part="fill", denseDensity=0.72, denseSpeed=10.0, denseOnly=False))


def scenario(**kw):
    return types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, quiet=True, vtkSnapshots=False, contactLoop="generic", **kw))


def calibration():
    """Seconds of a fixed memory-bound workload (random gathers over an 8 MB array, beyond the
    4 MB L2, inside the L3 that this VM shares with its host; best of 3), timed in every worker:
    the same work each time, so its spread between workers shows how much the machine itself
    (other processes, the host's other tenants in the shared cache) moved that worker's timings.
    Adds about 20 MB to the peak RSS."""
    import numpy as np
    rng = np.random.default_rng(0)
    a = rng.random(1_000_000)
    idx = rng.integers(0, a.size, 1_000_000)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(8):
            a[idx].sum()
        best = min(best, time.perf_counter() - t0)
    return best


def profile(steps):
    """(wall seconds per step, {engine: seconds per step}) over the next ``steps`` steps."""
    wall, per_engine = runner.timed_steps(steps, list(O.engines))
    return wall, {f"{i}:{e.__class__.__name__}": t for i, (e, t) in enumerate(zip(O.engines, per_engine))}


def real_contacts():
    return sum(1 for i in O.interactions if i.isReal)


def timed(p, steps, functors=None):
    """(seconds per step, {engine: seconds per step}, Python sampling per step, particles, dt,
    contacts) over ``steps`` steps of the scene of ``p`` built from its fill."""
    fr = die3d.fill(p)
    h = die3d.build(p, fr)
    if functors is not None:
        O.engines = engines.standard_engines(extra=[h["series"].engine, h["work"]], functors=functors)
    runner.run_steps(200)
    wall, prof = profile(steps)
    comp = die3d.Compaction(p, h)
    t1 = time.perf_counter()
    for _ in range(5):
        comp.sample()
    sample_cost = (time.perf_counter() - t1) / 5
    return wall, prof, sample_cost / comp.chunk, len(h["ids"]), O.dt, real_contacts()


def dense_state_path():
    """The cached dense state (O.save) and its handles, keyed by the fill and the pressing."""
    p = scenario()
    d = output.out_root() / "bench_die3d"
    stem = f"dense_{die3d.fill_key(p)}_{b.denseDensity}_{b.denseSpeed}"
    return d / f"{stem}.yade.bz2", d / f"{stem}.json"


def make_dense_state():
    """Press the quasi-static scene (punch at ``denseSpeed``) to relative density ``denseDensity``
    and save it (not timed; once per fill and pressing)."""
    state, meta = dense_state_path()
    p = scenario(punchSpeed=b.denseSpeed, unload=False)
    h = die3d.build(p, die3d.fill(p))
    c = die3d.Compaction(p, h)
    t0 = time.perf_counter()
    c.advance("loading", lambda: c.density() >= b.denseDensity, p.maxTime, lambda: ("", None, None))
    info = dict(wall_s=time.perf_counter() - t0, steps=O.iter, density=c.density(), max_overlap=c.rows[-1]["max_overlap"],
                upper=h["upper"]["id"], ids=[int(i) for i in h["ids"]])
    state.parent.mkdir(parents=True, exist_ok=True)
    O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
    O.save(str(state))
    meta.write_text(json.dumps(info))


def dense(steps, functors):
    """The step at compaction density, from the saved state of :func:`make_dense_state` (loaded
    in this fresh process, as a table row runs in its own): (1) our law as the rows run it, the
    punch at the rows' 1 m/s, ``steps`` steps, with the interactions in the collider's order and
    reordered by InteractionOrder (each from a fresh load of the state, alternating, best of
    ``repeats``); (2) ours against Hertz-Mindlin on the same frozen
    packing: every particle's DOFs blocked and the punch stopped, the interactions cleared so that
    each law builds its own on the same overlaps (Hertz-Mindlin could not take over our plastic
    contacts in motion: elastic at 0.3 R overlaps, the packing would explode), ``steps`` steps
    each, alternating ``repeats`` times, best of each. Both laws run the same engine list
    (engines.standard_engines with the scene's recorders dropped)."""
    state, meta = dense_state_path()
    info = json.loads(meta.read_text())
    from yade.wrapper import InsertionSortCollider, InteractionOrder
    moving = {}
    for order in ("collider", "morton") * b.repeats:
        # each from the same loaded state (same memory layout); the saved engine list predates
        # InteractionOrder: "morton" inserts it after the collider, active whatever the threads
        O.load(str(state))
        if order == "morton":
            eng = list(O.engines)
            k = [i for i, e in enumerate(eng) if isinstance(e, InsertionSortCollider)][0]
            O.engines = eng[:k + 1] + [InteractionOrder(minBodies=0, onlyWithThreads=False)] + eng[k + 1:]
        upper = O.bodies[info["upper"]]
        upper.state.vel = (0, 0, -die3d.DEFAULTS["punchSpeed"])
        runner.run_steps(200)
        wall, prof = profile(steps)
        if order not in moving or wall < moving[order]["s_per_step"]:
            moving[order] = dict(s_per_step=wall, profile=prof, contacts=real_contacts())
    upper = O.bodies[info["upper"]]
    upper.state.vel = (0, 0, 0)
    for i in info["ids"]:
        st = O.bodies[i].state
        st.blockedDOFs, st.vel, st.angVel = "xyzXYZ", (0, 0, 0), (0, 0, 0)
    variants = (("ours", engines.standard_engines()), ("mindlin", engines.standard_engines(functors=functors)))
    frozen = {"ours": [], "mindlin": []}
    contacts = {}
    for _ in range(b.repeats):
        for name, eng in variants:
            O.engines = eng
            O.interactions.clear()
            runner.run_steps(20)
            contacts[name] = real_contacts()
            frozen[name].append(profile(steps)[0])
    return dict(made=info, moving=moving, frozen_ours=min(frozen["ours"]), frozen_mindlin=min(frozen["mindlin"]),
                frozen_contacts=contacts)


if b.worker == -1:
    make_dense_state()
    print("BENCH {}")
elif b.worker and b.part == "dense":
    mindlin = engines.hertz_mindlin_functors()
    c0 = calibration()
    res = dense(b.steps, mindlin)
    res["calibration_s"] = [c0, calibration()]
    print("BENCH " + json.dumps(res))
elif b.worker:
    out = dict(threads=O.numThreads, calibration_s=[calibration()])
    qs, imp = scenario(), scenario(mode="impact")
    t_fill = time.perf_counter()
    fr = die3d.fill(qs)
    out["fill"] = dict(cached=fr["cached"], wall_s=time.perf_counter() - t_fill, steps=fr["steps"],
                       density=float(fr["radii"].size and (4 / 3 * 3.141592653589793 * (fr["radii"] ** 3).sum()) / (fr["area"] * fr["top"])),
                       top=fr["top"])
    for name, p in (("quasistatic", qs), ("impact", imp)):
        wall, prof, py, n, dt, contacts = timed(p, b.steps)
        out[name] = dict(s_per_step=wall, profile=prof, python_sampling_s_per_step=py, n=n, dt=dt, contacts=contacts)
    mindlin = engines.hertz_mindlin_functors()
    ours, theirs = [], []
    for _ in range(b.repeats):
        ours.append(timed(qs, b.steps)[0])
        theirs.append(timed(qs, b.steps, functors=mindlin)[0])
    out["law_vs_mindlin"] = dict(ours=min(ours), mindlin=min(theirs))
    out["calibration_s"].append(calibration())
    out["peak_rss_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print("BENCH " + json.dumps(out))
else:
    def worker(n, part="fill"):
        """Run a worker process with ``n`` threads (-1: make the dense state, 1 thread); its BENCH dict."""
        env = dict(os.environ, OMP_NUM_THREADS=str(max(n, 1)))
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", f"-j{max(n, 1)}", "-x", str(SCRIPT), f"worker={n}", f"part='{part}'",
                            f"nParticles={b.nParticles}", f"steps={b.steps}", f"repeats={b.repeats}",
                            f"denseDensity={b.denseDensity}", f"denseSpeed={b.denseSpeed}"], env=env, capture_output=True, text=True)
        lines = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH ")]
        if r.returncode != 0 or not lines:
            sys.exit(f"worker={n} part={part} failed:\n{r.stdout}\n{r.stderr}")
        return json.loads(lines[-1][6:])

    results = {}
    if b.denseDensity > 0 and not dense_state_path()[1].is_file():
        print(f"making the dense state (relative density {b.denseDensity}, not timed) ...", flush=True)
        worker(-1)
    for n in [int(x) for x in str(b.threads).split(",")]:
        res = results[n] = {} if b.denseOnly else worker(n)
        if b.denseDensity > 0:
            res["dense"] = worker(n, "dense")
        cal = res.get("calibration_s", []) + res.get("dense", {}).get("calibration_s", [])
        print(f"{n} thread(s): calibration workload {min(cal) * 1e3:.0f}-{max(cal) * 1e3:.0f} ms "
              f"(start/end of the workers: the machine's own drift)")
        if not b.denseOnly:
            f = res["fill"]
            fill_text = "cached" if f["cached"] else f"made in {f['wall_s']:.0f} s"
            print(f"  O.numThreads={res['threads']}, fill {fill_text} (relative density {f['density']:.3f}), peak RSS {res['peak_rss_MB']:.0f} MB")
            for mode in ("quasistatic", "impact"):
                m = res[mode]
                print(f"  {mode:11s}: {1 / m['s_per_step']:7.1f} steps/s, {m['s_per_step'] / m['n'] * 1e6:6.3f} µs per particle-step "
                      f"({m['n']} particles, {m['contacts']} contacts, dt {m['dt']:.3e} s)")
                for k, v in m["profile"].items():
                    print(f"      {k:45s} {v * 1e6:9.1f} µs/step ({100 * v / m['s_per_step']:5.1f} %)")
                print(f"      {'Python state sampling (per step, amortised)':45s} {m['python_sampling_s_per_step'] * 1e6:9.1f} µs/step "
                      f"({100 * m['python_sampling_s_per_step'] / m['s_per_step']:5.1f} %)")
            lm = res["law_vs_mindlin"]
            print(f"  our law {lm['ours'] * 1e6:.0f} µs/step, Hertz-Mindlin {lm['mindlin'] * 1e6:.0f} µs/step: ratio "
                  f"{lm['ours'] / lm['mindlin']:.3f} (goal <= 1.05)")
        if "dense" in res:
            d = res["dense"]
            n_particles = len(d["made"]["ids"])
            print(f"  dense state (own process, from {dense_state_path()[0].name}): pressed to relative density {d['made']['density']:.3f} "
                  f"at {b.denseSpeed} m/s ({d['made']['steps']} steps, {d['made']['wall_s']:.0f} s, not timed), largest overlap "
                  f"{d['made']['max_overlap']:.2f} R")
            for order, mv in d["moving"].items():
                print(f"    our law, punch at 1 m/s, interactions in {order} order: {1 / mv['s_per_step']:7.1f} steps/s, "
                      f"{mv['s_per_step'] / n_particles * 1e6:6.3f} µs per particle-step, "
                      f"{mv['s_per_step'] / mv['contacts'] * 1e9:5.0f} ns per contact-step ({mv['contacts']} contacts; best of {b.repeats})")
                for k, v in mv["profile"].items():
                    print(f"      {k:45s} {v * 1e6:9.1f} µs/step ({100 * v / mv['s_per_step']:5.1f} %)")
            fc = d["frozen_contacts"]
            print(f"    frozen packing: our law {d['frozen_ours'] * 1e6:.0f} µs/step ({fc['ours']} contacts), Hertz-Mindlin "
                  f"{d['frozen_mindlin'] * 1e6:.0f} µs/step ({fc['mindlin']} contacts): ratio {d['frozen_ours'] / d['frozen_mindlin']:.3f} (goal <= 1.05)")
        if b.denseOnly:
            continue
        qsm = res["quasistatic"]
        p = die3d.DEFAULTS
        # steps of qs_cylinder: the punch travels H_fill (1 - D_fill / 0.85) at punchSpeed, then about 5 % of that back
        travel = f["top"] * (1 - f["density"] / p["targetDensity"])
        steps_qs = 1.05 * travel / (p["punchSpeed"] * qsm["dt"])
        per = qsm["s_per_step"] + qsm["python_sampling_s_per_step"]
        print(f"  projected qs_cylinder to {p['targetDensity']}: {steps_qs:.0f} steps, {steps_qs * per / 60:.1f} min (goal <= 10 min)")
        im = res["impact"]
        print(f"  projected impact stroke of {b.strokeSteps} steps: "
              f"{b.strokeSteps * (im['s_per_step'] + im['python_sampling_s_per_step']) / 60:.1f} min (goal <= 5 min)")
    if 1 in results and 2 in results and "dense" in results[1]:
        one, two = results[1]["dense"]["moving"], results[2]["dense"]["moving"]
        for order in one:
            print(f"speed-up 2 threads / 1 thread (dense, {order} order): {one[order]['s_per_step'] / two[order]['s_per_step']:.2f}; "
                  f"against 1 thread in the collider's order: {one['collider']['s_per_step'] / two[order]['s_per_step']:.2f}")
    if 1 in results and 2 in results and not b.denseOnly:
        for mode in ("quasistatic", "impact"):
            print(f"speed-up 2 threads / 1 thread ({mode}): "
                  f"{results[1][mode]['s_per_step'] / results[2][mode]['s_per_step']:.2f}")
