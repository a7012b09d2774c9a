"""The time-step study's decision rule (yade_ext.convergence), on hand-made results: deviations from
the smallest factor, the perturbation's band for chaotic quantities, and the recommended factor."""
import pytest

from yade_ext import convergence


def _run(energy=1e-8, **q):
    return dict(quantities=q, energy_balance_rel_error=energy, steps=1, wall_clock_s=1.0, dt_s=1e-9)


def test_deviations_are_relative_to_the_smallest_factor():
    results = {"a": {0.005: _run(x=2.0, y=-4.0), 0.01: _run(x=2.002, y=-3.0), 0.02: _run(x=1.9, y=None)}}
    dev = convergence.deviations(results)["a"]
    assert dev[0.005] == {"x": 0.0, "y": 0.0}
    assert dev[0.01]["x"] == pytest.approx(1e-3, rel=1e-9) and dev[0.01]["y"] == pytest.approx(0.25, rel=1e-12)
    assert dev[0.02]["x"] == pytest.approx(0.05, rel=1e-12) and dev[0.02]["y"] is None


def test_recommend_stops_at_the_first_factor_that_fails_any_case():
    """0.02 moves x by 0.4 % (< 0.5 %), 0.05 by 1 %: 0.02. A bad energy balance at 0.02 in another
    case or a refusal makes it 0.01; a later good factor does not count after a failure."""
    a = {0.005: _run(x=1.0), 0.01: _run(x=1.001), 0.02: _run(x=1.004), 0.05: _run(x=1.01), 0.1: _run(x=1.0)}
    assert convergence.recommend({"a": a}) == 0.02
    b = {f: _run(z=5.0) for f in a}
    b[0.02] = _run(z=5.0, energy=2e-4)
    assert convergence.recommend({"a": a, "b": b}) == 0.01
    b[0.02] = dict(refused="dt above the stability limit")
    assert convergence.recommend({"a": a, "b": b}) == 0.01
    a_none = {**a, 0.01: _run(x=None)}
    assert convergence.recommend({"a": a_none}) == 0.005


def test_chaotic_quantities_are_judged_against_twice_their_perturbation_change():
    """x changes by 3e-3 under the 1e-9 perturbation (chaotic: > 1e-4): its band is 6e-3, so a 0.55 %
    deviation passes and 0.7 % fails; y changes by 1e-6 (not chaotic) and keeps the 0.5 % rule."""
    results = {"a": {0.005: _run(x=1.0, y=1.0), 0.01: _run(x=1.0055, y=1.004), 0.02: _run(x=1.007, y=1.0)}}
    perturbed = {"a": _run(x=1.003, y=1.000001)}
    sens = convergence.sensitivity(results, perturbed)
    assert sens["a"]["x"] == pytest.approx(3e-3, rel=1e-9) and sens["a"]["y"] == pytest.approx(1e-6, rel=1e-6)
    allowed = convergence.tolerances(sens)
    assert allowed["a"]["x"] == pytest.approx(6e-3, rel=1e-9) and allowed["a"]["y"] == convergence.QUANTITY_RTOL
    assert convergence.recommend(results) == 0.005
    assert convergence.recommend(results, allowed=allowed) == 0.01


def test_the_3d_impact_is_a_case_of_the_study():
    module, overrides, extract, driver = convergence.cases()["die3d_impact"]
    assert driver == "impactVelocity"
    assert module.__name__.endswith("die3d") and overrides["mode"] == "impact"
    summary = dict(max_relative_density=0.7, stroke_relative_densities=[0.69, 0.71], final_relative_density=0.68,
                   max_upper_punch_pressure_Pa=9e7, springback=0.02)
    assert extract(summary) == dict(max_relative_density=0.7, stroke_relative_density=0.71, final_relative_density=0.68,
                                    max_upper_punch_pressure=9e7, springback=0.02)


def test_the_high_density_die_is_a_case_driven_by_its_punch_speed(monkeypatch):
    """The quasi-static die to 0.95 (issue 21) is a case: its quantities are read from a summary, and
    the sensitivity run perturbs the punch speed that drives it (an impact velocity would change nothing)."""
    module, overrides, extract, driver = convergence.cases()["die3d_high_density"]
    assert driver == "punchSpeed"
    # the row qs_hd_small of the table, as the table holds it (overrides: what it sets apart from the
    # defaults): its parameters but the factor, which the study sets
    run_params = dict(module.DEFAULTS, **overrides)
    assert run_params["mode"] == "quasistatic" and run_params["targetDensity"] == 0.95 and run_params["highDensity"] == "bulk"
    assert run_params["nParticles"] == 300 and run_params["dieRadius"] == 5.0 and run_params["unload"] is True
    assert "timestepFactor" not in overrides and overrides["quiet"] is True
    summary = dict(pressure_at_density_Pa={"0.85": 4e8, "0.90": 1e9, "0.95": 2e9}, final_relative_density=0.86, springback=0.1,
                   largest_overlap_over_radius=0.7, bulk_confined_fraction=0.98)
    assert extract(summary) == {"pressure_at_0.85": 4e8, "pressure_at_0.90": 1e9, "pressure_at_0.95": 2e9, "final_relative_density": 0.86,
                                "springback": 0.1, "largest_overlap_over_radius": 0.7, "bulk_confined_fraction": 0.98}
    seen = []

    def fake_run(p):
        seen.append((p.punchSpeed, p.impactVelocity, p.timestepFactor))
        return [dict(summary, energy_balance_rel_error=1e-8, steps=1, wall_clock_s=0.0, dt_s=1e-9)]

    monkeypatch.setattr(module, "run", fake_run)
    convergence.run_case("die3d_high_density", 0.02)
    convergence.run_case("die3d_high_density", 0.02, perturb=True)
    (v0, u0, f0), (v1, u1, f1) = seen
    assert f0 == f1 == 0.02 and u1 == u0
    assert v1 == pytest.approx(v0 * (1 + convergence.PERTURBATION), rel=1e-15) and v1 != v0


def test_a_case_naming_a_row_the_table_lacks_is_an_error_naming_it():
    from yade_ext.scenarios import die3d
    with pytest.raises(ValueError, match="no row 'qs_hd_smal'"):
        convergence.row_overrides(die3d, "die_3d_high_density.table", "qs_hd_smal")


def test_every_case_perturbs_a_parameter_of_its_scenario():
    """The sensitivity run changes the case's driving parameter: one its scenario has and is not zero
    (a misspelt or absent one would perturb nothing and report every quantity deterministic)."""
    for name, (module, overrides, _, driver) in convergence.cases().items():
        value = dict(module.DEFAULTS, **overrides).get(driver)
        assert value not in (None, 0), (name, driver)
