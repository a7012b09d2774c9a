"""The LAMMPS mdr example scenes in YADE (yade_ext.peers.yade_mdr, scripts/mdr_compare.py): the scene
follows the prescribed motion, its forces are physical, and the bulk option changes nothing until a
particle is confined. Each test a few seconds (the triaxial scene runs its whole stroke: 7000 steps of
12 spheres; the die only to just past the punch's first contact, with a 10x larger time step)."""
import math
import types

from pathlib import Path

import numpy as np
import pytest

from yade_ext import params
from yade_ext.peers import lammps_mdr as lm
from yade_ext.peers.yade_mdr import formulas, run, scenes, summary


ROOT = Path(__file__).resolve().parent.parent


def _p(**kw):
    p = dict(run.DEFAULTS)
    p.update(kw)
    return types.SimpleNamespace(description="test", **p)


def _action_reaction():
    """Sum of all forces on all bodies (contact forces and bulk forces are pairs): ~0."""
    from yade import O
    total = sum((O.forces.f(b.id) for b in O.bodies), start=O.forces.f(0) * 0)
    scale = max(O.forces.f(b.id).norm() for b in O.bodies)
    return total.norm(), scale


#: psi_b of the triaxial test runs: with the examples' 0.5 no particle of ours is confined in this stroke
#: (the law's Hertz contact areas leave psi >= 0.58), and the test is about what confinement changes.
PSI_B_TEST = 0.7


@pytest.fixture(scope="module")
def triaxial_runs():
    """Full triaxial12 stroke with and without the bulk option (about 1 s each)."""
    from yade import O
    out = {}
    for hd in ("bulk", "none"):
        h, s, parts, _ = run.run(_p(case="triaxial12", highDensity=hd, psiB=PSI_B_TEST))
        out[hd] = (h, s, parts, _action_reaction())
        O.reset()
    return out


def test_triaxial_walls_follow_the_prescribed_motion(triaxial_runs):
    h, s, _, _ = triaxial_runs["bulk"]
    v = scenes.triaxial_wall_velocity()
    assert v == pytest.approx(10.0)
    np.testing.assert_allclose(s["disp"], v * s["time"], rtol=0, atol=1e-9)
    width = 2 * lm.TRIAXIAL12["box_half_width"] - 2 * v * s["time"]
    np.testing.assert_allclose(s["rel_density"], h["solid_volume"] / width ** 3, rtol=1e-9)
    assert s["disp"][-1] == pytest.approx(lm.TRIAXIAL12["disp_max"], abs=1e-9)
    assert s["rel_density"][-1] == pytest.approx(0.782002611, rel=1e-8)     # LAMMPS's final row
    # our time step (eq. 3.3, f_t = 0.01), a whole fraction of LAMMPS's 5e-5 s rows
    assert h["dt"] <= h["dt_eq33"] and (5e-5 / h["dt"]) == pytest.approx(round(5e-5 / h["dt"]), abs=1e-9)


def test_triaxial_forces_compressive_and_first_contact_is_geometric(triaxial_runs):
    h, s, _, (residual, scale) = triaxial_runs["bulk"]
    F = np.column_stack([s[k] for k in summary.WALLS])
    assert F.min() >= 0.0                      # no adhesion (Delta gamma = 0): walls only push
    assert F[-1].min() > 1e7                   # every wall loaded at the end
    # first contact: the packing's smallest gap to a wall (pure geometry), within one row (5e-4 m)
    pk = scenes.read_packing("triaxial12")
    gap = (lm.TRIAXIAL12["box_half_width"] - (np.abs(pk["x"]) + pk["radius"][:, None])).min()
    first = summary.triaxial(s)["first_contact_disp_m"]
    assert gap <= first < gap + 10 * 5e-5 + 1e-12
    assert residual < 1e-9 * scale             # walls' and particles' forces balance (bulk forces too)
    # for E/Y = 20 our law's yield overlap is above R0 (formulas): no contact ever yields
    assert s["contacts"].max() > 20 and s["contacts_yielded"].max() == 0


def test_triaxial_bulk_changes_nothing_until_a_particle_is_confined(triaxial_runs):
    _, sb, parts, _ = triaxial_runs["bulk"]
    _, sn, _, _ = triaxial_runs["none"]
    mb = np.mean([sb[k] for k in summary.WALLS], axis=0)
    mn = np.mean([sn[k] for k in summary.WALLS], axis=0)
    confined = sb["n_activated"] > 0
    assert confined.any() and not confined[0]
    k = int(np.argmax(confined))
    # the pairwise law is the same; the apparent radius grows but adds no force before confinement
    np.testing.assert_array_equal(mb[:k - 1], mn[:k - 1])
    assert sb["RRo_max"][k - 1] > 1.0          # ... although the radii did grow
    assert mb[-1] > 1.1 * mn[-1]               # the confined particles' bulk response stiffens the end (observed 1.18x at psi_b 0.7)
    # monotonic compression: every confined particle's psi is below psi_b at the end
    last = parts["step"] == parts["step"].max()
    assert parts["activated"][last].sum() == sb["n_activated"][-1] > 0
    assert np.all(parts["psi"][last][parts["activated"][last] == 1] < PSI_B_TEST)
    assert "psi_min" not in sn


