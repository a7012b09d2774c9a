"""Time-step convergence study (scripts/timestep_study.py): each scenario run at several factors
f_t of eq. (3.3), every reported quantity compared with the run at the smallest factor."""
import math
import types

import numpy as np

FACTORS = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2)
#: Relative change of the impact velocity of the sensitivity run (smallest factor): quantities of
#: chaotic runs (many-particle rearrangement, repeated impacts) change by far more than a time-step
#: truncation error under such a perturbation; they cannot converge pointwise.
PERTURBATION = 1e-9
#: A quantity is "chaotic" when the perturbation changes it by more than this...
CHAOTIC_ABOVE = 1e-4
#: ... and a factor is then acceptable for it when its deviation is at most this many times the
#: perturbation's (or within QUANTITY_RTOL).
CHAOS_MARGIN = 2.0
#: A factor is acceptable when every quantity is within this of the smallest factor's run...
QUANTITY_RTOL = 5e-3
#: ... and every energy balance within this.
ENERGY_TOL = 1e-4


def _namespace(module, **kw):
    return types.SimpleNamespace(description="timestep_study", **dict(module.DEFAULTS, **kw))


def cases(read_tables=True):
    """{name: (module, parameter overrides, function(summary) -> {quantity: value}, the parameter that
    drives the run, which the sensitivity run perturbs)}. The 3D cases are included when the die3d
    scenario is present (its 'study' parameters, see the module). A case may run a row of a table
    (:func:`table_row_cases`): its overrides are then the row's, read with YADE's reader, unless
    ``read_tables`` is false (the documentation, built without YADE, names the row instead)."""
    from .scenarios import assembly2d, chain, piston_die
    out = {
        "chain_paperA": (chain, dict(), lambda s: {
            "shock_speed_first_pass": s["shock_speed_first_pass_m_s"], "shock_speed_first_cycle": s["shock_speed_first_cycle_m_s"],
            "total_final_deformation": float(np.sum(s["final_particle_deformation_m"])),
            "final_loading_element_velocity": s["final_loading_element_velocity_m_s"]}, "impactVelocity"),
        "piston_die_D": (piston_die, dict(case="D"), lambda s: dict(
            {f"first_impact_velocity_{e}": v for e, v in s["first_impact_velocities_m_s"].items()}, SPD=s["SPD_m"],
            final_hammer_velocity=s["final_hammer_velocity_m_s"]), "hammerVelocity"),
        "hex": (assembly2d, dict(case="hex", vtkInterval=0.0), lambda s: {
            "final_compact_deformation": s["final_compact_deformation_m"], "compact_deformation_P3": s["points"]["P3"]["compact_deformation_m"]},
            "impactVelocity"),
        "random": (assembly2d, dict(case="random", vtkInterval=0.0), lambda s: {
            "final_compact_deformation": s["final_compact_deformation_m"], "compact_deformation_P3": s["points"]["P3"]["compact_deformation_m"]},
            "impactVelocity"),
    }
    try:
        from .scenarios import die3d
    except ImportError:
        die3d = None
    if die3d is not None and hasattr(die3d, "TIMESTEP_STUDY"):
        overrides, extract = die3d.TIMESTEP_STUDY
        out["die3d_impact"] = (die3d, overrides, extract, "impactVelocity")
    if die3d is not None and hasattr(die3d, "TIMESTEP_STUDY_HIGH_DENSITY"):
        (table, row), extra, extract = die3d.TIMESTEP_STUDY_HIGH_DENSITY
        overrides = dict(row_overrides(die3d, table, row) if read_tables else {}, **extra)
        out["die3d_high_density"] = (die3d, overrides, extract, "punchSpeed")  # quasi-static: driven by its punch
    return out


def table_row_cases():
    """{case name: (table, row description)} of the cases that run a row of ``scripts/tables/``."""
    try:
        from .scenarios import die3d
    except ImportError:
        return {}
    study = getattr(die3d, "TIMESTEP_STUDY_HIGH_DENSITY", None)
    return {"die3d_high_density": study[0]} if study else {}


