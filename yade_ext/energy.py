"""Energy bookkeeping from YADE's energy tracker (O.trackEnergy must be True).

The contact law reports ``elasticStored`` (reset every step), ``plasticDissipation``,
``adhesionWork`` and ``frictionDissipation`` (cumulative). The kinetic term of every balance is
:func:`kinetic_on_step`: the dynamic bodies only, paired with the step's contact forces.
YADE's own ``kinetic`` (NewtonIntegrator) differs on two counts: it takes v(n-1/2), half a step
off the contact energies, and it counts every moving body, also a kinematic one whose motion is
imposed (the quasi-static punch, a 1 kg box at 1 m/s: 0.5 J that no contact ever received).
:func:`energies` and :func:`total` therefore use :func:`kinetic_on_step`; :func:`tracker_energies`
keeps YADE's raw values for comparison.
"""
from . import ENERGY_NAMES

ALL_NAMES = ("kinetic",) + ENERGY_NAMES


def tracker_energies(omega=None):
    """YADE's tracked energies as they stand [J] (missing ones are 0): ``kinetic`` is
    NewtonIntegrator's, v(n-1/2) of every moving body, kinematic ones included."""
    if omega is None:
        from yade import O as omega
    d = dict(omega.energy.items())
    return {n: float(d.get(n, 0.0)) for n in ALL_NAMES}


def energies(omega=None, aspherical=()):
    """The energies of the balance [J]: ``kinetic`` = :func:`kinetic_on_step` (dynamic bodies;
    ``aspherical``: see there), the contact law's stored and dissipated energies from the tracker
    (missing ones are 0)."""
    e = tracker_energies(omega)
    e["kinetic"] = float(kinetic_on_step(omega, aspherical))
    return e


def total(omega=None, aspherical=()):
    """Kinetic (:func:`kinetic_on_step`) + stored + dissipated energy [J]; equals the initial
    kinetic energy plus the work put in from outside (imposed motions), to O(dt^2)."""
    return total_of(energies(omega, aspherical))


def total_of(e):
    """The sum of the balance's terms (``ALL_NAMES``) of an :func:`energies` dict, e.g. a sampled
    row that holds other keys too, so that a sample needs no second pass over the bodies."""
    return sum(e[n] for n in ALL_NAMES)


def tracker_total(omega=None):
    """:func:`total` with YADE's own kinetic energy (the O(F v dt) mismatch, kinematic bodies)."""
    return sum(tracker_energies(omega).values())


def _free_mask(blocked, rotational):
    axes = "XYZ" if rotational else "xyz"
    return [0.0 if a in blocked else 1.0 for a in axes]


def kinetic_on_step(omega=None, aspherical=()):
    """Kinetic energy at the time of the last contact-force evaluation [J].

    YADE's tracker reports ``kinetic`` with the velocity v(n-1/2) of the leapfrog scheme, half a
    step away from the positions x(n) at which the contact energies are evaluated; in a stiff
    impact that mismatch is O(F v dt). The leapfrog pairing 1/2 m v(n-1/2).v(n+1/2), computed after
    the step from v(n+1/2) and the force F(n) (v(n-1/2) = v(n+1/2) - F dt/m on the free DOFs), is the
    kinetic energy that conserves with the contact energies at x(n) to O(dt^2).

    Computed in C++ (``StateArrays.kineticOnStep``: a Python loop over 3000 bodies took 30 ms);
    :func:`kinetic_on_step_python` is the same sum in Python, kept as its independent check.

    Both take the rotational term with the world components of the angular velocity and the
    principal moments, exact for isotropic inertia (spheres, loading elements that do not rotate)
    only; ``aspherical`` lists bodies (clump particles) whose rotational term is replaced by the
    frame-free one (:func:`aspherical_correction`)."""
    if omega is None:
        from yade.wrapper import StateArrays
        k = StateArrays.kineticOnStep()
    else:
        k = kinetic_on_step_python(omega)
    return k + aspherical_correction(aspherical, omega) if len(aspherical) else k


def aspherical_correction(ids, omega=None):
    """The exact rotational term minus :func:`kinetic_on_step_python`'s for the bodies ``ids``
    (freely rotating, e.g. clumps of overlapping spheres) [J]. For an aspherical body NewtonIntegrator
    advances the world angular momentum, L(n+1/2) = L(n-1/2) + T dt, and derives w(n+1/2) from it; the
    pairing 1/2 w(n+1/2).L(n-1/2) = 1/2 w.(L - T dt) is the rotational analogue of the translational
    1/2 m v(n+1/2).v(n-1/2), in any frame (1/2 w.L = 1/2 sum I_k w_k^2 in the principal frame)."""
    if omega is None:
        from yade import O as omega
    dt = omega.dt
    corr = 0.0
    for i in ids:
        s = omega.bodies[i].state
        w, t = s.angVel, omega.forces.t(i)
        L = s.angMom if omega.bodies[i].aspherical else type(w)(*(s.inertia[k] * w[k] for k in range(3)))
        corr += 0.5 * w.dot(L - t * dt)
        free = _free_mask(s.blockedDOFs, True)
        for k in range(3):
            if s.inertia[k] > 0:
                corr -= 0.5 * s.inertia[k] * w[k] * (w[k] - free[k] * t[k] * dt / s.inertia[k])
    return corr


def kinetic_on_step_python(omega=None):
    """:func:`kinetic_on_step` summed body by body in Python (the check of the C++ sum)."""
    if omega is None:
        from yade import O as omega
    dt = omega.dt
    total = 0.0
    for b in omega.bodies:
        if b is None or not b.dynamic or b.isClumpMember:
            continue
        s = b.state
        blocked = s.blockedDOFs
        # A clump's slot already holds its members' forces and torques after the step:
        # NewtonIntegrator adds them there before moving it (adding them again counted them twice).
        f, t = omega.forces.f(b.id), omega.forces.t(b.id)
        m, inertia = s.mass, s.inertia
        free, free_rot = _free_mask(blocked, False), _free_mask(blocked, True)
        for i in range(3):
            v = s.vel[i]
            total += 0.5 * m * v * (v - free[i] * f[i] * dt / m)
            w = s.angVel[i]
            if inertia[i] > 0:
                total += 0.5 * inertia[i] * w * (w - free_rot[i] * t[i] * dt / inertia[i])
    return total


def total_on_step(omega=None, aspherical=()):
    """:func:`total` (the name the scenarios' balances were written with)."""
    return total(omega, aspherical)
