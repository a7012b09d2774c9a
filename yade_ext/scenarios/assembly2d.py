"""2D assemblies (thesis 3.4 and 4.3; Paper D): build, run and analyse one assembly.

Spheres in the plane z = 0 (out-of-plane motion and rotations blocked: ``blockedDOFs = 'zXYZ'``,
the thesis neglects rotation) in a rigid container: fixed walls at the bottom (y = 0) and at the
sides (x = ±W/2), and a hammer (a flat steel Box spanning the container width, moving along y only)
whose face touches the highest particle and which starts downwards at ``impactVelocity``. Its mass
is set from the compaction energy per gram of powder, 1/2 M v^2 = E_c m_powder (thesis 4.3:
5 m/s, 0.1-0.6 J/g). Cases (``case``):

- ``hex``: closely packed hexagonal, rows alternating W/2R and W/2R - 1 touching particles; the
  thesis's 992 aluminium particles of radius 50 µm in a container of width 32 radii are 64 rows.
- ``random``: ``nParticles`` (100) equal aluminium particles placed by random sequential addition
  (yade_ext.packing2d) at area fraction ``packingFraction`` in a container of width ``widthRadii``
  (default 20 radii for this case), reproducible from ``seed``.
- ``nonhomog``: the lattice of ``hex`` (992 sites, width 32 radii) where a fraction
  ``smallFraction`` of the sites (random, ``seed``) holds a smaller particle (radius uniform in
  [smallRadiusMin R, R)) and a fraction ``steelFraction`` of the particles is steel; every particle
  is dropped along its site's column onto the particles below (no overlaps, every particle supported).

Contacts: our law everywhere (new contacts virgin, history kept across separation). ``friction``
switches μ = 0.1 and ``adhesion`` w = 0.5 J/m² on for particle-particle and particle-wall contacts
(the container walls are steel with a yield stress so high that they stay elastic). The hammer is a
loading element (contact-law.md: steel, elastic, w = 0): it takes the friction switch, never adhesion.

Stop criterion (``stopCriterion``): 'release' (default) runs until the hammer moves up with no
closed contact left, then ``afterRelease`` seconds more, or until ``maxTime``; 'time' runs to
``maxTime``.

Sign convention (thesis 4.3): forces, velocities and displacements are positive along +x and +y;
the hammer moves in -y. "Hammer velocity" in figures and in the P-point analysis is its downward
speed -v_y; ``final_hammer_velocity_m_s`` is v_y (positive: rebound).

Hex (and nonhomog) rows: row-averaged y net force, y velocity and deformation (rows counted from the
hammer) give space-time maps; the shock front is the row with the largest ``|mean net force|`` at each
sample (yade_ext.analysis.shock_front), its mean speeds over the first pass and the first cycle come
from analysis.shock_speeds, and the compaction cycles (front hammer -> bottom -> hammer) are
detected on it up to P3 (:func:`compaction_cycles`).

Points P0..P3 (Figs 4.8, 4.9) are detected on the hammer's downward speed u(t): P0 the start,
P3 the end of loading (the first sample with u <= 0, else the last sample), P2 the knee of u on
[P0, P3] (largest distance of u above the chord from P0 to P3: the start of the sharp deceleration
once the assembly is dense), P1 the first time u falls halfway from u(P0) to u(P2). Stages: S1 =
[P0, P2] (filling and rearrangement), S2 = [P2, P3] (dense compaction).
"""

import numpy as np

from .. import analysis, builders, energy, engines, materials, packing2d, paraview, params, recorders, runner, timestep

CASES = ("hex", "random", "nonhomog")
STOP_CRITERIA = ("release", "time")

