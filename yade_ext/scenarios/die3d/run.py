"""Running a 3D die compaction: fill (or the cached fill), build, the phases in order, the summary;
checkpoints written on the way and a run resumed from one."""
import time

from ... import recorders
from . import output
from .fill import fill
from .parameters import DEFAULTS, NOT_RESULTS, check, state_interval
from .phases import _phases
from .sampling import Compaction, Progress
from .scene import build


def pressed(p, density):
    """The die of ``p`` filled and pressed as it loads (the upper punch at ``p.punchSpeed``) until the
    compact's relative density reaches ``density``, then the punch stopped: the dense states of the
    benchmarks. Returns (handles, Compaction)."""
    from yade import O
    h = build(p, fill(p))
    c = Compaction(p, h)
    c.advance("loading", lambda: c.density() >= density, p.maxTime, lambda: ("", None, None))
    O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
    return h, c


def checkpoint(p, root=None):
    """The run's :class:`yade_ext.checkpoint.Checkpoint` (in ``root``/die_3d/.checkpoints/, root
    the output directory by default), None when ``checkpointInterval`` is 0."""
    from ... import checkpoint as ckpt
    if not p.checkpointInterval > 0:
        return None
    params = {k: getattr(p, k) for k in DEFAULTS if k not in NOT_RESULTS}
    return ckpt.Checkpoint("die_3d", getattr(p, "description", "default"), params, p.checkpointInterval, root=root)


def _resume(p, cp, vtk_dir):
    """(handles, Compaction, ParaView numbering state) from the checkpoint ``cp`` (its scene loaded
    into O), or None."""
    from yade import O
    loaded = cp.load()
    if loaded is None:
        return None
    state, meta = loaded
    h = dict(state["handles"])
    engine = {e.label: e for e in O.engines if e.label}
    h["series"] = recorders.ParticleSeries.attach(engine["particleRecorder"], h["record"])
    h["work"] = engine["punchWork"]
    c = Compaction(p, h, state["compaction"])
    code, now_code = meta.get("code"), cp.code
    c.resumes.append(dict(iter=O.iter, time_s=O.time, checkpoint_written=meta.get("written"), checkpoint_code=code,
                          code=now_code))
    if vtk_dir is not None and state["vtk"] is not None:
        cp.restore_attachments(vtk_dir)
    if not p.quiet:
        print(f"die_3d: resuming from the checkpoint {cp.path} (written {meta.get('written')}; t = {O.time * 1e6:.2f} µs, "
              f"step {O.iter}, phase {c.phase!r})" + ("" if code == now_code else
                                                     f"; it was written by yade_ext {code}, this is {now_code}"), flush=True)
    return h, c, state["vtk"]


