"""Impact against press at equal final density (issue 23).

Jonsén et al. (2007, water-atomised iron, Hydropulsor) report that high-velocity compacts need a
lower ejection force and reach a higher density at equal energy than quasi-static ones. To test it
here, an impact compact (``mode='impact'``, unloaded and ejected) is compared with a press compact
(``mode='quasistatic'``) of the SAME fill (the fill cache key holds no mode) and the same final,
unloaded relative density: the press's ``targetDensity`` (the density at which the upper punch
turns back) is found by a secant iteration on the press's final density (:func:`find_target`).

Pure numpy here (tested without YADE) but :func:`compare`, which runs the compacts with
:func:`~yade_ext.scenarios.die3d.run` (each one a fresh scene: die3d.build resets O).
"""
import math
import types

import numpy as np

from ... import params
from .parameters import DEFAULTS as DIE_DEFAULTS, PARAMETER_RANGES

#: ``|D_final(press) - D_final(impact)|`` accepted: about what the time step alone moves the final density
#: (0.0016 for the 300-particle impact compact between time-step factors 0.01 and 0.05), 1 % of a 5 J/g
#: stroke's density gain there (0.48 -> 0.63)
DEFAULT_TOLERANCE = 0.002
#: press runs of the target iteration at most (each one a full press, unloading and ejection)
DEFAULT_MAX_PRESS_RUNS = 4
#: the press's targetDensity stays in this interval (parameters.py: targetDensity in (0, 1))
TARGET_BOUNDS = (0.3, 0.97)


#: scripts/impact_vs_press.py's parameters: the die's, an impact unloaded and ejected, and the iteration's
DEFAULTS = params.Defaults(DIE_DEFAULTS, mode="impact", eject=True, checkpointInterval=0.0, vtkSnapshots=False,
                           densityTolerance=DEFAULT_TOLERANCE, maxPressRuns=DEFAULT_MAX_PRESS_RUNS)
DEFAULTS.ranges = dict(PARAMETER_RANGES, densityTolerance=params.interval(0, 0.05, low_open=True),
                       maxPressRuns=params.interval(1, 8, integer=True))
#: the parameters of the comparison itself, not of the die's runs
OWN_PARAMETERS = ("densityTolerance", "maxPressRuns")


class TargetOutOfReach(RuntimeError):
    """The press cannot be given the wanted final density within the bounds or the runs allowed."""


def specific_work(gap, force, mass_kg):
    """Cumulative work of the upper punch on the compact per powder mass [J/g] along a press curve:
    W_i = sum over samples of the trapezoid 1/2 (F_j + F_j+1) (gap_j - gap_j+1) / m, i.e. the integral
    of F (-dz) of the punch moving down (the lower punch fixed: the gap's change is the upper punch's
    travel). ``force`` is the compact's force on the upper punch (> 0 pressing)."""
    gap, force = np.asarray(gap, dtype=float), np.asarray(force, dtype=float)
    if gap.shape != force.shape or gap.ndim != 1:
        raise ValueError(f"gap and force: one-dimensional series of the same length (got {gap.shape}, {force.shape})")
    if not mass_kg > 0:
        raise ValueError(f"mass_kg={mass_kg!r}: the powder mass must be positive")
    steps = 0.5 * (force[1:] + force[:-1]) * (gap[:-1] - gap[1:])
    return np.concatenate([[0.0], np.cumsum(steps)]) / (mass_kg * 1e3)


def press_curve(series, summary):
    """The press's loading from the recorder (0.2 µs samples; a state sample every 1 µs would miss
    the curve's start): relative density, upper-punch pressure [Pa] and cumulative specific work
    [J/g] up to the end of the loading phase."""
    t_end = next(ph["t_end_s"] for ph in summary["phases"] if ph["name"] == "loading")
    keep = np.asarray(series["rec_t"]) <= t_end
    gap, force = np.asarray(series["rec_gap"])[keep], np.asarray(series["rec_upper_force"])[keep]
    A = summary["die_area_m2"]
    return dict(density=summary["solid_volume_m3"] / (A * gap), pressure_Pa=force / A,
                specific_work_J_per_g=specific_work(gap, force, summary["powder_mass_kg"]))


def at_work(curve, work):
    """The press curve's density where its cumulative specific work reaches ``work`` [J/g], None
    beyond its end."""
    W = curve["specific_work_J_per_g"]
    if work > W[-1]:
        return None
    return float(np.interp(work, W, curve["density"]))