DEFAULTS = params.Defaults(
    case="hex",               # 'hex', 'random' or 'nonhomog'
    radius=50e-6,             # normal particle radius R [m] (thesis 4.3: 50 µm)
    widthRadii=0.0,           # container width in radii; 0 = case default (hex/nonhomog 32, random 20)
    nRows=64,                 # lattice rows (hex, nonhomog): 64 rows of 16/15 = 992 particles
    nParticles=100,           # random case
    packingFraction=0.45,     # random case: area fraction of the random sequential addition
    seed=1,                   # random case positions; nonhomog sizes and materials
    smallFraction=0.3,        # nonhomog: fraction of sites with a smaller particle
    smallRadiusMin=0.75,      # nonhomog: smaller radii uniform in [smallRadiusMin R, R)
    steelFraction=0.3,        # nonhomog: fraction of steel particles
    friction=False,           # mu = 0.1 between particles and with walls and hammer
    frictionModel="sliding",  # 'sliding' (thesis eq. 2.12 as written) or 'spring' (Mindlin spring + Coulomb cap)
    adhesion=False,           # w = 0.5 J/m^2 between particles and with walls
    compactionEnergy=0.3,     # E_c [J/g of powder] (thesis range 0.1-0.6 J/g)
    impactVelocity=5.0,       # hammer speed at impact [m/s] (thesis 4.3)
    dt=0.0,                   # time step [s]; 0 = eq. (3.3)
    timestepFactor=0.01,     # f_t of eq. (3.3) when dt = 0 (0.01: the thesis's; see the time-step study)
    sampleInterval=0.1e-6,    # recording interval [s]
    vtkInterval=10e-6,        # ParaView snapshots every ... [s] (0 = none; needs a directory in run())
    stopCriterion="release",
    afterRelease=5e-6,        # [s] recorded after the hammer left the assembly
    maxTime=1e-3,             # [s] hard limit
)

#: Stored regression references (yade_ext.regression; tools/make_reference.sh assembly_2d).
REFERENCES = dict(
    name="assembly_2d", tables=["assembly_paper_d.table"],
    extra={"hex_small": dict(widthRadii=8.0, nRows=8),
           "random_small": dict(case="random", nParticles=16, widthRadii=8.0, friction=True, adhesion=True)},
    summary_keys=["final_compact_deformation_m", "max_wall_force_left_N", "max_wall_force_right_N", "max_wall_force_bottom_N",
                  "final_hammer_velocity_m_s", "steps", "dt_s", "n_particles", "t_P2_s", "t_P3_s"],
    series_keys=["hammer_v", "hammer_y", "compact_deformation", "wall_force_bottom", "wall_force_left", "deformation"])

WALLS = ("left", "right", "bottom")


def _width(v, p):
    """widthRadii: 0 (the case's default), at least one diameter for the random case, an even
    integer >= 4 for the lattices (rows of widthRadii/2 touching particles)."""
    if v == 0:
        return
    if p.case == "random":
        if not v >= 2:
            raise ValueError("the random case needs at least one diameter")
    elif not (v >= 4 and float(v).is_integer() and int(v) % 2 == 0):
        raise ValueError(f"case {p.case!r} needs an even integer >= 4")


#: Allowed values of every parameter (yade_ext.params.check_ranges), checked in this order before
#: anything is built (case and maxTime before the parameters whose range depends on them).
PARAMETER_RANGES = dict(
    case=params.OneOf(*CASES),
    radius=params.positive(),
    widthRadii=params.Validated(_width, "0 (case default), >= 2 for case 'random', an even integer >= 4 for 'hex'/'nonhomog'"),
    nRows=params.at_least(1),
    nParticles=params.at_least(1),
    # random sequential addition jams near 0.547 (yade_ext.packing2d)
    packingFraction=params.interval(0, 0.5, low_open=True),
    seed=params.non_negative(integer=True),
    smallFraction=params.fraction(),
    smallRadiusMin=params.interval(0, 1, low_open=True),
    steelFraction=params.fraction(),
    friction=params.flag(),
    frictionModel=params.OneOf(*materials.FRICTION_MODELS),
    adhesion=params.flag(),
    compactionEnergy=params.positive(),
    impactVelocity=params.positive(),  # hammer speed towards the particles
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    timestepFactor=params.interval(0, 1, low_open=True),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    vtkInterval=params.non_negative(),  # 0 = no snapshots
    stopCriterion=params.OneOf(*STOP_CRITERIA),
    afterRelease=params.non_negative(),
)


DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES."""
    return params.check_ranges(p, PARAMETER_RANGES)


def width_radii(p):
    return p.widthRadii if p.widthRadii > 0 else (20.0 if p.case == "random" else 32.0)


def layout(p):
    """Particle centres, radii, material names and lattice rows (-1 for the random case)."""
    check(p)
    R, wr = p.radius, width_radii(p)
    W = wr * R
    if p.case == "random":
        x, y, r = packing2d.random_sequential_addition(p.nParticles, W, R, p.packingFraction, p.seed)
        return x, y, r, ["aluminium"] * len(x), np.full(len(x), -1), W
    sites = packing2d.lattice_columns(wr, p.nRows, R)
    n = sum(len(s) for s in sites)
    radii = np.full(n, R)
    kind = ["aluminium"] * n
    if p.case == "nonhomog":
        rng = np.random.default_rng(p.seed)
        small = rng.choice(n, size=int(round(p.smallFraction * n)), replace=False)
        radii[small] = R * rng.uniform(p.smallRadiusMin, 1.0, size=len(small))
        for i in rng.choice(n, size=int(round(p.steelFraction * n)), replace=False):
            kind[int(i)] = "steel"
    x, y, r, rows = packing2d.column_deposition(sites, radii)
    return x, y, r, kind, rows, W


def build(p):
    """Build the scene in O; returns a dict of handles."""
    from yade import O, utils
    x, y, r, kind, rows, W = layout(p)
    O.reset()
    fm = p.frictionModel
    mats = {"aluminium": materials.aluminium(adhesion=p.adhesion, friction=p.friction, friction_model=fm),
            "steel": materials.steel(adhesion=p.adhesion, friction=p.friction, friction_model=fm)}
    wall_mat = materials.steel(adhesion=p.adhesion, friction=p.friction, label="container", friction_model=fm,
                               yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS)
    hammer_mat = materials.loading_steel(label="hammer", friction=p.friction, friction_model=fm)
    for m in list(mats.values()) + [wall_mat, hammer_mat]:
        O.materials.append(m)
    bodies = []
    for xi, yi, ri, k in zip(x, y, r, kind):
        b = utils.sphere((float(xi), float(yi), 0.0), float(ri), material=mats[k])
        b.state.blockedDOFs = "zXYZ"
        bodies.append(b)
    ids = list(O.bodies.append(bodies))
    walls = {"left": O.bodies.append(utils.wall((-W / 2, 0, 0), axis=0, material=wall_mat)),
             "right": O.bodies.append(utils.wall((W / 2, 0, 0), axis=0, material=wall_mat)),
             "bottom": O.bodies.append(utils.wall((0, 0, 0), axis=1, material=wall_mat))}
    powder_mass = sum(O.bodies[i].state.mass for i in ids)
    mass = builders.mass_from_compaction_energy(p.compactionEnergy, powder_mass, p.impactVelocity)
    face = float(np.max(y + r))
    R = p.radius
    hammer = builders.add_loading_element(face, mass, -p.impactVelocity, hammer_mat, R, label="hammer", axis=1, direction=-1,
                                          half_extents=(W / 2, R, R))
    series = recorders.ParticleSeries(ids + [hammer, walls["left"], walls["right"], walls["bottom"]], p.sampleInterval,
                                      every_step=getattr(p, "sampleEveryStep", False))  # every step: for tests
    O.engines = engines.standard_engines(extra=[series.engine])
    O.dt = timestep.scene_time_step(p, coordination=6)
    O.trackEnergy = True
    return dict(ids=ids, hammer=hammer, walls=walls, x0=x, y0=y, radii=r, kind=kind, rows=rows, width=W, face0=face,
                hammer_half_thickness=R, powder_mass=powder_mass, mass=mass, series=series,
                packing_fraction=packing2d.area_fraction(r, W, face), e0=0.5 * mass * p.impactVelocity ** 2)


class VTKSnapshots:
    """ParaView files (YADE's yade.export.VTKExporter, legacy VTK) of the particles every ``interval``:
    position, radius, velocity, net force and deformation (from a ParticleRecorder sampled on the
    same steps), plus the hammer's face height in the file comment."""

    def __init__(self, directory, ids, hammer, half_thickness, interval):
        from yade.wrapper import PyRunner
        import __main__
        self.ids, self.hammer, self.half = list(ids), hammer, half_thickness
        self.writer = paraview.ParaViewWriter(directory, "assembly2d")
        self.writer.exporter.deformation = {}
        self.recorder = recorders.ParticleSeries(self.ids, interval, label="vtkRecorder")
        self.times = []
        __main__._assembly2d_vtk = self.snapshot  # PyRunner commands run in __main__
        self.runner = PyRunner(command="_assembly2d_vtk()", virtPeriod=interval, initRun=True, label="vtkRunner")
        self.engines = [self.recorder.engine, self.runner]

    @property
    def files(self):
        return self.writer.files

    def snapshot(self):
        from yade import O
        rec = self.recorder.engine
        n = rec.nSamples()
        raw = np.frombuffer(rec.rawBytes(), dtype=np.float64).reshape(n, len(self.ids), len(recorders.FIELDS))
        self.writer.exporter.deformation = dict(zip(self.ids, raw[-1, :, recorders.FIELDS.index("deformation")].tolist()))
        face = O.bodies[self.hammer].state.pos[1] - self.half
        self.writer.spheres(self.ids, what=dict(velocity="b.state.vel", netForce="O.forces.f(b.id)",
                                                deformation="self.deformation[b.id]"),
                            comment=f"yade_ext assembly_2d t={O.time:.6e} s hammer_face_y={face:.6e} m")
        self.times.append(O.time)


def _hammer_released(hammer):
    from yade import O
    if O.bodies[hammer].state.vel[1] <= 0:
        return False
    for I in O.interactions.withBody(hammer):
        if I.isReal and I.phys.branch != 0:
            return False
    return True


def detect_points(t, u):
    """Indices of P0..P3 on the hammer's downward speed u(t) (see module doc)."""
    t, u = np.asarray(t), np.asarray(u)
    i0 = 0
    below = np.where(u <= 0)[0]
    i3 = int(below[0]) if len(below) else len(u) - 1
    if i3 <= i0 + 1:
        return [i0, i0, i0, i3]
    seg = slice(i0, i3 + 1)
    chord = u[i0] + (u[i3] - u[i0]) * (t[seg] - t[i0]) / (t[i3] - t[i0])
    i2 = i0 + int(np.argmax(u[seg] - chord))
    half = 0.5 * (u[i0] + u[i2])
    k = np.where(u[i0:i2 + 1] <= half)[0]
    i1 = i0 + int(k[0]) if len(k) else i2
    return [i0, i1, i2, i3]


def compaction_cycles(t, front, n_rows, tol=None):
    """Cycles of the shock through the rows (rows ordered from the hammer): each cycle is the front
    going from the hammer to the bottom (turning point: deepest row reached once within ``tol`` rows
    of the bottom, default max(2, n/20)) and back to the hammer (shallowest row once within ``tol``
    rows of the top). Returns a list of dicts with the sample indices and times of both turns; a last
    cycle that does not come back has ``top`` None."""
    t = np.asarray(t)
    front = np.asarray(front)
    n = n_rows
    tol = max(2, n // 20) if tol is None else tol
    cycles = []
    active = np.where(front >= 0)[0]
    if len(active) == 0 or n < 2 * tol + 3:
        return cycles
    i = int(active[0])

    def first(cond, start):
        k = np.where(cond[start:])[0]
        return start + int(k[0]) if len(k) else None

    while i < len(front):
        mid = first((front >= n // 2) & (front < n - 1 - tol), i)
        a = first(front >= n - 1 - tol, mid) if mid is not None else None
        if a is None:
            break
        b = first((front >= 0) & (front < n - 1 - tol), a)
        b = len(front) if b is None else b
        s_bot = a + int(np.argmax(front[a:b]))
        cyc = dict(bottom_sample=s_bot, t_bottom_s=float(t[s_bot]), bottom_row=int(front[s_bot]), top_sample=None, t_top_s=None)
        cycles.append(cyc)
        mid = first((front > tol) & (front <= n // 2), b) if b < len(front) else None
        c = first((front >= 0) & (front <= tol), mid) if mid is not None else None
        if c is None:
            break
        e = first(front > tol, c)
        e = len(front) if e is None else e
        seg = np.where(front[c:e] >= 0, front[c:e], n)
        s_top = c + int(np.argmin(seg))
        cyc.update(top_sample=s_top, t_top_s=float(t[s_top]), top_row=int(front[s_top]))
        i = e
    return cycles


def row_averages(series, rows, n_rows):
    """Row-averaged y net force, y velocity and deformation (samples x rows), rows ordered from the
    hammer (column 0 = the top row)."""
    out = {}
    order = [n_rows - 1 - j for j in range(n_rows)]
    for key, field in (("row_force", "net_force_y"), ("row_velocity", "vel_y"), ("row_deformation", "deformation")):
        a = series[field]
        out[key] = np.column_stack([a[:, rows == j].mean(axis=1) for j in order])
    return out


def run(p, vtk_dir=None, chunk=2000):
    """Build and run; returns (scene handles, series dict, energies dict, summary dict)."""
    from yade import O
    h = build(p)
    ids, hammer = h["ids"], h["hammer"]
    vtk = None
    if vtk_dir is not None and p.vtkInterval > 0:
        vtk = VTKSnapshots(vtk_dir, ids, hammer, h["hammer_half_thickness"], p.vtkInterval)
        O.engines = O.engines[:-1] + vtk.engines + O.engines[-1:]
    es = recorders.EnergySeries()
    released = (lambda: _hammer_released(hammer)) if p.stopCriterion == "release" else (lambda: False)
    t_release, wall = runner.run_until_event(p.maxTime, released, p.afterRelease, chunk, es)
    s = h["series"].arrays()
    n = len(ids)
    col = {"hammer": n, "left": n + 1, "right": n + 2, "bottom": n + 3}
    t = s["t"]
    series = dict(t=t, x=s["x"][:, :n], y=s["y"][:, :n], vel_x=s["vx"][:, :n], vel_y=s["vy"][:, :n],
                  net_force_x=s["fx"][:, :n], net_force_y=s["fy"][:, :n], deformation=s["deformation"][:, :n],
                  hammer_y=s["y"][:, col["hammer"]], hammer_v=s["vy"][:, col["hammer"]], hammer_force=s["fy"][:, col["hammer"]],
                  wall_force_left=s["fx"][:, col["left"]], wall_force_right=s["fx"][:, col["right"]],
                  wall_force_bottom=s["fy"][:, col["bottom"]])
    series["compact_deformation"] = series["deformation"].sum(axis=1)
    series["hammer_displacement"] = series["hammer_y"][0] - series["hammer_y"]
    u = -series["hammer_v"]
    P = detect_points(t, u)
    e = es.arrays()
    total = energy.total_of(e)
    balance_series = np.abs(total - h["e0"]) / h["e0"]
    pts = {f"P{k}": dict(sample=int(i), t_s=float(t[i]), hammer_speed_m_s=float(u[i]),
                         hammer_displacement_m=float(series["hammer_displacement"][i]),
                         compact_deformation_m=float(series["compact_deformation"][i])) for k, i in enumerate(P)}
    n_curve = min(len(t), 400)
    ci = np.unique(np.linspace(0, len(t) - 1, n_curve).round().astype(int))
    summary = dict(
        case=p.case, friction=p.friction, friction_model=p.frictionModel if p.friction else None, adhesion=p.adhesion, n_particles=n, n_steel=sum(k == "steel" for k in h["kind"]),
        container_width_m=h["width"], container_width_radii=width_radii(p), initial_height_m=h["face0"],
        initial_packing_fraction=h["packing_fraction"], radius_min_m=float(h["radii"].min()), radius_max_m=float(h["radii"].max()),
        dt_s=O.dt, steps=O.iter, wall_clock_s=wall, steps_per_second=O.iter / wall if wall > 0 else None, threads=O.numThreads,
        simulated_time_s=O.time, release_time_s=t_release, stop_criterion=p.stopCriterion,
        compaction_energy_J_per_g=p.compactionEnergy, impact_velocity_m_s=p.impactVelocity, powder_mass_kg=h["powder_mass"],
        hammer_mass_kg=h["mass"], energy_initial_J=h["e0"],
        final_compact_deformation_m=float(series["compact_deformation"][-1]),
        max_compact_deformation_m=float(series["compact_deformation"].max()),
        final_hammer_velocity_m_s=float(O.bodies[hammer].state.vel[1]),
        max_hammer_displacement_m=float(series["hammer_displacement"].max()),
        max_wall_force_N={w: float(np.abs(series[f"wall_force_{w}"]).max()) for w in WALLS},
        max_hammer_force_N=float(np.abs(series["hammer_force"]).max()),
        energy_balance_rel_error=float(balance_series.max()), energy_balance_final_rel_error=float(balance_series[-1]),
        energies_final_J=energy.energies(),
        points=pts, t_P2_s=pts["P2"]["t_s"], t_P3_s=pts["P3"]["t_s"],
        stage_S1_compact_deformation_m=pts["P2"]["compact_deformation_m"],
        stage_S2_compact_deformation_m=pts["P3"]["compact_deformation_m"] - pts["P2"]["compact_deformation_m"],
        curves=dict(t_s=t[ci], hammer_speed_m_s=u[ci], compact_deformation_m=series["compact_deformation"][ci],
                    hammer_displacement_m=series["hammer_displacement"][ci]),
        vtk_files=[str(f) for f in vtk.files] if vtk else [], vtk_times_s=vtk.times if vtk else [],
        parameters={k: getattr(p, k) for k in DEFAULTS},
    )
    for w in WALLS:
        summary[f"max_wall_force_{w}_N"] = summary["max_wall_force_N"][w]
    if p.case in ("hex", "nonhomog"):
        n_rows = int(h["rows"].max()) + 1
        ra = row_averages(series, h["rows"], n_rows)
        series.update(ra)
        front = analysis.shock_front(ra["row_force"])
        depth = h["face0"] - np.array([h["y0"][h["rows"] == j].mean() for j in range(n_rows - 1, -1, -1)])
        v_pass, v_cycle, events = analysis.shock_speeds(t, front, depth)
        reasons = {k: events.pop(f"{k}_reason") for k in ("first_pass", "first_cycle")}  # why a speed is None
        # cycles during loading only (to P3): once the hammer turns back the front is noise
        cycles = compaction_cycles(t[:P[3] + 1], front[:P[3] + 1], n_rows)
        for c in cycles:
            k = c["top_sample"]
            if k is not None:
                c["compact_deformation_m"] = float(series["compact_deformation"][k])
                c["row_deformation_m"] = ra["row_deformation"][k].tolist()
        series["row_front"] = front
        series["row_depth"] = depth
        summary.update(n_rows=n_rows, shock_speed_first_pass_m_s=v_pass, shock_speed_first_cycle_m_s=v_cycle,
                       shock_speed_first_pass_reason=reasons["first_pass"], shock_speed_first_cycle_reason=reasons["first_cycle"],
                       shock_events_s=events, compaction_cycles=cycles, n_complete_cycles=sum(c["top_sample"] is not None for c in cycles))
    series["P_samples"] = np.array(P)
    series["radii"] = h["radii"]
    series["rows"] = h["rows"]
    series["is_steel"] = np.array([k == "steel" for k in h["kind"]])
    return h, series, e, summary
