"""Shock-front speeds of short and long chains (yade_ext.analysis.shock_speeds): every speed is either
reported and consistent with a front tracked independently, or None with a reason.

Independent front: the particle velocities (thesis 4.1: the incident wave brings a particle to about
the loading element's velocity, the wave reflected at the dead end brings it back to about zero). The
incident wave reaches particle i when its velocity first reaches half the impact velocity, the
reflected wave when it first falls below half again (extrapolated to particle 1, which the loading
element keeps pushing). The distances are those the analysis uses
(between the centres of the turning particles), so the two speeds must agree within the resolution
of the two trackers (a sample and the rise time of a particle: 5 %).

Other checks: the plain aluminium chain's first pass travels at the plastic-chain speed
2R sqrt(k/m) (k of eq. 2.7, yade_ext.timestep) within 6 % (the first contacts at the loading
element take a while to yield, which lowers the mean speed of the shortest chains by ~5 %); the
first-cycle speed, corrected for the path the front travels unseen at the dead end (from the
turning particle to the wall and back: the max-force particle stays there while the wave reflects),
agrees with the first-pass speed within 5 %. Chains of 10 to 100 particles, with and without
adhesion, and with a void at mid-chain, each run just past its first cycle (a few seconds)."""
import math
import types

import numpy as np
import pytest

from yade_ext import analysis, materials, timestep
from yade_ext.scenarios import chain

AL = materials.ALUMINIUM
R = chain.DEFAULTS["radius"]
T_PARTICLE = timestep.plastic_wave_transit_time(R, AL["density"], AL["yieldStress"])  # 2R / (2R sqrt(k/m))
PLASTIC_CHAIN_SPEED = 2 * R / T_PARTICLE
VOID_GAP = 5e-6


def run_chain(n, adhesion, void):
    # a first cycle takes ~2 n particle transits (longer with adhesion): run a bit past it
    p = dict(chain.DEFAULTS, nParticles=n, adhesion=adhesion, stopCriterion="time", maxTime=(2.8 * n + 8) * T_PARTICLE)
    if void:
        p["voids"] = f"{VOID_GAP}@{n // 2 + 1}"
    h, s, e, summary = chain.run(types.SimpleNamespace(**p))
    return h, s, summary


def velocity_front(t, v, v0):
    """(time the incident wave reaches each particle, time the reflected wave reaches it), from
    the particle velocities; NaN where it does not happen in the run."""
    n = v.shape[1]
    t_in, t_back = np.full(n, np.nan), np.full(n, np.nan)
    for i in range(n):
        up = np.where(v[:, i] >= v0 / 2)[0]
        if len(up):
            t_in[i] = t[up[0]]
            down = np.where(v[up[0]:, i] < v0 / 2)[0]
            if len(down):
                t_back[i] = t[up[0] + down[0]]
    return t_in, t_back


CASES = [(n, adhesion, void) for n in (10, 20, 50, 100) for adhesion, void in ((False, False), (True, False), (False, True))]


