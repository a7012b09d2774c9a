"""3D results that cannot be wrong without a sign (issue 20): a phase cut off by its time limit
reports no result for it (and the script's exit status says so), an impact followed by unloading
and ejection keeps its energy balance and its loading elements apart, the time step is checked
against the contacts that exist while the run goes, the stroke-end test sees rotations and
neighbours closing on each other. Small scenes (30-60 particles)."""
import json
import math
import os
import subprocess
import types
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import materials, timestep
from yade_ext.scenarios import die3d
import scenes

ROOT = Path(__file__).resolve().parent.parent
R = 50e-6
SMALL = dict(nParticles=60, dieRadius=3.0)


params = scenes.die_params


# --- phases that did not finish ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def finished_quasistatic():
    """The small quasi-static case with unloading and ejection, run to its end."""
    p = params(**SMALL, targetDensity=0.62, punchSpeed=5.0, eject=True, ejectDistance=0.5)
    return p, die3d.run(p)[3]


def test_a_finished_run_says_so(finished_quasistatic):
    p, s = finished_quasistatic
    assert s["completed"] and s["unfinished_phases"] == []
    assert [ph["name"] for ph in s["phases"]] == ["loading", "unloading", "ejection"]
    assert all(ph["finished"] for ph in s["phases"])
    assert s["springback"] > 0 and s["springback_reason"] is None
    assert s["ejection_force_N"] > 0 and s["ejection_force_reason"] is None
    assert s["unloading_stiffness_N_per_m"] > 0


@pytest.mark.parametrize("cut", [pytest.param(c, marks=pytest.mark.slow) for c in ("unloading", "ejection")])
def test_a_phase_cut_off_by_maxTime_reports_no_result_for_it(finished_quasistatic, cut):
    """maxTime 1.5 µs before the end of the unloading (or inside the ejection): that phase and those
    after it are unfinished, their quantities are None with the reason; what finished before is
    reported as in the complete run (same trajectory up to the cut)."""
    p, full = finished_quasistatic
    end = {ph["name"]: ph["t_end_s"] for ph in full["phases"]}
    t_cut = end["unloading"] - 1.5e-6 if cut == "unloading" else 0.5 * (end["unloading"] + end["ejection"])
    s = die3d.run(types.SimpleNamespace(**dict(vars(p), maxTime=t_cut)))[3]
    assert not s["completed"]
    assert s["unfinished_phases"] == (["unloading", "ejection"] if cut == "unloading" else ["ejection"])
    assert s["ejection_force_N"] is None and "maxTime reached" in s["ejection_force_reason"]
    assert s["ejection_force_reason"].startswith("ejection did not finish" if cut == "ejection" else "ejection not run")
    if cut == "unloading":
        assert s["springback"] is None and s["unloading_stiffness_N_per_m"] is None
        assert "unloading did not finish: maxTime reached" in s["springback_reason"]
        assert "upper punch force still" in s["springback_reason"]
    else:
        assert s["springback"] == full["springback"]
    assert s["max_upper_punch_pressure_Pa"] == full["max_upper_punch_pressure_Pa"]


@pytest.mark.slow
def test_the_script_exits_with_status_3_when_a_phase_did_not_finish(tmp_path):
    """Through bin/yade: the results are written (summary with completed = false and the reason)
    and the exit status is 3."""
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"))
    args = ["nParticles=30", "dieRadius=3.0", "targetDensity=0.55", "punchSpeed=5.0", "quiet=True", "maxTime=2e-6",
            "vtkSnapshots=False"]
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-x", str(ROOT / "scripts" / "die_3d.py"), *args], env=env,
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 3, r.stdout[-3000:] + r.stderr[-3000:]
    assert "NOT COMPLETE: loading did not finish: maxTime reached" in r.stdout
    summary = json.loads(next((tmp_path / "out" / "die_3d").glob("default_*/summary.json")).read_text())
    assert summary["completed"] is False and summary["target_reached"] is False
    assert summary["springback"] is None
    assert summary["springback_reason"] == "unloading not run: maxTime reached during loading"


# --- impact, then unloading and ejection ----------------------------------------------------------

