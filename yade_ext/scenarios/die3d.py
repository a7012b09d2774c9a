"""3D die compaction (issue 11): fill a prismatic die with spheres, press them quasi-statically or
by hammer impacts between an upper and a lower punch.

Scene (axis z, lower punch face at z = 0):

- Die: a prismatic wall of facets (yade_ext.dies): ``die='cylinder'`` (``dieSegments`` faces, vertices
  on the circle of radius ``dieRadius`` R), ``'square'`` (half side ``dieRadius`` R), ``'gear'`` (a
  ``gearTeeth``-tooth gear cavity between ``gearRootRadius`` and ``gearTipRadius`` R, written as an
  ASCII STL by the package and read back with YADE's ``ymport.stl``), or any prismatic STL
  (``dieStl``, in metres, axis z). The cross-section area A is the shoelace area of the profile; for
  an STL die it is the mesh's volume / height (checked equal to the profile's). With ``dieMesh='prism'``
  (default) the wall is one tall triangle per side face (dies module doc: YADE's facet contact
  counts a sphere twice near the shared diagonal of two coplanar triangles); ``'stl'`` uses the STL's
  triangles as they are. The die is fixed, elastic steel (``loading_steel``), μ = ``wallFriction``.
- Punches: Boxes wider than the die (a punch covers any cross-section; YADE has no Box-Facet
  contact, and collision masks keep punches, die and hammers apart), moving along z only, steel,
  μ = ``wallFriction``. Quasi-static mode: the upper punch is driven at ``punchSpeed`` (kinematic),
  the lower one fixed. Impact mode: the upper punch is a rigid body of mass ``punchMassRatio`` x the
  hammer mass, with a curved top face (a clump member of radius ``contactRadiusRatio`` R, as Paper
  C's piston) struck by the flat hammer, optionally through ``assists`` relaxation assists (each
  ``assistMassFraction`` of the hammer mass, curved top, flat bottom, stacked as in Paper C).
- Particles: ``nParticles`` spheres of radius ``radius`` (a fraction ``smallFraction`` smaller,
  uniform in [smallRadiusMin R, R); a fraction ``steelFraction`` steel; ``seed``), aluminium,
  ``friction`` (μ = 0.1) and ``adhesion`` (w = 0.5 J/m²) between particles.

Filling (:func:`fill`): a jittered loose cubic lattice (yade_ext.packing3d) collapses under a strong
artificial gravity ``fillGravity`` with NewtonIntegrator damping ``fillDamping`` (damping only here)
until the unbalanced force is below ``fillTolerance`` and the mean particle speed below 1 % of
sqrt(fillGravity R) (particles still falling carry no contact force); then ``fillQuenchChunks``
chunks of 500 steps of static relaxation (velocities zeroed after each) under gravity and as many
with gravity off, so that the packing ends at rest with unloaded contacts. The fill runs with an elastic copy of the
materials (yield stress 1e12 Pa), and the compaction scene is then built new from the settled
positions with the real materials: every compaction contact starts virgin, at the elastic
overlap of the fill, so "contacts at fill speeds stay elastic" holds by construction. Time step of
the fill: ``fillTimestepFactor`` (0.2) instead of 0.01 in eq. (3.3): contacts are elastic and soft
at these overlaps. The settled geometry is cached (``fillCache``) in out/die_3d/.fill_cache/ under a
hash of every parameter the fill depends on. The fill (apparent) relative density is the solid
volume over A x the height of the highest particle top.

Relative density D = solid volume of the particles / (A x gap between the punch faces).

Quasi-static mode: upper punch down at ``punchSpeed`` to ``targetDensity`` (or ``targetPressure`` if
> 0), then up at the same speed until its force is zero (``unload``; springback = relative height
recovery), then optionally (``eject``) the lower punch pushes the compact up by ``ejectDistance`` R at
``ejectSpeed`` (the ejection force against die-wall friction is its peak force). Quasi-static
criterion: the inertia number I = (punchSpeed / gap) 2R sqrt(ρ / P) (strain rate x particle size x
sqrt(density / pressure)) stays below 1e-3 where P is reported; summary ``inertia_number_at_density``.
Rate independence is tested (half the speed changes P(D) by < 2 %).

Impact mode: the hammer (mass M from 1/2 M v^2 = ``compactionEnergy`` [J/g] x powder mass, speed
``impactVelocity``) strikes the upper punch stack; the lower punch is fixed, or (``doubleActing``) a
rigid body of mass ``punchMassRatio`` x M struck from below by a second hammer of energy
``lowerEnergyFraction`` x the upper one's, ``lowerDelay`` s later. A stroke ends when every hammer
and assist moves away from the compact with no contact among the loading elements and each punch
moves away from the compact, or the compact and punches are at rest (kinetic energy below
``restEnergyFraction`` of the stroke's input; ``strokeMaxTime`` bounds a stroke); the punches are then held (their velocity zeroed, the
removed kinetic energy is booked) and the compact rests ``restTime`` s with the punches held.
``strokes`` > 1 strikes again (hammer and assists put back at rest on the punch stack, the hammer at
``impactVelocity``). After the last stroke, ``unload`` and ``eject`` as in the quasi-static mode.

Energy: kinetic (at the force step) + contact energies = initial + hammers' input + the work of the
kinematic punches (accumulated every step) - the kinetic energy removed when holding elements;
``energy_balance_rel_error`` is the largest deviation over the run / the total input.
"""
import hashlib
import json
import math
import os
import time

import numpy as np

from .. import builders, dies, energy, engines, materials, output, packing3d, recorders, runner, timestep

MODES = ("quasistatic", "impact")
DIES = ("cylinder", "square", "gear")
DENSITY_KEYS = ("0.65", "0.70", "0.75", "0.80", "0.85")
# collision masks (groupMask): particles meet everything below 16; loading elements meet only their neighbours
PARTICLE_MASK, UPPER_MASK, LOWER_MASK, DIE_MASK = 15, 2, 4, 8
FIRST_ELEMENT_BIT = 16
# Bump when the fill algorithm changes: it invalidates every cached fill. The contact law's sources
# are part of the key too (LAW_SOURCES): the fill settles under the law's friction, and under version
# 2, without them, fills cached before the law's tangential fix (issue 12) were still served (the
# default 3000-particle fill settled to a top of 1.734 mm, today's law to 1.766 mm); the table rows
# run on those fills keep them as reference_data.
FILL_VERSION = 3
#: the files of the contact law (cpp/), hashed into every fill key
LAW_SOURCES = ("ElastoPlasticAdhesive.hpp", "ElastoPlasticAdhesive.cpp", "ElastoPlasticAdhesiveFormulas.hpp")

