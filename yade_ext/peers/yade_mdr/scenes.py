"""The two LAMMPS mdr scenes built in YADE with our law (docs/peers/lammps_mdr.md, "What the YADE scene
needs"): the same packings (``benchmarks/lammps_mdr/spheres*.data``), the same rigid walls, the same
prescribed motions, the examples' E, nu, Y, densities, friction and adhesion.

Choices (each said in the docs):

- Particles: :class:`ElastoPlasticAdhesiveMat` with E, nu, sigma_y = Y, the density of the data file,
  mu = mu_s, c^2 = 1.43 (the thesis's), ``frictionModel='spring'`` (Mindlin 8 G* a, capped by Coulomb;
  LAMMPS: linear_history k_t = 2/7 E R_ref), ``highDensity`` and ``psiB`` as asked.
- Work of adhesion: w = 2 Delta gamma (``W_PER_DELTA_GAMMA``). MDR computes each side of a pair
  contact as a sphere against a rigid flat with Delta gamma (its tensile springs'
  l_max = sqrt(2 pi a Delta gamma / E_eff) is the MDR form of JKR with work of adhesion Delta gamma on
  that interface) and takes the pair force as the mean of the two sides, so the pair's pull-off is a
  sphere-flat JKR pull-off 3/2 pi Delta gamma R, which for two equal spheres (R0 = R/2) is JKR's
  3/2 pi w R0 with w = 2 Delta gamma: the pair is two adhesive interfaces in series, each Delta gamma.
- Walls rigid: an ElastoPlasticAdhesiveMat with ``WALL_STIFFNESS_FACTOR`` x the particles' E (same nu,
  so E* = E/(1-nu^2) to 1e-4, MDR's particle on a rigid flat; a wall of the particles' own material
  would halve E*), a yield stress that is never reached (the pair takes the particle's), no adhesion
  (the examples' walls have Delta gamma = 0), the case's wall friction.
- Collision masks keep walls and facets apart (YADE has no wall-wall or wall-facet contact).
- tableting200: the die's side is ``dieSegments`` facets whose faces are tangent to the 4 mm cylinder
  (the polygon circumscribes it, :func:`yade_ext.dies.wall_triangles`), from z = 0 to 20 mm; its
  lower end cap is a wall fixed at z = 0, coincident with the lower punch's starting plane, as in
  LAMMPS (``doubleBottom``; False leaves the punch alone).
"""
import math
from pathlib import Path

import numpy as np

from .. import lammps_mdr as lm

ROOT = Path(__file__).resolve().parents[3]
DATA = {"triaxial12": ROOT / "benchmarks" / "lammps_mdr" / "spheres12.data",
        "tableting200": ROOT / "benchmarks" / "lammps_mdr" / "spheres200.data"}
CASES = {"triaxial12": lm.TRIAXIAL12, "tableting200": lm.TABLETING200}
#: w = W_PER_DELTA_GAMMA x MDR's Delta gamma (module doc).
W_PER_DELTA_GAMMA = 2.0
#: The walls' E relative to the particles' (rigid walls: E* within 1e-4 of E/(1-nu^2)).
WALL_STIFFNESS_FACTOR = 1e4
#: A wall's yield stress (Pa): never reached (the pair's sigma_y is the smaller, the particle's).
WALL_YIELD_STRESS = 1e15
#: The six triaxial walls: name, axis, inward direction (+1: the wall on the negative side).
TRIAXIAL_WALLS = (("xlo", 0, +1), ("xhi", 0, -1), ("ylo", 1, +1), ("yhi", 1, -1), ("zlo", 2, +1), ("zhi", 2, -1))
#: groupMask bits: particles meet everything; walls and facets only particles.
PARTICLE_MASK = 0xFFFF


