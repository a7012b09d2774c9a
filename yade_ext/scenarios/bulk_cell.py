"""A periodic cell of a sphere lattice pressed to high density: the check of the high-density model.

A lattice (simple cubic or FCC, ``cells`` unit cells per side) of equal frictionless aluminium spheres
fills a periodic cell, which shrinks at a constant strain rate until the relative density
(particle volume / cell volume) reaches ``targetDensity``: ``loading='isotropic'`` (all three axes) or
``'die'`` (a closed die: only z). With ``highDensity='bulk'`` the particles have the bulk response
(cpp/BulkResponse.hpp); with ``'none'`` the thesis's pairwise law alone. Sampled: the mean stress and
the axial stress from the contact forces (pairwise + bulk), the particles' apparent volume, the volume
the pairwise overlaps count twice, the confined particles and their strain.

Every particle of a lattice is alike, so that the cell is the model's answer for one particle with
Z = 6 or 12 contacts, without the randomness of a packing (docs/model/high-density.rst).
"""
import math

import numpy as np

from .. import params

#: Packing fraction of each lattice at touch, and the number of spheres of its unit cell.
LATTICES = {"sc": (math.pi / 6, 1), "fcc": (math.pi / (3 * math.sqrt(2)), 4)}
R = 50e-6
#: The sampled quantities kept in the summary (for the comparison figure of the rows).
CURVE_KEYS = ("relative_density", "mean_stress_Pa", "axial_stress_Pa", "apparent_volume", "counted_twice", "mean_strain")

DEFAULTS = params.Defaults(
    lattice="fcc",          # 'sc' or 'fcc'
    cells=3,                # unit cells per side (YADE keeps one interaction per pair: fcc needs 3, sc 4)
    loading="isotropic",    # 'isotropic' or 'die' (uniaxial, lateral strain 0)
    highDensity="bulk",     # 'none' or 'bulk' (ElastoPlasticAdhesiveMat.highDensity)
    psiB=0.5,               # psi_b
    targetDensity=0.97,     # relative density at the end
    steps=20000,            # steps of the compression
    samples=80,             # samples along it
    timestepFactor=0.2,     # f_t of eq. (3.3)
)


def _min_cells(v, p):
    need = 4 if p.lattice == "sc" else 3
    if not (isinstance(v, int) and v >= need):
        raise ValueError(f"{p.lattice} needs cells >= {need} (a sphere and its periodic image must not share a pair of ids, "
                         "and the collider needs the cell wider than twice a particle's bound)")


def _target(v, p):
    start = LATTICES[p.lattice][0]
    if not (isinstance(v, (int, float)) and start < v < 1):
        raise ValueError(f"must be above the lattice's packing fraction at touch ({start:.4f}) and below 1 (the cell would hold "
                         "more solid than its volume)")


DEFAULTS.ranges = dict(
    lattice=params.OneOf("sc", "fcc"),
    cells=params.Validated(_min_cells, "an integer >= 4 (sc) or >= 3 (fcc)"),
    loading=params.OneOf("isotropic", "die"),
    highDensity=params.OneOf("none", "bulk"),
    psiB=params.interval(0, 1, low_open=True, high_open=True),
    targetDensity=params.Validated(_target, "a relative density between the lattice's at touch and 1"),
    steps=params.at_least(100),
    samples=params.interval(2, "steps", integer=True),
    timestepFactor=params.interval(0, 1, low_open=True),
)


