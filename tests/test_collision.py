"""Free binary collisions integrated by YADE (NewtonIntegrator, damping 0)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
import scenes
from yade_ext import energy, materials

AL = materials.ALUMINIUM


def run_collision(v, adhesion, dt_factor, max_steps=200000):
    """Run until the spheres separate; record overlap and energies. Returns dict."""
    from yade import O
    id1, id2, ke0 = scenes.two_sphere_collision(v, adhesion=adhesion, dt_factor=dt_factor)
    ts, hs, totals, tracker_totals = [], [], [], []
    started = False
    for _ in range(max_steps):
        O.step()
        x1, x2 = O.bodies[id1].state.pos[0], O.bodies[id2].state.pos[0]
        h = 2 * scenes.R - (x2 - x1)
        ts.append(O.time)
        hs.append(h)
        totals.append(energy.total_on_step())
        tracker_totals.append(energy.tracker_total())
        if h > 0:
            started = True
        if started and h < -1e-3 * scenes.R:
            break
    else:
        raise AssertionError("spheres did not separate")
    return dict(t=np.array(ts), h=np.array(hs), total=np.array(totals), tracker_total=np.array(tracker_totals), ke0=ke0, v_out=scenes.relative_velocity(id1, id2),
                dt=O.dt)


def crossing_times(t, h):
    """Times where h crosses 0 upwards and downwards, by linear interpolation between steps.
    (Positions after step n are those at time t_n, as recorded.)"""
    s = np.sign(h)
    up = np.where((s[:-1] <= 0) & (s[1:] > 0))[0][0]
    down = np.where((s[:-1] > 0) & (s[1:] <= 0))[0][-1]
    lerp = lambda i: t[i] + (t[i + 1] - t[i]) * (0 - h[i]) / (h[i + 1] - h[i])
    return lerp(up), lerp(down)


def test_elastic_collision_restitution_and_hertz_duration():
    """Below yield the law is Hertz (2.4): restitution 1 (within 1e-6) and contact duration equal to
    Hertz's closed form (Johnson 1985, eq. 11.24; within 0.5 %)."""
    v = 0.5  # m/s: h_max ~ 0.4 h_y, elastic throughout
    rec = run_collision(v, adhesion=False, dt_factor=0.05)
    m = AL["density"] * 4 / 3 * math.pi * scenes.R ** 3
    Estar = 1 / (2 * (1 - AL["poisson"] ** 2) / AL["young"])
    pair = ref.Pair(R0=scenes.R / 2, Estar=Estar, sigmaY=AL["yieldStress"])
    tc, hmax = ref.hertz_contact_duration(m / 2, scenes.R / 2, Estar, v)
    assert rec["h"].max() < pair.hy, "the test must stay elastic"
    assert_allclose(rec["h"].max(), hmax, rtol=2e-3)
    t_in, t_out = crossing_times(rec["t"], rec["h"])
    assert_allclose(t_out - t_in, tc, rtol=5e-3)
    restitution = -rec["v_out"] / (-v)
    assert_allclose(restitution, 1.0, atol=1e-6)


@pytest.mark.parametrize("adhesion", [False, True])
def test_plastic_collision_energy_balance(adhesion):
    """Above yield: kinetic + elastic stored + plastic + adhesion work stays equal to the initial
    kinetic energy within 1e-4 at every step (frictionless, so no tangential terms), with the
    kinetic energy taken at the contact-force time (energy.kinetic_on_step); once the spheres are
    apart, YADE's own tracker total agrees too."""
    v = 10.0  # m/s: h_max ~ 20 h_y
    rec = run_collision(v, adhesion=adhesion, dt_factor=0.2)
    err = np.abs(rec["total"] - rec["ke0"]) / rec["ke0"]
    assert err.max() < 1e-4
    assert abs(rec["tracker_total"][-1] - rec["ke0"]) / rec["ke0"] < 1e-4
    e = energy.energies()
    assert e["plasticDissipation"] > 0.5 * rec["ke0"]  # most of the energy goes into plastic work at 10 m/s
    if adhesion:
        assert e["adhesionWork"] != 0
    restitution = rec["v_out"] / v
    assert 0 < restitution < 1