def particle_material(case, high_density="bulk", psi_b=0.5, w_per_delta_gamma=W_PER_DELTA_GAMMA, label="particles"):
    """The particles' material of ``case`` ('triaxial12' | 'tableting200')."""
    from yade.wrapper import ElastoPlasticAdhesiveMat
    c = CASES[case]
    return ElastoPlasticAdhesiveMat(density=c["density"], young=c["E"], poisson=c["nu"], yieldStress=c["Y"],
                                    workOfAdhesion=w_per_delta_gamma * c["gamma"], frictionAngle=math.atan(c["mu_s"]),
                                    c2=1.43, frictionModel="spring", highDensity=high_density, psiB=psi_b, label=label)


def wall_material(case, label="walls"):
    """Rigid walls of ``case``: see the module doc."""
    from yade.wrapper import ElastoPlasticAdhesiveMat
    c = CASES[case]
    return ElastoPlasticAdhesiveMat(density=c["density"], young=WALL_STIFFNESS_FACTOR * c["E"], poisson=c["nu"],
                                    yieldStress=WALL_YIELD_STRESS, workOfAdhesion=0.0,
                                    frictionAngle=math.atan(c.get("mu_s_wall", c["mu_s"])), c2=1.43,
                                    frictionModel="spring", label=label)


def read_packing(case):
    """The case's packing (:func:`yade_ext.peers.lammps_mdr.read_data`), radii added."""
    d = lm.read_data(DATA[case])
    d["radius"] = d["diameter"] / 2
    return d


def _add_particles(packing, mat):
    from yade import O, utils
    ids = []
    for x, r in zip(packing["x"], packing["radius"]):
        b = utils.sphere(tuple(float(v) for v in x), float(r), material=mat)
        b.groupMask = PARTICLE_MASK
        ids.append(O.bodies.append(b))
    return ids


def _add_wall(position, axis, mat, mask):
    from yade import O, utils
    b = utils.wall(position, axis=axis, material=mat)
    b.groupMask = mask
    return O.bodies.append(b)


def build_triaxial12(high_density="bulk", psi_b=0.5, w_per_delta_gamma=W_PER_DELTA_GAMMA):
    """The 12 spheres and the six walls at +-1.5 m (not yet moving). Returns the scene's handles:
    ids (particles, LAMMPS id k = ids[k-1]), walls (name -> (body id, axis, inward sign)), radii,
    solid_volume."""
    from yade import O
    pk = read_packing("triaxial12")
    mat, wmat = particle_material("triaxial12", high_density, psi_b, w_per_delta_gamma), wall_material("triaxial12")
    O.materials.append(mat)
    O.materials.append(wmat)
    ids = _add_particles(pk, mat)
    half = lm.TRIAXIAL12["box_half_width"]
    walls = {}
    for k, (name, axis, sign) in enumerate(TRIAXIAL_WALLS):
        pos = [0.0, 0.0, 0.0]
        pos[axis] = -sign * half
        walls[name] = (_add_wall(tuple(pos), axis, wmat, 1 << k), axis, sign)
    return dict(case="triaxial12", ids=ids, walls=walls, radii=pk["radius"],
                solid_volume=float(np.sum(4 / 3 * math.pi * pk["radius"] ** 3)))


def triaxial_wall_velocity():
    """Inward speed of each triaxial wall [m/s]: 1e-5 m per 1e-6 s step."""
    return lm.TRIAXIAL12["wall_rate"] / lm.TRIAXIAL12["dt"]


def set_triaxial_motion(handles, stroke):
    """Every wall moving inward at 10 m/s (``stroke`` is not a speed: the run stops at it)."""
    from yade import O
    v = triaxial_wall_velocity()
    for bid, axis, sign in handles["walls"].values():
        vel = [0.0, 0.0, 0.0]
        vel[axis] = sign * v
        O.bodies[bid].state.vel = tuple(vel)


def die_profile(segments):
    """Polygon (``segments`` vertices) whose faces are tangent to the die's 4 mm circle."""
    from ... import dies
    R = lm.TABLETING200["die_radius"]
    return dies.regular_polygon(R / math.cos(math.pi / segments), segments)


