"""The C++ pure functions of the law (yade_ext._contact_law, the code the Law2 runs) against the
independent closed forms, plus the continuity properties the spec requires."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import _contact_law as cl
from yade_ext import materials

AL, ST = materials.ALUMINIUM, materials.STEEL


def make(p):
    return cl.makePairConstants(R0=p.R0, Estar=p.Estar, Gstar=p.Gstar, sigmaY=p.sigmaY, c2=p.c2, w=p.w, mu=p.mu)


@pytest.fixture(params=[(AL, AL, 50e-6, 50e-6), (AL, ST, 50e-6, 30e-6), (ST, ST, 40e-6, math.inf)], ids=["Al-Al", "Al-St", "St-flat"])
def pair(request):
    m1, m2, R1, R2 = request.param
    return ref.pair_from_materials(R1, R2, m1["young"], m1["poisson"], m2["young"], m2["poisson"], m1["yieldStress"],
                                   m2["yieldStress"], 0.5, 0.5, 0.1, 0.1)


def test_pair_constants(pair):
    k = make(pair)
    assert_allclose(k.yieldOverlap, pair.hy, rtol=1e-13)
    assert_allclose(k.p0, 3 * pair.sigmaY, rtol=1e-15)
    assert_allclose(k.plasticStiff, 6 * math.pi * pair.c2 * pair.sigmaY * pair.R0, rtol=1e-14)  # (2.7)
    assert_allclose(cl.effectiveModulus(AL["young"], AL["poisson"], ST["young"], ST["poisson"]),
                    1 / ((1 - 0.3 ** 2) / 70e9 + (1 - 0.35 ** 2) / 210e9), rtol=1e-14)  # (2.2)
    assert cl.effectiveRadius(50e-6, math.inf) == 50e-6 and cl.effectiveRadius(math.inf, 20e-6) == 20e-6
    assert_allclose(cl.effectiveRadius(50e-6, 30e-6), 50e-6 * 30e-6 / 80e-6, rtol=1e-15)  # (2.1)


def test_branches_pointwise(pair):
    k = make(pair)
    rng = np.random.default_rng(1)
    for h in rng.uniform(0, 20, 200) * pair.hy:
        c = ref.Contact(pair)
        e = c.step(h)
        F, Fcrit, Fad, a, branch, h0, yielded = cl.normalResponse(k, 0.0, False, h)
        assert branch == e["branch"] and yielded == c.yielded
        assert_allclose([F, Fcrit, Fad, a, h0], [e["F"], e["Fcrit"], e["Fad"], e["a"], c.h0], rtol=1e-12, atol=0)
    h0 = 10 * pair.hy
    for h in np.linspace(ref.residual(pair, h0) - pair.hy, h0, 301):
        Fu, au = ref.unloading(pair, h0, h)
        F, a = cl.unloading(k, h0, h)
        assert_allclose([F, a], [Fu, au], rtol=1e-9, atol=1e-12 * ref.plastic(pair, h0))


def test_continuity_at_yield_and_at_unloading_start(pair):
    k = make(pair)
    hy = pair.hy
    # loading force min(Fe, Fp) is continuous at h_y: Fe(h_y) = Fp(h_y)
    assert_allclose(cl.hertzForce(k, hy), cl.plasticForce(k, hy), rtol=1e-13)
    eps = 1e-9 * hy
    below = cl.normalResponse(k, 0.0, False, hy - eps)
    above = cl.normalResponse(k, 0.0, False, hy + eps)
    assert below[4] == 1 and above[4] == 2
    assert_allclose(below[1], above[1], rtol=1e-8)
    # Fu(h0) = F0 = Fp(h0): unloading starts where plastic loading ended
    for h0 in (1.5 * hy, 4 * hy, 30 * hy):
        F0 = cl.plasticForce(k, h0)
        assert_allclose(cl.unloading(k, h0, h0)[0], F0, rtol=1e-14)
        assert_allclose(cl.unloading(k, h0, h0 * (1 - 1e-10))[0], F0, rtol=1e-7)
        # unloading tangent stiffness dFu/dh = 2 E* a (differentiate 2.10-2.11)
        d = 1e-6 * h0
        h = h0 - 0.3 * (h0 - cl.residualOverlap(k, h0))
        slope = (cl.unloading(k, h0, h + d)[0] - cl.unloading(k, h0, h - d)[0]) / (2 * d)
        assert_allclose(slope, 2 * pair.Estar * cl.unloading(k, h0, h)[1], rtol=1e-6)
        # ... and the contact opens at h_res = h0 - 2 p0 a0 / E*
        hres = cl.residualOverlap(k, h0)
        assert cl.unloading(k, h0, hres)[0] < 1e-12 * F0 and cl.unloading(k, h0, hres - 1e-9 * h0)[0] == 0
        assert cl.unloading(k, h0, hres + 1e-6 * h0)[0] > 0


def test_adhesion_jump_at_yield(pair):
    """At yield a^2 jumps from R0 h to 2 c^2 R0 h, so the adhesive term jumps by
    2 sqrt(2 pi w E*) [(2 c^2 R0 h_y)^(3/4) - (R0 h_y)^(3/4)] (contact-law.md keeps this)."""
    k = make(pair)
    hy = pair.hy
    eps = 1e-10 * hy
    F_below = cl.normalResponse(k, 0.0, False, hy - eps)[0]
    F_above = cl.normalResponse(k, 0.0, False, hy + eps)[0]
    jump = 2 * math.sqrt(2 * math.pi * pair.w * pair.Estar) * ((2 * pair.c2 * pair.R0 * hy) ** 0.75 - (pair.R0 * hy) ** 0.75)
    # Fn = Fcrit - Fad: the net force drops by the jump (Fcrit itself is continuous)
    assert_allclose(F_below - F_above, jump, rtol=1e-6)
    assert jump > 0


def test_energies_closed_forms(pair):
    """Elastic energy = integral of the force along the reversible curve; plastic dissipation =
    loading work - recovered work; checked by numerical quadrature of the force itself."""
    from scipy.integrate import quad as _quad

    def quad(f, a, b):
        return _quad(f, a, b, epsabs=0, epsrel=1e-12, limit=200)
    k = make(pair)
    hy = pair.hy
    assert_allclose(cl.elasticEnergy(k, 0.0, False, 0.7 * hy), quad(lambda x: ref.hertz(pair, x), 0, 0.7 * hy)[0], rtol=1e-10)
    h0 = 8 * hy
    hres = ref.residual(pair, h0)
    for h in (h0, 0.5 * (h0 + hres), hres + 0.01 * (h0 - hres)):
        expected = quad(lambda x: ref.unloading(pair, h0, x)[0], hres, h)[0]
        assert_allclose(cl.elasticEnergy(k, h0, True, h), expected, rtol=1e-8)
        # the law's step computes it from the unloading point it found (one asin instead of two): the
        # same closed form to rounding (its s comes from another but equal expression). Near the end of
        # the curve x - s asin(x) - x^3/3 = O(x^5) cancels, so a last bit of s shows at ~1e-12 there
        assert_allclose(cl.elasticEnergyAtResponse(k, h0, True, h), cl.elasticEnergy(k, h0, True, h), rtol=1e-10)
    # off the unloading branch it is the same function: Hertz, and plastic loading past h0 (h0 advances)
    assert cl.elasticEnergyAtResponse(k, 0.0, False, 0.7 * hy) == cl.elasticEnergy(k, 0.0, False, 0.7 * hy)
    assert cl.elasticEnergyAtResponse(k, h0, True, 1.2 * h0) == cl.elasticEnergy(k, 1.2 * h0, True, 1.2 * h0)
    work = quad(lambda x: ref.hertz(pair, x), 0, hy)[0] + quad(lambda x: ref.plastic(pair, x), hy, h0)[0]
    recovered = quad(lambda x: ref.unloading(pair, h0, x)[0], hres, h0)[0]
    assert_allclose(cl.loadingWork(k, h0), work, rtol=1e-10)
    assert_allclose(cl.plasticDissipation(k, h0, True), work - recovered, rtol=1e-8)
    assert cl.plasticDissipation(k, 0.5 * hy, False) == 0


def test_friction_limit_uses_force_without_adhesion(pair):
    k = make(pair)
    h0 = 5 * pair.hy
    h = ref.residual(pair, h0) + 0.05 * (h0 - ref.residual(pair, h0))  # late unloading: tensile with adhesion
    F, Fcrit, Fad, a, *_ = cl.normalResponse(k, h0, True, h)
    assert F < 0 < Fcrit
    assert_allclose(cl.frictionLimit(k, Fcrit), pair.mu * (F + Fad), rtol=1e-12)
    assert_allclose(cl.tangentialStiffness(k, a), 8 * pair.Gstar * a, rtol=1e-14)


def test_critical_time_step_eq_3_3():
    from yade_ext import timestep
    m = AL["density"] * 4 / 3 * math.pi * 50e-6 ** 3
    k = 6 * math.pi * 1.43 * AL["yieldStress"] * 25e-6
    dt = 0.01 * math.sqrt(m / k)
    assert_allclose(cl.criticalTimeStep(m, k), dt, rtol=1e-15)
    assert_allclose(timestep.critical_time_step_from([m, 2 * m], [(AL["yieldStress"], 25e-6, 1.43)]), dt, rtol=1e-15)


def test_a_step_s_outputs_come_back_from_its_carried_history(pair):
    """SphereContactLoop keeps only what a contact carries to the next step and recomputes the step's normal
    outputs for its readers (epa::lastStepOutputs). That is exact only if the normal response at the step's
    overlap, with the history the step left, is the step's own: checked to the bit (==) on every branch and
    transition, with adhesion (w = 0.5 J/m^2): elastic, first yield, plastic loading past h0, unloading and
    reloading below h0, unloading to the end of contact with and without keepSeparated, and a pair apart."""
    k = make(pair)
    hy = k.yieldOverlap
    cases = [(0.0, False, 0.0, h) for h in (0.3 * hy, 0.999 * hy, hy)]                     # virgin, elastic
    cases += [(0.0, False, 0.5 * hy, h) for h in (1.0001 * hy, 3 * hy, 40 * hy)]            # first yield
    cases += [(5 * hy, True, 5 * hy, h) for h in (5 * hy, 5.5 * hy, 60 * hy)]              # plastic (re)loading
    h0 = 20 * hy
    delta = 2 * k.p0 * cl.plasticContactRadius(k, h0) / k.Estar
    cases += [(h0, True, h0, h0 - f * delta) for f in (1e-9, 0.01, 0.3, 0.7, 0.999, 0.9999999)]  # unloading, s in (0, 1)
    cases += [(h0, True, h0 - 0.5 * delta, h0 - f * delta) for f in (0.2, 0.6)]                 # reloading below h0
    cases += [(h0, True, h0 - 0.9 * delta, h0 - 1.2 * delta)]                                    # unloaded past h_res, h > 0
    checked = 0
    for h0_, yielded, prev, h in cases:
        for keep in (False, True):
            status, step, back = cl.stepAndRecompute(k, h0_, yielded, prev, h, keep)
            assert status == 0
            assert back == step, (h0_, yielded, prev, h, keep)
            checked += 1
    # apart: the step opens the contact (no force, the loop keeps only the history) unless keepSeparated
    status, step, back = cl.stepAndRecompute(k, h0, True, h0 - delta, -0.1 * hy, False)
    assert status == 1 and step[2] == 0 and step[6] == 0
    status, step, back = cl.stepAndRecompute(k, h0, True, h0 - delta, -0.1 * hy, True)
    assert status == 0 and back == step and step[2] == 0
    branches = {cl.stepAndRecompute(k, *c)[1][2] for c in cases}
    assert branches == {0, 1, 2, 3} and checked == 2 * len(cases)