def first_guess(final_density, springback):
    """The press target giving ``final_density`` after unloading, if the press compact springs back
    as the impact one did: D_final = D_target / (1 + springback) (the height grows by the springback
    at constant mass and cross-section)."""
    return final_density * (1.0 + springback)


def find_target(evaluate, goal, guess, tolerance=DEFAULT_TOLERANCE, max_runs=DEFAULT_MAX_PRESS_RUNS,
                bounds=TARGET_BOUNDS):
    """The press target x with ``|evaluate(x)[0] - goal| <= tolerance``: ``evaluate(x)`` runs the press
    to x and returns (final density, anything). From ``guess``, a step of slope one (D_final grows
    about as the target), then secant steps kept inside a bracket once there is one (bisection when
    the secant leaves it). Returns dict(target, final_density, result, history=[(x, D_final)]).
    TargetOutOfReach when the goal lies beyond what ``bounds`` give or ``max_runs`` runs did not
    converge (with the runs in the message)."""
    if not tolerance > 0:
        raise ValueError(f"tolerance={tolerance!r}: must be > 0")
    if not (isinstance(max_runs, int) and max_runs >= 1):
        raise ValueError(f"max_runs={max_runs!r}: must be an integer >= 1")
    lo, hi = bounds
    history, results = [], []

    def run(x):
        d, res = evaluate(x)
        history.append((float(x), float(d)))
        results.append(res)
        return d - goal

    def done(k):
        return dict(target=history[k][0], final_density=history[k][1], result=results[k], history=list(history),
                    results=list(results))

    def closer(run_, side):  # the run closest to the goal on its side (below: f < 0, above: f > 0)
        return run_ if side is None or abs(run_[1]) < abs(side[1]) else side

    x = min(max(guess, lo), hi)
    f = run(x)
    xp = fp = None  # the previous run (the secant's other point)
    below = above = None  # the closest runs under and over the goal: a bracket once both exist
    while True:
        if f < 0:
            below = closer((x, f), below)
        elif f > 0:
            above = closer((x, f), above)
        if abs(f) <= tolerance:
            return done(len(history) - 1)
        if len(history) >= max_runs:
            raise TargetOutOfReach(f"no press target within {max_runs} runs gives the final density {goal:.4f} "
                                   f"+- {tolerance}: (target, final density) = {_runs(history)}")
        slope = (f - fp) / (x - xp) if xp is not None and x != xp else 0.0
        # D_final grows with the target: a secant slope <= 0 is the runs' scatter; take slope one then
        x_new = x - f / slope if slope > 0 else x - f
        if below is not None and above is not None and not min(below[0], above[0]) < x_new < max(below[0], above[0]):
            x_new = 0.5 * (below[0] + above[0])
        if (x_new >= hi and x == hi) or (x_new <= lo and x == lo):
            raise TargetOutOfReach(f"the final density {goal:.4f} is out of the press's reach: target {x} (the bound "
                                   f"of {bounds}) gives {goal + f:.4f}; runs {_runs(history)}")
        xp, fp = x, f
        x = min(max(x_new, lo), hi)
        f = run(x)


def _runs(history):
    return ", ".join(f"({x:.4f}, {d:.4f})" for x, d in history)


def springback(summary):
    """Relative height recovery from the smallest gap to the unloaded one, H_unloaded / H_min - 1 =
    D_max / D_final - 1 (constant mass and cross-section), from the state samples; the summary's
    ``springback`` is the same recovery read from the recorder's finer press curve (until session 11
    its last sample could hold the ejection's 20 R lift of the upper punch: 0.82 instead of 0.018;
    output._press_curve now stops before it). An impact's includes the punch's rebound in the stroke."""
    return summary["max_relative_density"] / summary["final_relative_density"] - 1.0


def unloading_springback(summary):
    """The part of :func:`springback` recovered in the unloading: from the compact at rest under the
    held punch (an impact's last stroke end) or at the press's turning point to the unloaded one."""
    ends = summary.get("stroke_relative_densities") or []
    if summary["mode"] == "impact" and ends and ends[-1] is None:
        return None  # the stroke's density is not the compact's (its reason is in the summary)
    loaded = ends[-1] if summary["mode"] == "impact" and ends else summary["max_relative_density"]
    return loaded / summary["final_relative_density"] - 1.0


