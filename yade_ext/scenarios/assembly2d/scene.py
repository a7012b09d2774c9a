"""The 2D assembly in O: the particles' centres, radii and materials of each case (:func:`layout`), and
the scene built from them with its container, hammer, recorder and engines (:func:`build`)."""
import numpy as np

from ... import builders, engines, materials, packing2d, recorders, timestep
from .parameters import check, width_radii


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
    if p.contactLoop != "generic":
        engines.mark_non_particles([hammer] + list(walls.values()))
    O.engines = engines.standard_engines(extra=[series.engine], contact_loop=p.contactLoop)
    O.dt = timestep.scene_time_step(p, coordination=6)
    O.trackEnergy = True
    return dict(ids=ids, hammer=hammer, walls=walls, x0=x, y0=y, radii=r, kind=kind, rows=rows, width=W, face0=face,
                hammer_half_thickness=R, powder_mass=powder_mass, mass=mass, series=series,
                packing_fraction=packing2d.area_fraction(r, W, face), e0=0.5 * mass * p.impactVelocity ** 2)
