"""Analysis shared by the scenarios: shock front tracking and wave speeds.

Shock front (thesis 4.1): at each sampled time, the particle with the largest ``|net force|``.
Shock velocity: the speed of that front. Mean speeds reported:

- first forward pass: distance between the centres of the particle hit first and of the particle
  where the front turns back near the dead end, divided by the time between the first sample with a
  force (impact) and the turning point;
- first compaction cycle (forward to the dead end and back, thesis 4.1): the distance travelled
  forward and back to the front's turning point near particle 1, divided by the time from the
  impact to that turning point.

The resolution is the sampling interval (sampleInterval); the relative error is about
sampleInterval / pass time. A pass or cycle that is not completed in the run, or over which the
front could not be followed (:func:`shock_speeds`: it moved back by more than the end tolerance, as
when a reflection at a void or an inhomogeneity carries the largest force), is reported as None
with its reason. Short-lived maxima elsewhere (a few samples at the loading element's contact while
the front's own amplitude dips at the dead end) are removed first (:func:`remove_spikes`): taken
for the front, such a spike in a short chain could pass for its return to particle 1.
"""
import numpy as np


def shock_front(net_force, rel_threshold=1e-3):
    """Index of the particle with the largest ``|net force|`` per sample, -1 where no force acts
    (max ``|F|`` below rel_threshold of the run's maximum)."""
    a = np.abs(np.asarray(net_force))
    front = a.argmax(axis=1)
    peak = a.max(axis=1)
    front[peak <= rel_threshold * peak.max()] = -1
    return front


#: Spikes (:func:`remove_spikes`): at most this many consecutive samples with the largest force
#: elsewhere, more than SPIKE_DEVIATION particles away from the front.
SPIKE_WINDOW = 3
SPIKE_DEVIATION = 2


def remove_spikes(front, window=SPIKE_WINDOW, max_deviation=SPIKE_DEVIATION):
    """The front indices with spikes set to -1: samples more than ``max_deviation`` particles away
    from the median front of the ``2 window + 1`` samples around them (samples with a force only).
    A travelling front, its turning points and its steps (e.g. across a steel cluster, whose nearly
    equal forces move the maximum from one end to the other) are kept; a maximum that is elsewhere
    for at most ``window`` consecutive samples (the loading element's contact, noise while the
    front's own amplitude dips at a reflection) is removed."""
    front = np.asarray(front)
    out = front.copy()
    active = np.where(front >= 0)[0]
    f = front[active]
    for j in range(len(active)):
        med = np.median(f[max(0, j - window): j + window + 1])
        if abs(f[j] - med) > max_deviation:
            out[active[j]] = -1
    return out


def _largest_fallback(front, first, last, direction):
    """Largest distance (in particles) the front fell back against ``direction`` (+1: towards the
    dead end) behind the farthest point it had reached, over samples first..last (spikes, -1,
    skipped); returns (fallback, sample where it happened, farthest index reached by then)."""
    sel = first + np.where(front[first:last + 1] >= 0)[0]
    if len(sel) == 0:
        return 0, first, None
    g = direction * front[sel]
    reached = np.maximum.accumulate(g)
    k = int(np.argmax(reached - g))
    return int(reached[k] - g[k]), int(sel[k]), int(direction * reached[k])