def linear_at(xs, ys, x):
    """y at ``x`` on the line through the two points (xs, ys) closest to ``x`` in xs (an interpolation
    between press runs that bracket x, else a short extrapolation); None with fewer than two
    distinct xs."""
    pts = sorted(zip(xs, ys), key=lambda q: abs(q[0] - x))
    other = next((q for q in pts[1:] if q[0] != pts[0][0]), None)
    if other is None:
        return None
    (x1, y1), (x2, y2) = pts[0], other
    return float(y1 + (y2 - y1) * (x - x1) / (x2 - x1))


def radial_std_over_mean(summary):
    """Std / mean of the final radial ring densities (rings of equal width, unweighted, as the
    axial slices' std / mean)."""
    rings = np.asarray(summary["final_ring_relative_density"], dtype=float)
    return float(np.std(rings) / np.mean(rings))


def residual_radial_stress(summary):
    """Mean normal stress of the compact on the die wall in the steady ejection [Pa]: the die wall's
    sliding friction force / (mu x wall area of the compact), wall area = perimeter x height, the
    perimeter that of the circle of the die's area (a 48-gon's differs by 0.07 %). The ejection
    force is the Coulomb friction of this stress: what the unloading path leaves of the radial
    stress sets it. None without an ejection or wall friction."""
    f = summary.get("ejection_die_wall_sliding_force_N")
    mu = summary["parameters"]["wallFriction"]
    if f is None or not mu > 0 or summary["parameters"]["wallFrictionLaw"] != "constant":
        return None
    A = summary["die_area_m2"]
    height = summary["solid_volume_m3"] / (A * summary["final_relative_density"])
    return float(f / (mu * 2.0 * math.sqrt(math.pi * A) * height))


#: the table's rows: (name, how to read it from a summary with its specific energy added)
QUANTITIES = (
    ("final_relative_density", lambda s: s["final_relative_density"]),
    ("max_relative_density", lambda s: s["max_relative_density"]),
    ("specific_energy_J_per_g", lambda s: s["specific_energy_J_per_g"]),
    ("max_upper_punch_pressure_MPa", lambda s: s["max_upper_punch_pressure_Pa"] * 1e-6),
    ("ejection_force_N", lambda s: s["ejection_force_N"]),
    ("ejection_sliding_force_N", lambda s: s["ejection_sliding_force_N"]),
    ("residual_radial_stress_MPa", lambda s: None if residual_radial_stress(s) is None else residual_radial_stress(s) * 1e-6),
    ("springback", springback),
    ("springback_unloading", unloading_springback),
    ("springback_recorder", lambda s: s["springback"]),  # the summary's: equal to springback since session 11
    ("axial_density_std_over_mean", lambda s: s["axial_density_std_over_mean"]),
    ("radial_density_std_over_mean", radial_std_over_mean),
    # where the energy went (the run's end, ejection included): the law's plastic work, Coulomb friction
    ("plastic_dissipation_J_per_g", lambda s: s["energies_final_J"]["plasticDissipation"] / (s["powder_mass_kg"] * 1e3)),
    ("friction_dissipation_J_per_g", lambda s: s["energies_final_J"]["frictionDissipation"] / (s["powder_mass_kg"] * 1e3)),
    ("energy_balance_rel_error", lambda s: s["energy_balance_rel_error"]),
)


def comparison_table(impact, press):
    """{quantity: dict(impact, press, ratio impact / press)} of two summaries (each with
    ``specific_energy_J_per_g``: the impact's hammer input, the press's loading work); the ratio is
    None where a value is None or the press's is 0."""
    table = {}
    for name, read in QUANTITIES:
        a, b = read(impact), read(press)
        ratio = None if a is None or b is None or b == 0 else a / b
        table[name] = dict(impact=a, press=b, ratio=ratio)
    return table


def impact_parameters(p):
    """The impact run's parameters: ``p`` with unload and eject on; ValueError naming ``mode`` if it
    is not 'impact'."""
    if p.mode != "impact":
        raise ValueError(f"parameter mode={p.mode!r}: the impact side of the comparison needs mode='impact'")
    return types.SimpleNamespace(**dict(vars(p), unload=True, eject=True))


