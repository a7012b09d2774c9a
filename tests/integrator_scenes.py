"""The scenes on which YADE's NewtonIntegrator is checked (tests/test_newton_integrator.py), and from
which its stored reference was made (tools/make_integrator_reference.sh, reference_data/integrator/).

Each ``run_*`` returns (an array of every body's pos, vel, angVel and ori after the run, the energy
terms); the integrator's class and settings are the caller's, so that the same scene runs on any
NewtonIntegrator."""
import numpy as np

from scenes import R
from yade_ext import engines, materials, timestep

#: NewtonIntegrator's settings the box of spheres is run with (300 steps each)
BOX_SETTINGS = {
    "undamped": dict(damping=0.0),
    "damped-gravity": dict(damping=0.3, gravity=(0, 0, -9.81)),
    "gravity-undamped-split": dict(damping=0.3, gravity=(1.0, 0, -9.81), dampGravity=False, kinSplit=True),
    "mask": dict(damping=0.1, mask=1),
}
BOX_STEPS = 300


def _states(O):
    return np.array([list(b.state.pos) + list(b.state.vel) + list(b.state.angVel) + list(b.state.ori) for b in O.bodies if b])


def box_start(n_side=4, seed=3):
    """The box's random part: each sphere's radius, velocity and spin (n_side^3 rows of 7). The stored
    reference keeps them (a numpy of another version may draw other numbers from the same seed)."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n_side**3):
        radius = R * (0.9 + 0.1 * rng.random())
        rows.append([radius, *rng.normal(0, 2.0, 3), *rng.normal(0, 1e4, 3)])
    return np.array(rows)


def box_of_spheres(start, erased=()):
    """n_side^3 aluminium spheres (adhesion, friction) with the radii, velocities and spins of ``start``
    (box_start), overlapping so that they touch from the first step, in a box of walls, a kinematic box
    pressing from above and turning; some spheres with blocked DOFs, one undamped, one outside mask 1.
    ``erased``: indices of spheres taken out again (their slots in O.bodies stay empty)."""
    from yade import O, utils
    n_side = round(len(start) ** (1 / 3))
    assert n_side**3 == len(start), len(start)
    mat = materials.aluminium(adhesion=True, friction=True)
    O.materials.append(mat)
    ids = []
    for n, (i, j, k) in enumerate(np.ndindex(n_side, n_side, n_side)):
        b = utils.sphere((1.95 * R * i, 1.95 * R * j, 1.95 * R * k), start[n, 0], material=mat)
        b.state.vel = tuple(start[n, 1:4])
        b.state.angVel = tuple(start[n, 4:7])
        ids.append(O.bodies.append(b))
    O.bodies[ids[1]].state.blockedDOFs = "x"
    O.bodies[ids[2]].state.blockedDOFs = "XYZ"
    O.bodies[ids[3]].state.blockedDOFs = "yzX"
    O.bodies[ids[4]].state.isDamped = False
    O.bodies[ids[5]].groupMask = 2  # with mask=1 the integrator leaves it where it is
    size = 1.95 * R * n_side
    walls = [utils.wall(-R, axis=a, material=mat) for a in range(3)]
    lid = utils.box((size / 2, size / 2, size + R), (size, size, R / 2), fixed=True, material=mat)
    lid.state.vel = (0, 0, -1.0)
    lid.state.angVel = (0, 0, 50.0)
    for t in O.bodies.append(walls + [lid]):
        O.bodies[t].groupMask = 3
    for i in erased:
        O.bodies.erase(ids[i])
    return ids


def run_box(integrator_class, settings, start, steps=BOX_STEPS, erased=(), **extra):
    """The box of spheres from ``start`` on the standard engines, its integrator replaced by
    ``integrator_class(**settings, **extra)``, for ``steps`` steps of 0.2 of the critical step, energy
    tracking on. (states, energies, real contacts)."""
    from yade import O
    O.reset()
    box_of_spheres(start, erased=erased)
    eng = engines.standard_engines()
    eng[-1] = integrator_class(label=engines.INTEGRATOR_LABEL, **settings, **extra)
    O.engines = eng
    O.dt = 0.2 * timestep.critical_time_step()
    O.trackEnergy = True
    O.run(steps, True)
    return _states(O), dict(O.energy.items()), sum(1 for i in O.interactions if i.isReal)


def _clumps():
    """Two clumps of two spheres each, spinning and falling, with a standalone sphere between them."""
    from yade import O, utils
    mat = materials.aluminium()
    O.materials.append(mat)
    for x in (0.0, 6 * R):
        cid, _ = O.bodies.appendClumped([utils.sphere((x, 0, 0), R, material=mat), utils.sphere((x + 1.5 * R, 0, 0), 0.8 * R, material=mat)])
        O.bodies[cid].state.vel = (1.0, -0.5, 0.2)
        O.bodies[cid].state.angVel = (300.0, -200.0, 1000.0)
    s = utils.sphere((3.5 * R, 3 * R, 0), R, material=mat)
    s.state.angVel = (0, 0, 500.0)
    O.bodies.append(s)


def _periodic():
    from yade import O, utils
    O.periodic = True
    O.cell.hSize = np.diag([10 * R] * 3)
    O.bodies.append(utils.sphere((5 * R, 5 * R, 5 * R), R, material=materials.aluminium()))
    O.bodies[0].state.vel = (1.0, 0, 0)
    O.bodies[0].state.angVel = (0, 200.0, 0)


def _aspherical():
    """A sphere marked aspherical with unequal inertia, spinning about a skew axis (the aspherical rotation)."""
    from yade import O, utils
    b = utils.sphere((0, 0, 0), R, material=materials.aluminium())
    b.aspherical = True
    b.state.inertia = tuple(np.array([1.0, 2.0, 3.0]) * b.state.inertia[0])
    b.state.angVel = (1000.0, 500.0, -300.0)
    O.bodies.append(b)


OTHER_SCENES = {"clumps": _clumps, "periodic": _periodic, "aspherical": _aspherical}


def run_other(name, integrator_class, steps=200, **extra):
    """One of OTHER_SCENES under gravity, undamped, dt 1e-6: (states, energies)."""
    from yade import O
    from yade.wrapper import ForceResetter
    O.reset()
    OTHER_SCENES[name]()
    O.engines = [ForceResetter(), integrator_class(damping=0.0, gravity=(0, 0, -9.81), **extra)]
    O.dt = 1e-6
    O.trackEnergy = True
    O.run(steps, True)
    return _states(O), dict(O.energy.items())
