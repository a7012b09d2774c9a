"""Piston-die assembly (thesis 3.3, 4.2): rigid-body collisions, energy, SED/SPD bookkeeping."""
import types

import pytest
from numpy.testing import assert_allclose

from yade_ext import runner
from yade_ext.scenarios import piston_die


def params(**kw):
    return types.SimpleNamespace(**dict(piston_die.DEFAULTS, **kw))


def run_for(p, duration):
    from yade import O
    h = piston_die.build(p)
    runner.run_steps(int(duration / O.dt))
    return h, {e: O.bodies[i].state.vel[0] for e, i in h["elements"].items()}


def test_hammer_piston_collision_is_the_elastic_two_body_result():
    """Hammer (M) on the piston (M/2), the piston 100 µm away from the particles: a free elastic
    impact, v_h' = v (M - m)/(M + m) = v/3 and v_p' = 2 M v/(M + m) = 4v/3. The Hertz contact
    (R0 = 18 R) is resolved in ~1000 steps, for which the leapfrog restitution is 1 to ~1e-6."""
    p = params(case="B", hammerGap=0.0, elementGap=100e-6)
    h, v = run_for(p, 5e-6)
    v0 = p.hammerVelocity
    assert_allclose([v["hammer"], v["piston"]], [v0 / 3, 4 * v0 / 3], rtol=1e-5)


def test_sequential_collisions_hammer_piston_ra1():
    """Case D with 20 µm gaps between piston, RA1 and the particles: the hammer hits the piston
    (v/3, 4v/3), the piston then hits RA1 (M/4): 4v/9 and 16v/9; the hammer never catches up."""
    p = params(case="D", hammerGap=0.0, elementGap=20e-6)
    h, v = run_for(p, 8e-6)
    v0 = p.hammerVelocity
    assert_allclose([v["hammer"], v["piston"], v["RA1"]], [v0 / 3, 4 * v0 / 9, 16 * v0 / 9], rtol=1e-5)


@pytest.mark.parametrize("case,adhesion", [("E", False), ("C", True)])
def test_energy_and_compaction_bookkeeping(case, adhesion):
    """Whole run with 20 particles: (1) kinetic + stored + dissipated energy equals the hammer's
    initial energy (1e-4); (2) geometry: the distance between the compaction ends is the sum of the
    particle diameters minus SPD plus the gaps, so room for separation = SPD - SED = the particles'
    separations + the gap at the rear face, at the end of the final expansion and at the end of the
    run (to round-off: 1e-12 of the particle radius)."""
    p = params(case=case, adhesion=adhesion, nParticles=20, sampleEveryStep=True)
    h, s, e, summary = piston_die.run(p)
    assert summary["energy_balance_rel_error"] < 1e-4
    assert summary["room_for_separation_end_of_run_m"] > 0
    tol = 1e-12 * p.radius
    assert_allclose(summary["room_for_separation_m"], summary["total_particle_separation_m"] + summary["rear_gap_m"], rtol=0, atol=tol)
    assert_allclose(summary["room_for_separation_end_of_run_m"],
                    summary["total_particle_separation_end_of_run_m"] + summary["rear_gap_end_of_run_m"], rtol=0, atol=tol)


def test_events_and_outputs_of_case_b():
    """Case B follows the thesis's sequence (4.2): P0 impact, P1 piston stops, P2 pushed free,
    P3 struck by the hammer, P4 stops again, P5 free... SED and SPD agree during the first loading."""
    p = params(case="B", nParticles=30)
    h, s, e, summary = piston_die.run(p)
    names = [n for _, n, _ in summary["events"]]
    assert names[:6] == ["impact sequence ends", "front element stops", "particles push it free", "struck again",
                         "front element stops", "particles push it free"]
    t_p1 = summary["events"][1][2]
    loading = (s["t"] < t_p1) & (s["SED"] > 0)   # from the first contact with particle 1 to P1
    assert_allclose(s["SPD"][loading], s["SED"][loading], rtol=0, atol=1e-3 * s["SPD"].max())
    assert summary["compaction_rounds"] >= 2


def test_bad_parameters_named():
    for kw, msg in [(dict(case="F"), "case"), (dict(hammerMassRatio=0.0), "hammerMassRatio"), (dict(elementGap=-1e-6), "elementGap"),
                    (dict(hammerVelocity=-3.0), "hammerVelocity"), (dict(nParticles=1), "nParticles")]:
        with pytest.raises(ValueError, match=msg):
            piston_die.build(params(**kw))


def test_default_start_is_a_sequence_of_separate_impacts():
    """Default (sequential) start of case D: the hammer-piston impact is over before the piston
    reaches RA1, that one is over before RA1 reaches particle 1 (the contact forces of successive
    interfaces never overlap in time), and when RA1 first touches particle 1 the elements still carry
    the hammer's whole initial energy (elastic elements, no friction: the gaps cost nothing)."""
    from yade import O
    p = params(case="D", nParticles=10)
    h = piston_die.build(p)
    front_box, first = h["members"]["RA1"][0], h["ids"][0]
    on = {"piston": [], "RA1": [], "particles": []}
    for k in range(int(30e-6 / O.dt)):
        O.step()
        for e in ("piston", "RA1"):
            if O.forces.f(h["struck"][e], sync=True).norm() > 0:
                on[e].append(k)
        if O.interactions.has(front_box, first) and O.interactions[front_box, first].isReal \
                and O.interactions[front_box, first].phys.branch != 0:
            on["particles"].append(k)
            break
    assert on["piston"] and on["RA1"] and on["particles"]
    assert max(on["piston"]) < min(on["RA1"]) and max(on["RA1"]) < min(on["particles"])
    ke = sum(0.5 * h["masses"][e] * O.bodies[h["elements"][e]].state.vel[0] ** 2 for e in ("hammer", "piston", "RA1"))
    assert_allclose(ke, h["e0"], rtol=1e-5)
