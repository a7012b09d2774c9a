"""StandaloneNewtonIntegrator (cpp/StandaloneNewtonIntegrator.hpp): YADE's NewtonIntegrator, bit for bit.

It claims NewtonIntegrator's arithmetic statement for statement, reading memory in another order: so a
scene integrated by one and by the other must agree to the last bit in every body's state and every
energy term, over a range of settings (damping, gravity damped or not, split kinetic energy, a mask,
blocked DOFs, undamped bodies, a moving kinematic tool). The scenes it leaves to NewtonIntegrator's own
code say so. And, apart from YADE, the leapfrog's closed form for free bodies."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import scenes
from yade_ext import engines, materials, timestep

R = scenes.R


def _box_of_spheres(n_side=4, seed=3):
    """n_side^3 aluminium spheres (adhesion, friction) with random velocities and spins in a box of
    walls, a kinematic box pressing from above; some spheres with blocked DOFs or undamped."""
    from yade import O, utils
    rng = np.random.default_rng(seed)
    mat = materials.aluminium(adhesion=True, friction=True)
    O.materials.append(mat)
    ids = []
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_side):
                c = (1.95 * R * i, 1.95 * R * j, 1.95 * R * k)  # overlapping: contacts from the first step
                b = utils.sphere(c, R * (0.9 + 0.1 * rng.random()), material=mat)
                b.state.vel = tuple(rng.normal(0, 2.0, 3))
                b.state.angVel = tuple(rng.normal(0, 1e4, 3))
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
    tools = O.bodies.append(walls + [lid])
    for t in tools:
        O.bodies[t].groupMask = 3
    return ids


def _run(integrator_class, steps, **settings):
    """The box of spheres integrated by ``integrator_class`` with ``settings``: each body's state and the energies."""
    from yade import O
    O.reset()
    _box_of_spheres()
    eng = engines.standard_engines()
    eng[-1] = integrator_class(label=engines.INTEGRATOR_LABEL, **settings)
    O.engines = eng
    O.dt = 0.2 * timestep.critical_time_step()
    O.trackEnergy = True
    O.run(steps, True)
    state = np.array([list(b.state.pos) + list(b.state.vel) + list(b.state.angVel) + list(b.state.ori) for b in O.bodies])
    energies = dict(O.energy.items())
    contacts = sum(1 for i in O.interactions if i.isReal)
    return state, energies, contacts, O.engines[-1]


SETTINGS = [
    dict(damping=0.0),
    dict(damping=0.3, gravity=(0, 0, -9.81)),
    dict(damping=0.3, gravity=(1.0, 0, -9.81), dampGravity=False, kinSplit=True),
    dict(damping=0.1, mask=1),
]


@pytest.mark.parametrize("settings", SETTINGS, ids=["undamped", "damped-gravity", "gravity-undamped-split", "mask"])
def test_same_bits_as_newton_integrator(settings):
    from yade.wrapper import NewtonIntegrator, StandaloneNewtonIntegrator
    steps = 300
    base, base_energy, contacts, _ = _run(NewtonIntegrator, steps, **settings)
    ours, our_energy, _, integrator = _run(StandaloneNewtonIntegrator, steps, **settings)
    assert integrator.fallbackBecause == ""
    assert base_energy.keys() == our_energy.keys()
    assert np.abs(base[:, 3:6]).max() > 0.1 and contacts > 10  # the bodies move and touch
    if scenes.TWO_THREAD_RUN:  # per-thread energy sums in the same chunks; the contact forces' sums differ run to run
        assert_allclose(ours, base, rtol=1e-9, atol=1e-12 * np.abs(base).max())
        return
    assert_array_equal(ours, base)
    for name, value in base_energy.items():
        assert our_energy[name] == value, name


def test_free_bodies_follow_the_leapfrog_closed_form():
    """Apart from YADE's code: a free sphere under gravity g, undamped, from v0 at x0:
    v_n = v0 + n g dt, x_n = x0 + dt sum_{k=1..n} v_k = x0 + n dt v0 + n(n+1)/2 g dt^2 (the velocity at the
    half step moves the position); a torque-free spin w turns the orientation by n |w| dt about w."""
    from yade import O, utils
    from yade.wrapper import ForceResetter, StandaloneNewtonIntegrator
    g = np.array([0.3, -2.0, -9.81])
    v0, w = np.array([1.0, 2.0, -0.5]), np.array([3.0, -4.0, 12.0])
    b = utils.sphere((0, 0, 0), R, material=materials.aluminium())
    b.state.vel, b.state.angVel = tuple(v0), tuple(w)
    i = O.bodies.append(b)
    O.engines = [ForceResetter(), StandaloneNewtonIntegrator(damping=0.0, gravity=tuple(g))]
    O.dt, n = 1e-4, 500
    O.run(n, True)
    s = O.bodies[i].state
    assert_allclose(np.array(s.vel), v0 + n * g * O.dt, rtol=1e-12)
    assert_allclose(np.array(s.pos), n * O.dt * v0 + n * (n + 1) / 2 * g * O.dt**2, rtol=1e-10)
    axis, angle = s.ori.toAxisAngle()
    assert_allclose(angle, n * np.linalg.norm(w) * O.dt, rtol=1e-10)
    assert_allclose(np.array(axis), w / np.linalg.norm(w), atol=1e-10)


def _clump_scene():
    from yade import O, utils
    mat = materials.aluminium()
    O.materials.append(mat)
    O.bodies.appendClumped([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((1.5 * R, 0, 0), R, material=mat)])
    O.bodies[0].state.vel = (1.0, 0, 0)


def _periodic_scene():
    from yade import O, utils
    O.periodic = True
    O.cell.hSize = np.diag([10 * R] * 3)
    O.bodies.append(utils.sphere((5 * R, 5 * R, 5 * R), R, material=materials.aluminium()))
    O.bodies[0].state.vel = (1.0, 0, 0)


def _aspherical_scene():
    from yade import O, utils
    b = utils.sphere((0, 0, 0), R, material=materials.aluminium())
    b.aspherical = True
    b.state.angVel = (10.0, 0, 0)
    O.bodies.append(b)


@pytest.mark.parametrize("make, reason", [(_clump_scene, "clumps"), (_periodic_scene, "a periodic cell"),
                                          (_aspherical_scene, "aspherical rotation")])
def test_scenes_it_does_not_take_go_to_newton_integrator(make, reason):
    """A clump, a periodic cell, a free aspherical body: NewtonIntegrator's own code, with the same result."""
    from yade import O
    from yade.wrapper import ForceResetter, NewtonIntegrator, StandaloneNewtonIntegrator
    results = []
    for cls in (NewtonIntegrator, StandaloneNewtonIntegrator):
        O.reset()
        make()
        O.engines = [ForceResetter(), cls(damping=0.0, gravity=(0, 0, -9.81))]
        O.dt = 1e-6
        O.run(20, True)
        results.append(np.array([list(b.state.pos) + list(b.state.vel) + list(b.state.ori) for b in O.bodies]))
    assert reason in O.engines[-1].fallbackBecause
    assert_array_equal(results[1], results[0])


def test_standard_engines_integrate_with_it():
    from yade.wrapper import NewtonIntegrator, StandaloneNewtonIntegrator
    integrator = engines.standard_engines(damping=0.2)[-1]
    assert isinstance(integrator, StandaloneNewtonIntegrator) and isinstance(integrator, NewtonIntegrator)
    assert integrator.label == engines.INTEGRATOR_LABEL and integrator.damping == 0.2
