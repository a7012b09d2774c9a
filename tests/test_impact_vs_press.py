"""Impact against press at equal final density (issue 23; yade_ext.scenarios.die3d.equal_density):
the press's specific work against closed forms, the target iteration on synthetic final-density
functions, the comparison table's ratios, bad input, and one small end-to-end comparison."""
import math
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext.scenarios import die3d
from yade_ext.scenarios.die3d import equal_density as ed
import scenes


params = scenes.die_params


# --- specific work ----------------------------------------------------------------------------

def test_work_of_a_linear_spring_is_half_k_dz_squared():
    """F = k (H0 - H): the trapezoids are exact for a linear force, W = 1/2 k dH^2 / m [J/g]."""
    k, H0, dH, m = 2.0e5, 1.0e-3, 3.0e-4, 2.0e-6
    gap = np.linspace(H0, H0 - dH, 7)
    W = ed.specific_work(gap, k * (H0 - gap), m)
    assert_allclose(W[-1], 0.5 * k * dH ** 2 / (m * 1e3), rtol=1e-12)
    assert W[0] == 0.0 and np.all(np.diff(W) > 0)


def test_work_of_a_power_law_force_converges_to_its_integral():
    """F = c (H0 - H)^3: W = c dH^4 / 4; the trapezoid error falls as 1 / n^2 of the samples."""
    c, H0, dH, m = 1e12, 1e-3, 2e-4, 1e-6
    exact = c * dH ** 4 / 4 / (m * 1e3)
    errors = []
    for n in (50, 100):
        gap = np.linspace(H0, H0 - dH, n + 1)
        errors.append(abs(ed.specific_work(gap, c * (H0 - gap) ** 3, m)[-1] - exact) / exact)
    assert errors[1] < 1e-3 and errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


def test_press_curve_reads_the_recorder_up_to_the_end_of_the_loading():
    """Density = V_s / (A gap), pressure = F / A, and the work stops at the loading's end (the
    unloading's samples, force falling as the gap grows, are not part of it)."""
    t = np.linspace(0.0, 2.0, 21)
    gap = np.where(t <= 1.0, 2.0 - t, 1.0 + 0.1 * (t - 1.0))
    force = np.where(t <= 1.0, 10.0 * (2.0 - gap), np.maximum(0.0, 10.0 - 100.0 * (t - 1.0)))
    summary = dict(phases=[dict(name="loading", t_end_s=1.0)], die_area_m2=0.5, solid_volume_m3=0.6, powder_mass_kg=1e-3)
    c = ed.press_curve(dict(rec_t=t, rec_gap=gap, rec_upper_force=force), summary)
    assert len(c["density"]) == 11
    assert_allclose(c["density"][-1], 0.6 / (0.5 * 1.0))
    assert_allclose(c["pressure_Pa"][-1], 10.0 / 0.5)
    assert_allclose(c["specific_work_J_per_g"][-1], 0.5 * 10.0 * 1.0 ** 2 / 1.0)
    # 5 (2 - gap)^2 = 2.5 J/g at gap 2 - sqrt(0.5); interpolated linearly between samples 0.1 apart
    assert ed.at_work(c, 2.5) == pytest.approx(0.6 / (0.5 * (2.0 - math.sqrt(0.5))), rel=1e-3)
    assert ed.at_work(c, 5.1) is None


def test_specific_work_rejects_mismatched_series_and_no_mass():
    with pytest.raises(ValueError, match="same length"):
        ed.specific_work([1.0, 0.9], [0.0], 1.0)
    with pytest.raises(ValueError, match="mass_kg"):
        ed.specific_work([1.0, 0.9], [0.0, 1.0], 0.0)


# --- target iteration -------------------------------------------------------------------------

def springing_back(springback, offset=0.0):
    """A synthetic press: D_final = D_target / (1 + springback(D_target)) - offset, monotone."""
    calls = []

    def evaluate(x):
        calls.append(x)
        return x / (1.0 + springback(x)) - offset, dict(target=x)
    return evaluate, calls


