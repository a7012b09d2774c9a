"""Regression of the piston-die assembly against reference_data/piston_die (tools/make_reference.sh
piston_die), plus the thesis's qualitative findings (4.2) that hold robustly in these results.

Fast subset (default run): case D with adhesion — the relaxation-assist mechanism (four compaction
rounds, three loading elements) with adhesion, the most demanding single row (~10 s). The other nine
rows run with ``tools/test.sh --full-regression``. Tolerances: yade_ext.regression.compare_run
(deterministic single-thread runs: rtol 1e-6)."""
import pytest

from yade_ext import regression

FAST = ("D_adhesion",)
FULL = ("A", "B", "C", "D", "E", "A_adhesion", "B_adhesion", "C_adhesion", "E_adhesion", "D_touching", "E_touching")


def run_and_compare(desc):
    regression.run_and_compare("piston_die", desc)


@pytest.mark.slow  # ~10 s
def test_the_default_contact_loop_meets_the_reference():
    """The references were made on the generic path (REFERENCES' made_with); on the default,
    contactLoop='auto', the chain's particle contacts run on SphereContactLoop (the loading elements, their
    clumps and the die wall get a mask bit of their own so that the scene allows it). A particle has at
    most two contacts, so its forces are the same sums: case D with adhesion meets its reference at 1e-6."""
    from yade import O
    from yade.wrapper import SphereContactLoop
    regression.run_and_compare("piston_die", "D_adhesion", contactLoop="auto")
    loop = next(e for e in O.engines if isinstance(e, SphereContactLoop))
    assert not loop.dead and loop.genericBecause == "" and loop.particleCount == regression.reference_runs("piston_die")["D_adhesion"].nParticles


def test_every_reference_is_covered():
    assert sorted(FAST + FULL) == sorted(regression.reference_runs("piston_die"))


@pytest.mark.slow  # 44 s: the piston-die behaviour stays in the default run (tests/test_piston_die.py)
@pytest.mark.parametrize("desc", FAST)
def test_fast_subset(desc):
    run_and_compare(desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", FULL)
def test_full_set(desc):
    run_and_compare(desc)


@pytest.mark.parametrize("adhesion", ["", "_adhesion"])
def test_thesis_findings_in_the_references(adhesion):
    """Robust in our results (sequential start), with and without adhesion (see README for what is
    not): the more loading elements, the less kinetic energy the hammer keeps (|final velocity|
    A > B > C > D, E; thesis Fig 4.6c), the more SPD (A < B, C < D < E; Fig 4.6b; B and C agree
    within 0.5 %, and which is larger depends on the start), and the more compaction rounds
    (A: 1 < B, C: 2 < D, E; the 'smooth compaction' of 4.2). The first impacts are the free elastic
    ones: hammer v/3, piston 4v/3 (B, C); hammer v/3, piston 4v/9, RA1 16v/9 (D, E)."""
    rows = {c: regression.load("piston_die", c + adhesion)[0] for c in "ABCDE"}
    v = {c: abs(rows[c]["final_hammer_velocity_m_s"]) for c in "ABCDE"}
    assert v["A"] > v["B"] > v["C"] > max(v["D"], v["E"])
    spd = {c: rows[c]["SPD_m"] for c in "ABCDE"}
    assert spd["A"] < min(spd["B"], spd["C"]) and max(spd["B"], spd["C"]) < spd["D"] < spd["E"]
    assert abs(spd["B"] - spd["C"]) < 5e-3 * spd["B"]
    r = {c: rows[c]["compaction_rounds"] for c in "ABCDE"}
    assert r["A"] < min(r["B"], r["C"]) <= max(r["B"], r["C"]) < min(r["D"], r["E"])
    v0 = 3.0
    for c in "BC":
        fi = rows[c]["first_impact_velocities_m_s"]
        assert abs(fi["hammer"] - v0 / 3) < 1e-4 and abs(fi["piston"] - 4 * v0 / 3) < 1e-4
    for c in "DE":
        fi = rows[c]["first_impact_velocities_m_s"]
        assert abs(fi["hammer"] - v0 / 3) < 1e-4 and abs(fi["piston"] - 4 * v0 / 9) < 1e-4 and abs(fi["RA1"] - 16 * v0 / 9) < 1e-4


def test_initial_arrangement_changes_the_outcome():
    """Touching start (every element in contact at t = 0) against the sequential default, cases D
    and E: the elements share the hammer's momentum while all touch, so the first impact leaves the
    hammer with less (0.71 vs 1.0 m/s) and the front element with less too (RA1 5.02 vs 5.33 m/s);
    the touching start gives fewer compaction rounds and keeps the hammer slower at the end."""
    for c in "DE":
        seq, touch = regression.load("piston_die", c)[0], regression.load("piston_die", c + "_touching")[0]
        assert touch["first_impact_velocities_m_s"]["RA1"] < seq["first_impact_velocities_m_s"]["RA1"]
        assert touch["first_impact_velocities_m_s"]["hammer"] < seq["first_impact_velocities_m_s"]["hammer"]
        assert touch["compaction_rounds"] < seq["compaction_rounds"]
        assert abs(touch["final_hammer_velocity_m_s"]) < abs(seq["final_hammer_velocity_m_s"])


def test_adhesion_separates_fewer_particles_when_a_piston_is_used():
    """Thesis 4.2: with adhesion fewer particles separate (cases B-E; in case A the count is equal)."""
    for c in "BCDE":
        assert regression.load("piston_die", c + "_adhesion")[0]["separated_particles"] < regression.load("piston_die", c)[0]["separated_particles"]
