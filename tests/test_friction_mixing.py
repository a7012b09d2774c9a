"""Coulomb friction (2.12 with the spec's F_crit) and the pair mixing rules."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import loading_path, materials

AL, ST = materials.ALUMINIUM, materials.STEEL
R = 50e-6


@pytest.mark.parametrize("adhesion", [False, True])
@pytest.mark.parametrize("partner", ["sphere", "wall"])
def test_sliding_force_is_mu_fcrit(adhesion, partner):
    """Hold a plastic overlap, then slide sphere 2 tangentially: once sliding, |Ft| = mu F_crit
    with F_crit = F_n + F_ad (the force without adhesion). Before sliding, Ft = 8 G* a u."""
    mat = materials.aluminium(adhesion=adhesion, friction=True)
    R1 = R if partner == "sphere" else math.inf
    w = 0.5 if adhesion else 0.0
    pair = ref.pair_from_materials(R1, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], w, w, 0.1, 0.1)
    h_hold = 3 * pair.hy
    n_load, n_slide = 200, 400
    h = np.concatenate([np.linspace(0, h_hold, n_load), np.full(n_slide, h_hold)])
    u = np.concatenate([np.zeros(n_load), np.linspace(0, 2e-6, n_slide)])  # 2 µm of sliding
    rec = loading_path.drive_pair(h, partner, mat, mat, R, R, tangential=u)
    c = ref.Contact(pair)
    for x in h:
        e = c.step(x)
    a = e["a"]
    Fcrit = e["Fcrit"]
    assert_allclose(rec["FnNoAdhesion"][-1], Fcrit, rtol=1e-9)
    # stick: the first tangential step gives |Ft| = ks du with ks = 8 G* a and du the displacement of
    # the contact point (not YADE's ScGeom shear increment, which scales it by (R1+R2)/(R1+R2-h))
    du = u[n_load + 1] - u[n_load]
    assert_allclose(rec["ks"][-1], 8 * pair.Gstar * a, rtol=1e-9)
    assert_allclose(rec["Ft"][n_load + 1], 8 * pair.Gstar * a * du, rtol=1e-6)  # sphere: the normal tilts by u/d
    # slip: capped at mu F_crit (never mu |Fn|)
    assert_allclose(rec["Ft"][-50:], pair.mu * Fcrit, rtol=1e-9)
    if adhesion:
        assert rec["Fn"][-1] < Fcrit
    # the dissipated energy is the slip work: mu F_crit times the slip distance (up to the stick part)
    slip = u[-1] - u[np.argmax(rec["Ft"] >= pair.mu * Fcrit * (1 - 1e-9))]
    assert_allclose(rec["friction"][-1], pair.mu * Fcrit * slip, rtol=2e-2)


def test_mixing_rules_two_materials():
    """Al sphere (R 50 µm, w 0.5) against a steel sphere (R 30 µm, w 0.2, mu 0.3, c2 1.2):
    R0 (2.1), E* (2.2), sigma_y = min (2.3), w = sqrt(w1 w2), mu = min, c2 of the softer."""
    from yade import O, utils
    from yade_ext import engines
    al = materials.aluminium(work_of_adhesion=0.5, mu=0.1)
    st = materials.steel(work_of_adhesion=0.2, mu=0.3, c2=1.2)
    O.materials.append([al, st])
    O.bodies.append([utils.sphere((0, 0, 0), 50e-6, material=al, fixed=True),
                     utils.sphere((80e-6 - 1e-8, 0, 0), 30e-6, material=st, fixed=True)])
    O.engines = engines.standard_engines(integrator=False)
    O.dt = 1e-9
    O.step()
    phys = O.interactions[0, 1].phys
    expected = ref.pair_from_materials(50e-6, 30e-6, AL["young"], AL["poisson"], ST["young"], ST["poisson"], AL["yieldStress"],
                                       ST["yieldStress"], 0.5, 0.2, 0.1, 0.3)
    assert_allclose(phys.R0, expected.R0, rtol=1e-14)
    assert_allclose(phys.Estar, expected.Estar, rtol=1e-14)
    assert_allclose(phys.Gstar, expected.Gstar, rtol=1e-14)
    assert phys.sigmaY == AL["yieldStress"]
    assert_allclose(phys.workOfAdhesion, math.sqrt(0.5 * 0.2), rtol=1e-14)
    assert_allclose(phys.mu, 0.1, rtol=1e-14)
    assert phys.c2 == 1.43  # c2 of aluminium, the material that yields
    assert_allclose(phys.yieldOverlap, ref.Pair(expected.R0, expected.Estar, AL["yieldStress"]).hy, rtol=1e-13)


def test_frictmat_partner_never_yields_and_is_not_adhesive():
    from yade import O, utils
    from yade.wrapper import FrictMat
    from yade_ext import engines
    al = materials.aluminium()
    plain = FrictMat(young=210e9, poisson=0.3, density=7800, frictionAngle=math.atan(0.05))
    O.materials.append([al, plain])
    # ours first, FrictMat second: the Ip2 must find its side whatever the order
    O.bodies.append([utils.sphere((0, 0, 0), R, material=al, fixed=True), utils.sphere((2 * R - 1e-8, 0, 0), R, material=plain, fixed=True)])
    O.engines = engines.standard_engines(integrator=False)
    O.dt = 1e-9
    O.step()
    phys = O.interactions[0, 1].phys
    assert phys.sigmaY == AL["yieldStress"] and phys.workOfAdhesion == 0
    assert_allclose(phys.mu, 0.05, rtol=1e-14)