@pytest.fixture(scope="module")
def tableting_run():
    """The die to 30 ms (settling + the punch's first 10 ms, past its first contact) with f_t = 0.1."""
    from yade import O
    h, s, parts, _ = run.run(_p(case="tableting200", endTime=0.03, timestepFactor=0.1))
    out = (h, s, parts, _action_reaction())
    O.reset()
    return out


@pytest.mark.slow
def test_tableting_punches_follow_the_prescribed_motion(tableting_run):
    h, s, _, (residual, scale) = tableting_run
    for t, zu, zl, ph in zip(s["time"], s["z_upper"], s["z_lower"], s["phase"]):
        phase, zl0, zu0 = scenes.tableting_punches(t * (1 - 1e-12))
        assert (phase, zl, zu) == (ph, pytest.approx(zl0, abs=1e-12), pytest.approx(zu0, abs=1e-12))
    np.testing.assert_allclose(s["rel_density"], h["solid_volume"] / (math.pi * 4e-3 ** 2 * (s["z_upper"] - s["z_lower"])),
                               rtol=1e-9)
    assert s["rel_density"][0] == pytest.approx(0.292316367, rel=1e-8)        # LAMMPS's first row
    assert residual < 1e-9 * scale


@pytest.mark.slow
def test_tableting_forces_are_physical(tableting_run):
    _, s, _, _ = tableting_run
    # the die's lower cap and the lower punch are coincident planes (as in LAMMPS): equal forces
    np.testing.assert_allclose(s["F_die_cap"], s["F_lower"], rtol=1e-9, atol=1e-15)
    assert s["F_lower"].max() > 0
    # no wall adhesion: punches and cap only push
    assert min(s["F_upper"].min(), s["F_lower"].min()) >= 0.0
    # the upper punch first pushes when it has reached the top of the bed (ours: f_t = 0.01 at 2.46 mm,
    # LAMMPS at 2.61 mm; here, with f_t = 0.1, a particle thrown up while settling comes first) and still at 30 ms
    k = int(np.argmax(s["F_upper"] > 0))
    assert k > 0 and s["phase"][k] == 1 and s["z_upper"][k] < s["bed_top"][k]
    assert s["F_upper"][-1] > 0
    # the die's side pushes inward
    assert s["F_die_radial"].min() >= -1e-12 and s["F_die_radial"][-1] > 0


def test_tableting_single_bottom():
    """doubleBottom=False: no die cap, the lower punch alone carries the bed."""
    from yade import O
    h, s, _, _ = run.run(_p(case="tableting200", endTime=2e-3, timestepFactor=0.1, doubleBottom=False))
    assert h["cap"] is None and np.all(s["F_die_cap"] == 0)
    assert O.bodies[h["lower"]].state.pos[2] == 0.0


def test_materials_and_walls():
    """w = 2 Delta gamma, rigid walls: E* of a wall contact within 1e-4 of MDR's E/(1-nu^2)."""
    from yade import O
    run.build(_p(case="tableting200", endTime=1e-3))
    mats = {m.label: m for m in O.materials}
    assert mats["particles"].workOfAdhesion == pytest.approx(4.0)
    assert mats["walls"].workOfAdhesion == 0.0
    assert math.tan(mats["walls"].frictionAngle) == pytest.approx(0.1)
    c = lm.TABLETING200
    Estar = 1 / ((1 - c["nu"] ** 2) / c["E"] + (1 - c["nu"] ** 2) / (scenes.WALL_STIFFNESS_FACTOR * c["E"]))
    assert Estar == pytest.approx(lm.plane_strain_modulus(c), rel=1.01e-4)
    with pytest.raises(ValueError, match="endTime"):
        run.check(_p(case="triaxial12", endTime=1.0))


def test_table_has_the_four_rows():
    rows = params.table_rows(ROOT / "scripts" / "tables" / "mdr_compare.table", run.DEFAULTS)
    assert sorted((r.case, r.highDensity) for r in rows.values()) == sorted(
        (c, hd) for c in ("triaxial12", "tableting200") for hd in ("bulk", "none"))
    assert all(r.endTime == 0 and r.stroke == 0 for r in rows.values())       # full runs
    probe = params.table_rows(ROOT / "scripts" / "tables" / "mdr_compare_rotations.table", run.DEFAULTS)
    assert [(r.case, r.highDensity, r.blockRotations) for r in probe.values()] == [("tableting200", "bulk", True)]


def test_single_contact_formulas():
    """The laws' loading curves behind the comparison: both Hertz with the same modulus before MDR
    yields; ours never yields for the examples' E/Y (h_y > R0), MDR does at small overlaps."""
    for (R, E, nu, Y) in ((0.5, 1e9, 0.3, 50e6), (0.55e-3, 5e6, 0.4, 1.9e5)):
        d = formulas.equal_pair(R, E, nu, Y, [0.01, 0.02, 0.3])
        assert d["ratio"][0] == pytest.approx(1.0, rel=1e-12)                  # Hertz = Hertz
        assert d["mdr_yield_h_over_R"] < 0.2 and d["ours_yield_h_over_R"] > 0.8
        assert d["ratio"][2] > 1.2                                            # ours stiffer at 0.3 R
        w = formulas.rigid_wall(R, E, nu, Y, [0.01])
        assert w["ratio"][0] == pytest.approx(1.0, rel=1e-12)
        wy = formulas.rigid_wall(R, E, nu, Y, [0.01], wall_factor=scenes.WALL_STIFFNESS_FACTOR)
        assert wy["ratio"][0] == pytest.approx(1.0, rel=2e-4)