def build_tableting200(high_density="bulk", psi_b=0.5, w_per_delta_gamma=W_PER_DELTA_GAMMA, die_segments=64,
                       double_bottom=True):
    """The 200 spheres, the die (facets), its lower cap (a wall at z = 0, if ``double_bottom``), the
    lower punch (wall at z = 0, normal +z) and the upper punch (wall at z = 10 mm). Returns handles:
    ids, upper, lower, cap (body ids; cap None without it), facets (ids), facet_normals (inward,
    unit, k x 3), radii, solid_volume, die_area (pi (4 mm)^2, LAMMPS's), polygon_area."""
    from yade import O, utils
    from ... import dies
    c = lm.TABLETING200
    pk = read_packing("tableting200")
    mat, wmat = particle_material("tableting200", high_density, psi_b, w_per_delta_gamma), wall_material("tableting200")
    O.materials.append(mat)
    O.materials.append(wmat)
    ids = _add_particles(pk, mat)
    profile = die_profile(die_segments)
    tris = dies.wall_triangles(profile, 0.0, 2 * c["die_height"])
    facets, normals = [], []
    for t in tris:
        b = utils.facet([tuple(v) for v in t], material=wmat)
        b.groupMask = 8
        facets.append(O.bodies.append(b))
        m = 0.5 * (t[0, :2] + t[2, :2])       # the face's top edge midpoint: inward normal -m/|m|
        normals.append([-m[0] / np.hypot(*m), -m[1] / np.hypot(*m), 0.0])
    upper = _add_wall((0, 0, c["die_height"]), 2, wmat, 1)
    lower = _add_wall((0, 0, 0), 2, wmat, 2)
    cap = _add_wall((0, 0, 0), 2, wmat, 4) if double_bottom else None
    return dict(case="tableting200", ids=ids, upper=upper, lower=lower, cap=cap, facets=facets,
                facet_normals=np.array(normals), radii=pk["radius"],
                solid_volume=float(np.sum(4 / 3 * math.pi * pk["radius"] ** 3)),
                die_area=math.pi * c["die_radius"] ** 2, polygon_area=dies.polygon_area(profile))


#: tableting200 stage boundaries [s]: settling, compression and release, ejection, free float.
def tableting_stages():
    c = lm.TABLETING200
    n = [c["settling_steps"], c["compression_steps"], c["ejection_steps"], c["free_float_steps"]]
    return tuple(float(x) for x in np.cumsum(n) * c["dt"])


def tableting_punches(t, stroke=None):
    """(phase, z_lower, z_upper) [m] at time ``t`` of the example's motion (in.tableting200):
    settle; upper punch 10 mm - stroke sin(pi t'/0.056 s); lower punch 10 mm sin(pi t'/0.112 s), upper
    10 mm + 0.9 of it; both held. ``stroke`` (m) defaults to the example's 7 mm."""
    c = lm.TABLETING200
    H = c["die_height"]
    s = c["stroke"] if stroke is None else stroke
    t1, t2, t3, _ = tableting_stages()
    if t < t1:
        return 0, 0.0, H
    if t < t2:
        return 1, 0.0, H - s * math.sin(math.pi * (t - t1) / (t2 - t1))
    if t < t3:
        low = H * math.sin(0.5 * math.pi * (t - t2) / (t3 - t2))
        return 2, low, H + 0.9 * low
    return 3, H, H + 0.9 * H


def set_punch_velocities(handles, t_next, dt_span, stroke=None):
    """Velocities of the punches such that they are at the prescribed positions at ``t_next``
    after ``dt_span`` seconds of constant velocity (the path between is a chord of the sine)."""
    from yade import O
    _, zl, zu = tableting_punches(t_next, stroke)
    for bid, z in ((handles["upper"], zu), (handles["lower"], zl)):
        b = O.bodies[bid]
        b.state.vel = (0.0, 0.0, (z - b.state.pos[2]) / dt_span)