DEFAULTS = dict(
    mode="quasistatic",        # 'quasistatic' or 'impact'
    die="cylinder",            # 'cylinder', 'square', 'gear' (ignored when dieStl is given)
    dieStl="",                 # path of a prismatic STL die (axis z, metres)
    dieMesh="prism",           # 'prism': one tall triangle per side face; 'stl': the STL's triangles as they are
    dieRadius=15.0,            # cylinder inner radius / square half side [R]
    dieSegments=48,            # faces of the cylinder
    gearTeeth=12,
    gearRootRadius=13.0,       # [R]
    gearTipRadius=16.5,        # [R]
    nParticles=3000,
    radius=50e-6,              # R [m]
    smallFraction=0.0,         # fraction of smaller particles (radius uniform in [smallRadiusMin R, R))
    smallRadiusMin=0.75,
    steelFraction=0.0,         # fraction of steel particles
    seed=1,
    friction=True,             # mu = 0.1 between particles
    adhesion=False,            # w = 0.5 J/m^2 between particles
    wallFriction=0.1,          # mu of die-particle and punch-particle contacts
    fillGap=0.05,               # lattice gap of the initial loose lattice [fraction of the diameter]
    fillGravity=2e5,           # artificial gravity of the fill [m/s^2]
    fillDamping=0.7,           # NewtonIntegrator damping while filling (only then)
    fillTolerance=0.05,        # unbalanced force ending the collapse
    fillQuenchChunks=20,       # static relaxation after the collapse: chunks of 500 steps with velocities zeroed
    fillTimestepFactor=0.2,    # f_t of eq. (3.3) while filling (elastic contacts)
    fillMaxSteps=400000,
    fillCache=True,
    timestepFactor=0.01,       # f_t of eq. (3.3) for the compaction
    dt=0.0,                    # [s]; 0 = eq. (3.3) with timestepFactor
    punchSpeed=1.0,            # quasi-static loading/unloading speed [m/s]
    targetDensity=0.85,
    targetPressure=0.0,        # [Pa]; > 0: load to this upper-punch pressure instead of targetDensity
    unload=True,
    eject=False,
    ejectSpeed=1.0,            # [m/s]
    ejectDistance=2.0,         # [R]
    compactionEnergy=5.0,      # [J/g] of powder, upper hammer
    impactVelocity=10.0,       # [m/s]
    punchMassRatio=0.5,        # punch mass / hammer mass (impact mode)
    assists=0,                 # relaxation assists between hammer and upper punch
    assistMassFraction=0.25,   # each assist's mass / hammer mass
    contactRadiusRatio=18.0,   # curved struck faces of punches and assists [R]
    strokes=1,
    doubleActing=False,
    lowerEnergyFraction=1.0,   # lower hammer energy / upper hammer energy
    lowerDelay=0.0,            # [s] the lower hammer arrives this much later
    restTime=10e-6,            # [s] with punches held after a stroke
    strokeMaxTime=400e-6,      # [s] per stroke
    restEnergyFraction=1e-3,   # a stroke's compact and punches are at rest below this fraction of its input energy
    maxTime=3e-3,              # [s] simulated time limit of the whole run
    nSlices=10,                # axial slices (density profile, stress map)
    nRings=5,                  # radial rings (density profile)
    sampleInterval=0.2e-6,     # punch/hammer/die force recording [s] (C++ recorder)
    stateInterval=0.0,         # [s] density, overlaps, slice stresses (Python); 0 = 1 µs quasi-static, 0.1 µs impact
    vtkSnapshots=True,         # ParaView files at the phase ends (needs a directory in run())
    progressInterval=30.0,     # [s of wall clock] between progress lines
    checkpointInterval=1800.0, # [s of wall clock] between checkpoints (yade_ext.checkpoint; scripts/die_3d.py); 0 = none
    resume=True,               # continue from a checkpoint of the same parameters if there is one
    quiet=False,
)

FULL_TABLE = "die_3d.table"

#: Stored regression references (yade_ext.regression): the small cases (``tools/make_reference.sh die_3d
#: qs_small impact_small``, a minute) and the eight rows of scripts/tables/die_3d.table (each a long run at
#: the default size: they are stored from a finished yade-batch / yade-sweep run of the row with
#: ``tools/make_reference.sh die_3d --from-out ROW``, and re-run by ``tools/test.sh --table-regression -k table_row``).
REFERENCES = dict(
    name="die_3d", tables=[FULL_TABLE],
    extra={"qs_small": dict(nParticles=60, dieRadius=3.0, targetDensity=0.62, punchSpeed=5.0, quiet=True, vtkSnapshots=False),
           "impact_small": dict(mode="impact", nParticles=60, dieRadius=3.0, compactionEnergy=0.5, quiet=True, vtkSnapshots=False,
                                restTime=1e-6, punchSpeed=5.0)},
    summary_keys=["n_particles", "fill_relative_density", "final_relative_density", "max_upper_punch_pressure_Pa", "springback",
                  "steps", "dt_s", "pressure_at_density_Pa", "max_relative_density", "axial_density_std_over_mean"],
    series_keys=["density", "upper_force", "lower_force", "die_force"])


#: The 3D case of the time-step study (yade_ext.convergence, scripts/timestep_study.py): one impact
#: stroke of the default energy (5 J/g at 10 m/s) on 300 particles in a 5 R cylinder, rest and unloading;
#: the reported quantities are the compact's densities (largest, after the stroke, unloaded), the
#: peak upper-punch pressure and the springback.
TIMESTEP_STUDY = (
    dict(mode="impact", nParticles=300, dieRadius=5.0, restTime=2e-6, quiet=True, vtkSnapshots=False),
    lambda s: dict(max_relative_density=s["max_relative_density"],
                   stroke_relative_density=s["stroke_relative_densities"][-1],
                   final_relative_density=s["final_relative_density"],
                   max_upper_punch_pressure=s["max_upper_punch_pressure_Pa"], springback=s["springback"]))

def _check(p):
    if p.mode not in MODES:
        raise ValueError(f"mode={p.mode!r} must be one of {MODES}")
    if not p.dieStl and p.die not in DIES:
        raise ValueError(f"die={p.die!r} must be one of {DIES} (or give dieStl)")
    if p.dieMesh not in ("prism", "stl"):
        raise ValueError(f"dieMesh={p.dieMesh!r} must be 'prism' or 'stl'")
    for name in ("radius", "punchSpeed", "ejectSpeed", "compactionEnergy", "impactVelocity", "punchMassRatio",
                 "assistMassFraction", "contactRadiusRatio", "sampleInterval", "maxTime", "strokeMaxTime", "fillGravity",
                 "fillTimestepFactor", "timestepFactor", "lowerEnergyFraction", "fillTolerance", "dieRadius"):
        if not getattr(p, name) > 0:
            raise ValueError(f"{name}={getattr(p, name)} must be > 0")
    if not 0 < p.restEnergyFraction < 1:
        raise ValueError(f"restEnergyFraction={p.restEnergyFraction} must be in (0, 1)")
    for name in ("dt", "targetPressure", "ejectDistance", "lowerDelay", "restTime", "stateInterval", "wallFriction",
                 "progressInterval", "checkpointInterval"):
        if not getattr(p, name) >= 0:
            raise ValueError(f"{name}={getattr(p, name)} must be >= 0")
    if not 0 <= p.fillDamping < 1:
        raise ValueError(f"fillDamping={p.fillDamping} must be in [0, 1)")
    if not 0 < p.targetDensity < 1:
        raise ValueError(f"targetDensity={p.targetDensity} must be in (0, 1)")
    for name in ("strokes", "nSlices", "nRings", "nParticles", "fillQuenchChunks"):
        v = getattr(p, name)
        if not (isinstance(v, int) and v >= 1):
            raise ValueError(f"{name}={v!r} must be an integer >= 1")
    if not (isinstance(p.assists, int) and 0 <= p.assists <= 6):
        raise ValueError(f"assists={p.assists!r} must be an integer in 0..6")
    if not (isinstance(p.seed, int) and p.seed >= 0):
        raise ValueError(f"seed={p.seed!r} must be an integer >= 0")


# --- die ----------------------------------------------------------------------------------------

