"""The lower punches of a multi-level part in a running scene (:mod:`~yade_ext.scenarios.die3d.levels`
defines them): their bodies (in the fill and in the compaction), their motions, their forces, the
compact's volume over them and each level's density."""
import numpy as np

from ... import dies
from . import analysis, levels
from .geometry import DIE_MASK


def regions(p, die_profile, core_profile):
    """Each region of ``p``'s levels (None without levels): dict(r_in, r_out [m] (None at the
    axis / die wall), z0 [m], motion, area [m^2], base (True: on the base punch))."""
    lv = levels.parse(p)
    if lv is None:
        return None
    R = p.radius
    radii = [r * R for r in lv["radii"]]
    areas = levels.region_areas(die_profile, core_profile, radii)
    bounds = [None] + radii + [None]
    return [dict(r_in=bounds[k], r_out=bounds[k + 1], z0=z * R, motion=lv["motions"][k], area=float(areas[k]),
                 base=(z == 0)) for k, z in enumerate(lv["heights"])]


def _wall_facet(vertices, material):
    from yade import utils
    b = utils.facet([tuple(v) for v in vertices], material=material)
    b.groupMask = DIE_MASK  # as the die's: the particles meet them, the punches pass through them
    return b


def _face(r_in, r_out, z, material):
    """A punch face: a FlatAnnulus (cpp/FlatAnnulus.hpp) between r_in (0: a disc) and r_out at height z."""
    from yade import utils
    from yade.wrapper import Body, FlatAnnulus
    b = Body()
    b.shape = FlatAnnulus(innerRadius=r_in, outerRadius=r_out, wire=True)
    utils._commonBodySetup(b, 0.0, utils.Vector3(0, 0, 0), material=material, pos=utils.Vector3(0, 0, z), fixed=True)
    b.groupMask = DIE_MASK
    return b


def add(p, regs, die_extent, material):
    """The punch of every raised region (not on the base): its face (a FlatAnnulus over the region,
    reaching ``die_extent`` from the axis for the outermost, beyond the die wall) and its step walls,
    down from the face by its fill height + the most it rises while loading + 2 R (their lower end
    stays under the base punch's face). Returns the regions with ``face`` (its body id), ``walls``
    and ``ids`` (every body of the punch) added to the raised ones."""
    from yade import O
    R = p.radius
    for reg in regs:
        if reg["base"]:
            continue
        z = reg["z0"]
        r_out = die_extent if reg["r_out"] is None else reg["r_out"]
        face = O.bodies.append(_face(reg["r_in"] or 0.0, r_out, z, material))
        walls = []
        kind, value = reg["motion"]
        depth = z + (max(0.0, value * R - z) if kind == "to" else 0.0) + 2 * R
        for r in (reg["r_in"], reg["r_out"]):
            if r is not None:
                for t in dies.wall_triangles(dies.regular_polygon(r, levels.LEVEL_SEGMENTS), z - depth, z):
                    walls.append(O.bodies.append(_wall_facet(t, material)))
        reg.update(face=face, walls=walls, ids=[face] + walls)
    return regs


def punch_ids(regs):
    """Every body of the raised punches."""
    return [i for reg in regs or () if not reg["base"] for i in reg["ids"]]


def face_z(reg, z_base):
    """The height of a region's lower face [m]: its punch's, or the base punch's ``z_base``."""
    from yade import O
    return z_base if reg["base"] else float(O.bodies[reg["face"]].state.pos[2])


def compact_volume(regs, z_upper, z_base):
    """The volume between the upper punch face and each region's lower face [m^3]."""
    return sum(reg["area"] * (z_upper - face_z(reg, z_base)) for reg in regs)


def set_velocity(reg, vz):
    from yade import O
    for i in reg["ids"]:
        O.bodies[i].state.vel = (0, 0, vz)


def start_loading(p, regs, gap0):
    """Each raised punch's loading speed (module doc of levels: 'rule', 'speed=V', 'to=Z')."""
    for reg in regs or ():
        if reg["base"]:
            continue
        kind, value = reg["motion"]
        v = dict(fixed=0.0, rule=levels.rule_speed(p.punchSpeed, reg["z0"], gap0), speed=value or 0.0,
                 to=np.sign((value or 0.0) * p.radius - reg["z0"]) * p.punchSpeed)[kind]
        set_velocity(reg, v)