@pytest.mark.parametrize("n,adhesion,void", CASES, ids=lambda c: str(c))
def test_speeds_are_followed_or_none_with_a_reason(n, adhesion, void):
    h, s, summary = run_chain(n, adhesion, void)
    v_pass, v_cycle = summary["shock_speed_first_pass_m_s"], summary["shock_speed_first_cycle_m_s"]
    ev, x0 = summary["shock_events_s"], h["x0"]
    for v, reason in ((v_pass, summary["shock_speed_first_pass_reason"]), (v_cycle, summary["shock_speed_first_cycle_reason"])):
        assert (v is None) == bool(reason), (v, reason)  # a reason exactly when a speed is missing
    if not void:
        # homogeneous chains: the front can be followed over the whole cycle, both speeds reported
        assert v_pass is not None and v_cycle is not None, summary["shock_speed_first_cycle_reason"]
    t_in, t_back = velocity_front(s["t"], s["velocity"], summary["impact_velocity_m_s"])
    print(f"n={n} adhesion={adhesion} void={void}: pass {v_pass}, cycle {v_cycle}; "
          f"{summary['shock_speed_first_pass_reason'] or ''} {summary['shock_speed_first_cycle_reason'] or ''}")
    if v_pass is not None:
        i_pass = ev["pass_turn_index"]
        d_pass = x0[i_pass] - x0[0]
        independent = d_pass / (t_in[i_pass] - t_in[0])
        print(f"  pass: velocity-tracked {independent:.1f} m/s, plastic-chain {PLASTIC_CHAIN_SPEED:.1f} m/s")
        assert v_pass == pytest.approx(independent, rel=0.05)
        if not adhesion and not void:
            assert v_pass == pytest.approx(PLASTIC_CHAIN_SPEED, rel=0.06)
    if v_cycle is not None:
        i_pass, i_back = ev["pass_turn_index"], ev["cycle_turn_index"]
        d_cycle = (x0[i_pass] - x0[0]) + (x0[i_pass] - x0[i_back])
        # particle 1 is pushed on by the loading element and barely slows down: the reflected wave's
        # arrival there is extrapolated from its arrivals at the particles of the front half
        near = np.arange(i_back + 1, max(i_back + 4, n // 2))
        near = near[np.isfinite(t_back[near])]
        assert len(near) >= 3, "the reflected wave must reach the front half in the run"
        slope, intercept = np.polyfit(x0[near], t_back[near], 1)
        independent = d_cycle / (slope * x0[i_back] + intercept - t_in[0])
        wall = x0[-1] + R
        unseen = 2 * (wall - x0[i_pass])
        print(f"  cycle: velocity-tracked {independent:.1f} m/s, corrected for the dead end {v_cycle * (d_cycle + unseen) / d_cycle:.1f} m/s")
        assert v_cycle == pytest.approx(independent, rel=0.05)
        assert v_cycle * (d_cycle + unseen) / d_cycle == pytest.approx(v_pass, rel=0.05)


def test_short_adhesive_chain_first_cycle_is_not_a_spike():
    """The reported case: 20 particles with adhesion gave 1349 m/s for the first cycle against 730
    m/s for the first pass. While the wave reflects at the dead end the front's force dips and for
    two samples the largest force is at particles 7 and 1 (the loading element's contact), which
    passed for the front's return. Those samples are spikes: the cycle now ends when the front
    really comes back, about twice the pass time after the impact."""
    h, s, summary = run_chain(20, True, False)
    ev = summary["shock_events_s"]
    assert summary["shock_speed_first_cycle_m_s"] < summary["shock_speed_first_pass_m_s"]
    t_pass, t_cycle = ev["t_first_pass"] - ev["t_impact"], ev["t_first_cycle"] - ev["t_impact"]
    assert 1.8 < t_cycle / t_pass < 2.3


def test_spikes_and_fallbacks_on_a_synthetic_front():
    """remove_spikes drops up to SPIKE_WINDOW samples elsewhere and keeps steps; a front that falls
    back by more than the end tolerance is not followed (None, with the particle and time)."""
    n = 40
    x0 = np.arange(n) * 2 * R
    go = list(range(0, n - 1)) + [n - 2] * 3
    back = list(range(n - 2, -1, -1))
    front = np.array(go + back)
    spiky = front.copy()
    spiky[len(go) + 2: len(go) + 4] = [0, 5]  # two samples at the loading element, as in the reported case
    t = np.arange(len(front)) * 50e-9
    v_clean = analysis.shock_speeds(t, front, x0)
    v_spiky = analysis.shock_speeds(t, spiky, x0)
    assert v_clean[:2] == v_spiky[:2]
    assert v_clean[0] == pytest.approx((n - 2) * 2 * R / ((n - 2) * 50e-9))
    stepped = front.copy()
    stepped[10:20] = 30  # a stretch the front crosses at once (e.g. a steel cluster): a step, kept
    assert analysis.remove_spikes(stepped)[10:20].tolist() == [30] * 10
    fell = np.array(list(range(0, 21)) + list(range(20, 0, -1)) + list(range(1, n - 1)) + back)  # back from index 20 to 1 (a void)
    v, c, ev = analysis.shock_speeds(np.arange(len(fell)) * 50e-9, fell, x0)
    assert v is None and c is None
    assert "fell back from particle 21 to 2" in ev["first_pass_reason"] and ev["first_cycle_reason"].startswith("no first pass")