def die_geometry(p, work_dir=None):
    """(profile [m], cross-section area [m^2], triangles of an STL die or None, STL path or None)."""
    R = p.radius
    if p.dieStl or p.die == "gear":
        path = p.dieStl
        if not path:
            from pathlib import Path
            d = Path(work_dir) if work_dir is not None else output.out_root() / "die_3d" / ".fill_cache"
            d.mkdir(parents=True, exist_ok=True)
            path = d / f"gear{p.gearTeeth}_{p.gearRootRadius:g}_{p.gearTipRadius:g}_R{R:g}.stl"
            # a prism from z = 0 to 1 R: only the profile matters, the die's height is set by the scene
            dies.write_gear_stl(path, p.gearRootRadius * R, p.gearTipRadius * R, p.gearTeeth, 0.0, R)
        tris = dies.load_stl_triangles(path)
        profile = dies.profile_from_triangles(tris)
        area = dies.mesh_cross_section_area(tris)
        if abs(area - dies.polygon_area(profile)) > 1e-6 * area:
            raise ValueError(f"dieStl={str(path)!r}: mesh area {area} differs from its profile's {dies.polygon_area(profile)}: "
                             "not a prism along z")
        return profile, area, tris, str(path)
    if p.die == "cylinder":
        profile = dies.regular_polygon(p.dieRadius * R, p.dieSegments)
    else:
        profile = dies.square(p.dieRadius * R)
    return profile, dies.polygon_area(profile), None, None


def add_die(profile, z_bottom, z_top, material, stl_triangles=None, mesh="prism"):
    """Die wall facets (fixed), mask DIE_MASK; returns their ids."""
    from yade import O, utils
    if mesh == "stl" and stl_triangles is not None:
        # stretch the STL prism over [z_bottom, z_top]
        t = np.array(stl_triangles, dtype=float)
        z0, z1 = t[..., 2].min(), t[..., 2].max()
        t[..., 2] = z_bottom + (t[..., 2] - z0) * (z_top - z_bottom) / (z1 - z0)
        # side faces only: the caps would close the die
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        t = t[np.abs(n[:, 2]) < 1e-6 * np.linalg.norm(n, axis=1)]
    else:
        t = dies.wall_triangles(profile, z_bottom, z_top)
    bodies = []
    for tri in t:
        b = utils.facet([tuple(v) for v in tri], material=material)
        b.groupMask = DIE_MASK
        bodies.append(b)
    return list(O.bodies.append(bodies))


# --- materials and time step --------------------------------------------------------------------

def _particle_materials(p, elastic=False):
    kw = dict(adhesion=p.adhesion and not elastic, friction=p.friction)
    extra = dict(yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS) if elastic else {}
    return {"aluminium": materials.aluminium(label="aluminium" + ("_fill" if elastic else ""), **kw, **extra),
            "steel": materials.steel(label="steel" + ("_fill" if elastic else ""), **kw, **extra)}


def _time_step(radii, kinds, ft):
    """eq. (3.3) over the (radius, material) kinds present, with the REAL materials' yield stress: the
    fill runs with elastic copies of the materials (so timestep.critical_time_step of its scene would
    see their 1e12 Pa yield stress)."""
    import itertools
    props = {"aluminium": materials.ALUMINIUM, "steel": materials.STEEL}
    masses = [builders.sphere_mass(r, props[k]["density"]) for r, k in zip(radii, kinds)]
    kset = sorted({(float(r), props[k]["yieldStress"]) for r, k in zip(radii, kinds)})
    pairs = [(min(s1, s2), r1 * r2 / (r1 + r2), materials.THESIS_C2)
             for (r1, s1), (r2, s2) in itertools.combinations_with_replacement(kset, 2)]
    return timestep.critical_time_step_from(masses, pairs, ft)


# --- filling ------------------------------------------------------------------------------------

FILL_KEYS = ("die", "dieStl", "dieMesh", "dieRadius", "dieSegments", "gearTeeth", "gearRootRadius", "gearTipRadius", "nParticles",
             "radius", "smallFraction", "smallRadiusMin", "steelFraction", "seed", "friction", "wallFriction", "fillGap",
             "fillGravity", "fillDamping", "fillTolerance", "fillQuenchChunks", "fillTimestepFactor", "fillMaxSteps")


def fill_key(p):
    d = {k: getattr(p, k) for k in FILL_KEYS}
    if p.dieStl:
        from pathlib import Path
        if not Path(p.dieStl).is_file():
            raise ValueError(f"dieStl={p.dieStl!r}: no such file")
        d["dieStlHash"] = hashlib.sha256(Path(p.dieStl).read_bytes()).hexdigest()
    d["version"] = FILL_VERSION
    d["law"] = _law_source_hash()
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def _law_source_hash():
    """sha256 of the contact law's source files (a changed law settles another fill)."""
    from pathlib import Path
    cpp = Path(__file__).resolve().parents[2] / "cpp"
    h = hashlib.sha256()
    for name in LAW_SOURCES:
        h.update((cpp / name).read_bytes())
    return h.hexdigest()


def _add_particles(centres, radii, kinds, mats):
    """The particles as spheres of their materials (``mats[kind]``), in the particles' collision group."""
    from yade import O, utils
    ids = []
    for c, r, k in zip(centres, radii, kinds):
        b = utils.sphere(tuple(float(x) for x in c), float(r), material=mats[k])
        b.groupMask = PARTICLE_MASK
        ids.append(O.bodies.append(b))
    return ids


def fill_cache_path(key):
    """The cached settled fill of fill key ``key`` (:func:`fill_key`): out/die_3d/.fill_cache/fill_<key>.npz."""
    return output.out_root() / "die_3d" / ".fill_cache" / f"fill_{key}.npz"


def reference_files(summary):
    """Files a stored table row keeps beside its summary ({name in reference_data: source}): the
    settled fill it started from, so that the row can be re-run from the same packing whatever the
    cache holds (tools/make_reference.py --from-out; tests/test_regression_die3d.py seeds it)."""
    return {"fill.npz": fill_cache_path(summary["fill_key"])}


def seed_fill(p, path):
    """Put the stored fill ``path`` into the cache as the fill of ``p``, after checking that it was
    settled with ``p``'s fill parameters (the ones it records); returns the cache path."""
    import shutil
    with np.load(path) as z:
        stored = json.loads(str(z["params"]))
        n = len(z["radii"])
    wanted = json.loads(json.dumps({k: getattr(p, k) for k in FILL_KEYS}))
    differ = sorted(k for k in FILL_KEYS if stored.get(k) != wanted[k])
    if differ or n != p.nParticles:
        raise ValueError(f"seed_fill: {path} was settled with other fill parameters "
                         f"({', '.join(f'{k}={stored.get(k)!r} not {wanted[k]!r}' for k in differ) or f'{n} particles'})")
    f = fill_cache_path(fill_key(p))
    f.parent.mkdir(parents=True, exist_ok=True)
    tmp = f.with_name(f".{f.name}.tmp-{os.getpid()}.npz")
    shutil.copyfile(path, tmp)
    tmp.replace(f)
    return f