@pytest.mark.slow
def test_impact_then_unloading_and_ejection_keeps_the_energy_balance_and_the_elements_apart():
    """One 0.5 J/g stroke, rest, unloading and ejection (60 particles): the hammer is held and moved
    out of the punches' way before they move kinematically, and the punch's work counts on every
    face. Energy balance within 1e-4 of the input over the whole run (before: 1.2e6); after the
    stroke no two loading elements overlap by more than 1e-3 R, and during it the hammer on the
    punch's curved face overlaps less than Hertz's closed-form maximum for the whole hammer energy
    (Johnson 1985, 11.2: an elastic impact of the hammer on the punch at rest)."""
    p = params(**SMALL, mode="impact", compactionEnergy=0.5, restTime=1e-6, punchSpeed=5.0, unload=True, eject=True,
               ejectDistance=0.5)
    h, s, e, summary = die3d.run(p)
    assert summary["completed"], summary["unfinished_phases"]
    assert summary["energy_balance_rel_error"] < 1e-4
    after = s["element_overlap"][np.isin(s["phase"], ["unloading", "ejection"])]
    assert len(after) and after.max() < 1e-3
    st = materials.STEEL
    Estar = 1 / (2 * (1 - st["poisson"] ** 2) / st["young"])
    M = summary["hammer_mass_kg"]
    m_eff = M * p.punchMassRatio * M / (M + p.punchMassRatio * M)
    h_max = (15 * m_eff * p.impactVelocity ** 2 / (16 * Estar * math.sqrt(p.contactRadiusRatio * R))) ** 0.4
    assert s["element_overlap"].max() * R < h_max
    assert summary["ejection_force_N"] > 0 and summary["springback"] > 0


# --- the live stability check ---------------------------------------------------------------------

def _pressed_pair(h0_over_R, dt_factor=0.05):
    """Two Al spheres pressed to the overlap h0 (plastically), then at rest at it: (ids, pair)."""
    from yade import O, utils
    from yade.wrapper import StabilityCheck
    from yade_ext import engines, runner
    mat = materials.aluminium(adhesion=False, friction=False)
    O.materials.append(mat)
    a = utils.sphere((0, 0, 0), R, material=mat)
    b = utils.sphere((2 * R, 0, 0), R, material=mat)
    ids = O.bodies.append([a, b])
    for i in ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
    check = StabilityCheck(interval=1, coordination=12, label="stabilityCheck")
    O.engines = engines.standard_engines(stability_check=check)
    O.dt = timestep.critical_time_step(ft=dt_factor)
    # press kinematically to h0, then stop
    speed = 0.5
    O.bodies[ids[1]].state.vel = (-speed, 0, 0)
    steps = int(h0_over_R * R / speed / O.dt)
    runner.run_steps(steps)
    O.bodies[ids[1]].state.vel = (0, 0, 0)
    runner.run_steps(1)
    return ids, check


def test_the_stability_bound_is_the_stiffest_response_of_the_contacts_that_exist():
    """A pair of Al spheres pressed to 0.3 R and held (both fixed, so the bound is evaluated with the
    masses made free again): the C++ bound equals 2 / sqrt(Z k (1/m1 + 1/m2)) with k = max(plastic
    stiffness 6 pi c2 sigma_y R0, elastic unloading 2 E* a0), a0 = sqrt(2 c2 R0 h0) (eqs. 2.5-2.11,
    computed here from reference_law, not from the C++)."""
    from yade import O
    ids, check = _pressed_pair(0.3)
    for i in ids:
        O.bodies[i].state.blockedDOFs = ""  # dynamic bodies: their masses count
    limit = check.evaluate()
    al = materials.ALUMINIUM
    pair = ref.pair_from_materials(R, R, al["young"], al["poisson"], al["young"], al["poisson"], al["yieldStress"],
                                   al["yieldStress"])
    h0 = O.interactions[ids[0], ids[1]].phys.maxOverlap
    assert_allclose(h0, 0.3 * R, rtol=0.02)
    k = max(6 * math.pi * pair.c2 * pair.sigmaY * pair.R0, 2 * pair.Estar * ref.a_plastic(pair, h0))
    m = O.bodies[ids[0]].state.mass
    assert_allclose(limit, 2 / math.sqrt(12 * k * (2 / m)), rtol=1e-9)
    assert f"body {ids[0]}" in check.stiffest and "overlap" in check.stiffest