def test_target_iteration_is_done_at_once_when_springback_is_the_impacts():
    evaluate, calls = springing_back(lambda x: 0.02)
    found = ed.find_target(evaluate, 0.75, ed.first_guess(0.75, 0.02), tolerance=0.002)
    assert len(calls) == 1 and found["final_density"] == pytest.approx(0.75)
    assert found["result"] == dict(target=found["target"])


@pytest.mark.parametrize("springback", [lambda x: 0.01 + 0.2 * (x - 0.6) ** 2, lambda x: 0.08 * x, lambda x: 0.002])
def test_target_iteration_converges_within_the_tolerance_in_four_runs(springback):
    """The press springs back more (or less) than the impact compact did (first guess with 5 %)."""
    evaluate, calls = springing_back(springback, offset=0.003)
    found = ed.find_target(evaluate, 0.78, ed.first_guess(0.78, 0.05), tolerance=0.002, max_runs=4)
    assert abs(found["final_density"] - 0.78) <= 0.002
    assert len(calls) <= 4 and found["history"][-1] == (found["target"], found["final_density"])


def test_target_iteration_brackets_a_kinked_function():
    """A stiff kink (the press's final density jumps by 0.01 at 0.8): the secant step leaves the
    bracket, bisection keeps it; the tolerance is met from both sides."""
    evaluate, calls = springing_back(lambda x: 0.03, offset=0.0)
    kinked = lambda x: (evaluate(x)[0] + (0.01 if x > 0.8 else 0.0), None)  # noqa: E731
    found = ed.find_target(kinked, 0.785, 0.70, tolerance=0.002, max_runs=8)
    assert abs(found["final_density"] - 0.785) <= 0.002


def test_target_out_of_reach_is_a_clear_error():
    """The press's final density saturates at 0.8 (x / 1.2 capped): 0.85 cannot be reached."""
    evaluate = lambda x: (min(x / 1.2, 0.8), None)  # noqa: E731
    with pytest.raises(ed.TargetOutOfReach, match="out of the press's reach"):
        ed.find_target(evaluate, 0.85, 0.9, tolerance=0.002, max_runs=4, bounds=(0.3, 0.97))


def test_target_iteration_that_does_not_converge_names_its_runs():
    """A final density that moves with the target only 1 % as fast: 4 runs are not enough."""
    evaluate = lambda x: (0.7 + 0.01 * (x - 0.7) + 0.02 * math.sin(80 * x), None)  # noqa: E731
    with pytest.raises(ed.TargetOutOfReach, match=r"within 2 runs.*\(target, final density\)"):
        ed.find_target(evaluate, 0.75, 0.76, tolerance=1e-4, max_runs=2)


@pytest.mark.parametrize("kw, name", [(dict(tolerance=0.0), "tolerance"), (dict(tolerance=-1e-3), "tolerance"),
                                      (dict(max_runs=0), "max_runs")])
def test_target_iteration_rejects_bad_settings(kw, name):
    with pytest.raises(ValueError, match=name):
        ed.find_target(lambda x: (x, None), 0.7, 0.7, **kw)


# --- table, parameters ------------------------------------------------------------------------

def summary(**kw):
    s = dict(final_relative_density=0.75, max_relative_density=0.78, specific_energy_J_per_g=5.0,
             max_upper_punch_pressure_Pa=300e6, ejection_force_N=0.2, ejection_sliding_force_N=0.05,
             ejection_die_wall_sliding_force_N=0.04, springback=0.02, mode="impact", stroke_relative_densities=[0.77], axial_density_std_over_mean=0.03,
             final_ring_relative_density=[0.7, 0.8, 0.75], energy_balance_rel_error=1e-3, die_area_m2=math.pi * 25 * 2.5e-9,
             solid_volume_m3=300 * 4 / 3 * math.pi * 1.25e-13, powder_mass_kg=4e-7,
             energies_final_J=dict(plasticDissipation=1.2e-3, frictionDissipation=0.8e-3), parameters=dict(wallFriction=0.1, wallFrictionLaw="constant"))
    s.update(kw)
    return s