def fill(p, progress=None):
    """Settled fill: dict(centres, radii, kinds, top, steps, wall_clock_s, cached, unbalanced, profile, area)."""
    _check(p)
    key = fill_key(p)
    f = fill_cache_path(key)
    cache = f.parent
    profile, area, tris, stl = die_geometry(p)
    if p.fillCache and f.is_file():
        with np.load(f) as z:
            return dict(centres=z["centres"], radii=z["radii"], kinds=[str(k) for k in z["kinds"]], top=float(z["top"]),
                        steps=int(z["steps"]), wall_clock_s=float(z["wall_clock_s"]), unbalanced=float(z["unbalanced"]),
                        cached=True, profile=profile, area=area, stl_triangles=tris, stl_path=stl, key=key)
    from yade import O, utils
    R = p.radius
    radii, kinds = packing3d.particle_sizes_and_kinds(p.nParticles, R, p.smallFraction, p.smallRadiusMin, p.steelFraction, p.seed)
    centres, top = packing3d.loose_lattice(radii, profile, 0.0, p.fillGap, p.seed)
    O.reset()
    mats = _particle_materials(p, elastic=True)
    wall = materials.loading_steel(label="die_fill", friction=p.wallFriction > 0, mu=p.wallFriction)
    for m in list(mats.values()) + [wall]:
        O.materials.append(m)
    add_die(profile, -2 * R, top + 2 * R, wall, tris, p.dieMesh)
    ext = float(np.abs(profile).max()) + 2 * R
    floor = utils.box((0, 0, -R), (ext, ext, R), material=wall, fixed=True)
    floor.groupMask = LOWER_MASK
    O.bodies.append(floor)
    ids = _add_particles(centres, radii, kinds, mats)
    O.engines = engines.standard_engines(gravity=(0, 0, -p.fillGravity), damping=p.fillDamping)
    O.dt = _time_step(radii, kinds, p.fillTimestepFactor)
    t0 = time.perf_counter()
    chunk = 500
    unb, vmax = float("inf"), float("inf")
    # 1. collapse under gravity: at least the damped free-fall time over the lattice height, then until
    # the forces are balanced
    t_fall = math.sqrt(2 * top / (p.fillGravity * (1 - p.fillDamping)))
    while O.iter < p.fillMaxSteps:
        runner.run_steps(chunk)
        if O.time < t_fall:
            continue
        unb = utils.unbalancedForce()
        # particles still falling have no contact force, so the unbalanced force alone ends the collapse
        # too early (a loose top): the mean speed must also be small against the free-fall speed over R
        v_mean = sum(O.bodies[i].state.vel.norm() for i in ids) / len(ids)
        v_tol = 0.01 * math.sqrt(p.fillGravity * R)
        if progress:
            progress("filling (collapse)", f"unbalanced force {unb:.3f} / {p.fillTolerance}, mean speed {v_mean:.2e} / "
                     f"{v_tol:.2e} m/s", O.iter, p.fillMaxSteps)
        if unb < p.fillTolerance and v_mean < v_tol:
            break
    collapse_steps = O.iter
    vmax = max(O.bodies[i].state.vel.norm() for i in ids)
    newton = [e for e in O.engines if e.label == engines.INTEGRATOR_LABEL][0]
    newton.damping = max(p.fillDamping, 0.8)

    def quench(chunks):
        # static relaxation: velocities zeroed after every chunk (rattlers and particles still in flight
        # end at rest; under gravity they sink onto the packing)
        for _ in range(chunks):
            for i in ids:
                O.bodies[i].state.vel = (0, 0, 0)
                O.bodies[i].state.angVel = (0, 0, 0)
            runner.run_steps(chunk)
        for i in ids:
            O.bodies[i].state.vel = (0, 0, 0)
            O.bodies[i].state.angVel = (0, 0, 0)
    # 2. still under gravity, then 3. gravity off: the elastic overlaps of the gravity load relax,
    # leaving a packing at rest with (nearly) unloaded contacts
    quench(p.fillQuenchChunks)
    newton.gravity = (0, 0, 0)
    quench(p.fillQuenchChunks)
    centres = np.array([tuple(O.bodies[i].state.pos) for i in ids])
    top = float((centres[:, 2] + radii).max())
    wall_clock = time.perf_counter() - t0
    steps = O.iter
    cache.mkdir(parents=True, exist_ok=True)
    tmp = cache / f".fill_{key}.tmp-{os.getpid()}.npz"  # parallel runs never share a temporary file
    np.savez(tmp, centres=centres, radii=radii, kinds=np.array(kinds), top=top, steps=steps, wall_clock_s=wall_clock,
             unbalanced=unb, collapse_steps=collapse_steps, max_speed_after_collapse=vmax, params=json.dumps({k: getattr(p, k) for k in FILL_KEYS}))
    tmp.replace(f)
    return dict(centres=centres, radii=radii, kinds=kinds, top=top, steps=steps, wall_clock_s=wall_clock, unbalanced=unb,
                cached=False, profile=profile, area=area, stl_triangles=tris, stl_path=stl, key=key)


def fill_from_positions(centres, radii, kinds, profile, area=None, stl_triangles=None):
    """A fill result from given positions (tests, prepared packings): the top is the highest
    particle top, the lower punch face is z = 0."""
    centres, radii = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    return dict(centres=centres, radii=radii, kinds=list(kinds), top=float((centres[:, 2] + radii).max()), steps=0,
                wall_clock_s=0.0, unbalanced=0.0, cached=False, profile=np.asarray(profile, dtype=float),
                area=dies.polygon_area(profile) if area is None else area, stl_triangles=stl_triangles, stl_path=None,
                key="given")


# --- the compaction scene -----------------------------------------------------------------------

def build(p, fill_result=None, progress=None):
    """Build the compaction scene in O from a settled fill; returns a dict of handles."""
    from yade import O, utils
    _check(p)
    fr = fill_result if fill_result is not None else fill(p, progress)
    R = p.radius
    centres, radii, kinds, top = fr["centres"], fr["radii"], fr["kinds"], fr["top"]
    profile, area = fr["profile"], fr["area"]
    O.reset()
    mats = _particle_materials(p)
    wall = materials.loading_steel(label="die", friction=p.wallFriction > 0, mu=p.wallFriction)
    for m in list(mats.values()) + [wall]:
        O.materials.append(m)
    ids = _add_particles(centres, radii, kinds, mats)
    solid_volume = float(np.sum(4.0 / 3.0 * math.pi * radii ** 3))
    powder_mass = float(sum(O.bodies[i].state.mass for i in ids))
    die_top = top + max(4 * R, (p.ejectDistance + 2) * R if p.eject else 0.0)
    facets = add_die(profile, -2 * R, die_top, wall, fr["stl_triangles"], p.dieMesh)
    ext = float(np.abs(profile).max()) + 2 * R
    half = (ext, ext, R)
    impact = p.mode == "impact"
    M = builders.mass_from_compaction_energy(p.compactionEnergy, powder_mass, p.impactVelocity) if impact else None
    curved = p.contactRadiusRatio * R
    bit = FIRST_ELEMENT_BIT
    # lower punch: fixed box, or a free body with a curved bottom struck from below
    lower_hammer = None
    if impact and p.doubleActing:
        lower = builders.add_faced_element(0.0, +1, p.punchMassRatio * M, wall, half, axis=2, curved_radius=curved,
                                           mask_flat=LOWER_MASK, mask_curved=bit)
        M_low = M * p.lowerEnergyFraction
        gap = p.impactVelocity * p.lowerDelay
        lower_hammer = builders.add_faced_element(lower["back"] - gap, +1, M_low, wall, half, axis=2, mask_flat=bit,
                                                  velocity=+p.impactVelocity)
        bit *= 2
    else:
        lower = builders.add_faced_element(0.0, +1, 1.0, wall, half, axis=2, mask_flat=LOWER_MASK)
        O.bodies[lower["id"]].dynamic = False
    # upper punch and the stack above it
    stack = []
    if impact:
        upper = builders.add_faced_element(top, -1, p.punchMassRatio * M, wall, half, axis=2, curved_radius=curved,
                                           mask_flat=UPPER_MASK, mask_curved=bit)
        face = upper["back"]
        for k in range(p.assists):
            ra = builders.add_faced_element(face, -1, p.assistMassFraction * M, wall, half, axis=2, curved_radius=curved,
                                            mask_flat=bit, mask_curved=2 * bit)
            stack.append(ra)
            bit *= 2
            face = ra["back"]
        hammer = builders.add_faced_element(face, -1, M, wall, half, axis=2, mask_flat=bit, velocity=-p.impactVelocity)
    else:
        upper = builders.add_faced_element(top, -1, 1.0, wall, half, axis=2, mask_flat=UPPER_MASK)
        ub = O.bodies[upper["id"]]
        ub.dynamic = False
        ub.state.vel = (0, 0, -p.punchSpeed)
        hammer = None
    record = [upper["flat"], lower["flat"], upper["id"], lower["id"]]
    if hammer:
        record.append(hammer["id"])
    if lower_hammer:
        record.append(lower_hammer["id"])
    record += [e["id"] for e in stack]
    record += facets
    series = recorders.ParticleSeries(record, p.sampleInterval)
    work = punch_work([upper, lower])
    O.engines = engines.standard_engines(extra=[series.engine, work])
    O.dt = timestep.scene_time_step(p, coordination=12)  # eq. (3.3), checked against the stability limit
    O.trackEnergy = True
    e_hammers = 0.0
    if hammer:
        e_hammers += 0.5 * M * p.impactVelocity ** 2
    if lower_hammer:
        e_hammers += 0.5 * M * p.lowerEnergyFraction * p.impactVelocity ** 2
    return dict(ids=ids, radii=np.asarray(radii), kinds=kinds, facets=facets, upper=upper, lower=lower, hammer=hammer,
                lower_hammer=lower_hammer, stack=stack, series=series, record=record, work=work, profile=profile, area=area,
                solid_volume=solid_volume, powder_mass=powder_mass, fill=fr, fill_top=top, hammer_mass=M, die_top=die_top,
                half=half, e_stroke=e_hammers)


