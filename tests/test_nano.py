"""Nano-particles (issue 23, row qs_nano): R = 50 nm aluminium with the thesis's w = 0.5 J/m^2, where
adhesion dominates (the pull-off force exceeds the yield force). At that scale: the law's adhesive
branches against the independent closed forms (tests/reference_law.py), the elastic pull-off
against JKR's -3/2 pi w R0, the time step of eq. (3.3) against its formula and its scaling, and the
energy balance of an adhesive collision that sticks (agglomeration)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import reference_law as ref
from yade_ext import energy, engines, loading_path, materials, runner, timestep

RN = 50e-9
AL = materials.ALUMINIUM
W = materials.THESIS_WORK_OF_ADHESION


def pair(radius, w=W, yield_stress=AL["yieldStress"]):
    return ref.pair_from_materials(radius, radius, AL["young"], AL["poisson"], AL["young"], AL["poisson"], yield_stress,
                                   yield_stress, w, w)


def test_adhesion_dominates_at_50_nm_not_at_50_um():
    """Pull-off of the thesis's law after loading to 2 h_y (the most tensile force on the unloading
    curve, reference law) against the yield force F_y = 6 pi c2 sigma_y R0 h_y: 13 x above it at 50 nm,
    16 x below it at 50 um."""
    ratios = {}
    for R in (RN, 1000 * RN):
        p = pair(R)
        c = ref.Contact(p)
        hs = np.concatenate([np.linspace(0, 2 * p.hy, 200), np.linspace(2 * p.hy, 0, 4000)])
        F = np.array([c.step(h)["F"] for h in hs])
        ratios[R] = -F.min() / ref.plastic(p, p.hy)
    assert ratios[RN] > 10.0
    assert ratios[1000 * RN] < 0.1
    assert ratios[RN] / ratios[1000 * RN] > 100


def test_adhesive_branches_at_50_nm_follow_the_closed_forms():
    """The path load -> yield -> unload -> separate -> reload past h0 -> separate through YADE at
    R = 50 nm with adhesion: branch, force, adhesive force and contact radius equal the reference
    law's at every step (rtol 1e-9 of the path's force scale, as at 50 um in test_law_branches)."""
    p = pair(RN)
    hy = p.hy
    path = np.concatenate([np.linspace(0, 6 * hy, 300), np.linspace(6 * hy, -0.5 * hy, 600),
                           np.linspace(-0.5 * hy, 9 * hy, 400), np.linspace(9 * hy, -0.5 * hy, 600)])
    mat = materials.aluminium(adhesion=True, friction=False)
    rec = loading_path.drive_pair(path, "sphere", mat, mat, RN, RN, dt=1e-12)
    h = np.where(rec["exists"] > 0, rec["hGeom"], path)
    c = ref.Contact(p)
    exp = [c.step(x) for x in h]
    F = np.array([e["F"] for e in exp])
    scale = np.abs(F).max()
    assert F.min() < -0.5 * scale  # tension of the order of the largest compression: adhesion dominates
    assert_array_equal(rec["branch"], [e["branch"] for e in exp])
    assert_allclose(rec["Fn"], F, rtol=1e-9, atol=1e-9 * scale)
    assert_allclose(rec["Fad"], [e["Fad"] for e in exp], rtol=1e-9, atol=1e-9 * scale)
    assert_allclose(rec["a"], [e["a"] for e in exp], rtol=1e-9, atol=1e-9 * math.sqrt(p.R0 * 9 * hy))


def test_elastic_pull_off_at_50_nm_is_jkr():
    """An elastic contact (yield stress 1e12 Pa, the fill's materials) with the law's adhesive term
    2 sqrt(2 pi w E*) a^1.5 on the Hertz force: its most tensile force is JKR's pull-off -3/2 pi w R0
    (the minimum of 4 E* a^3/(3 R0) - 2 sqrt(2 pi w E*) a^1.5, at a^1.5 = 3 sqrt(2 pi w E*) R0 / (4 E*)),
    through YADE at R = 50 nm, to 1e-6 on a path 1000 steps through the minimum."""
    elastic = materials.aluminium(adhesion=True, friction=False, yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS)
    p = pair(RN, yield_stress=materials.LOADING_ELEMENT_YIELD_STRESS)
    S = math.sqrt(2 * math.pi * W * p.Estar)
    a_min = (3 * S * p.R0 / (4 * p.Estar)) ** (2 / 3)
    h_min = a_min ** 2 / p.R0
    rec = loading_path.drive_pair(np.linspace(0.2 * h_min, 3 * h_min, 1000), "sphere", elastic, elastic, RN, RN, dt=1e-12)
    assert set(np.unique(rec["branch"])) == {1}  # Hertz all along
    F_pull = -1.5 * math.pi * W * p.R0
    assert_allclose(rec["Fn"].min(), F_pull, rtol=1e-6)
    assert_allclose(F_pull, -5.89e-8, rtol=1e-3)  # 1.5 pi 0.5 J/m^2 25 nm


def test_time_step_of_eq_3_3_at_50_nm():
    """dt = f_t sqrt(m / k), k = 6 pi c2 sigma_y R0 (eq. 2.7, 3.3), for two 50 nm spheres, by hand;
    and dt scales as R (m ~ R^3, k ~ R): 1000 x smaller than at 50 um."""
    from yade import O, utils
    dts = []
    for R in (RN, 1000 * RN):
        O.reset()
        mat = materials.aluminium(adhesion=True)
        O.materials.append(mat)
        O.bodies.append([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((3 * R, 0, 0), R, material=mat)])
        dts.append(timestep.critical_time_step())
    m = AL["density"] * 4 / 3 * math.pi * RN ** 3
    k = 6 * math.pi * materials.THESIS_C2 * AL["yieldStress"] * RN / 2
    assert_allclose(dts[0], 0.01 * math.sqrt(m / k), rtol=1e-12)
    assert_allclose(dts[1] / dts[0], 1000, rtol=1e-12)


def equilibrium_overlap(p):
    """The overlap where the plastic branch with adhesion stops attracting: 6 pi c2 sigma_y R0 h =
    2 sqrt(2 pi w E*) (2 c2 R0 h)^(3/4) (eqs. 2.5, 2.6, 2.11), i.e. h_eq = K^4 / R0 with
    K = 2 sqrt(2 pi w E*) (2 c2)^(3/4) / (6 pi c2 sigma_y): h_eq / R0 grows as 1 / R0^2."""
    K = 2 * math.sqrt(2 * math.pi * p.w * p.Estar) * (2 * p.c2) ** 0.75 / (6 * math.pi * p.c2 * p.sigmaY)
    return K ** 4 / p.R0


def test_plastic_adhesive_contact_has_no_equilibrium_while_50_nm_spheres_overlap():
    """The thesis's law at 50 nm: on the plastic branch the adhesive term outgrows the plastic force
    up to h_eq = K^4 / R0 (closed form above; the root of the reference law's force, by bisection,
    agrees to 1e-9), which is 19 R at 50 nm: two touching particles are pulled into each other with
    nothing to stop them short of a full overlap (at 50 um h_eq is 2e-5 R). Through YADE, two 50 nm
    spheres meeting at 0.05 m/s do exactly that: the overlap passes R (the pairwise law and its
    geometry are meaningless there), where a pair at 50 um stays below 1e-3 R."""
    for R, low, high in ((RN, 2 * RN, math.inf), (1000 * RN, 0, 1e-4 * 1000 * RN)):
        p = pair(R)
        a, b = 1e-30 * R, 1e3 * R  # the branch formula: adhesion (h^3/4) wins at small h, plasticity (h) at large
        force = lambda h: ref.plastic(p, h) - ref.adhesion(p, ref.a_plastic(p, h))  # noqa: E731
        assert force(a) < 0 < force(b)
        for _ in range(200):
            mid = 0.5 * (a + b)
            a, b = (mid, b) if force(mid) < 0 else (a, mid)
        assert_allclose(a, equilibrium_overlap(p), rtol=1e-9)
        assert low < a < high
    from yade import O, utils
    deepest = {}
    for R in (RN, 1000 * RN):
        O.reset()
        mat = materials.aluminium(adhesion=True, friction=False)
        O.materials.append(mat)
        b1, b2 = utils.sphere((0, 0, 0), R, material=mat), utils.sphere((2 * R + 1e-4 * R, 0, 0), R, material=mat)
        b1.state.vel, b2.state.vel = (0.025, 0, 0), (-0.025, 0, 0)
        i1, i2 = O.bodies.append([b1, b2])
        O.engines = engines.standard_engines()
        O.dt = 0.2 * timestep.critical_time_step()
        deepest[R] = 0.0
        for _ in range(300):
            runner.run_steps(20)
            if O.interactions.has(i1, i2) and O.interactions[i1, i2].isReal:
                deepest[R] = max(deepest[R], O.interactions[i1, i2].geom.penetrationDepth / R)
            if deepest[R] > 1:
                break
    assert deepest[RN] > 1.0
    assert deepest[1000 * RN] < 1e-3


def collision_energy_error(R, case, ft, v, travel):
    """Largest |kinetic (at the force step) + stored + dissipated - initial kinetic| / initial kinetic
    over 400 samples of a head-on collision of two spheres of radius R at v (until they have closed
    by ``travel`` x R: contact and separation), dt = ft sqrt(m / k) (eq.
    3.3 with the real aluminium's plastic stiffness); 'plastic': the real material without adhesion,
    'adhesive': the fill's elastic copy (yield stress 1e12 Pa) with w = 0.5 J/m^2."""
    from yade import O, utils
    O.reset()
    kw = dict(yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS) if case == "adhesive" else {}
    mat = materials.aluminium(adhesion=case == "adhesive", friction=False, **kw)
    O.materials.append(mat)
    b1, b2 = utils.sphere((0, 0, 0), R, material=mat), utils.sphere((2 * R + 1e-3 * R, 0, 0), R, material=mat)
    b1.state.vel, b2.state.vel = (v / 2, 0, 0), (-v / 2, 0, 0)
    i1, i2 = O.bodies.append([b1, b2])
    O.engines = engines.standard_engines()
    m = AL["density"] * 4 / 3 * math.pi * R ** 3
    O.dt = ft * math.sqrt(m / timestep.plastic_stiffness(AL["yieldStress"], R / 2))
    O.trackEnergy = True
    ke0 = energy.total_on_step()
    steps = int(travel * R / v / O.dt)
    err = 0.0
    for _ in range(400):
        runner.run_steps(max(1, steps // 400))
        err = max(err, abs(energy.total_on_step() - ke0) / ke0)
    assert (O.bodies[i2].state.vel - O.bodies[i1].state.vel)[0] > 0  # they separated
    return err


def test_energy_balance_of_50_nm_collisions():
    """Without adhesion the balance does not see the size: a plastic collision at 5 m/s has the same
    largest error at 50 nm as at 50 um (4.9e-5 at the thesis's f_t = 0.01: the scene is the same in
    units of R, dt ~ R). With adhesion (elastic, w = 0.5 J/m^2, 0.5 m/s) it is 1000 x worse at 50 nm
    (2.9e-2 against 2.8e-5 at f_t = 0.01): the adhesive force 2 sqrt(2 pi w E*) (R0 h)^(3/4) is there
    as large as the elastic one and its slope is infinite at first contact, which eq. (3.3) (the
    plastic stiffness) does not see; it falls as dt^2 (1.8e-3 at f_t = 0.0025)."""
    plastic = [collision_energy_error(R, "plastic", 0.01, 5.0, 0.1) for R in (RN, 1000 * RN)]
    assert plastic[0] < 1e-4
    assert_allclose(plastic[0], plastic[1], rtol=1e-3)
    nano, micro = (collision_energy_error(R, "adhesive", 0.01, 0.5, 0.02) for R in (RN, 1000 * RN))
    assert nano > 100 * micro and micro < 1e-4
    finer = collision_energy_error(RN, "adhesive", 0.0025, 0.5, 0.02)
    assert finer < nano / 8 and finer < 3e-3
