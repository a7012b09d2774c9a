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