def punch_work(elements):
    """The C++ KinematicWork engine summing, every step, the work -F . v dt done on the particles by
    the punches while they are moved kinematically (non-dynamic with a velocity); F is the contact
    force on the punch's flat face (a member when the punch is a clump), v the punch's velocity."""
    from yade.wrapper import KinematicWork
    return KinematicWork(ids=[e["flat"] for e in elements], velocityOf=[e["id"] for e in elements], label="punchWork")


# --- running ------------------------------------------------------------------------------------

class Progress:
    """A progress line every ``interval`` s of wall clock: phase, value against target, steps/s, ETA."""

    def __init__(self, interval, quiet):
        self.interval, self.quiet = interval, quiet
        self.t_last = time.perf_counter()
        self.iter_last = None
        self.hist = {}

    def __call__(self, phase, text, value=None, target=None):
        if self.quiet:
            return
        from yade import O
        now = time.perf_counter()
        if self.iter_last is None:
            self.iter_last, self.t_last = O.iter, now
            self.hist[phase] = (now, value)
            return
        if now - self.t_last < self.interval:
            return
        rate = (O.iter - self.iter_last) / (now - self.t_last)
        eta = ""
        t0, v0 = self.hist.get(phase, (None, None))
        if value is not None and target is not None and v0 is not None and value != v0 and now > t0:
            speed = (value - v0) / (now - t0)
            remaining = (target - value) / speed
            if remaining >= 0:
                eta = f", ETA {remaining:.0f} s"
        if phase not in self.hist:
            self.hist[phase] = (now, value)
        print(f"die_3d: {phase}: {text}, {rate:.0f} steps/s{eta}", flush=True)
        self.iter_last, self.t_last = O.iter, now


class Compaction:
    """State sampling and phases of one compaction run. Everything a resumed run needs besides
    the scene is in :data:`PICKLED` (:meth:`state` returns it; ``Compaction(p, h, state)`` restores it)."""

    #: the attributes a checkpoint keeps (the samples, the energy bookkeeping, where the run is)
    PICKLED = ("rows", "e0", "e_in", "e_removed", "phase", "stroke", "stroke_ends", "phase_index", "vars",
               "done_at_checkpoint", "wall_steps_s", "wall_total_s", "iter0", "resumes")

    def __init__(self, p, h, state=None):
        from yade import O
        self.p, self.h = p, h
        self.energy = recorders.EnergySeries()
        self.progress = Progress(p.progressInterval, p.quiet)
        interval = p.stateInterval or (0.1e-6 if p.mode == "impact" else 1e-6)
        self.chunk = max(1, int(round(interval / O.dt)))
        self.radii_list = h["radii"].tolist()  # once: StateArrays.contactStats takes a list
        self.checkpoint, self.snaps = None, None
        self.start_clocks(time.perf_counter())
        if state is not None:
            for k in self.PICKLED:
                setattr(self, k, state[k])
            self.energy.rows = state["energy_rows"]
            return
        self.rows = []
        # the energy before anything moves: the hammers' kinetic energy is booked as input (e_in)
        self.e0 = energy.total_on_step() - h["e_stroke"]
        self.e_in = h["e_stroke"]  # the first stroke's hammer energy; later strokes add theirs
        self.e_removed = 0.0
        self.phase, self.stroke = "start", 0
        self.stroke_ends = []
        # the run's phases (run()): the index of the one started last, and what phases keep between
        # their start and their end (limits, targets, results)
        self.phase_index, self.vars, self.done_at_checkpoint = -1, {}, None
        # wall clock of the steps and of the whole run in earlier segments (resumed runs), the first step
        self.wall_steps_s, self.wall_total_s, self.iter0 = 0.0, 0.0, O.iter
        self.resumes = []

    def state(self):
        """The picklable state of the run (with the time spent so far in this segment)."""
        s = {k: getattr(self, k) for k in self.PICKLED}
        now = time.perf_counter()
        s.update(wall_steps_s=self.wall_steps_s + now - self.t_steps, wall_total_s=self.wall_total_s + now - self.t_total,
                 energy_rows=self.energy.rows)
        return s

    def start_clocks(self, t_total):
        """This segment's clocks: the whole run's from ``t_total``, the steps' from now."""
        self.t_total, self.t_steps = t_total, time.perf_counter()

    def wall_clock(self):
        """(wall clock of the steps, of the whole run) [s], over every segment of a resumed run."""
        now = time.perf_counter()
        return self.wall_steps_s + now - self.t_steps, self.wall_total_s + now - self.t_total

    def save_checkpoint(self):
        handles = {k: v for k, v in self.h.items() if k not in ("series", "work")}
        vtk = self.snaps.state() if self.snaps else None
        self.checkpoint.save(dict(compaction=self.state(), handles=handles, vtk=vtk),
                             attachments=self.snaps.files if self.snaps else ())

    def gap(self):
        from yade import O
        h = self.h
        zu = O.bodies[h["upper"]["flat"]].state.pos[2] - h["half"][2]
        zl = O.bodies[h["lower"]["flat"]].state.pos[2] + h["half"][2]
        return zu, zl

    def density(self):
        zu, zl = self.gap()
        return self.h["solid_volume"] / (self.h["area"] * (zu - zl))

    def forces(self):
        """(upper punch force pressing the compact, lower punch force, axial die-wall force) [N]:
        positive when they push the compact downwards / upwards / upwards (die: the force the wall
        exerts on the particles, i.e. minus the facets' z force)."""
        from yade import O
        h = self.h
        f_up = O.forces.f(h["upper"]["flat"])[2]      # particles push the upper punch up: > 0
        f_low = -O.forces.f(h["lower"]["flat"])[2]    # particles push the lower punch down: > 0
        f_die = -sum(O.forces.f(i)[2] for i in h["facets"])  # friction holding the compact up: > 0
        return f_up, f_low, f_die

    def sample(self):
        from yade import O
        from yade.wrapper import StateArrays
        h, p = self.h, self.p
        zu, zl = self.gap()
        ids = h["ids"]
        pos = np.frombuffer(StateArrays.positions(ids), dtype=np.float64).reshape(-1, 3)
        # largest overlap / radius (of the smaller sphere of a pair, or of the sphere against a wall)
        # and the particle contacts, in C++: a Python loop over 12 000 dense contacts took ~60 ms a
        # sample, 4-11 % of a dense impact run sampled every 83 steps (tests/test_state_arrays.py checks
        # it against that loop)
        max_ov, n_pp = StateArrays.contactStats(ids, self.radii_list)
        # axial slices between the punch faces: solid fraction and mean stress (compression > 0)
        edges = np.linspace(zl, zu, p.nSlices + 1)
        vs = packing3d.slice_solid_volumes(pos[:, 2], h["radii"], edges)
        vol_slice = h["area"] * (zu - zl) / p.nSlices
        # the mean stress of each particle (YADE's bodyStressTensors: Love-Weber), times its volume; the
        # traces in C++ (reading 3000 Python matrices took 7-10 ms a dense sample)
        trace = np.frombuffer(StateArrays.stressTraces(ids), dtype=np.float64)
        vol = 4.0 / 3.0 * math.pi * h["radii"] ** 3
        p_i = -trace / 3.0 * vol
        k = np.clip(((pos[:, 2] - zl) / (zu - zl) * p.nSlices).astype(int), 0, p.nSlices - 1)
        slice_stress = np.bincount(k, weights=p_i, minlength=p.nSlices) / vol_slice
        f_up, f_low, f_die = self.forces()
        bal = energy.total_of(self.energy.sample()) - (self.e0 + self.e_in + h["work"].work - self.e_removed)
        self.rows.append(dict(t=O.time, iter=O.iter, phase=self.phase, stroke=self.stroke, z_upper=zu, z_lower=zl,
                              density=h["solid_volume"] / (h["area"] * (zu - zl)), upper_force=f_up, lower_force=f_low,
                              die_force=f_die, max_overlap=max_ov, coordination=2.0 * n_pp / len(ids),
                              slice_density=(vs / vol_slice).astype(np.float32), slice_stress=slice_stress.astype(np.float32),
                              energy_error=bal, e_in=self.e_in, work=h["work"].work))

    def advance(self, phase, done, max_time, describe):
        """Run in chunks (sampling after each) until done() or max_time [s]; returns True if done."""
        from yade import O
        self.phase = phase
        t_limit = min(max_time, self.p.maxTime)
        # a resumed run takes done() as it was when the checkpoint was written: the conditions read
        # O.forces, which O.load does not restore (they are zero until the next step)
        finished = done() if self.done_at_checkpoint is None else self.done_at_checkpoint
        self.done_at_checkpoint = None
        while not finished:
            if O.time >= t_limit:
                return False
            runner.run_steps(self.chunk)
            self.sample()
            text, value, target = describe()
            self.progress(phase, text, value, target)
            finished = done()
            if self.checkpoint is not None and self.checkpoint.due():
                self.done_at_checkpoint = finished
                self.save_checkpoint()
                self.done_at_checkpoint = None
        return True

    # --- element handling
    def hold(self, element):
        """Stop a dynamic element (the machine holds it): book its kinetic energy as removed."""
        from yade import O
        b = O.bodies[element["id"]]
        self.e_removed += 0.5 * b.state.mass * b.state.vel.squaredNorm()
        b.state.vel = (0, 0, 0)
        b.dynamic = False

    def release(self, element):
        from yade import O
        b = O.bodies[element["id"]]
        b.dynamic = True
        b.state.blockedDOFs = "xyXYZ"


