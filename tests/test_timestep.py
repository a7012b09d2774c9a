"""The stability limit of a scene (timestep.stability_limit) and the eq. (3.3) time step."""
import math

import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import materials, timestep

AL, ST = materials.ALUMINIUM, materials.STEEL
R = 50e-6


def test_unloading_stiffness_is_2_estar_a0():
    """The stiffness bound's elastic part is the slope of the unloading curve at h0 (2.8-2.11):
    finite difference of the independent reference law against 2 E* a0."""
    pair = ref.pair_from_materials(R, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"], AL["yieldStress"])
    h0 = 0.2 * R
    dh = 1e-4 * h0   # not smaller: asin near 1 loses digits
    F = lambda h: ref.unloading(pair, h0, h)[0]
    slope = (3 * F(h0) - 4 * F(h0 - dh) + F(h0 - 2 * dh)) / (2 * dh)   # one-sided, second order
    k = timestep.contact_stiffness_bound(pair.Estar, pair.R0, pair.sigmaY, 1.43, h0)
    assert_allclose(k, slope, rtol=1e-5)
    # about 6x the plastic stiffness after a 10 m/s impact (h0 ~ 12 h_y), growing as sqrt(h0)
    assert k > 6 * timestep.plastic_stiffness(pair.sigmaY, pair.R0)


def test_stability_limit_names_the_stiffest_pair_and_checks_dt():
    """Al particles against a steel wall of a never-yielding steel: R0 = R and the larger E* make the
    particle-wall contact the stiffest; the limit is 2 / sqrt(z k / m) for it; a larger dt is refused
    naming the pair, eq. (3.3)'s is accepted."""
    from yade import O, utils
    al = materials.aluminium(adhesion=False, friction=False)
    wall_steel = materials.loading_steel()
    O.materials.append([al, wall_steel])
    O.bodies.append([utils.sphere((0, 0, 0), R, material=al), utils.sphere((3 * R, 0, 0), R, material=al),
                     utils.wall((0, -R, 0), axis=1, material=wall_steel)])
    dt, pair = timestep.stability_limit()
    assert "loading_steel" in pair and "flat" in pair
    m = O.bodies[0].state.mass
    Estar = 1 / ((1 - AL["poisson"] ** 2) / AL["young"] + (1 - ST["poisson"] ** 2) / ST["young"])
    a0 = math.sqrt(2 * 1.43 * R * timestep.DEFAULT_MAX_OVERLAP_RATIO * R)
    assert_allclose(dt, 2 / math.sqrt(timestep.DEFAULT_COORDINATION * 2 * Estar * a0 / m), rtol=1e-12)
    with pytest.raises(ValueError, match="loading_steel"):
        timestep.check_time_step(1.01 * dt)
    assert timestep.check_time_step(timestep.critical_time_step()) == dt
    # a chain (coordination 2) of equal particles: exactly the leapfrog limit of its highest mode
    dt2, _ = timestep.stability_limit(coordination=2)
    assert_allclose(dt2, dt * math.sqrt(timestep.DEFAULT_COORDINATION / 2), rtol=1e-12)