def test_comparison_table_ratios():
    imp = summary(ejection_force_N=0.1, springback=0.03, specific_energy_J_per_g=5.0)
    press = summary(ejection_force_N=0.2, springback=0.01, specific_energy_J_per_g=2.0, ejection_sliding_force_N=None)
    t = ed.comparison_table(imp, press)
    assert t["ejection_force_N"] == dict(impact=0.1, press=0.2, ratio=pytest.approx(0.5))
    assert t["springback_recorder"]["ratio"] == pytest.approx(3.0)
    assert t["specific_energy_J_per_g"]["ratio"] == pytest.approx(2.5)
    assert t["final_relative_density"]["ratio"] == pytest.approx(1.0)
    assert t["ejection_sliding_force_N"]["ratio"] is None
    assert t["max_upper_punch_pressure_MPa"]["impact"] == pytest.approx(300.0)
    assert t["plastic_dissipation_J_per_g"]["impact"] == pytest.approx(3.0)  # 1.2 mJ / 0.4 mg
    rings = np.array([0.7, 0.8, 0.75])
    assert t["radial_density_std_over_mean"]["impact"] == pytest.approx(np.std(rings) / np.mean(rings))


def test_springback_from_the_densities_splits_rebound_and_unloading():
    """Constant mass and cross-section: H / H_min = D_max / D. An impact compact at 0.78 at its peak,
    0.77 at rest under the held punch, 0.75 unloaded: (1 + total) = (1 + rebound)(1 + unloading)."""
    s = summary(max_relative_density=0.78, stroke_relative_densities=[0.77], final_relative_density=0.75)
    assert ed.springback(s) == pytest.approx(0.78 / 0.75 - 1)
    assert ed.unloading_springback(s) == pytest.approx(0.77 / 0.75 - 1)
    press = summary(mode="quasistatic", stroke_relative_densities=[], max_relative_density=0.78)
    assert ed.unloading_springback(press) == pytest.approx(ed.springback(press))


def test_residual_radial_stress_is_the_sliding_friction_over_mu_and_wall_area():
    s = summary()
    A = s["die_area_m2"]
    H = s["solid_volume_m3"] / (A * 0.75)
    sigma = ed.residual_radial_stress(s)
    assert sigma * 0.1 * 2 * math.pi * math.sqrt(A / math.pi) * H == pytest.approx(0.04)
    assert ed.residual_radial_stress(summary(parameters=dict(wallFriction=0.0, wallFrictionLaw="constant"))) is None


def test_linear_at_uses_the_two_nearest_runs():
    """Three press runs on W = 100 D - 58 but the farthest off the line: the two nearest give the
    line exactly, inside their bracket and (a short extrapolation) beyond it; one run gives None."""
    d = [0.60, 0.631, 0.634]
    w = [9.9, 100 * 0.631 - 58, 100 * 0.634 - 58]
    assert ed.linear_at(d, w, 0.6325) == pytest.approx(100 * 0.6325 - 58)
    assert ed.linear_at(d, w, 0.636) == pytest.approx(100 * 0.636 - 58)
    assert ed.linear_at([0.63], [5.0], 0.64) is None
    assert ed.linear_at([0.63, 0.63], [5.0, 5.1], 0.64) is None


def test_first_guess_corrects_for_springback():
    assert ed.first_guess(0.75, 0.04) == pytest.approx(0.78)


