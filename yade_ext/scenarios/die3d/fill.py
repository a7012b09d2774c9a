"""The fill: a loose lattice collapsed under artificial gravity in the die, settled and cached
under a key of everything that decides it; stored fills can be seeded into the cache."""
import hashlib
import json
import math
import os
import time

import numpy as np

from ... import builders, codehash, dies, engines, materials, output, packing3d, runner, timestep
from . import clumpfill, level_punches, levels
from .geometry import LOWER_MASK, PARTICLE_MASK, add_die, die_geometry
from .parameters import DEFAULTS, check
from .tooling import check_tooling

#: The code that decides a settled fill besides its parameters (yade_ext.codehash, relative to the
#: repository): the fill and die geometry, the materials, packing, engines, integration and time
#: step, our C++ (the contact law, the engines), and YADE's version, build options and patches. A
#: change of any of them (not of a comment) gives another fill key. Until key version 3 only the
#: law's sources were hashed, with a manual version number: fills cached before the law's
#: tangential fix (issue 12) were served until the number was bumped; the table rows keep the fills
#: they ran on as reference_data.
FILL_CODE = ("yade_ext/scenarios/die3d/fill.py", "yade_ext/scenarios/die3d/geometry.py", "yade_ext/scenarios/die3d/tooling.py",
             "yade_ext/scenarios/die3d/levels.py", "yade_ext/scenarios/die3d/level_punches.py",
             "yade_ext/scenarios/die3d/clumpfill.py", "yade_ext/clumps.py", "yade_ext/materials.py",
             "yade_ext/packing3d.py", "yade_ext/dies.py", "yade_ext/engines.py", "yade_ext/runner.py", "yade_ext/builders.py",
             "yade_ext/timestep.py", "cpp/*.hpp", "cpp/*.cpp", "tools/yade-config.sh", "tools/yade-patches/*.patch")


#: The powder's preset and properties: the packing's kind 'aluminium' (yade_ext.packing3d) is the particles
#: of the powder, aluminium or iron (``powder``); 'steel' the steel fraction.
POWDER_PRESETS = {"aluminium": (materials.aluminium, materials.ALUMINIUM), "iron": (materials.iron, materials.IRON)}


def _particle_materials(p, elastic=False):
    """The particles' materials by kind; the compaction's (not the fill's elastic copies) carry the
    high-density option."""
    kw = dict(adhesion=p.adhesion and not elastic, friction=p.friction)
    extra = dict(yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS) if elastic else {}
    make = POWDER_PRESETS[p.powder][0]
    mats = {"aluminium": make(label=p.powder + ("_fill" if elastic else ""), **kw, **extra),
            "steel": materials.steel(label="steel" + ("_fill" if elastic else ""), **kw, **extra)}
    if not elastic:
        for m in mats.values():
            m.highDensity, m.psiB = p.highDensity, p.psiB
    return mats


def _time_step(radii, kinds, ft, powder="aluminium", volumes=None):
    """eq. (3.3) over the (radius, material) kinds present, with the REAL materials' yield stress: the
    fill runs with elastic copies of the materials (so timestep.critical_time_step of its scene would
    see their 1e12 Pa yield stress). ``volumes``: the clumps' volumes (their masses at the lightest
    material's density; the pairs are those of the members ``radii``), None for spheres."""
    import itertools
    props = {"aluminium": POWDER_PRESETS[powder][1], "steel": materials.STEEL}
    if volumes is None:
        masses = [builders.sphere_mass(r, props[k]["density"]) for r, k in zip(radii, kinds)]
    else:
        masses = [v * min(props[k]["density"] for k in set(kinds)) for v in volumes]
        radii, kinds = [max(radii)] * len(set(kinds)), sorted(set(kinds))  # the largest member sets the stiffest pair
    kset = sorted({(float(r), props[k]["yieldStress"]) for r, k in zip(radii, kinds)})
    pairs = [(min(s1, s2), r1 * r2 / (r1 + r2), materials.THESIS_C2)
             for (r1, s1), (r2, s2) in itertools.combinations_with_replacement(kset, 2)]
    return timestep.critical_time_step_from(masses, pairs, ft)