@pytest.mark.parametrize("model", ["spring", "sliding"])
@pytest.mark.parametrize("adhesion", [False, True])
def test_oblique_frictional_collision_energy_balance(model, adhesion):
    """An oblique plastic collision with friction (mu 0.1) and free rotations: kinetic (translation
    and rotation, at the force step) + stored (normal and tangential) + plastic + adhesion + friction
    equals the initial kinetic energy within 1e-4 at every step, for both friction models; friction
    dissipated a measurable part, and the spheres leave spinning (the tangential force acts at the
    contact point)."""
    from yade import O
    mat = materials.aluminium(adhesion=adhesion, friction=True, friction_model=model)
    id1, id2, _ = scenes.two_sphere_collision(10.0, material=mat, dt_factor=0.2)
    # tangential component: sphere 2 also moves along y, hitting sphere 1 off-centre
    O.bodies[id2].state.vel = (-5.0, 3.0, 0)
    O.bodies[id2].state.pos = O.bodies[id2].state.pos + (0, 0.3 * scenes.R, 0)
    ke0 = sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in (id1, id2))
    err, touched = 0.0, False
    for _ in range(60000):
        O.step()
        err = max(err, abs(energy.total_on_step() - ke0) / ke0)
        real = O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal
        touched = touched or real
        if touched and not real and O.iter % 100 == 0 and (O.bodies[id2].state.pos - O.bodies[id1].state.pos).norm() > 2.2 * scenes.R:
            break
    assert touched
    assert err < 1e-4
    assert O.energy["frictionDissipation"] > 1e-3 * ke0
    assert O.bodies[id1].state.angVel.norm() > 0 and O.bodies[id2].state.angVel.norm() > 0


def _restitution_from_the_closed_forms(v, pair, m_eff):
    """The restitution coefficient of the law without adhesion from its closed forms alone
    (reference_law, not the C++): loading stores 1/2 m v^2 = int_0^h0 F dh, Hertz (2.4) up to h_y
    and the plastic branch (2.5) beyond, which gives h0 in closed form; the unloading (2.9-2.11)
    returns int_hres^h0 F_unload dh (quadrature); e = sqrt(returned / stored)."""
    from scipy.integrate import quad
    e_in = 0.5 * m_eff * v ** 2
    hy = pair.hy
    e_hertz = 8.0 / 15.0 * pair.Estar * math.sqrt(pair.R0) * hy ** 2.5
    if e_in <= e_hertz:
        return 1.0
    h0 = math.sqrt(hy ** 2 + (e_in - e_hertz) / (3.0 * math.pi * pair.c2 * pair.sigmaY * pair.R0))
    returned, _ = quad(lambda h: ref.unloading(pair, h0, h)[0], ref.residual(pair, h0), h0, limit=200, epsabs=0, epsrel=1e-12)
    return math.sqrt(returned / e_in)


@pytest.mark.parametrize("v_over_vy", [0.98, 1.02, 3.0, 20.0])
def test_restitution_of_a_normal_collision_is_the_closed_forms(v_over_vy):
    """Frictionless Al-Al head-on collisions without adhesion below and above the yield velocity v_y
    (1/2 m_eff v_y^2 = the Hertz energy at h_y): the simulated restitution equals the one computed
    from the law's closed forms (rtol 2e-3 at dt = 0.05 of eq. 3.3, leapfrog's error ~ (omega dt)^2).
    Below v_y it is 1; just above, it jumps to about 0.73 (contact-law.md, 'Known property'): the
    plastic unloading from h0 = h_y keeps a permanent overlap of about 0.5 h_y."""
    m = AL["density"] * 4 / 3 * math.pi * scenes.R ** 3
    Estar = 1 / (2 * (1 - AL["poisson"] ** 2) / AL["young"])
    pair = ref.Pair(R0=scenes.R / 2, Estar=Estar, sigmaY=AL["yieldStress"])
    e_hertz = 8.0 / 15.0 * Estar * math.sqrt(pair.R0) * pair.hy ** 2.5
    v_y = math.sqrt(2 * e_hertz / (m / 2))
    v = v_over_vy * v_y
    expected = _restitution_from_the_closed_forms(v, pair, m / 2)
    rec = run_collision(v, adhesion=False, dt_factor=0.05)
    assert_allclose(rec["v_out"] / v, expected, rtol=2e-3)
    if v_over_vy < 1:
        assert expected == 1.0
    elif v_over_vy < 1.1:
        assert 0.70 < expected < 0.76  # the jump at yield
        assert_allclose(ref.residual(pair, pair.hy) / pair.hy, 0.5, atol=0.1)
    else:
        assert expected < _restitution_from_the_closed_forms(1.02 * v_y, pair, m / 2)  # harder impacts return less
