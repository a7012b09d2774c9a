"""Running one scene (parameters, time step, motion, sampling) into the columns of LAMMPS's stored
``force_displacement.csv`` (same names, same sign convention: a wall's force on the particles along
its inward normal, compression > 0), so that the two codes' curves are compared row by row.

Time step: ours, eq. (3.3) with ``timestepFactor`` (yade_ext.timestep.scene_time_step, refused above
the stability limit), rounded down so that the motion interval (a whole fraction of the sample
interval) is a whole number of steps; a StabilityCheck engine checks it against the contacts as the
run goes. The prescribed positions are met exactly at every motion interval's end (triaxial: constant
speed; tableting: the punches move at constant speed along the chord of the sine over each interval,
``MOTION_INTERVAL``), so the relative density of a row is the prescribed one.
"""
import math
import time

import numpy as np

from ... import params
from .. import lammps_mdr as lm
from . import scenes

DEFAULTS = params.Defaults(
    case="triaxial12",        # 'triaxial12' | 'tableting200'
    highDensity="bulk",       # 'bulk' (our bulk response, MDR's counterpart) | 'none' (the thesis's law alone)
    psiB=0.5,                 # psi_b of both examples
    wPerDeltaGamma=scenes.W_PER_DELTA_GAMMA,   # our w = this x MDR's Delta gamma (tableting: 2 J/m2)
    timestepFactor=0.01,      # f_t of eq. (3.3)
    dt=0.0,                   # > 0: this time step instead [s]
    stroke=0.0,               # 0: the example's (triaxial: 0.499 m per wall; tableting: 7 mm punch amplitude)
    endTime=0.0,              # 0: the example's run (0.0499 s / 0.152 s); else stop there [s]
    sampleInterval=0.0,       # 0: LAMMPS's stored rows (5e-5 s / 8e-5 s)
    dieSegments=64,           # tableting: faces of the die polygon (tangent to the 4 mm cylinder)
    doubleBottom=True,        # tableting: the die's lower cap coincides with the lower punch (as LAMMPS's)
    blockRotations=False,     # probe: no particle rotates (a stand-in for LAMMPS's rolling resistance, which we lack)
)
DEFAULTS.ranges = dict(
    case=params.OneOf("triaxial12", "tableting200"),
    highDensity=params.OneOf("bulk", "none"),
    psiB=params.interval(0, 1, low_open=True, high_open=True),
    wPerDeltaGamma=params.non_negative(),
    timestepFactor=params.positive(),
    dt=params.non_negative(),
    stroke=params.non_negative(),
    endTime=params.non_negative(),
    sampleInterval=params.non_negative(),
    dieSegments=params.at_least(8),
    doubleBottom=params.flag(),
    blockRotations=params.flag(),
)
#: LAMMPS's stored row interval per case [s].
LAMMPS_ROW = {"triaxial12": 50 * lm.TRIAXIAL12["dt"], "tableting200": 20 * lm.TABLETING200["dt"]}
#: Longest interval of constant punch speed (tableting) [s].
MOTION_INTERVAL = 1e-5
#: LAMMPS's full run [s].
FULL_TIME = {"triaxial12": lm.TRIAXIAL12["steps"] * lm.TRIAXIAL12["dt"], "tableting200": scenes.tableting_stages()[-1]}


def check(p):
    params.check_ranges(p, DEFAULTS.ranges)
    if p.endTime > FULL_TIME[p.case] * (1 + 1e-12):
        raise ValueError(f"parameter endTime={p.endTime!r} is beyond the example's run ({FULL_TIME[p.case]:g} s)")


def stroke_of(p):
    if p.case == "triaxial12":
        return p.stroke if p.stroke > 0 else lm.TRIAXIAL12["disp_max"]
    return p.stroke if p.stroke > 0 else lm.TABLETING200["stroke"]


def end_time(p):
    """Triaxial: the time the walls travel the stroke (or endTime); tableting: endTime or the full run."""
    if p.case == "triaxial12":
        t = stroke_of(p) / scenes.triaxial_wall_velocity()
        return min(t, p.endTime) if p.endTime > 0 else t
    return p.endTime if p.endTime > 0 else FULL_TIME[p.case]


