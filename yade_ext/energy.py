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


def energies(omega=None):
    """The energies of the balance [J]: ``kinetic`` = :func:`kinetic_on_step` (dynamic bodies), the
    contact law's stored and dissipated energies from the tracker (missing ones are 0)."""
    e = tracker_energies(omega)
    e["kinetic"] = float(kinetic_on_step(omega))
    return e


def total(omega=None):
    """Kinetic (:func:`kinetic_on_step`) + stored + dissipated energy [J]; equals the initial
    kinetic energy plus the work put in from outside (imposed motions), to O(dt^2)."""
    return total_of(energies(omega))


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


def kinetic_on_step(omega=None):
    """Kinetic energy at the time of the last contact-force evaluation [J].

    YADE's tracker reports ``kinetic`` with the velocity v(n-1/2) of the leapfrog scheme, half a
    step away from the positions x(n) at which the contact energies are evaluated; in a stiff
    impact that mismatch is O(F v dt). The leapfrog pairing 1/2 m v(n-1/2).v(n+1/2), computed after
    the step from v(n+1/2) and the force F(n) (v(n-1/2) = v(n+1/2) - F dt/m on the free DOFs), is the
    kinetic energy that conserves with the contact energies at x(n) to O(dt^2).

    Rotations: for an aspherical body rotating freely (a clump of overlapping spheres)
    NewtonIntegrator advances the world angular momentum, L(n+1/2) = L(n-1/2) + T dt, and derives
    w(n+1/2) from it; the pairing 1/2 w(n+1/2).(L(n+1/2) - T dt) is the rotational analogue of the
    translational one, in any frame. Other bodies (spheres, loading elements whose rotations are
    blocked) take 1/2 I_k w_k (w_k - T_k dt / I_k) per axis, exact for isotropic inertia.

    Computed in C++ (``StateArrays.kineticOnStep``: a Python loop over 3000 bodies took 30 ms);
    :func:`kinetic_on_step_python` is the same sum in Python, kept as its independent check."""
    if omega is None:
        from yade.wrapper import StateArrays
        return StateArrays.kineticOnStep()
    return kinetic_on_step_python(omega)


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
        free_aspherical = b.aspherical and not any(a in blocked for a in "XYZ")
        for i in range(3):
            v = s.vel[i]
            total += 0.5 * m * v * (v - free[i] * f[i] * dt / m)
            w = s.angVel[i]
            if inertia[i] > 0 and not free_aspherical:
                total += 0.5 * inertia[i] * w * (w - free_rot[i] * t[i] * dt / inertia[i])
        if free_aspherical:
            total += 0.5 * s.angVel.dot(s.angMom - t * dt)
    return total


def total_on_step(omega=None):
    """:func:`total` (the name the scenarios' balances were written with)."""
    return total(omega)