FILL_KEYS = ("die", "dieStl", "dieMesh", "dieRadius", "dieSegments", "gearTeeth", "gearRootRadius", "gearTipRadius", "nParticles",
             "radius", "smallFraction", "smallRadiusMin", "steelFraction", "powder", "particleShape", "clumpMembers",
             "clumpTemplates", "seed", "friction", "wallFriction", "fillGap",
             "fillGravity", "fillDamping", "fillTolerance", "fillQuenchChunks", "fillTimestepFactor", "fillMaxSteps",
             "coreRadius", "coreSegments", "coreStl", "levelRadii", "levelHeights")


def fill_key(p, root=None):
    """The cache key of the fill of ``p``: its fill parameters (FILL_KEYS), an STL die's content, and
    the code that settles it (FILL_CODE under ``root``, the repository by default)."""
    d = {k: getattr(p, k) for k in FILL_KEYS}
    if p.dieStl:
        from pathlib import Path
        if not Path(p.dieStl).is_file():
            raise ValueError(f"dieStl={p.dieStl!r}: no such file")
        d["dieStlHash"] = hashlib.sha256(Path(p.dieStl).read_bytes()).hexdigest()
    if p.coreStl:
        from pathlib import Path
        if not Path(p.coreStl).is_file():
            raise ValueError(f"coreStl={p.coreStl!r}: no such file")
        d["coreStlHash"] = hashlib.sha256(Path(p.coreStl).read_bytes()).hexdigest()
    if p.particleShape == "clump" and p.clumpTemplates:
        from pathlib import Path
        d["clumpTemplatesHash"] = hashlib.sha256(Path(p.clumpTemplates).read_bytes()).hexdigest()
    d["code"] = codehash.fingerprint(FILL_CODE, **({} if root is None else dict(root=root)))
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def _add_particles(centres, radii, kinds, mats, clump_of=None):
    """The particles as spheres of their materials (``mats[kind]``), in the particles' collision
    group: their ids; with ``clump_of`` (member -> particle) clumps of those spheres
    (clumpfill.add): (clump ids, member ids, union volume of each clump)."""
    from yade import O, utils
    if clump_of is not None:
        return clumpfill.add(centres, radii, kinds, clump_of, mats, PARTICLE_MASK)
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
        n = len(np.unique(z["clump_of"])) if "clump_of" in z.files else len(z["radii"])
    wanted = json.loads(json.dumps({k: getattr(p, k) for k in FILL_KEYS}))
    # a key the file does not record did not exist when it was settled: the fill had its default
    differ = sorted(k for k in FILL_KEYS if stored.get(k, DEFAULTS[k]) != wanted[k])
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
    """Settled fill: dict(centres, radii, kinds, top, steps, wall_clock_s, cached, unbalanced, profile, area,
    clump_of): the spheres, or the clumps' members with ``clump_of`` (member -> clump; None for spheres)."""
    check(p)
    key = fill_key(p)
    f = fill_cache_path(key)
    cache = f.parent
    profile, area, tris, stl = die_geometry(p)
    core = check_tooling(p, profile)  # the die's size and the core rod, before a fill (even a cached one) is used
    core_profile = None if core is None else core[0]
    levels.check_in_die(p, profile)
    regions = level_punches.regions(p, profile, core_profile)  # a multi-level part's lower punches (levels)
    if p.fillCache and f.is_file():
        with np.load(f) as z:
            return dict(centres=z["centres"], radii=z["radii"], kinds=[str(k) for k in z["kinds"]], top=float(z["top"]),
                        clump_of=z["clump_of"] if "clump_of" in z.files else None,
                        steps=int(z["steps"]), wall_clock_s=float(z["wall_clock_s"]), unbalanced=float(z["unbalanced"]),
                        cached=True, profile=profile, area=area, stl_triangles=tris, stl_path=stl, key=key, core_profile=core_profile)
    from yade import O, utils
    R = p.radius
    radii, kinds = packing3d.particle_sizes_and_kinds(p.nParticles, R, p.smallFraction, p.smallRadiusMin, p.steelFraction, p.seed)
    clump_of, masses = None, [builders.sphere_mass(r, 1.0) for r in radii]  # a clump has its sphere's volume
    if p.particleShape == "clump":
        if core is not None:
            raise ValueError("particleShape='clump' with a core rod (coreRadius/coreStl) is not supported yet")
        centres, radii, clump_of, kinds, top = clumpfill.place(p, radii, kinds, profile)
    else:
        # above the highest lower punch face: the powder falls into the lower levels
        z_floor = 0.0 if regions is None else max(reg["z0"] for reg in regions)
        centres, top = packing3d.loose_lattice(radii, profile, z_floor, p.fillGap, p.seed, holes=() if core is None else (core_profile,))
    O.reset()
    mats = _particle_materials(p, elastic=True)
    wall = materials.loading_steel(label="die_fill", friction=p.wallFriction > 0, mu=p.wallFriction)
    for m in list(mats.values()) + [wall]:
        O.materials.append(m)
    add_die(profile, -2 * R, top + 2 * R, wall, tris, p.dieMesh)
    if core is not None:
        add_die(core_profile, -2 * R, top + 2 * R, wall)  # the core rod: a wall like the die's
    ext = float(np.abs(profile).max()) + 2 * R
    floor = utils.box((0, 0, -R), (ext, ext, R), material=wall, fixed=True)
    floor.groupMask = LOWER_MASK
    O.bodies.append(floor)
    if regions is not None:
        level_punches.add(p, regions, ext, wall)
    ids = members = _add_particles(centres, radii, kinds, mats, clump_of)
    if clump_of is not None:
        ids, members, _ = ids
    O.engines = engines.standard_engines(gravity=(0, 0, -p.fillGravity), damping=p.fillDamping)
    O.dt = _time_step(radii, kinds, p.fillTimestepFactor, p.powder, None if clump_of is None else masses)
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
    centres = np.array([tuple(O.bodies[i].state.pos) for i in members])
    top = float((centres[:, 2] + radii).max())
    wall_clock = time.perf_counter() - t0
    steps = O.iter
    cache.mkdir(parents=True, exist_ok=True)
    tmp = cache / f".fill_{key}.tmp-{os.getpid()}.npz"  # parallel runs never share a temporary file
    np.savez(tmp, centres=centres, radii=radii, kinds=np.array(kinds), top=top, steps=steps, wall_clock_s=wall_clock,
             unbalanced=unb, collapse_steps=collapse_steps, max_speed_after_collapse=vmax, params=json.dumps({k: getattr(p, k) for k in FILL_KEYS}),
             **({} if clump_of is None else dict(clump_of=clump_of)))
    tmp.replace(f)
    return dict(centres=centres, radii=radii, kinds=kinds, top=top, steps=steps, wall_clock_s=wall_clock, unbalanced=unb, clump_of=clump_of,
                cached=False, profile=profile, area=area, stl_triangles=tris, stl_path=stl, key=key, core_profile=core_profile)


def fill_from_positions(centres, radii, kinds, profile, area=None, stl_triangles=None):
    """A fill result from given positions (tests, prepared packings): the top is the highest
    particle top, the lower punch face is z = 0."""
    centres, radii = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    return dict(centres=centres, radii=radii, kinds=list(kinds), top=float((centres[:, 2] + radii).max()), steps=0, clump_of=None,
                wall_clock_s=0.0, unbalanced=0.0, cached=False, profile=np.asarray(profile, dtype=float),
                area=dies.polygon_area(profile) if area is None else area, stl_triangles=stl_triangles, stl_path=None,
                key="given")