def build(p):
    """The scene in O with its engines and time step; returns (handles, dt, sample interval, motion interval)."""
    from yade import O
    from yade.wrapper import StabilityCheck
    from ... import engines, runner, timestep
    check(p)
    O.reset()
    if p.case == "triaxial12":
        h = scenes.build_triaxial12(p.highDensity, p.psiB, p.wPerDeltaGamma)
        gravity = (0, 0, 0)
    else:
        h = scenes.build_tableting200(p.highDensity, p.psiB, p.wPerDeltaGamma, p.dieSegments, p.doubleBottom)
        gravity = (0, 0, -lm.TABLETING200["gravity"])
    if p.blockRotations:
        for i in h["ids"]:
            O.bodies[i].state.blockedDOFs = "XYZ"
    stability = StabilityCheck(coordination=12, timestepFactor=p.timestepFactor if not p.dt > 0 else 0.0,
                               label="stabilityCheck")
    O.engines = engines.standard_engines(gravity=gravity, stability_check=stability)
    dt0 = timestep.scene_time_step(p, coordination=12)
    sample = p.sampleInterval if p.sampleInterval > 0 else LAMMPS_ROW[p.case]
    motion = sample if p.case == "triaxial12" else sample / math.ceil(sample / MOTION_INTERVAL - 1e-9)
    steps = math.ceil(motion / dt0 - 1e-9)
    dt = motion / steps
    O.dt = 0.0
    runner.run_steps(1)     # the contacts of the packing (none overlap), nothing moves
    O.dt = dt
    h.update(dt=dt, dt_eq33=dt0, sample_interval=sample, motion_interval=motion, steps_per_motion=steps,
             stroke=stroke_of(p), end_time=end_time(p))
    return h


# ------------------------------------------------------------------------------------------------ sampling

def _bulk_engine():
    from yade import O
    from ... import engines as eng
    return next(e for e in O.engines if e.label == eng.BULK_LABEL)


def _bulk_state(ids, radii):
    """(R/Ro, psi, activated, pressure) per particle; the last three None without the bulk option
    (BulkResponse keeps no state then: the thesis's law has no psi)."""
    bulk = _bulk_engine()
    if not list(bulk.apparentRadius):
        return np.ones(len(ids)), None, None, None
    return (np.array(bulk.apparentRadius)[ids] / radii, np.array(bulk.freeSurfaceRatio)[ids],
            np.array(bulk.activated)[ids], np.array(bulk.pressure)[ids])


def _common(h, row, psi_b, t):
    from yade import O
    from yade.wrapper import StateArrays
    ids = h["ids"]
    row["step"] = O.iter
    row["time"] = t
    row["atoms"] = len(ids)
    row["ke"] = StateArrays.translationalKinetic(ids)
    row["erot"] = StateArrays.rotationalKinetic(ids)
    rr, psi, act, pres = _bulk_state(ids, h["radii"])
    row["RRo_ave"], row["RRo_max"] = float(rr.mean()), float(rr.max())
    if psi is not None:
        row["psi_ave"], row["psi_min"] = float(psi.mean()), float(psi.min())
        row["n_bulk"] = int(np.sum(psi < psi_b))
        row["n_activated"] = int(act.sum())
        row["p_bulk_ave"] = float(pres.mean())
    row["V_solid"] = h["solid_volume"]
    mx, nc = StateArrays.contactStats(ids, list(h["radii"]))
    row["max_overlap_over_R"], row["particle_contacts"] = mx, nc
    # contacts (with walls too) and how many of them have ever loaded plastically (our law's branch 2)
    real = [I.phys for I in O.interactions if I.isReal]
    row["contacts"] = len(real)
    row["contacts_yielded"] = sum(1 for ph in real if ph.yielded)
    return rr, psi, act, pres


def sample_triaxial(h, psi_b, t):
    """One row of the triaxial series at the prescribed time ``t``."""
    from yade import O
    row = {}
    _common(h, row, psi_b, t)
    half = lm.TRIAXIAL12["box_half_width"]
    xlo = O.bodies[h["walls"]["xlo"][0]].state.pos[0]
    row["disp"] = xlo + half
    row["box_width"] = O.bodies[h["walls"]["xhi"][0]].state.pos[0] - xlo
    widths = [O.bodies[h["walls"][n + "hi"][0]].state.pos[a] - O.bodies[h["walls"][n + "lo"][0]].state.pos[a]
              for a, n in enumerate("xyz")]
    row["rel_density"] = h["solid_volume"] / float(np.prod(widths))
    for name, (bid, axis, sign) in h["walls"].items():
        row["F_" + name] = -sign * O.forces.f(bid)[axis]
    a, b = h["ids"][0], h["ids"][-1]      # LAMMPS ids 1 and 12
    I = O.interactions[a, b] if O.interactions.has(a, b) else None
    row["A_1_12"] = math.pi * I.phys.contactRadius ** 2 if I is not None and I.isReal else 0.0
    return row