def shock_speeds(t, front, x0, end_tolerance=None, spike_window=SPIKE_WINDOW, spike_deviation=SPIKE_DEVIATION):
    """(first-pass speed, first-cycle speed, dict of events) from the front indices.

    Spikes are removed first (:func:`remove_spikes`). The front may turn back one or two particles
    before the very last one (the particle at the dead end shares its load with the wall), so a
    pass ends at its turning point: the largest index reached once the front has come within
    ``end_tolerance`` particles (default max(2, N/20)) of the end; the cycle ends at the smallest
    index reached once it has come back within that many particles of particle 1. Speeds are the
    distances between the centres travelled divided by the times from the impact.

    A speed is reported only if the front was followed over it: while going to the dead end it
    never fell back by more than ``end_tolerance`` particles behind the farthest point it had
    reached, and while coming back never moved forward by more than that behind the point nearest
    particle 1 it had reached. Otherwise another wave (reflected at a void or an inhomogeneity) or
    the loading element's contact carries the largest force, and the turning point may not be the
    front's. The dict gives the times and indices of the turning points of the speeds reported and,
    for a speed not reported (None), the reason (``first_pass_reason``, ``first_cycle_reason``)."""
    t = np.asarray(t)
    x0 = np.asarray(x0)
    n = len(x0)
    tol = max(2, n // 20) if end_tolerance is None else end_tolerance
    events = {"t_impact": None, "t_first_pass": None, "t_first_cycle": None, "pass_turn_index": None, "cycle_turn_index": None,
              "first_pass_reason": None, "first_cycle_reason": None}
    front = remove_spikes(front, spike_window, spike_deviation)

    def no_pass(reason):
        events.update(t_first_pass=None, pass_turn_index=None, first_pass_reason=reason, first_cycle_reason="no first pass: " + reason)
        return None, None, events

    active = np.where(front >= 0)[0]
    if len(active) == 0:
        return no_pass("no force recorded")
    s0 = active[0]
    events["t_impact"] = float(t[s0])
    # a pass is recognised only after the front was seen mid-chain
    mid = np.where((front[s0:] > tol) & (front[s0:] < n - 1 - tol) & (front[s0:] >= n // 2))[0]
    near_end = np.where(front[s0 + mid[0]:] >= n - 1 - tol)[0] if len(mid) else []
    if len(near_end) == 0:
        return no_pass("the front did not reach the dead end within the run")
    a = s0 + mid[0] + near_end[0]
    leave = np.where(front[a:] < n - 1 - tol)[0]
    b = a + leave[0] if len(leave) else len(front)
    s_pass = a + int(np.argmax(front[a:b]))
    i_pass = int(front[s_pass])
    events.update(t_first_pass=float(t[s_pass]), pass_turn_index=i_pass)
    fallback, k, reached = _largest_fallback(front, s0, s_pass, +1)
    if fallback > tol:
        return no_pass(f"front not followed: it fell back from particle {reached + 1} to {front[k] + 1} at t = {t[k] * 1e6:.3f} us "
                       f"before reaching the dead end (more than {tol} particles: another wave or the loading element's contact "
                       f"carries the largest force)")
    d_pass = abs(x0[i_pass] - x0[front[s0]])
    v_pass = float(d_pass / (t[s_pass] - t[s0]))

    def no_cycle(reason):
        events.update(t_first_cycle=None, cycle_turn_index=None, first_cycle_reason=reason)
        return v_pass, None, events

    mid = np.where((front[b:] > tol) & (front[b:] <= n // 2))[0] if b < len(front) else []
    near_start = np.where((front[b + mid[0]:] >= 0) & (front[b + mid[0]:] <= tol))[0] if len(mid) else []
    if len(near_start) == 0:
        return no_cycle("the front did not come back to particle 1 within the run")
    c = b + mid[0] + near_start[0]
    leave = np.where(front[c:] > tol)[0]
    e = c + leave[0] if len(leave) else len(front)
    s_back = c + int(np.argmin(np.where(front[c:e] >= 0, front[c:e], n)))
    i_back = int(front[s_back])
    events.update(t_first_cycle=float(t[s_back]), cycle_turn_index=i_back)
    fallback, k, reached = _largest_fallback(front, s_pass, s_back, -1)
    if fallback > tol:
        return no_cycle(f"front not followed: coming back it moved forward again from particle {reached + 1} to {front[k] + 1} "
                        f"at t = {t[k] * 1e6:.3f} us (more than {tol} particles: another wave or the loading element's contact "
                        f"carries the largest force)")
    d_cycle = d_pass + abs(x0[i_pass] - x0[i_back])
    return v_pass, float(d_cycle / (t[s_back] - t[s0])), events


def front_speed_fit(t, front, x0, first, last):
    """Least-squares speed of the front while it moves from particle index ``first`` to ``last``
    during its first forward pass (for a steady wave such as a Hertzian solitary wave)."""
    t = np.asarray(t)
    x0 = np.asarray(x0)
    active = np.where(front >= 0)[0]
    s = active[0]
    reached = np.where(front[s:] >= last)[0]
    if len(reached) == 0:
        raise ValueError(f"the front never reached particle {last}")
    stop = s + reached[0]
    sel = np.arange(s, stop + 1)
    sel = sel[(front[sel] >= first) & (front[sel] <= last)]
    if len(sel) < 3:
        raise ValueError("too few samples on the fitted stretch; reduce sampleInterval")
    slope, _ = np.polyfit(t[sel], x0[front[sel]], 1)
    return float(slope)


def hertz_solitary_wave_speed(F_max, diameter, young, poisson, density):
    """Speed of Nesterenko's solitary wave in a chain of identical Hertzian spheres (V. F. Nesterenko,
    Dynamics of Heterogeneous Materials, Springer 2001, ch. 1; long-wave limit):
    V_s = (2/sqrt(5)) c xi_m^(1/4), c^2 = 2E / (pi rho (1 - nu^2)), xi_m = delta_m / a with the
    maximum contact force F_max = A delta_m^(3/2), A = E sqrt(a) / (3 (1 - nu^2)) (Hertz, eq. 2.4
    with R0 = a/4). Equivalently V_s = 0.6802 (2E / (a rho^(3/2) (1 - nu^2)))^(1/3) F_max^(1/6)."""
    A = young * np.sqrt(diameter) / (3 * (1 - poisson ** 2))
    delta_m = (F_max / A) ** (2.0 / 3.0)
    c = np.sqrt(2 * young / (np.pi * density * (1 - poisson ** 2)))
    return float(2 / np.sqrt(5) * c * (delta_m / diameter) ** 0.25)
