"""The piston-die scene in O (:func:`build`): the particles in a chain against the die wall, the loading
elements upstream (and RA2 downstream), each interacting only across its own interface, the recorder
and the engines."""
import numpy as np

from ... import builders, engines, materials, recorders, timestep
from .parameters import CASES, REAR, check

#: the bit that SphereContactLoop's scenes add to the masks of the non-particle bodies meeting the particles
OWN_LOOP_BIT = 1 << 20


def build(p):
    """Build the scene in O; returns handles (ids of elements, members, particles; initial data)."""
    from yade import O, utils
    check(p)
    O.reset()
    R, n = p.radius, int(p.nParticles)
    al = materials.aluminium(adhesion=p.adhesion, friction=False)
    steel = materials.loading_steel(label="loading_elements")
    O.materials.append([al, steel])
    PARTICLE_BIT = 1
    # particles: particle 1 touches x = 0
    ids = builders.add_chain([R] * n, [al] * n)
    for i in ids:
        O.bodies[i].groupMask = PARTICLE_BIT
    x0 = np.array([O.bodies[i].state.pos[0] for i in ids])
    m_p = O.bodies[ids[0]].state.mass
    M_h = p.hammerMassRatio * m_p
    masses = {"hammer": M_h, "piston": p.pistonMassFraction * M_h, "RA1": p.assistMassFraction * M_h, "RA2": p.assistMassFraction * M_h}
    radii = {"piston": p.contactRadiusRatio * R, "RA1": p.assistContactRadiusRatio * R, "RA2": p.assistContactRadiusRatio * R}
    upstream = CASES[p.case]
    elements, members = {}, {}
    # build upstream elements from the particles outwards; interface bits 2, 4, 8...
    next_bit = 2
    x_face = -p.elementGap
    mask_towards_particles = PARTICLE_BIT
    struck_force_member = {}  # element -> member that is struck by the upstream element
    for name in reversed(upstream):
        if name == "hammer":
            L = R
            b = utils.box((x_face - L, 0, 0), (L, L, L), material=steel)
            b.groupMask = mask_towards_particles
            hid = O.bodies.append(b)
            hb = O.bodies[hid]
            hb.state.mass, hb.state.inertia = M_h, (1, 1, 1)
            hb.state.blockedDOFs, hb.state.vel, hb.dynamic = builders.ONLY_X, (p.hammerVelocity, 0, 0), True
            elements[name], members[name] = hid, (hid, None)
            break
        bit = next_bit
        next_bit *= 2
        e = builders.add_faced_element(x_face, +1, masses[name], steel, (R, R, R), curved_radius=radii[name],
                                       mask_flat=mask_towards_particles, mask_curved=bit)
        elements[name], members[name], pole = e["id"], (e["flat"], e["curved"]), e["back"]
        struck_force_member[name] = e["curved"]
        mask_towards_particles = bit
        gap = p.hammerGap if upstream[upstream.index(name) - 1] == "hammer" else p.elementGap
        x_face = pole - gap
    # rear end
    x_end = x0[-1] + R
    if REAR[p.case]:
        bit = next_bit
        next_bit *= 2
        e = builders.add_faced_element(x_end + p.rearGap, -1, masses["RA2"], steel, (R, R, R), curved_radius=radii["RA2"],
                                       mask_flat=PARTICLE_BIT, mask_curved=bit)
        elements["RA2"], members["RA2"], pole = e["id"], (e["flat"], e["curved"]), e["back"]
        die = O.bodies.append(utils.wall((pole + p.rearGap, 0, 0), axis=0, material=steel))
        O.bodies[die].groupMask = bit
    else:
        die = O.bodies.append(utils.wall((x_end + p.rearGap, 0, 0), axis=0, material=steel))
        O.bodies[die].groupMask = PARTICLE_BIT
    order = list(upstream) + (["RA2"] if REAR[p.case] else [])
    front = upstream[-1]
    record = ids + [elements[e] for e in order] + [struck_force_member[e] for e in order if e in struck_force_member] + [die]
    series = recorders.ParticleSeries(record, p.sampleInterval, every_step=getattr(p, "sampleEveryStep", False))
    if p.contactLoop != "generic":
        # SphereContactLoop takes the pairs of mask-1 spheres: the bodies that meet particles with mask 1
        # (the flat faces, the die wall, the clumps holding them) get a bit of their own besides, which no
        # other body has (the interface bits are 2, 4, 8...), so that they meet exactly what they met before
        particles = set(ids)
        engines.mark_non_particles([b.id for b in O.bodies if b.groupMask == PARTICLE_BIT and b.id not in particles],
                                   mask=PARTICLE_BIT | OWN_LOOP_BIT)
    O.engines = engines.standard_engines(extra=[series.engine], contact_loop=p.contactLoop)
    O.dt = timestep.scene_time_step(p, coordination=2)
    O.trackEnergy = True
    return dict(case=p.case, ids=ids, x0=x0, elements=elements, members=members, order=order, front=front, die=die, series=series,
                rear_id=members["RA2"][0] if REAR[p.case] else die,
                record=record, struck=struck_force_member, masses={e: masses[e] for e in order}, particle_mass=m_p,
                e0=0.5 * M_h * p.hammerVelocity ** 2)
