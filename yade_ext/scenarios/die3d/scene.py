"""The compaction scene: particles from a settled fill, the die, the punches, hammers and relaxation
assists, the recorders and the engines."""
import math

import numpy as np

from ... import builders, engines, materials, recorders, runner, timestep
from . import clumpfill, level_punches
from .fill import _add_particles, _particle_materials, fill
from .geometry import FIRST_ELEMENT_BIT, LOWER_MASK, UPPER_MASK, add_die
from .parameters import check
from .tooling import core_geometry
from .wall_friction import apply_mu, setup_wall_friction


def build(p, fill_result=None, progress=None):
    """Build the compaction scene in O from a settled fill; returns a dict of handles."""
    from yade import O
    check(p)
    fr = fill_result if fill_result is not None else fill(p, progress)
    R = p.radius
    centres, radii, kinds, top = fr["centres"], fr["radii"], fr["kinds"], fr["top"]
    profile, area = fr["profile"], fr["area"]
    core = core_geometry(p)  # the core rod (tooling module): the compact's cross-section is the die's minus the core's
    if core is not None:
        area = area - core[1]
    O.reset()
    mats = _particle_materials(p)
    wall = materials.loading_steel(label="die", friction=p.wallFriction > 0, mu=p.wallFriction)
    for m in list(mats.values()) + [wall]:
        O.materials.append(m)
    clump_of = fr.get("clump_of")
    weights = None
    if clump_of is None:
        ids = bodies = _add_particles(centres, radii, kinds, mats)
        solid_volume = float(np.sum(4.0 / 3.0 * math.pi * radii ** 3))
    else:  # clumps: the solid volume is the union of each clump's members (yade_ext.clumps)
        bodies, ids, volumes = _add_particles(centres, radii, kinds, mats, clump_of)
        solid_volume = float(volumes.sum())
        weights = clumpfill.volume_weights(radii, clump_of, volumes)
    powder_mass = float(sum(O.bodies[i].state.mass for i in bodies))
    die_top = top + max(4 * R, (p.ejectDistance + 2) * R if p.eject else 0.0)
    facets = add_die(profile, -2 * R, die_top, wall, fr["stl_triangles"], p.dieMesh)
    core_facets = [] if core is None else add_die(core[0], -2 * R, die_top, wall)
    ext = float(np.abs(profile).max()) + 2 * R
    half = (ext, ext, R)
    # a multi-level part: the raised regions' lower punches (levels); the base punch below is the Box
    regions = level_punches.regions(p, profile, None if core is None else core[0])
    if regions is not None:
        level_punches.add(p, regions, ext, wall)
    level_facets = level_punches.punch_ids(regions)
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
    record += level_facets + core_facets + facets  # the die's facets last (output._recorded)
    series = recorders.ParticleSeries(record, p.sampleInterval)
    work = punch_work([upper, lower], level_facets + core_facets)
    wall_law = setup_wall_friction(p, wall, powder_mass / (area * top))
    from yade.wrapper import StabilityCheck
    # the time step against the contacts that exist, every 100 steps (the start-of-run check below
    # assumes overlaps of 0.2 R; dense compaction reaches 0.6 R)
    stability = StabilityCheck(coordination=12, timestepFactor=p.timestepFactor if not p.dt > 0 else 0.0, label="stabilityCheck")
    O.engines = engines.standard_engines(extra=[series.engine, work], stability_check=stability, contact_loop=p.contactLoop)
    # eq. (3.3), checked against the stability limit (clump particles: the clump's mass, the members' radii)
    dt = timestep.scene_time_step(p, coordination=12, clump_ids=None if clump_of is None else bodies)
    O.trackEnergy = True
    # One step of zero length: the fill's contacts are made and the energy they hold (the elastic
    # overlaps the fill leaves, up to 1e-4 of a small impact's input) is in the tracker before the
    # balance's initial energy is taken (sampling.Compaction); nothing moves, the time stays 0.
    O.dt = 0.0
    runner.run_steps(1)
    O.dt = dt
    if wall_law is not None:  # the fill's contacts with the walls take the law's mu at once
        apply_mu(wall_law["mu"], facets + core_facets + level_facets + [upper["flat"], lower["flat"]])
    e_hammers = 0.0
    if hammer:
        e_hammers += 0.5 * M * p.impactVelocity ** 2
    if lower_hammer:
        e_hammers += 0.5 * M * p.lowerEnergyFraction * p.impactVelocity ** 2
    # ids, radii: the spheres (the clumps' members); bodies: the particles that move (spheres or
    # clumps); volume_weights: a member's share of its clump's union volume (None for spheres)
    return dict(ids=ids, bodies=bodies, volume_weights=weights, radii=np.asarray(radii), kinds=kinds, facets=facets, upper=upper, lower=lower, hammer=hammer,
                lower_hammer=lower_hammer, stack=stack, series=series, record=record, work=work, profile=profile, area=area,
                solid_volume=solid_volume, powder_mass=powder_mass, fill=fr, fill_top=top, hammer_mass=M, die_top=die_top,
                half=half, e_stroke=e_hammers, core_facets=core_facets, core_profile=None if core is None else core[0],
                wall_friction=wall_law, levels=regions, level_facets=level_facets)


def punch_work(elements, facets=()):
    """The C++ KinematicWork engine summing, every step, the work -F . v dt done by the punches
    while they are moved kinematically (non-dynamic with a velocity): F the contact force on each of
    a punch's faces (the flat one on the compact and, for a clump, the curved one a hammer may still
    touch), v the punch's velocity; and of kinematic ``facets`` (a core rod moving with a punch:
    zero while it is fixed)."""
    from yade.wrapper import KinematicWork
    faces = [(f, e["id"]) for e in elements for f in (e["flat"], e["curved"]) if f is not None]
    faces += [(f, f) for f in facets]
    return KinematicWork(ids=[f for f, _ in faces], velocityOf=[i for _, i in faces], label="punchWork")