def sample_tableting(h, psi_b, stroke, t):
    """One row of the tableting series at the prescribed time ``t`` (a row at a stage's end belongs
    to that stage, as LAMMPS's)."""
    from yade import O
    from yade.wrapper import StateArrays
    row = {}
    rr, psi, act, pres = _common(h, row, psi_b, t)
    H = lm.TABLETING200["die_height"]
    phase = scenes.tableting_punches(t * (1 - 1e-12), stroke)[0]
    row["phase"] = phase
    zu, zl = O.bodies[h["upper"]].state.pos[2], O.bodies[h["lower"]].state.pos[2]
    row["disp_upper"], row["disp_lower"], row["z_upper"], row["z_lower"] = zu - H, zl, zu, zl
    row["rel_density"] = h["solid_volume"] / (h["die_area"] * (zu - zl))
    row["F_upper"] = O.forces.f(h["upper"])[2]
    row["F_lower"] = -O.forces.f(h["lower"])[2]
    row["F_die_cap"] = -O.forces.f(h["cap"])[2] if h["cap"] is not None else 0.0
    f = np.array([O.forces.f(i) for i in h["facets"]])
    row["F_die_radial"] = float(-(f * h["facet_normals"]).sum())
    row["F_die_axial"] = float(-f[:, 2].sum())
    row["n_cap"] = sum(1 for i in O.interactions.withBody(h["cap"]) if i.isReal) if h["cap"] is not None else 0
    x = np.frombuffer(StateArrays.positions(h["ids"])).reshape(-1, 3)
    row["bed_top"] = float((x[:, 2] + rr * h["radii"]).max())
    return row


def particles_frame(h, t):
    """Per-particle state now: LAMMPS id, Ro, apparent radius, psi, activated, pressure, position,
    force, contacts."""
    from yade import O
    from yade.wrapper import StateArrays
    ids = h["ids"]
    rr, psi, act, pres = _bulk_state(ids, h["radii"])
    x = np.frombuffer(StateArrays.positions(ids)).reshape(-1, 3)
    f = np.array([O.forces.f(i) for i in ids])
    nc = [sum(1 for I in O.interactions.withBody(i) if I.isReal) for i in ids]
    n = len(ids)
    out = dict(step=np.full(n, O.iter), time=np.full(n, t), id=np.arange(1, n + 1), Ro=h["radii"],
               radius=rr * h["radii"], R_over_Ro=rr)
    if psi is not None:
        out.update(psi=psi, activated=act, pressure=pres)
    out.update(x=x[:, 0], y=x[:, 1], z=x[:, 2], fx=f[:, 0], fy=f[:, 1], fz=f[:, 2], contacts=np.array(nc))
    return out


def particle_times(p, h):
    """Times of the per-particle frames: LAMMPS's dump steps stored in its particles.csv."""
    ref = lm.load_reference(scenes.ROOT / "reference_data" / "lammps_mdr" / p.case)
    c = scenes.CASES[p.case]
    return sorted({float(s) * c["dt"] for s in ref["provenance"]["dump_steps_stored_in_particles_csv"]})


# ------------------------------------------------------------------------------------------------ the run

def run(p, progress=None):
    """Build and run the scene of ``p``; returns (handles, series (column -> array), particle frames
    (column -> array, long format), wall-clock seconds)."""
    from yade import O
    from ... import runner
    h = build(p)
    rows, frames = [], []
    psi_b = p.psiB
    if p.case == "triaxial12":
        sample = lambda t: sample_triaxial(h, psi_b, t)  # noqa: E731
    else:
        sample = lambda t: sample_tableting(h, psi_b, h["stroke"], t)  # noqa: E731
    frame_times = [t for t in particle_times(p, h) if t <= h["end_time"] * (1 + 1e-9)]
    if p.case == "triaxial12":
        scenes.set_triaxial_motion(h, h["stroke"])
    rows.append(sample(0.0))
    frames.append(particles_frame(h, 0.0))
    per_sample = int(round(h["sample_interval"] / h["motion_interval"]))
    n_motion = int(math.floor(h["end_time"] / h["motion_interval"] + 1e-9))
    wall0 = time.perf_counter()
    next_frame = 1
    for k in range(1, n_motion + 1):
        if p.case == "tableting200":
            scenes.set_punch_velocities(h, k * h["motion_interval"], h["motion_interval"], h["stroke"])
        runner.run_steps(h["steps_per_motion"])
        t = k * h["motion_interval"]     # the prescribed time (O.time sums the steps: the same to round-off)
        if k % per_sample == 0 or k == n_motion:
            rows.append(sample(t))
            if progress and len(rows) % 100 == 0:
                progress(rows[-1])
        while next_frame < len(frame_times) and t >= frame_times[next_frame] - 0.5 * h["motion_interval"]:
            frames.append(particles_frame(h, t))
            next_frame += 1
    wall = time.perf_counter() - wall0
    if p.case == "triaxial12":
        for bid, axis, sign in h["walls"].values():
            O.bodies[bid].state.vel = (0, 0, 0)
    keys = list(rows[0])
    series = {k: np.array([r.get(k, np.nan) for r in rows], float) for k in keys}
    parts = {k: np.concatenate([f[k] for f in frames]) for k in frames[0]}
    limit = float(next(e for e in O.engines if e.label == "stabilityCheck").smallestLimit)
    h["stability_limit_s"] = limit if math.isfinite(limit) else None     # None: never a contact
    return h, series, parts, wall