def test_a_dense_state_pressed_just_below_the_start_of_run_limit_is_stopped():
    """The 60-particle die pressed towards D = 0.85 at a time-step factor 2 % below what the
    start-of-run check allows (which assumes overlaps of 0.2 R): once the contacts' largest radii
    outgrow that assumption, the live check stops the run with an error that names the pair, its
    overlap and the largest safe factor, before the energy balance degrades."""
    p = params(**SMALL, targetDensity=0.85, punchSpeed=5.0, unload=False)
    fr = die3d.fill(p)
    die3d.build(p, fr)
    f_start = timestep.stability_limit(coordination=12)[0] / timestep.critical_time_step(ft=1.0)
    p = params(**SMALL, targetDensity=0.85, punchSpeed=5.0, unload=False, timestepFactor=0.98 * f_start)
    with pytest.raises(RuntimeError, match=r"StabilityCheck: the time step dt = .* exceeds the stability limit") as e:
        die3d.run(p, fill_result=fr)
    message = str(e.value)
    assert "largest safe timestepFactor here is" in message and "overlap" in message and "body" in message
    import re
    safe = float(re.search(r"largest safe timestepFactor here is ([0-9]+\.[0-9]+(?:e[-+]?[0-9]+)?)", message).group(1))
    assert safe < 0.98 * f_start


# --- the stroke-end test ------------------------------------------------------------------------------

def test_the_stroke_end_test_sees_rotations_and_neighbours_closing():
    """An impact scene at rest with the hammer moving away: released. The punch rebounding faster
    than the hammer above it (they close: a second strike) is not; nor are spinning particles
    whose rotational energy exceeds the rest fraction of the stroke's input (translation at rest)."""
    from yade import O
    p = params(nParticles=30, dieRadius=3.0, mode="impact", compactionEnergy=0.5)
    h = die3d.build(p)
    c = die3d.Compaction(p, h)
    O.bodies[h["hammer"]["id"]].state.vel = (0, 0, 0.2)
    for i in h["ids"]:
        O.bodies[i].state.vel = (0, 0, 0)
        O.bodies[i].state.angVel = (0, 0, 0)
    assert die3d._elements_released(c, h["e_stroke"])
    up = O.bodies[h["upper"]["id"]]
    up.state.vel = (0, 0, 0.5)  # rebounds faster than the hammer above it
    assert not die3d._elements_released(c, h["e_stroke"])
    up.state.vel = (0, 0, -1e-3)  # drifts onto the compact: the energy decides
    assert die3d._elements_released(c, h["e_stroke"])
    w = math.sqrt(2 * h["e_stroke"] / sum(O.bodies[i].state.inertia[0] for i in h["ids"]))  # spins with the whole input
    for i in h["ids"]:
        O.bodies[i].state.angVel = (0, w, 0)
    assert not die3d._elements_released(c, h["e_stroke"])


@pytest.mark.slow
def test_a_punch_held_off_the_compact_after_a_stroke_is_reported():
    """A stroke through two assists (60 steel particles, die 3 R, 5 J/g): the punch may rebound with the
    assists, and is held where it stops. If it stops clear of the compact (0.1 R, far above the contacts'
    overlaps), its stroke density and springback (read from the gap between the punch faces) are not the
    compact's: they are None with the reason (until session 11 they were reported as results) and the run
    is not complete; if it rests on the compact, they are reported. The energy balance holds (1e-4) either
    way. Where the punch stops is chaotic (measured on this machine: 60 aluminium particles at 2 J/g held it
    1.706 R off in session 16, 0.433 R with only the order of the die's wall contacts changed, 0 R with
    them in SphereContactLoop, and 0 R on the generic path; this steel scene 1.43 R on the loop, session
    18), so the test checks that the report agrees with where the punch stopped, not where that is."""
    p = params(**SMALL, mode="impact", compactionEnergy=5.0, restTime=1e-6, punchSpeed=5.0, assists=2, strokeMaxTime=2e-3,
               maxTime=5e-3, steelFraction=1.0)
    h, s, e, summary = die3d.run(p)
    gap = summary["stroke_upper_punch_gap_m"][0]
    print(f"punch {gap / R:.3f} R above the compact; {summary['stroke_relative_densities_reason']}; {summary['springback_reason']}")
    if gap > 0.1 * R:
        assert summary["stroke_relative_densities"] == [None] and "above the compact" in summary["stroke_relative_densities_reason"]
        assert summary["springback"] is None and "above the compact" in summary["springback_reason"]
        assert not summary["completed"] and any(ph.startswith("rest after stroke 1") for ph in summary["unfinished_phases"])
    else:
        assert gap < 0.05 * R  # on the compact (within the overlaps), or clearly off: nothing in between here
        assert summary["stroke_relative_densities"][0] is not None and summary["stroke_relative_densities_reason"] is None
    assert summary["energy_balance_rel_error"] < 1e-4
