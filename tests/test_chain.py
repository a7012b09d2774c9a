"""1D chains (thesis 3.2, 4.1): conservation laws, an independent wave-speed solution, voids."""
import math
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import analysis, materials, runner
from yade_ext.scenarios import chain

AL = materials.ALUMINIUM


def params(**kw):
    p = dict(chain.DEFAULTS)
    p.update(kw)
    return types.SimpleNamespace(**p)


def test_momentum_changes_only_by_the_dead_end_impulse():
    """Internal contact forces cancel pairwise, so the momentum of particles + loading element
    changes only by the impulse of the dead end: P(n) - P(0) = -dt sum_{k<n} F_wall(k). Exact for
    the leapfrog scheme; checked at every step to 1e-10 of the initial momentum."""
    from yade import O
    p = params(nParticles=12, maxTime=3e-6, stopCriterion="time", sampleEveryStep=True)
    h, s, e, summary = chain.run(p)
    masses = np.array([O.bodies[i].state.mass for i in h["ids"]])
    P = s["velocity"] @ masses + s["tool_v"] * h["mass"]
    impulse = -O.dt * np.concatenate([[0.0], np.cumsum(s["dead_end_force"][:-1])])
    P0 = h["mass"] * p.impactVelocity
    assert np.abs(s["dead_end_force"]).max() > 0, "the wave must reach the dead end in this test"
    assert_allclose(P - P0, impulse, rtol=0, atol=1e-10 * P0)


@pytest.mark.parametrize("adhesion", [False, True])
def test_energy_is_conserved_over_the_run(adhesion):
    """Kinetic (at the force step) + stored + plastic + adhesion energy equals the hammer's initial
    kinetic energy within 1e-4 at every sample of a complete run (to release and beyond)."""
    p = params(nParticles=20, adhesion=adhesion)
    h, s, e, summary = chain.run(p)
    total = e["kinetic"] + e["elasticStored"] + e["plasticDissipation"] + e["adhesionWork"]
    err = np.abs(total - h["e0"]) / h["e0"]
    assert err.max() < 1e-4
    assert summary["energy_balance_rel_error"] < 1e-4
    assert summary["release_time_s"] is not None and summary["final_loading_element_velocity_m_s"] < 0


def test_elastic_chain_wave_travels_at_nesterenko_speed():
    """Below yield the chain is Hertzian: the impact of a light striker forms Nesterenko's solitary
    wave, whose speed for the maximum contact force F_m is
    V_s = 0.6802 (2E / (a rho^(3/2) (1 - nu^2)))^(1/3) F_m^(1/6)
    (Nesterenko, Dynamics of Heterogeneous Materials, 2001, ch. 1; derivation in
    yade_ext.analysis.hertz_solitary_wave_speed). The measured front speed (fit over particles
    20-45) must match within 3 %, the accuracy of the long-wave approximation for a discrete chain."""
    from yade import O
    from yade.wrapper import PyRunner
    n, v = 60, 0.2
    mass_ratio = 1.0  # striker of one particle mass
    m = AL["density"] * 4 / 3 * math.pi * 50e-6 ** 3
    energy = 0.5 * mass_ratio * m * v ** 2 / (n * m * 1e3)
    p = params(nParticles=n, impactVelocity=v, compactionEnergy=energy, sampleInterval=5e-9, stopCriterion="time", maxTime=12e-6)
    h = chain.build(p)
    ids = h["ids"]
    window = set(range(ids[20], ids[45]))
    peak = {}

    def track():
        for I in O.interactions:
            if I.isReal and I.id1 in window and I.id2 in window:
                f = I.phys.normalForce.norm()
                if f > peak.get((I.id1, I.id2), 0.0):
                    peak[(I.id1, I.id2)] = f
    O.engines = O.engines[:-1] + [PyRunner(command="_nesterenko_track()", iterPeriod=2)] + O.engines[-1:]
    import __main__
    __main__._nesterenko_track = track  # PyRunner commands run in __main__
    runner.run_steps(int(p.maxTime / O.dt))
    s = h["series"].arrays()
    front = analysis.shock_front(s["fx"][:, :n])
    speed = analysis.front_speed_fit(s["t"], front, h["x0"], 20, 45)
    assert not any(I.phys.yielded for I in O.interactions if I.isReal), "must stay elastic"
    F_m = np.median(list(peak.values()))
    expected = analysis.hertz_solitary_wave_speed(F_m, 2 * 50e-6, AL["young"], AL["poisson"], AL["density"])
    # the explicit Daraio et al. (2006) form of the same formula
    alt = 0.6802 * (2 * AL["young"] / (100e-6 * AL["density"] ** 1.5 * (1 - AL["poisson"] ** 2))) ** (1 / 3) * F_m ** (1 / 6)
    assert_allclose(expected, alt, rtol=1e-3)
    print(f"Nesterenko: measured {speed:.2f} m/s, predicted {expected:.2f} m/s for F_m = {F_m:.4e} N")
    assert_allclose(speed, expected, rtol=0.03)


def test_void_closes_before_the_chain_beyond_moves():
    """A gap before particle 11: particles 11.. stay exactly at rest until the gap closes."""
    gap = 5e-6
    p = params(nParticles=20, voids=f"{gap}@11", sampleInterval=10e-9, stopCriterion="time", maxTime=8e-6)
    h, s, e, summary = chain.run(p)
    x, v = s["x"], s["velocity"]
    R = p.radius
    g = x[:, 10] - x[:, 9] - 2 * R
    assert_allclose(g[0], gap, rtol=1e-12)
    closed = np.where(g <= 0)[0]
    assert len(closed) > 0, "the void must close within the run"
    k = closed[0]
    assert np.all(v[:k, 10:] == 0) and np.all(x[:k, 10:] == x[0, 10:])
    assert np.abs(v[k + 5:, 10]).max() > 0
    assert v[k - 1, 9] > 0  # particle 10 was moving into the gap


def test_bad_chain_parameters_are_named():
    for kw, msg in [(dict(nParticles=1), "nParticles"), (dict(steel="0-3"), "steel|index"), (dict(voids="1e-6@1"), "voids"),
                    (dict(sizes="-1@3"), "sizes"), (dict(stopCriterion="never"), "stopCriterion"), (dict(compactionEnergy=0.0), "compactionEnergy"),
                    (dict(steelFraction=1.5), "steelFraction")]:
        with pytest.raises(ValueError, match=msg):
            chain.build(params(**kw))