def press_parameters(p, target):
    """The press run of the impact parameters ``p``: the same fill, die, materials, time step and
    tooling speeds, quasi-static to ``target`` (no pressure target, no precompaction), unloaded
    and ejected."""
    return types.SimpleNamespace(**dict(vars(p), mode="quasistatic", targetDensity=float(target), targetPressure=0.0,
                                        precompactDensity=0.0, doubleActing=False, unload=True, eject=True))


def _completed(summary, what):
    if not summary["completed"]:
        raise RuntimeError(f"the {what} run did not complete: {summary['unfinished_phases']}")
    return summary


def _print(text):
    print(text, flush=True)


def compare(p, tolerance=DEFAULT_TOLERANCE, max_press_runs=DEFAULT_MAX_PRESS_RUNS, run=None, report=_print):
    """Run the impact compact of ``p`` (mode='impact'), then press compacts of the same fill until
    one has the impact's final density within ``tolerance`` (:func:`find_target`, first guess
    corrected by the impact's springback). Returns dict(table, impact, press, target, press_curve,
    impact_series, equal_energy). ``run``: die3d.run by default (tests pass another); ``report``
    receives a line after each run."""
    if not tolerance > 0:
        raise ValueError(f"parameter densityTolerance={tolerance!r}: must be > 0")
    if not (isinstance(max_press_runs, int) and max_press_runs >= 1):
        raise ValueError(f"parameter maxPressRuns={max_press_runs!r}: must be an integer >= 1")
    if run is None:
        from .run import run
    p_impact = impact_parameters(p)
    _, s_imp, _, impact = run(p_impact)
    impact = _completed(impact, "impact")
    impact["specific_energy_J_per_g"] = impact["cumulative_energy_J_per_g"][-1]  # the hammers' input
    report(f"impact_vs_press: impact {impact['specific_energy_J_per_g']:.3g} J/g: density {impact['max_relative_density']:.4f} "
           f"peak, {impact['final_relative_density']:.4f} unloaded (springback {springback(impact):.4f})")

    def press(target):
        _, series, _, summary = run(press_parameters(p_impact, target))
        summary = _completed(summary, f"press (targetDensity={target:.4f})")
        curve = press_curve(series, summary)
        summary["specific_energy_J_per_g"] = float(curve["specific_work_J_per_g"][-1])
        report(f"impact_vs_press: press to {target:.4f}: {summary['final_relative_density']:.4f} unloaded "
               f"(goal {goal:.4f}), {summary['specific_energy_J_per_g']:.3g} J/g")
        return summary["final_relative_density"], (summary, curve)

    goal = impact["final_relative_density"]
    found = find_target(press, goal, first_guess(goal, springback(impact)), tolerance, max_press_runs)
    press_summary, curve = found["result"]
    energy = impact["specific_energy_J_per_g"]
    # Jonsén's "better density at equal energy": the press's loaded density at the impact's energy (its
    # loading curve) and its final density at that energy and its work at the impact's final density
    # (the line through the two press runs nearest: D_final and W are both smooth in the target)
    runs = [(r[0]["final_relative_density"], r[0]["specific_energy_J_per_g"]) for r in found["results"]]
    equal_energy = dict(specific_energy_J_per_g=energy, impact_max_density=impact["max_relative_density"],
                        impact_final_density=goal,
                        press_final_density_at_energy=linear_at([w for _, w in runs], [d for d, _ in runs], energy),
                        press_work_at_impact_final_density_J_per_g=linear_at([d for d, _ in runs], [w for _, w in runs], goal),
                        press_runs=[dict(target=x, final_density=d, specific_work_J_per_g=w)
                                    for (x, _), (d, w) in zip(found["history"], runs)],
                        press_density_at_energy=at_work(curve, energy),
                        press_work_to_impact_max_density_J_per_g=(float(np.interp(impact["max_relative_density"], curve["density"],
                                                                                  curve["specific_work_J_per_g"]))
                                                                  if impact["max_relative_density"] <= curve["density"][-1] else None))
    return dict(table=comparison_table(impact, press_summary), impact=impact, press=press_summary,
                target=dict(target=found["target"], final_density=found["final_density"], goal=goal, tolerance=tolerance,
                            history=found["history"]),
                press_curve=curve, impact_series=dict(density=s_imp["density"], pressure_Pa=s_imp["pressure"], phase=s_imp["phase"]),
                equal_energy=equal_energy)