def _elements_released(c, stroke_input):
    """End of a stroke: hammers and assists move away from the compact (or stand still) with no
    contact among the loading elements, and each free punch moves away from the compact, or the
    compact and the punches are at rest: their kinetic energy is below ``restEnergyFraction`` of the
    stroke's input ``stroke_input`` [J]. (Without gravity and without a press holding it, a punch
    over a loose compact can drift on it for a long time at a few % of the impact speed, pushing a
    few particles: that is the end of the impact, not a part of it.)"""
    from yade import O
    h = c.h
    upper_side = h["stack"] + ([h["hammer"]] if h["hammer"] else [])
    for e in upper_side:
        if O.bodies[e["id"]].state.vel[2] < 0:
            return False
    if h["lower_hammer"] and O.bodies[h["lower_hammer"]["id"]].state.vel[2] > 0:
        return False
    curved = [e["curved"] for e in [h["upper"], h["lower"]] + h["stack"] if e["curved"] is not None]
    if any(O.forces.f(m).norm() > 0 for m in curved):
        return False
    up, low = O.bodies[h["upper"]["id"]], O.bodies[h["lower"]["id"]]
    if not ((up.dynamic and up.state.vel[2] < 0) or (low.dynamic and low.state.vel[2] > 0)):
        return True
    from yade.wrapper import StateArrays
    # the particles' sum in C++: a Python loop over 3000 bodies took ~20 ms at every sample
    kinetic = StateArrays.translationalKinetic([b.id for b in (up, low) if b.dynamic])
    kinetic += StateArrays.translationalKinetic(h["ids"])
    return kinetic < c.p.restEnergyFraction * stroke_input


def _restack(c):
    """Before a new stroke: assists and hammer back at rest on the (held) upper punch's curved face,
    the hammer at the impact velocity; the lower hammer likewise under the lower punch. The kinetic
    energy they had is booked as removed, the new hammer energy as input."""
    from yade import O
    h, p = c.h, c.p

    def place(e, face, direction, vel):
        b = O.bodies[e["id"]]
        c.e_removed += 0.5 * b.state.mass * b.state.vel.squaredNorm()
        flat = O.bodies[e["flat"]]
        dz = face - (flat.state.pos[2] + direction * h["half"][2])
        b.state.pos = b.state.pos + type(b.state.pos)(0, 0, dz)
        b.state.vel = (0, 0, vel)
        if b.isClump:
            for mid in b.shape.members:
                m = O.bodies[mid]
                m.state.pos = m.state.pos + type(m.state.pos)(0, 0, dz)

    face = _pole(h["upper"], +1)
    for e in h["stack"]:
        place(e, face, -1, 0.0)
        face = _pole(e, +1)
    place(h["hammer"], face, -1, -p.impactVelocity)
    c.e_in += 0.5 * h["hammer_mass"] * p.impactVelocity ** 2
    if h["lower_hammer"]:
        face = _pole(h["lower"], -1) - p.impactVelocity * p.lowerDelay
        place(h["lower_hammer"], face, +1, +p.impactVelocity)
        c.e_in += 0.5 * h["hammer_mass"] * p.lowerEnergyFraction * p.impactVelocity ** 2


def _pole(e, side):
    """z of the curved face's pole of element ``e`` (side +1: the top of an upper element, -1: the
    bottom of a lower one)."""
    from yade import O
    s = O.bodies[e["curved"]]
    return s.state.pos[2] + side * s.shape.radius


class _Phase:
    """One phase of a run: ``start(c)`` (the actions that begin it; skipped when a run resumes inside
    it), run until ``done(c)`` or simulated time ``limit(c)``, then ``finish(c, reached)``."""

    def __init__(self, name, done, limit, describe, start=None, finish=None):
        self.name, self.done, self.limit, self.describe = name, done, limit, describe
        self.start, self.finish = start or (lambda c: None), finish or (lambda c, ok: None)