def during_loading(p, regs, z_base, dt_chunk):
    """Stops a 'to=Z' punch at Z and a 'speed=V' punch at the base's face: the coming chunk would
    pass it (its speed is cut so that it arrives at the chunk's end)."""
    from yade import O
    for reg in regs or ():
        if reg["base"] or reg["motion"][0] not in ("to", "speed"):
            continue
        v = O.bodies[reg["face"]].state.vel[2]
        if v == 0:
            continue
        z = face_z(reg, z_base)
        goal = reg["motion"][1] * p.radius if reg["motion"][0] == "to" else z_base
        if (goal - z) * v <= 0:
            set_velocity(reg, 0.0)
        elif abs(v) * dt_chunk > abs(goal - z):
            set_velocity(reg, (goal - z) / dt_chunk)


def hold(regs):
    for reg in regs or ():
        if not reg["base"]:
            set_velocity(reg, 0.0)


def follow(regs, vz):
    """In the ejection the raised punches move with the base punch."""
    for reg in regs or ():
        if not reg["base"]:
            set_velocity(reg, vz)


def forces(regs):
    """The axial force of each raised punch on the compact [N] (> 0 pressing it up)."""
    from yade import O
    return [-sum(O.forces.f(i)[2] for i in reg["ids"]) for reg in regs if not reg["base"]]


def level_densities(regs, pos, radii, z_upper, z_base):
    """Relative density of each region's column (its solid volume over its area x height)."""
    bounds = [reg["r_out"] for reg in regs[:-1]]
    solid = analysis.solid_volumes_between_radii(pos[:, :2], radii, bounds)
    return [float(s / (reg["area"] * (z_upper - face_z(reg, z_base)))) for s, reg in zip(solid, regs)]


def contact_pairs():
    """(id1, id2, force on id1 (n x 3)) of the particle contacts, from either contact loop."""
    from yade import O
    from ... import engines
    loop = next((e for e in O.engines if e.label == engines.CONTACT_LOOP_LABEL), None)
    if loop is not None and not loop.dead:  # (dead: an automatic loop that left the scene to the generic path)
        c = loop.contacts()
        f = -(np.array(c["normalForce"]).reshape(-1, 3) + np.array(c["shearForce"]).reshape(-1, 3))
        return np.array(c["id1"], dtype=int), np.array(c["id2"], dtype=int), f
    i1, i2, f = [], [], []
    for I in O.interactions:
        if I.isReal and type(O.bodies[I.id1].shape).__name__ == "Sphere" and type(O.bodies[I.id2].shape).__name__ == "Sphere":
            i1.append(I.id1)
            i2.append(I.id2)
            f.append(-(I.phys.normalForce + I.phys.shearForce))
    return np.array(i1, dtype=int), np.array(i2, dtype=int), np.array(f, dtype=float).reshape(-1, 3)


def step_shear(regs, pos_of, z_upper, z_base):
    """At each boundary between two regions: (axial force [N] the outer powder exerts on the inner
    across it, > 0 up; its mean shear stress [Pa] over the boundary's cylinder where both columns
    hold powder). ``pos_of``: body id -> position (array indexed by id)."""
    i1, i2, f = contact_pairs()
    out = []
    for inner, outer in zip(regs, regs[1:]):
        if len(i1) == 0:
            out.append((0.0, 0.0))
            continue
        F = levels.exchange_force(pos_of[i1], pos_of[i2], f, inner["r_out"])
        height = z_upper - max(face_z(inner, z_base), face_z(outer, z_base))
        out.append((F, F / (2 * np.pi * inner["r_out"] * height) if height > 0 else None))
    return out


def state_of_levels(c):
    """What the summary reports of the levels at this moment (``c``: sampling.Compaction): the upper
    punch's face and each region's face height [m], density, punch force [N] (the base punch's for the base regions
    together), and at each boundary the step's exchanged axial force [N] and mean shear stress [Pa]."""
    from yade import O
    from yade.wrapper import StateArrays
    h = c.h
    regs = h["levels"]
    zu, zl = c.gap()
    pos = np.frombuffer(StateArrays.positions(h["ids"]), dtype=np.float64).reshape(-1, 3)
    pos_of = np.zeros((len(O.bodies), 3))
    pos_of[h["ids"]] = pos
    shear = step_shear(regs, pos_of, zu, zl)
    return dict(upper_face_z_m=zu, face_z_m=[face_z(r, zl) for r in regs], relative_density=level_densities(regs, pos, h["radii"], zu, zl),
                raised_punch_force_N=forces(regs), base_punch_force_N=c.forces()[1],
                step_force_N=[s[0] for s in shear], step_shear_stress_Pa=[s[1] for s in shear])
