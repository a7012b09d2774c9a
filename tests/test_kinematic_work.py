"""KinematicWork (cpp/KinematicWork.cpp): the work of a body moved kinematically, summed in C++,
against the closed form of the energy it puts into an elastic Hertz contact.

A box driven at constant speed presses an aluminium sphere (elastic: yield stress 1e12 Pa) held
fixed; the work done on the contact up to the positions of a step must equal the Hertz energy
8/15 E* sqrt(R0) h^(5/2) at that step's overlap (thesis 2.4 integrated; R0 = R against a flat
body, E* of Al-steel). The trapezoidal sum is second order in dt; the rectangle F(n) v dt it
replaced (issue 20) was first order: about 1.25 v dt / h of the energy."""
import math

import pytest
from numpy.testing import assert_allclose

from yade_ext import engines, materials, runner

R = 50e-6


def _press(dt, steps, v=1.0):
    """(work [J], overlap [m]) after ``steps`` steps of the box moving at ``v`` into the sphere from
    first touch."""
    from yade import O, utils
    from yade.wrapper import KinematicWork
    O.reset()
    al = materials.aluminium(adhesion=False, friction=False, yieldStress=1e12)
    wall = materials.loading_steel()
    O.materials.append(al)
    O.materials.append(wall)
    s = utils.sphere((0, 0, 0), R, material=al)
    s.state.blockedDOFs = "xyzXYZ"  # held (a dynamic body: the collider pairs it with the kinematic box)
    box = utils.box((0, 0, R + R), (2 * R, 2 * R, R), material=wall, fixed=True)  # its lower face touches the pole
    sid, bid = O.bodies.append([s, box])
    O.bodies[bid].state.vel = (0, 0, -v)
    work = KinematicWork(ids=[bid], label="work")
    O.engines = engines.standard_engines(extra=[work])
    O.dt = dt
    runner.run_steps(steps)
    h = R - (O.bodies[bid].state.pos[2] - R)  # overlap at the positions of the last step's forces
    # the last step moved the box once more after its forces: its position is one step ahead
    h -= v * dt
    return work.work, h


def _hertz_energy(h):
    al, st = materials.ALUMINIUM, materials.STEEL
    Estar = 1 / ((1 - al["poisson"] ** 2) / al["young"] + (1 - st["poisson"] ** 2) / st["young"])
    return 8.0 / 15.0 * Estar * math.sqrt(R) * h ** 2.5


@pytest.mark.parametrize("steps", [2000, 4000])
def test_kinematic_work_is_the_hertz_energy_to_second_order(steps):
    """2 % of R pressed in ``steps`` steps: the work equals the Hertz energy within 3e-7 (observed
    7.8e-8 at 2000 steps, 1.9e-8 at 4000; the rectangle rule would be off by ~6e-4), and the error
    falls fourfold when dt halves (second order)."""
    v, h_end = 1.0, 0.02 * R
    dt = h_end / v / steps
    W, h = _press(dt, steps + 1, v)
    assert_allclose(h, h_end, rtol=1e-9)
    err = abs(W - _hertz_energy(h)) / _hertz_energy(h)
    assert err < 3e-7
    W2, h2 = _press(dt / 2, 2 * steps + 1, v)
    err2 = abs(W2 - _hertz_energy(h2)) / _hertz_energy(h2)
    assert err2 < 0.3 * err