def test_press_parameters_keep_the_fill_and_press_to_the_target():
    p = ed.impact_parameters(params(mode="impact", nParticles=60, dieRadius=3.0, eject=False))
    assert p.unload and p.eject
    q = ed.press_parameters(p, 0.7)
    assert (q.mode, q.targetDensity, q.unload, q.eject) == ("quasistatic", 0.7, True, True)
    assert die3d.fill_key(q) == die3d.fill_key(p)  # the same cached fill
    die3d.check(q)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="mode='quasistatic'"):
        ed.compare(params(mode="quasistatic"), run=lambda p: pytest.fail("ran"))
    with pytest.raises(ValueError, match="densityTolerance"):
        ed.compare(params(mode="impact"), tolerance=0.0, run=lambda p: pytest.fail("ran"))
    with pytest.raises(ValueError, match="maxPressRuns"):
        ed.compare(params(mode="impact"), max_press_runs=0, run=lambda p: pytest.fail("ran"))


def test_every_row_of_the_table_passes_the_parameter_check():
    """scripts/tables/impact_vs_press.table: every row (the 3000-particle ones too, declared, not
    run) is a valid impact comparison: the die's checks, mode='impact', a positive tolerance."""
    from pathlib import Path
    from yade_ext import params as yparams
    table = Path(__file__).resolve().parent.parent / "scripts" / "tables" / "impact_vs_press.table"
    rows = yparams.table_rows(table, ed.DEFAULTS)
    assert {"n300_5J_1stroke", "n300_5J_3strokes", "n3000_5J_1stroke", "n3000_5J_3strokes"} <= set(rows)
    for name, p in rows.items():
        yparams.check_ranges(p, ed.DEFAULTS.ranges)
        q = ed.impact_parameters(types.SimpleNamespace(**{k: v for k, v in vars(p).items() if k not in ed.OWN_PARAMETERS}))
        die3d.check(ed.press_parameters(q, 0.7))
        assert 0 < p.densityTolerance <= 0.002, name


def test_a_tolerance_outside_its_range_is_refused_by_name():
    from yade_ext import params as yparams
    p = types.SimpleNamespace(**dict(ed.DEFAULTS, densityTolerance=0.0))
    with pytest.raises(ValueError, match="densityTolerance"):
        yparams.check_ranges(p, ed.DEFAULTS.ranges)


# --- end to end -------------------------------------------------------------------------------

@pytest.mark.slow
def test_small_impact_and_press_compacts_at_equal_final_density():
    """60 particles, die radius 3 R, 0.5 J/g (the impact_small reference): the press found has the
    impact's final density within the tolerance, every run completed, and the press's loading work
    integrated from the recorder is the kinematic work the C++ engine booked on the upper punch
    (minus what the unloading and ejection did: those are not in the loading integral)."""
    p = params(mode="impact", nParticles=60, dieRadius=3.0, compactionEnergy=0.5, restTime=1e-6, punchSpeed=5.0)
    out = ed.compare(p, tolerance=0.004, max_press_runs=4)
    t = out["table"]
    assert abs(t["final_relative_density"]["impact"] - t["final_relative_density"]["press"]) <= 0.004
    assert out["impact"]["completed"] and out["press"]["completed"]
    assert t["specific_energy_J_per_g"]["impact"] == pytest.approx(0.5)
    assert t["specific_energy_J_per_g"]["press"] > 0
    assert t["ejection_force_N"]["impact"] > 0 and t["ejection_force_N"]["press"] > 0
    assert len(out["target"]["history"]) <= 4
    assert out["press"]["energy_balance_rel_error"] < 0.02 and out["impact"]["energy_balance_rel_error"] < 0.02


def test_unloading_springback_is_none_when_the_strokes_density_is_not_the_compacts():
    """An impact whose last stroke's density is None (the punch held off the compact: die3d.phases)
    has no springback in the unloading (1 - 0.6/0.5 otherwise, read from the held compact)."""
    base = dict(mode="impact", max_relative_density=0.65, final_relative_density=0.5)
    assert ed.unloading_springback(dict(base, stroke_relative_densities=[None])) is None
    assert abs(ed.unloading_springback(dict(base, stroke_relative_densities=[0.6])) - (0.6 / 0.5 - 1)) < 1e-15