def lattice_sites(lattice, cells, spacing):
    """Centres of the lattice's spheres in a cube of ``cells`` unit cells of edge ``spacing``."""
    basis = [(0, 0, 0)] if lattice == "sc" else [(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]
    out = [((i + b[0] + 0.25) * spacing, (j + b[1] + 0.25) * spacing, (k + b[2] + 0.25) * spacing)
           for i in range(cells) for j in range(cells) for k in range(cells) for b in basis]
    return np.array(out)


def touching_spacing(lattice, radius):
    """Edge of the unit cell at which neighbours touch."""
    return 2 * radius if lattice == "sc" else 2 * math.sqrt(2) * radius


def lens_volume_fraction(radius, overlaps, volume):
    """Volume the pairwise overlaps of equal spheres count twice, over the particles' volume: each
    overlap h is a lens of two caps of height c = h/2, 2 pi c^2 (3 r - c) / 3."""
    c = np.asarray(overlaps, float) / 2
    return float(np.sum(2 * math.pi * c * c * (3 * radius - c) / 3) / volume)


def stresses(forces, branches, normals, cell_volume):
    """(mean stress, axial stress zz) [Pa], compression positive: sigma = sum F l n (x) n / V over the
    contacts (Love-Weber; F the repulsive normal force, l the centre distance)."""
    f = np.asarray(forces, float) * np.asarray(branches, float)
    n = np.asarray(normals, float)
    s = np.einsum("c,ci,cj->ij", f, n, n) / cell_volume
    return float(np.trace(s) / 3), float(s[2, 2])


def build(p):
    """The cell and its particles; returns (bulk engine or None, solid volume, initial cell edge)."""
    from yade import Matrix3, O, utils
    from yade_ext import engines, materials, timestep
    params.check_ranges(p, DEFAULTS.ranges)
    O.reset()
    mat = materials.aluminium(adhesion=False, friction=False)
    mat.highDensity = p.highDensity
    mat.psiB = p.psiB
    O.materials.append(mat)
    O.periodic = True
    a = touching_spacing(p.lattice, R) * 0.999  # a first touch, so that every contact exists at step 1
    O.cell.hSize = Matrix3(p.cells * a, 0, 0, 0, p.cells * a, 0, 0, 0, p.cells * a)
    for x in lattice_sites(p.lattice, p.cells, a):
        O.bodies.append(utils.sphere(tuple(x), R, material=mat))
    O.engines = engines.standard_engines()
    O.dt = p.timestepFactor * timestep.critical_time_step()
    solid = len(O.bodies) * 4 * math.pi * R ** 3 / 3
    bulk = next(e for e in O.engines if e.label == engines.BULK_LABEL)
    return bulk, solid


def sample(bulk, solid, p):
    from yade import O
    F, l, n, h = [], [], [], []
    for i in O.interactions:
        if not i.isReal:
            continue
        nrm = np.array(i.geom.normal)
        F.append(abs(float(np.dot(i.phys.normalForce, nrm))) + i.phys.bulkForce)
        l.append(2 * R - i.geom.penetrationDepth)
        n.append(nrm)
        h.append(i.geom.penetrationDepth)
    p_mean, s_zz = stresses(F, l, n, O.cell.volume)
    row = dict(time=O.time, relative_density=solid / O.cell.volume, mean_stress_Pa=p_mean, axial_stress_Pa=s_zz,
               largest_overlap_R=max(h) / R, counted_twice=lens_volume_fraction(R, h, solid))
    if p.highDensity == "bulk":
        row.update(apparent_volume=float(np.sum(bulk.geometricVolume) / solid), confined=bulk.nActivated, capped=bulk.nCapped,
                   mean_strain=float(np.mean(bulk.volumetricStrain)), largest_growth=bulk.largestGrowth,
                   psi=float(np.mean(bulk.psi())), bulk_pressure_Pa=float(np.mean(bulk.pressure)))
    return row


def run(p):
    """Press the cell; returns (rows, summary)."""
    from yade import Matrix3, O
    from yade_ext import runner
    bulk, solid = build(p)
    d0 = solid / O.cell.volume
    # a constant strain rate that ends at the target density: YADE's cell integrates
    # h(n+1) = (1 - rate dt) h(n) with the previous step's velocity gradient (zero at the first step), so
    # each shrinking edge ends at (1 - rate dt)^(steps - 1) of its length
    edge_ratio = (d0 / p.targetDensity) ** (1 / 3 if p.loading == "isotropic" else 1)
    rate = (1 - edge_ratio ** (1 / (p.steps - 1))) / O.dt
    if p.loading == "isotropic":
        O.cell.velGrad = Matrix3(-rate, 0, 0, 0, -rate, 0, 0, 0, -rate)
    else:
        O.cell.velGrad = Matrix3(0, 0, 0, 0, 0, 0, 0, 0, -rate)
    rows = [sample(bulk, solid, p)] if O.iter else []
    per = max(1, p.steps // p.samples)
    done = 0
    while done < p.steps:
        k = min(per, p.steps - done)
        runner.run_steps(k)
        done += k
        rows.append(sample(bulk, solid, p))
    summary = dict(n_particles=len(O.bodies), lattice=p.lattice, loading=p.loading, highDensity=p.highDensity, psiB=p.psiB,
                   initial_density=d0, final_density=rows[-1]["relative_density"], steps=O.iter, dt=O.dt,
                   final_mean_stress_Pa=rows[-1]["mean_stress_Pa"], final_axial_stress_Pa=rows[-1]["axial_stress_Pa"],
                   largest_overlap_R=max(r["largest_overlap_R"] for r in rows), counted_twice=rows[-1]["counted_twice"])
    summary["curve"] = {k: [r[k] for r in rows] for k in rows[0] if k in CURVE_KEYS}
    if p.highDensity == "bulk":
        conf = [r for r in rows if r["confined"]]
        summary.update(confined_at_density=conf[0]["relative_density"] if conf else None,
                       final_apparent_volume=rows[-1]["apparent_volume"], final_mean_strain=rows[-1]["mean_strain"],
                       largest_growth=max(r["largest_growth"] for r in rows), capped=rows[-1]["capped"])
    return rows, summary