def _phases(p, c):
    """The phases of a run of ``p`` (their order is fixed by ``p``, so that a resumed run finds its
    place by index); what a phase keeps from its start to its end is in ``c.vars`` (checkpointed)."""
    from yade import O
    h, R = c.h, p.radius
    snapshot = lambda label: c.snaps.snapshot(label) if c.snaps else None  # noqa: E731
    phases = []
    if p.mode == "quasistatic":
        if p.targetPressure > 0:
            done = lambda c: c.forces()[0] / h["area"] >= p.targetPressure  # noqa: E731
        else:
            done = lambda c: c.density() >= p.targetDensity  # noqa: E731

        def loaded(c, ok):
            c.vars["reached"] = ok
            snapshot("loaded")
        phases.append(_Phase("loading", done, lambda c: p.maxTime,
                             lambda c: (f"relative density {c.density():.4f} / {p.targetDensity}", c.density(), p.targetDensity),
                             finish=loaded))
    else:
        for k in range(p.strokes):
            def strike(c, k=k):
                c.stroke = k + 1
                if k > 0:
                    c.release(h["upper"])
                    if p.doubleActing:
                        c.release(h["lower"])
                    _restack(c)
                c.vars["t_end"] = O.time + p.strokeMaxTime

            def struck(c, ok):
                c.vars["reached"] = c.vars.get("reached", True) and ok
                c.hold(h["upper"])
                if p.doubleActing:
                    c.hold(h["lower"])

            def rest(c):
                c.vars["t_rest"] = O.time + p.restTime

            def rested(c, ok, k=k):
                c.stroke_ends.append(dict(stroke=k + 1, relative_density=c.density(), t_s=O.time,
                                          cumulative_energy_J_per_g=c.e_in / (h["powder_mass"] * 1e3)))
                if k + 1 == p.strokes:
                    snapshot("struck")
            phases.append(_Phase(f"stroke {k + 1} of {p.strokes}", lambda c: _elements_released(c, h["e_stroke"]),
                                 lambda c: c.vars["t_end"],
                                 lambda c: (f"t {O.time * 1e6:.1f} µs, relative density {c.density():.4f}", None, None),
                                 start=strike, finish=struck))
            phases.append(_Phase(f"rest after stroke {k + 1}", lambda c: O.time >= c.vars["t_rest"],
                                 lambda c: c.vars["t_rest"] + O.dt,
                                 lambda c: (f"t {O.time * 1e6:.1f} µs", O.time, c.vars["t_rest"]), start=rest, finish=rested))
    if p.unload:
        def unload(c):
            ub = O.bodies[h["upper"]["id"]]
            ub.dynamic = False
            ub.state.vel = (0, 0, +p.punchSpeed)

        def unloaded(c, ok):
            zu, zl = c.gap()
            c.vars["H_unloaded"] = zu - zl
            O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
        phases.append(_Phase("unloading", lambda c: c.forces()[0] <= 0.0, lambda c: p.maxTime,
                             lambda c: (f"upper punch force {c.forces()[0]:.3e} N", None, None), start=unload, finish=unloaded))
    if p.eject:
        def eject(c):
            # the upper punch out of the way (its contacts are open after unloading)
            b = O.bodies[h["upper"]["id"]]
            dz = 20 * R
            b.state.pos = b.state.pos + type(b.state.pos)(0, 0, dz)
            if b.isClump:
                for mid in b.shape.members:
                    O.bodies[mid].state.pos = O.bodies[mid].state.pos + type(b.state.pos)(0, 0, dz)
            lb = O.bodies[h["lower"]["id"]]
            lb.dynamic = False
            lb.state.vel = (0, 0, p.ejectSpeed)
            c.vars["z_start"] = c.gap()[1]
            c.vars["eject_target"] = c.vars["z_start"] + p.ejectDistance * R

        def ejected(c, ok):
            O.bodies[h["lower"]["id"]].state.vel = (0, 0, 0)
        phases.append(_Phase("ejection", lambda c: c.gap()[1] >= c.vars["eject_target"], lambda c: p.maxTime,
                             lambda c: (f"lower punch {(c.gap()[1] - c.vars['z_start']) / R:.2f} / {p.ejectDistance} R",
                                        c.gap()[1], c.vars["eject_target"]), start=eject, finish=ejected))
    return phases


#: parameters that do not change a run's results (a checkpoint of a run differing only in them is resumed)
NOT_RESULTS = ("quiet", "progressInterval", "checkpointInterval", "resume")


def checkpoint(p, root=None):
    """The run's :class:`yade_ext.checkpoint.Checkpoint` (in ``root``/die_3d/.checkpoints/, root
    the output directory by default), None when ``checkpointInterval`` is 0."""
    from .. import checkpoint as ckpt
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
    _check(p)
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
    c.snaps = VTKSnapshots(vtk_dir, h, vtk_state) if (vtk_dir is not None and p.vtkSnapshots) else None
    if c.snaps and resumed is None:
        c.snaps.snapshot("fill")
    c.start_clocks(t_wall0)
    for i, phase in enumerate(_phases(p, c)):
        if i < c.phase_index:
            continue  # finished before the checkpoint
        if i > c.phase_index:  # (a run resumed inside phase i has started it already)
            c.phase_index = i
            phase.start(c)
        ok = c.advance(phase.name, lambda: phase.done(c), phase.limit(c), lambda: phase.describe(c))
        phase.finish(c, ok)
    compaction = [r["z_upper"] - r["z_lower"] for r in c.rows if r["phase"] not in ("unloading", "ejection")]
    ej = [r["lower_force"] for r in c.rows if r["phase"] == "ejection"]
    if c.snaps:
        c.snaps.snapshot("end")
    wall, wall_total = c.wall_clock()
    return (h, *_analyse(p, h, c, dict(reached=c.vars.get("reached", True), H_min=min(compaction),
                                       H_unloaded=c.vars.get("H_unloaded"), eject_force=float(max(ej)) if ej else None,
                                       wall=wall, wall_total=wall_total, steps=O.iter - c.iter0, snaps=c.snaps)))


def _at_density(D, values, key):
    d = float(key)
    if len(D) < 2 or D.max() < d or D.min() > d:
        return None
    return float(np.interp(d, D, values))


