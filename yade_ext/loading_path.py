"""Drive two bodies through a prescribed overlap history (tests, and plots of the law).

Body 1 (a sphere, or a flat wall/box/facet whose face is the plane x = 0) sits at the origin; body
2 is a sphere on the +x side whose position is set every step so that the overlap is exactly the
prescribed one (optionally with a tangential displacement along y). Both bodies are non-dynamic:
the law is evaluated on the imposed kinematics alone, like MercuryDPM's contact-law test helpers.
The real engine list (collider, dispatchers, our Ip2/Law2) is used, so interaction creation,
deletion at separation and resumption of the history are exercised too.
"""
import math

import numpy as np

PARTNERS = ("sphere", "wall", "box", "facet")

RECORDED = ("h", "hGeom", "shearInc", "R0", "Fn", "FnNoAdhesion", "Fad", "a", "branch", "h0", "yielded", "hres", "Ft", "ks",
            "elastic", "plastic", "adhesion", "friction", "exists", "Fx1", "Fx2", "Fy1", "Fy2", "Tz1", "Tz2", "y2")


def drive_pair(overlaps, partner="sphere", mat1=None, mat2=None, radius1=50e-6, radius2=50e-6, tangential=None, dt=1e-9,
               track_energy=True, hertzian=False):
    """Impose the overlaps ``overlaps`` [m] (one per step) between body 1 and sphere 2.

    partner: 'sphere' (body 1 a sphere of radius1), 'wall', 'box' or 'facet' (body 1 flat).
    mat1, mat2: materials (default aluminium without adhesion/friction for both).
    tangential: optional per-step tangential displacement of sphere 2 along y [m].
    hertzian: the ``hertzian`` flag of YADE's Wall/Box/Facet Ig2 functors (radius they report for the
    flat body); the law must give R0 = R of the sphere either way.
    Returns a dict of numpy arrays, one value per step (see RECORDED); 'exists' tells whether the
    interaction existed (False once it was deleted at separation). Forces and torques (Fx1, Fy1,
    Tz1...) are those YADE applies to the bodies (O.forces), y2 the tangential position of sphere 2.
    """
    from yade import O
    from yade.wrapper import ElastoPlasticAdhesivePhys
    from yade import utils
    from . import engines, materials

    if partner not in PARTNERS:
        raise ValueError(f"partner={partner!r} must be one of {PARTNERS}")
    if not dt > 0:
        raise ValueError(f"dt={dt} must be > 0")
    overlaps = np.asarray(overlaps, dtype=float)
    if not np.all(np.isfinite(overlaps)):
        raise ValueError("overlaps must be finite")
    tang = np.zeros_like(overlaps) if tangential is None else np.asarray(tangential, dtype=float)
    if tang.shape != overlaps.shape:
        raise ValueError("tangential must have the same length as overlaps")
    O.reset()
    mat1 = mat1 if mat1 is not None else materials.aluminium(adhesion=False, friction=False)
    mat2 = mat2 if mat2 is not None else materials.aluminium(adhesion=False, friction=False)
    O.materials.append(mat1)
    if mat2 is not mat1:
        O.materials.append(mat2)
    if partner == "sphere":
        b1 = utils.sphere((0, 0, 0), radius1, material=mat1, fixed=True)
        contact_x = radius1
    elif partner == "wall":
        b1 = utils.wall((0, 0, 0), axis=0, sense=1, material=mat1)
        contact_x = 0.0
    elif partner == "box":
        L = 20 * radius2
        b1 = utils.box((-L, 0, 0), (L, L, L), material=mat1, fixed=True)
        contact_x = 0.0
    else:
        L = 20 * radius2
        b1 = utils.facet([(0, -L, -L), (0, L, -L), (0, 0, L)], material=mat1, fixed=True)
        contact_x = 0.0
    b2 = utils.sphere((contact_x + radius2 - overlaps[0], tang[0], 0), radius2, material=mat2, fixed=True)
    id1, id2 = O.bodies.append([b1, b2])
    # No integrator: positions are imposed. Without NewtonIntegrator the collider runs every step.
    O.engines = engines.standard_engines(integrator=False)
    loop = next(e for e in O.engines if type(e).__name__ == "InteractionLoop")
    for f in loop.geomDispatcher.functors:
        if hasattr(f, "hertzian"):
            f.hertzian = hertzian
    O.dt = dt
    O.trackEnergy = track_energy
    out = {k: np.zeros(len(overlaps)) for k in RECORDED}
    s2 = O.bodies[id2].state
    prev_y = tang[0]
    def position(h, y):
        if partner == "sphere":  # keep the centre distance R1 + R2 - h whatever the tangential offset
            d = radius1 + radius2 - h
            return (math.sqrt(d * d - y * y), y, 0)
        return (contact_x + radius2 - h, y, 0)

    for i, (h, y) in enumerate(zip(overlaps, tang)):
        s2.pos = position(h, y)
        # ScGeom takes the tangential increment from the relative velocity (times dt)
        s2.vel = (0, (y - prev_y) / dt, 0)
        prev_y = y
        O.step()
        out["h"][i] = h
        I = O.interactions[id1, id2] if O.interactions.has(id1, id2) else None
        phys = I.phys if (I is not None and I.isReal) else None
        f1, f2 = O.forces.f(id1, sync=True), O.forces.f(id2, sync=True)
        out["Fx1"][i], out["Fy1"][i] = f1[0], f1[1]
        out["Fx2"][i], out["Fy2"][i] = f2[0], f2[1]
        out["Tz1"][i], out["Tz2"][i] = O.forces.t(id1)[2], O.forces.t(id2)[2]
        out["y2"][i] = s2.pos[1]
        if isinstance(phys, ElastoPlasticAdhesivePhys):
            n = I.geom.normal
            out["exists"][i] = 1
            out["hGeom"][i] = I.geom.penetrationDepth
            out["shearInc"][i] = I.geom.shearInc.norm()
            out["R0"][i] = phys.R0
            out["Fn"][i] = phys.normalForce.dot(n)
            out["FnNoAdhesion"][i] = phys.normalForceNoAdhesion
            out["Fad"][i] = phys.adhesionForce
            out["a"][i] = phys.contactRadius
            out["branch"][i] = phys.branch
            out["h0"][i] = phys.maxOverlap
            out["yielded"][i] = phys.yielded
            out["hres"][i] = phys.residualOverlap
            out["Ft"][i] = phys.shearForce.norm()
            out["ks"][i] = phys.ks
            out["elastic"][i] = phys.elasticEnergy
            out["plastic"][i] = phys.plasticDissipation
            out["adhesion"][i] = phys.adhesionWork
            out["friction"][i] = phys.frictionDissipation
    out["ids"] = (id1, id2)
    return out


def load_unload_reload_path(h_max, h_reload_max, n=400, h_start=0.0, h_end_gap=None):
    """A standard path: load 0 -> h_max, unload to a gap below 0, reload to h_reload_max (> h_max
    reloads past h0), unload and separate. Returns the overlap array (n points per leg)."""
    gap = -0.2 * h_max if h_end_gap is None else h_end_gap
    legs = [np.linspace(h_start, h_max, n), np.linspace(h_max, gap, n), np.linspace(gap, h_reload_max, n),
            np.linspace(h_reload_max, gap, n)]
    return np.concatenate(legs)