def row_overrides(module, table, description):
    """The parameters that row ``description`` of ``scripts/tables/<table>`` sets apart from the
    module's DEFAULTS, but its time-step factor (the study's to set)."""
    from pathlib import Path

    from . import params
    path = Path(__file__).resolve().parent.parent / "scripts" / "tables" / table
    rows = params.table_rows(path, module.DEFAULTS)
    if description not in rows:
        raise ValueError(f"{path}: no row {description!r} (rows: {', '.join(rows)})")
    defaults = dict(module.DEFAULTS)
    return {k: v for k, v in vars(rows[description]).items() if k in defaults and k != "timestepFactor" and v != defaults[k]}


def run_case(name, factor, perturb=False):
    """One run; returns dict(quantities, energy_balance_rel_error, steps, wall_clock_s) or
    dict(refused=message) when the factor exceeds the stability limit. ``perturb``: the case's driving
    parameter (an impact velocity, a quasi-static die's punch speed) times (1 + PERTURBATION)."""
    module, overrides, extract, driver = cases()[name]
    p = _namespace(module, timestepFactor=factor, **overrides)
    if perturb:
        setattr(p, driver, getattr(p, driver) * (1 + PERTURBATION))
    try:
        result = module.run(p)
    except ValueError as e:
        if "stability limit" in str(e):
            return dict(refused=str(e))
        raise
    summary = result[-1]
    return dict(quantities=extract(summary), energy_balance_rel_error=summary["energy_balance_rel_error"], steps=summary["steps"],
                wall_clock_s=summary["wall_clock_s"], dt_s=summary["dt_s"])


def deviations(results):
    """{case: {factor: {quantity: relative deviation from the smallest factor's run}}}."""
    out = {}
    for name, by_factor in results.items():
        ok = {f: r for f, r in by_factor.items() if "quantities" in r}
        if not ok:
            continue
        ref = ok[min(ok)]["quantities"]
        out[name] = {}
        for f, r in ok.items():
            d = {}
            for q, v in r["quantities"].items():
                v0 = ref.get(q)
                if v is None or v0 is None:
                    d[q] = None if (v is None) != (v0 is None) else 0.0
                else:
                    d[q] = abs(v - v0) / abs(v0) if v0 != 0 else abs(v)
            out[name][f] = d
    return out


def sensitivity(results, perturbed):
    """{case: {quantity: relative change caused by the perturbed impact velocity at the smallest factor}}."""
    out = {}
    for name, r in perturbed.items():
        ref = results[name][min(results[name])]["quantities"]
        out[name] = {q: (abs(v - ref[q]) / abs(ref[q]) if (v is not None and ref.get(q)) else 0.0) for q, v in r["quantities"].items()}
    return out


def tolerances(sens, rtol=QUANTITY_RTOL):
    """{case: {quantity: allowed deviation}}: rtol, or CHAOS_MARGIN x the perturbation's change for
    a chaotic quantity."""
    return {c: {q: max(rtol, CHAOS_MARGIN * v) if v > CHAOTIC_ABOVE else rtol for q, v in d.items()} for c, d in sens.items()}


def recommend(results, rtol=QUANTITY_RTOL, energy_tol=ENERGY_TOL, allowed=None):
    """Largest factor such that, for every case, it and every smaller factor were accepted (not
    refused), every quantity is within its allowed deviation from the smallest factor's run (rtol,
    or ``allowed[case][quantity]``; a quantity that becomes None counts as a failure), and every
    energy balance is within energy_tol."""
    dev = deviations(results)
    factors = sorted({f for r in results.values() for f in r})
    best = None
    for f in factors:
        good = True
        for name, by_factor in results.items():
            r = by_factor.get(f)
            if r is None or "refused" in r or r["energy_balance_rel_error"] > energy_tol:
                good = False
                break
            tol = (allowed or {}).get(name, {})
            if any(v is None or v > tol.get(q, rtol) for q, v in dev[name][f].items()):
                good = False
                break
        if not good:
            break
        best = f
    return best
