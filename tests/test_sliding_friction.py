"""The thesis's sliding friction (eq. 2.12 as written; frictionModel='sliding'): F_t = -mu F_crit
along the slip velocity, no sticking spring, regularised at small slip speed so that an explicit
step never reverses the slip (contact-law.md, 'Friction')."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import energy, engines, loading_path, materials, runner

AL = materials.ALUMINIUM
R = 50e-6


def test_prescribed_slip_force_opposes_slip_velocity_with_mu_fcrit():
    """Hold a plastic overlap on a wall, slide +y then -y at imposed speed (non-dynamic bodies: no
    regularisation applies): F_y on the sphere is -mu F_crit sign(v), the wall gets the opposite,
    nothing is stored, and the dissipation is the work done, -sum 1/2 (F(n-1) + F(n)) du."""
    pair = ref.pair_from_materials(math.inf, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], 0, 0, 0.1, 0.1)
    n = 300
    hh = 3 * pair.hy
    h = np.concatenate([np.linspace(0, hh, n), np.full(2 * n, hh)])
    u = np.concatenate([np.zeros(n), np.linspace(0, 1e-6, n), np.linspace(1e-6, 0.2e-6, n)])
    mat = materials.aluminium(adhesion=False, friction=True, friction_model="sliding")
    rec = loading_path.drive_pair(h, "wall", mat, mat, R, R, tangential=u)
    Fcrit = ref.plastic(pair, hh)
    forward, backward = slice(n + 1, 2 * n), slice(2 * n + 1, 3 * n)
    assert_allclose(rec["Fy2"][forward], -pair.mu * Fcrit, rtol=1e-9)
    assert_allclose(rec["Fy2"][backward], pair.mu * Fcrit, rtol=1e-9)
    assert_allclose(rec["Fy1"], -rec["Fy2"], rtol=1e-12, atol=1e-30)
    assert np.all(rec["ks"] == 0)
    dy = np.diff(rec["y2"])
    work = np.cumsum(-0.5 * (rec["Fy2"][1:] + rec["Fy2"][:-1]) * dy)
    assert_allclose(rec["friction"][1:], work, rtol=0, atol=1e-9 * work[-1])
    # = mu Fcrit times the distance slid (1.8 µm), up to the two reversal steps
    assert_allclose(rec["friction"][-1], pair.mu * Fcrit * 1.8e-6, rtol=2e-3)


def _block_between_walls(v0, overlap, beta=None):
    """A sphere (translation along x only) squeezed between two fixed walls y = 0 and y = 2R - overlap,
    sliding along x at v0: constant F_crit at both contacts, sliding friction decelerates it."""
    from yade import O, utils
    mat = materials.aluminium(adhesion=False, friction=True, friction_model="sliding")
    O.materials.append(mat)
    w1 = utils.wall((0, 0, 0), axis=1, sense=1, material=mat)
    w2 = utils.wall((0, 2 * R - overlap, 0), axis=1, sense=-1, material=mat)
    s = utils.sphere((0, R - overlap / 2, 0), R, material=mat)
    s.state.blockedDOFs = "yzXYZ"
    s.state.vel = (v0, 0, 0)
    ids = O.bodies.append([w1, w2, s])
    O.engines = engines.standard_engines()
    if beta is not None:
        engines.contact_law().slidingStopFraction = beta
    O.dt = 1e-9
    O.trackEnergy = True
    return ids[2], mat


def test_sliding_decelerates_at_mu_fcrit_and_stops_without_chatter():
    """v(t) = v0 - 2 mu F_crit t / m while sliding (the regularisation is inactive there); the
    sphere stops at t_s = m v0 / (2 mu F_crit) and stays stopped: v never changes sign, F_x never
    points along the motion; all the kinetic energy is dissipated (1e-9), and the dissipation
    equals the quadrature of -F.v dt."""
    from yade import O
    v0 = 10.0
    pair = ref.pair_from_materials(math.inf, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], 0, 0, 0.1, 0.1)
    overlap = 6 * pair.hy           # 3 h_y at each wall: plastic, held
    sid, _ = _block_between_walls(v0, overlap)
    O.step()
    Fcrit = O.interactions[0, sid].phys.normalForceNoAdhesion
    m = O.bodies[sid].state.mass
    t_stop = m * v0 / (2 * pair.mu * Fcrit)
    n = int(1.5 * t_stop / O.dt)
    e0 = energy.total_on_step()
    v, f, t, bal = [], [], [], []
    for _ in range(n):
        O.step()
        v.append(O.bodies[sid].state.vel[0])
        f.append(O.forces.f(sid)[0])
        t.append(O.time)
        bal.append(energy.total_on_step())
    v, f, t = map(np.array, (v, f, t))
    assert np.all(v >= 0), "the slip velocity changed sign"
    assert np.all(f <= 0), "friction pushed along the motion"
    sliding = v > 0.2 * v0
    slope, intercept = np.polyfit(t[sliding], v[sliding], 1)
    assert_allclose(slope, -2 * pair.mu * Fcrit / m, rtol=1e-6)
    assert_allclose(v[sliding], slope * t[sliding] + intercept, rtol=0, atol=1e-9 * v0)
    assert v[-1] < 1e-6 * v0
    assert_allclose(np.array(bal), e0, rtol=1e-9)
    # everything the sphere had went into friction (to one step's change of velocity, 2.5e-3 of v0)
    assert_allclose(O.energy["frictionDissipation"], 0.5 * m * v0 ** 2, rtol=5e-3)


def test_friction_models_of_a_pair_must_agree():
    """Two materials with different friction models in contact: the run stops with an error that
    names frictionModel; an unknown model is refused when the material is made."""
    from yade import O, utils
    with pytest.raises(ValueError, match="frictionModel"):
        materials.aluminium(friction_model="viscous")
    from yade.wrapper import ElastoPlasticAdhesiveMat
    with pytest.raises(ValueError, match="frictionModel"):
        ElastoPlasticAdhesiveMat(frictionModel="stick")
    a = materials.aluminium(friction_model="spring")
    b = materials.aluminium(friction_model="sliding", label="al2")
    O.materials.append([a, b])
    O.bodies.append([utils.sphere((0, 0, 0), R, material=a, fixed=True), utils.sphere((2 * R - 1e-8, 0, 0), R, material=b, fixed=True)])
    O.engines = engines.standard_engines(integrator=False)
    O.dt = 1e-9
    with pytest.raises(RuntimeError, match="frictionModel"):
        runner.run_steps(2)