def run(p, vtk_dir=None, fill_result=None, checkpoint=None):
    """Fill (or reuse the cached fill), build and run; returns (handles, series, energies, summary).
    With a ``checkpoint`` (:func:`checkpoint`), the run writes one every ``checkpointInterval`` s of
    wall clock and, if one of the same parameters exists and ``resume`` is set, continues from it
    (``summary['resumes']`` says when; ``wall_clock_s`` sums the segments)."""
    from yade import O
    check(p)
    t_wall0 = time.perf_counter()
    resumed = _resume(p, checkpoint, vtk_dir) if (checkpoint is not None and p.resume) else None
    vtk_state = None
    if resumed is not None:
        h, c, vtk_state = resumed
    else:
        prog = Progress(p.progressInterval, p.quiet)
        fr = fill_result if fill_result is not None else fill(p, lambda ph, text, i, n: prog(ph, text, i, n))
        h = build(p, fr)
        c = Compaction(p, h)
        c.sample()
    c.checkpoint = checkpoint
    c.snaps = output.VTKSnapshots(vtk_dir, h, c.gap, vtk_state) if (vtk_dir is not None and p.vtkSnapshots) else None
    if c.snaps and resumed is None:
        c.snaps.snapshot("fill")
    c.start_clocks(t_wall0)
    for i, phase in enumerate(_phases(p, c)):
        if i < c.phase_index:
            continue  # finished before the checkpoint
        if c.vars.get("expired"):  # maxTime ran out in an earlier phase: this one cannot run
            c.vars["phases"].append(dict(name=phase.name, finished=False, t_end_s=O.time,
                                         reason=f"{phase.name} not run: {c.vars['expired']}"))
            continue
        if i > c.phase_index:  # (a run resumed inside phase i has started it already)
            c.phase_index = i
            phase.start(c)
        ok = c.advance(phase.name, lambda: phase.done(c), phase.limit(c), lambda: phase.describe(c), lambda: phase.during(c))
        c.vars.setdefault("phases", []).append(_phase_record(p, c, phase, ok))
        if not ok and O.time >= p.maxTime:
            c.vars["expired"] = f"maxTime reached during {phase.name}"
        phase.finish(c, ok)
    compaction = [r["z_upper"] - r["z_lower"] for r in c.rows if r["phase"] not in ("unloading", "ejection")]
    if c.snaps:
        c.snaps.snapshot("end")
    wall, wall_total = c.wall_clock()
    return (h, *output.summarise(p, h, c, dict(reached=c.vars.get("reached", True), H_min=min(compaction), wall=wall,
                                               wall_total=wall_total, steps=O.iter - c.iter0, snaps=c.snaps)))


def _phase_record(p, c, phase, finished):
    """What the summary keeps of a phase: its name, whether its end test was met, when it ended,
    and if not, why (the time limit that stopped it); an unfinished phase is said at once."""
    from yade import O
    rec = dict(name=phase.name, finished=bool(finished), t_end_s=O.time, reason=None)
    if not finished:
        limit = "maxTime" if p.maxTime <= phase.limit(c) else phase.limit_name
        rec["reason"] = f"{phase.name} did not finish: {limit} reached at t = {O.time * 1e6:.3f} µs"
        if phase.name == "unloading":
            rec["reason"] += f" with the upper punch force still {c.forces()[0]:.4g} N"
        if not p.quiet:
            print(f"die_3d: {rec['reason']}", flush=True)
    return rec



#: Perturbation of the starting positions [R] for a reference's measured bands (regression.
#: measure_bands): far below any physical scale, far above round-off, so that the runs show how far
#: the chaotic outcome moves when the last bits of a trajectory change (another machine's libm,
#: another thread count).
PERTURBATION = 1e-12


def seed_reference(p, directory):
    """Before a stored reference is run again: the packing it started from (``fill.npz`` beside it)
    into the fill cache, if it keeps one."""
    from .fill import seed_fill
    if (directory / "fill.npz").is_file():
        seed_fill(p, directory / "fill.npz")


def perturbed_run(p, seed, amplitude=PERTURBATION):
    """Run ``p`` from its (seeded or cached) fill with every starting position moved by
    ``amplitude`` R x a standard normal draw (``seed``); (handles, series, energies, summary)."""
    import numpy as np
    fr = fill(p)
    rng = np.random.default_rng(seed)
    return run(p, fill_result=dict(fr, centres=fr["centres"] + amplitude * p.radius * rng.standard_normal(fr["centres"].shape)))


def band_floors(p, summary, series):
    """The resolution of the quantities a run reads at sample times (regression.measure_bands): a
    phase ended by a force (unloading) or by the elements' motion (a stroke) ends at a state sample,
    so the step count moves by whole chunks of steps, one per such phase; the springback's
    unloaded height is interpolated between recorder samples, exactly only where the force crosses
    zero linearly, so it moves by up to one recorder interval of punch travel."""
    chunk = max(1, int(round(state_interval(p) / summary["dt_s"])))
    decided = [ph for ph in summary["phases"] if ph["name"] == "unloading" or ph["name"].startswith("stroke")]
    H_min = float(min(series["z_upper"] - series["z_lower"]))
    return {"steps": float(chunk * len(decided)), "springback": p.punchSpeed * p.sampleInterval / H_min}