def _analyse(p, h, c, info):
    from yade import O
    from yade.wrapper import StateArrays
    rows = c.rows
    t = np.array([r["t"] for r in rows])
    D = np.array([r["density"] for r in rows])
    F_up = np.array([r["upper_force"] for r in rows])
    F_low = np.array([r["lower_force"] for r in rows])
    F_die = np.array([r["die_force"] for r in rows])
    ov = np.array([r["max_overlap"] for r in rows])
    Z = np.array([r["coordination"] for r in rows])
    phase = np.array([r["phase"] for r in rows])
    A = h["area"]
    P = F_up / A
    loading = np.array([ph == "loading" or ph.startswith("stroke") for ph in phase])
    # the loading curve: samples where the density reaches a new maximum while loading
    run_max = -np.inf
    sel = []
    for i in range(len(D)):
        if loading[i] and D[i] > run_max:
            sel.append(i)
            run_max = D[i]
    sel = np.array(sel, dtype=int)
    Ds = D[sel] if len(sel) else np.array([])
    gap = np.array([r["z_upper"] - r["z_lower"] for r in rows])
    inertia = None
    if p.mode == "quasistatic" and len(sel):
        rho = materials.ALUMINIUM["density"]
        with np.errstate(divide="ignore", invalid="ignore"):
            I = (p.punchSpeed / gap[sel]) * 2 * p.radius * np.sqrt(rho / np.maximum(P[sel], 1e-30))
        inertia = {k: _at_density(Ds, I, k) for k in DENSITY_KEYS}
    at = lambda vals: {k: (_at_density(Ds, vals[sel], k) if len(sel) else None) for k in DENSITY_KEYS}  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(F_up > 0, F_low / np.where(F_up > 0, F_up, 1), 0.0)
    # the final compact: the last sample before an ejection (the upper punch is moved away for it, so
    # the gap between the punch faces no longer bounds the compact)
    i_final = max(i for i, r in enumerate(rows) if r["phase"] != "ejection")
    final = rows[i_final]
    slices = np.array([r["slice_density"] for r in rows])
    stress = np.array([r["slice_stress"] for r in rows])
    final_slices = slices[i_final]
    e_scale = max(c.e0 + c.e_in + max(abs(r["work"]) for r in rows), 1e-300)
    err = np.array([abs(r["energy_error"]) for r in rows]) / e_scale
    # the last sample of every rest phase (compact at rest under held punches)
    rest_ends = [i for i in range(len(rows)) if rows[i]["phase"].startswith("rest")
                 and (i + 1 == len(rows) or rows[i + 1]["phase"] != rows[i]["phase"])]
    # radial rings at the end, up to the largest profile radius; each ring's area is the die's
    # cross-section within it (in a gear die the outer ring holds the teeth and the steel between them)
    pos = np.frombuffer(StateArrays.positions(h["ids"]), dtype=np.float64).reshape(-1, 3)
    r_out = float(np.hypot(h["profile"][:, 0], h["profile"][:, 1]).max())
    ring_edges, ring_vol = packing3d.ring_solid_fractions(pos[:, :2], h["radii"], r_out, p.nRings, h["profile"])
    ring_density = ring_vol / (final["z_upper"] - final["z_lower"])  # radial positions do not change in an ejection
    springback = None
    if info["H_unloaded"] is not None:
        springback = (info["H_unloaded"] - info["H_min"]) / info["H_min"]
    strokes = c.stroke_ends
    fr = h["fill"]
    summary = dict(
        mode=p.mode, die=("stl:" + str(p.dieStl)) if p.dieStl else p.die, die_stl=fr["stl_path"], die_area_m2=A,
        n_particles=len(h["ids"]), powder_mass_kg=h["powder_mass"], solid_volume_m3=h["solid_volume"],
        fill_relative_density=h["solid_volume"] / (A * h["fill_top"]), fill_height_m=h["fill_top"], fill_steps=fr["steps"],
        fill_wall_clock_s=fr["wall_clock_s"], fill_cached=fr["cached"], fill_key=fr["key"],
        final_relative_density=float(final["density"]), max_relative_density=float(D.max()),
        target_reached=info["reached"],
        pressure_at_density_Pa=at(P), bottom_top_force_ratio_at_density=at(ratio),
        max_overlap_over_radius_at_density=at(ov), coordination_at_density=at(Z), inertia_number_at_density=inertia,
        max_upper_punch_pressure_Pa=float(P.max()), max_lower_punch_pressure_Pa=float((F_low / A).max()),
        springback=springback, ejection_force_N=info["eject_force"],
        stroke_relative_densities=[s["relative_density"] for s in strokes],
        cumulative_energy_J_per_g=[s["cumulative_energy_J_per_g"] for s in strokes],
        axial_density_std_over_mean=float(np.std(final_slices) / np.mean(final_slices)),
        final_slice_relative_density=final_slices.tolist(), final_ring_relative_density=ring_density.tolist(),
        ring_edges_m=ring_edges.tolist(),
        energy_balance_rel_error=float(err.max()), energy_balance_end_rel_error=float(err[-1]),
        energy_balance_at_rest_rel_error=(float(max(err[i] for i in rest_ends)) if rest_ends else None), energies_final_J=energy.energies(), punch_work_J=h["work"].work,
        energy_input_J=c.e_in, energy_removed_J=c.e_removed,
        hammer_mass_kg=h["hammer_mass"], steps=info["steps"], dt_s=O.dt, wall_clock_s=info["wall"],
        wall_clock_total_s=info["wall_total"], steps_per_second=info["steps"] / info["wall"] if info["wall"] > 0 else None,
        us_per_particle_step=(info["wall"] / max(info["steps"], 1) / len(h["ids"]) * 1e6), threads=O.numThreads,
        simulated_time_s=O.time, vtk_files=info["snaps"].files if info["snaps"] else [], resumes=c.resumes,
        parameters={k: getattr(p, k) for k in DEFAULTS},
    )
    # the recorder's punch, hammer and die-wall force histories (sampleInterval)
    s = h["series"].arrays()
    n_fac = len(h["facets"])
    rec = dict(rec_t=s["t"], rec_upper_force=s["fz"][:, 0], rec_lower_force=-s["fz"][:, 1], rec_upper_z=s["z"][:, 2],
               rec_upper_v=s["vz"][:, 2], rec_lower_z=s["z"][:, 3], rec_lower_v=s["vz"][:, 3],
               rec_die_force=-s["fz"][:, -n_fac:].sum(axis=1))
    col = 4
    if h["hammer"]:
        rec.update(rec_hammer_z=s["z"][:, col], rec_hammer_v=s["vz"][:, col])
        col += 1
    if h["lower_hammer"]:
        rec.update(rec_lower_hammer_z=s["z"][:, col], rec_lower_hammer_v=s["vz"][:, col])
    series = dict(t=t, density=D, upper_force=F_up, lower_force=F_low, die_force=F_die, pressure=P, max_overlap=ov,
                  coordination=Z, phase=phase.astype(str), stroke=np.array([r["stroke"] for r in rows]),
                  z_upper=np.array([r["z_upper"] for r in rows]), z_lower=np.array([r["z_lower"] for r in rows]),
                  slice_density=slices, slice_stress=stress, energy_error=err, loading_samples=sel, **rec)
    return series, c.energy.arrays(), summary


class VTKSnapshots:
    """ParaView files (YADE's yade.export.VTKExporter) of the particles (radius, velocity) and of the
    die facets, at the ends of the phases; the punch faces' heights are in each file's comment.
    ``state`` (of :meth:`state`) continues the numbering of a checkpointed run."""

    def __init__(self, directory, h, state=None):
        from yade.export import VTKExporter
        directory.mkdir(parents=True, exist_ok=True)
        self.h, self.directory = h, directory
        self.exporter = VTKExporter(str(directory / "die3d"))
        self.files = []
        if state is not None:
            self.exporter.spheresSnapCount, self.exporter.facetsSnapCount = state["counts"]
            self.files = [str(directory / name) for name in state["files"]]

    def state(self):
        return dict(counts=(self.exporter.spheresSnapCount, self.exporter.facetsSnapCount),
                    files=[os.path.basename(f) for f in self.files])

    def snapshot(self, label):
        from yade import O
        h = self.h
        zu = O.bodies[h["upper"]["flat"]].state.pos[2] - h["half"][2]
        zl = O.bodies[h["lower"]["flat"]].state.pos[2] + h["half"][2]
        comment = f"yade_ext die_3d {label} t={O.time:.6e} s upper_face_z={zu:.6e} m lower_face_z={zl:.6e} m"
        self.exporter.exportSpheres(ids=h["ids"], what=dict(velocity="b.state.vel"), comment=comment)
        self.files.append(self.exporter.baseName + "-spheres-%08d.vtk" % (self.exporter.spheresSnapCount - 1))
        self.exporter.exportFacets(ids=h["facets"], comment=comment)
        self.files.append(self.exporter.baseName + "-facets-%08d.vtk" % (self.exporter.facetsSnapCount - 1))
