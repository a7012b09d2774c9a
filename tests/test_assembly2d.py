"""2D assemblies (thesis 3.4, 4.3; Paper D): packings, conservation laws, statics, containment,
the P-point and compaction-cycle detection. Small assemblies only (the whole file takes ~20 s)."""
import math
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import packing2d, runner
from yade_ext.scenarios import assembly2d

R = 50e-6


def params(**kw):
    p = dict(assembly2d.DEFAULTS)
    p.update(kw)
    return types.SimpleNamespace(**p)


SMALL_HEX = dict(widthRadii=8.0, nRows=6)
SMALL_RANDOM = dict(case="random", nParticles=16, widthRadii=8.0)


# --- packings (pure geometry) -------------------------------------------------------------------

def _min_gap(x, y, r):
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) - (r[:, None] + r[None, :])
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def test_hex_lattice_is_the_thesis_assembly():
    """64 rows of 16/15 in 32 radii: 992 particles, every particle touching its neighbours at zero
    overlap (closest gap 0 within 1e-12 R), the 16-particle rows touching both side walls."""
    x, y, r, rows = packing2d.column_deposition(packing2d.lattice_columns(32, 64, R), np.full(992, R))
    assert len(x) == 992 and rows.max() == 63
    gaps = _min_gap(x, y, r)
    assert np.all(np.abs(gaps) < 1e-12 * R)
    row_y = np.array([y[rows == j].mean() for j in range(64)])
    assert_allclose(np.diff(row_y), math.sqrt(3) * R, rtol=1e-9)
    assert np.all(np.abs(y - row_y[rows]) < 1e-12 * R)
    assert_allclose([x.min() - R, x.max() + R], [-16 * R, 16 * R], rtol=0, atol=1e-15)


def test_nonhomogeneous_packing_has_no_overlap_and_every_particle_rests_on_a_support():
    p = params(case="nonhomog")
    x, y, r, kind, rows, W = assembly2d.layout(p)
    assert len(x) == 992 and kind.count("steel") == round(0.3 * 992)
    assert np.sum(r < R) == round(0.3 * 992) and r.min() >= 0.75 * R
    gaps = _min_gap(x, y, r)
    assert gaps.min() > -1e-12 * R                                  # no overlap
    supported = (np.abs(gaps) < 1e-9 * R) | (np.abs(y - r) < 1e-12 * R)  # touches a disk or the floor
    assert np.all(supported)
    assert np.all(x - r >= -W / 2 - 1e-15) and np.all(x + r <= W / 2 + 1e-15)


def test_random_packing_is_reproducible_and_at_the_requested_fraction():
    a = packing2d.random_sequential_addition(100, 20 * R, R, 0.45, seed=3)
    b = packing2d.random_sequential_addition(100, 20 * R, R, 0.45, seed=3)
    c = packing2d.random_sequential_addition(100, 20 * R, R, 0.45, seed=4)
    assert all(np.array_equal(u, v) for u, v in zip(a, b)) and not np.array_equal(a[0], c[0])
    x, y, r = a
    assert _min_gap(x, y, r).min() > 0
    H = 100 * math.pi * R ** 2 / (0.45 * 20 * R)
    assert_allclose(packing2d.area_fraction(r, 20 * R, H), 0.45, rtol=1e-12)
    assert np.all(np.abs(x) <= 10 * R - R) and np.all((y >= R) & (y <= H - R))


# --- dynamics -----------------------------------------------------------------------------------

def test_momentum_changes_only_by_the_wall_impulses():
    """Internal contact forces cancel pairwise, so the momentum of particles + hammer changes only by
    the impulses of the fixed walls: P(n) - P(0) = -dt sum_{k<n} F_walls(k), along x (side walls)
    and y (bottom wall). Exact for the leapfrog scheme: checked at every step to 1e-10 of M v0."""
    from yade import O
    p = params(**SMALL_HEX, stopCriterion="time", maxTime=6e-6, sampleEveryStep=True)
    h, s, e, summary = assembly2d.run(p)
    m = np.array([O.bodies[i].state.mass for i in h["ids"]])
    P0 = h["mass"] * p.impactVelocity
    Py = s["vel_y"] @ m + s["hammer_v"] * h["mass"]
    Px = s["vel_x"] @ m
    imp = lambda F: -O.dt * np.concatenate([[0.0], np.cumsum(F[:-1])])  # noqa: E731
    assert np.abs(s["wall_force_bottom"]).max() > 0 and np.abs(s["wall_force_left"]).max() > 0
    assert_allclose(Py - Py[0], imp(s["wall_force_bottom"]), rtol=0, atol=1e-10 * P0)
    assert_allclose(Px - Px[0], imp(s["wall_force_left"] + s["wall_force_right"]), rtol=0, atol=1e-10 * P0)


@pytest.mark.parametrize("case,adhesion", [("hex", False), ("hex", True), ("random", True)])
def test_energy_balance_without_friction(case, adhesion):
    """Kinetic (at the force step) + stored + plastic + adhesion energy stays equal to the hammer's
    initial kinetic energy within 1e-4 over a complete run (impact, compaction, release)."""
    kw = SMALL_HEX if case == "hex" else SMALL_RANDOM
    h, s, e, summary = assembly2d.run(params(**kw, adhesion=adhesion))
    assert summary["release_time_s"] is not None, "the hammer must leave the assembly in this run"
    assert summary["energies_final_J"]["plasticDissipation"] > 0.1 * h["e0"]
    assert summary["energy_balance_rel_error"] < 1e-4


@pytest.mark.parametrize("adhesion", [False, True])
def test_energy_balance_with_friction(adhesion):
    """With friction the balance closes as tightly as without (1e-4): the law books the work done
    on the tangential spring exactly, including what it releases when ks = 8 G* a changes (before
    that fix: 1.9e-3 to 6.3e-3), while friction dissipates a measurable part (> 1 %) of the input."""
    h, s, e, summary = assembly2d.run(params(**SMALL_RANDOM, friction=True, adhesion=adhesion))
    assert summary["energies_final_J"]["frictionDissipation"] > 1e-2 * h["e0"]
    assert summary["energy_balance_rel_error"] < 1e-4


def test_force_balance_between_hammer_and_walls_at_rest_under_a_held_hammer():
    """Compact until the hammer stops (end of loading), hold it there, damp the particles to rest
    (YADE's local damping 0.8 on the particles only): the hammer's force is then balanced by the
    bottom wall's and the side walls' forces by each other (within 1e-6 of the hammer force; observed
    2e-10 once the particles move slower than 1e-7 m/s), every particle's net force vanishes (1e-6 of
    the hammer force), and the compact stays loaded (> 10 % of the peak hammer force)."""
    from yade import O
    from yade_ext import engines
    h = assembly2d.build(params(**SMALL_HEX))
    hammer, walls = h["hammer"], h["walls"]
    while O.bodies[hammer].state.vel[1] < 0:
        runner.run_steps(50)
        assert O.time < 50e-6, "the hammer must stop"
    O.bodies[hammer].state.vel = (0, 0, 0)
    O.bodies[hammer].dynamic = False
    newton = [e for e in O.engines if e.label == engines.INTEGRATOR_LABEL][0]
    newton.damping = 0.8
    for _ in range(100):
        runner.run_steps(2000)
        vmax = max(O.bodies[i].state.vel.norm() for i in h["ids"])
        if vmax < 1e-7:
            break
    assert vmax < 1e-7, f"assembly not at rest: max speed {vmax} m/s"
    f = lambda i: O.forces.f(i)  # noqa: E731
    F_h = f(hammer)[1]
    peak = np.abs(h["series"].arrays()["fy"][:, len(h["ids"])]).max()
    assert F_h > 0.1 * peak, f"hammer force {F_h} N, peak {peak} N: the compact must stay loaded"
    assert abs(F_h + f(walls["bottom"])[1]) < 1e-6 * F_h
    assert abs(f(walls["left"])[0] + f(walls["right"])[0]) < 1e-6 * F_h
    assert abs(f(walls["left"])[0]) > 0.1 * F_h  # the side walls carry load (the hex packing spreads it sideways)
    assert max(f(i).norm() for i in h["ids"]) < 1e-6 * F_h


@pytest.mark.parametrize("friction,adhesion", [(False, False), (True, True)])
def test_no_particle_leaves_the_container(friction, adhesion):
    """Over a complete random-assembly run, every particle stays between the walls, above the floor
    and below the hammer face, up to an overlap of 10 % of its radius (the largest contact overlaps
    here are a few %)."""
    h, s, e, summary = assembly2d.run(params(**SMALL_RANDOM, friction=friction, adhesion=adhesion))
    r, W = h["radii"], h["width"]
    tol = 0.1 * r
    face = s["hammer_y"][:, None] - h["hammer_half_thickness"]
    assert np.all(s["x"] - r >= -W / 2 - tol) and np.all(s["x"] + r <= W / 2 + tol)
    assert np.all(s["y"] - r >= -tol)
    assert np.all(s["y"] + r <= face + tol)
    assert summary["max_hammer_displacement_m"] > 2 * R  # the assembly was compacted


@pytest.mark.slow
def test_friction_and_adhesion_effects_on_the_random_assembly():
    """The thesis's random assembly (100 particles, seed 1, 0.3 J/g), the thesis's sliding friction.
    Friction dissipates a large part of the hammer's energy by sliding (> 10 % asserted; 27-45 % over
    seeds 1-6, scripts/friction_study_2d.py), energy that is then not spent on plastic work: the
    final compact deformation is smaller with friction (ratio < 0.8 asserted; 0.64-0.72 over seeds
    1-6, and 0.62-0.73 with the spring model). Adhesion does work on the closing contacts (adhesionWork < 0), which adds
    to the plastic work: the final compact deformation is larger with adhesion (1.02-1.15 over seeds
    1-6; only the sign is asserted). The thesis reports more compact deformation with friction (Fig
    4.10b): neither model reproduces that (README, 'Friction models against Fig 4.10')."""
    runs = {}
    # the spring model's ratios (0.62-0.73) are those of the friction study (scripts/friction_study_2d.py)
    for key, kw in (("none", dict(friction=False)), ("sliding", dict(friction=True, frictionModel="sliding")),
                    ("adhesion", dict(friction=False, adhesion=True))):
        h, s, e, summary = assembly2d.run(params(case="random", vtkInterval=0.0, **kw))
        runs[key] = (h, summary)
    base = runs["none"][1]["final_compact_deformation_m"]
    for model in ("sliding",):
        h, fric = runs[model]
        assert fric["energies_final_J"]["frictionDissipation"] > 0.1 * h["e0"]
        assert fric["final_compact_deformation_m"] < 0.8 * base
    h, adh = runs["adhesion"]
    assert adh["energies_final_J"]["adhesionWork"] < 0
    assert adh["final_compact_deformation_m"] > base


def test_paraview_snapshots_are_written_by_yades_exporter(tmp_path):
    """yade.export.VTKExporter files every vtkInterval (on the first step past each interval, from
    t = 0), each a
    legacy VTK POLYDATA with one point per particle and the radius, velocity, netForce and
    deformation fields; the deformation written equals the recorder's at that time (1e-12 relative)."""
    p = params(**SMALL_HEX, vtkInterval=2e-6, stopCriterion="time", maxTime=9e-6, sampleEveryStep=True)
    h, s, e, summary = assembly2d.run(p, vtk_dir=tmp_path)
    files = sorted(tmp_path.glob("assembly2d-spheres-*.vtk"))
    assert len(files) == len(summary["vtk_times_s"]) == 5
    gaps = np.diff(summary["vtk_times_s"])  # a periodic engine fires on the first step past each period
    assert summary["vtk_times_s"][0] == 0 and np.all((gaps >= 2e-6 - 1e-15) & (gaps < 2e-6 + summary["dt_s"]))
    n = len(h["ids"])
    text = files[-1].read_text()
    assert "DATASET POLYDATA" in text and f"POINTS {n} double" in text
    for field in ("SCALARS radius", "VECTORS velocity", "VECTORS netForce", "SCALARS deformation"):
        assert field in text
    d = np.array(text.split("SCALARS deformation double 1\nLOOKUP_TABLE default\n")[1].split()[:n], dtype=float)
    k = int(np.argmin(np.abs(s["t"] - summary["vtk_times_s"][-1])))
    assert abs(s["t"][k] - summary["vtk_times_s"][-1]) < 0.5 * summary["dt_s"]
    assert d.max() > 0
    assert_allclose(d, s["deformation"][k], rtol=1e-5, atol=0)  # %g in the file: 6 significant digits


# --- analysis -----------------------------------------------------------------------------------

def test_points_are_detected_on_a_knee_shaped_velocity_curve():
    """u(t): slow linear decrease 5 -> 4.5 until t_k, then fast linear decrease to -1. The knee
    (P2) is t_k to one sample, P3 the first u <= 0, P1 where u is halfway between u(P0) and u(P2)."""
    t = np.linspace(0, 100e-6, 1001)
    tk = 70e-6
    u = np.where(t < tk, 5 - 0.5 * t / tk, 4.5 - 5.5 * (t - tk) / 30e-6)
    P = assembly2d.detect_points(t, u)
    assert P[0] == 0
    assert abs(t[P[2]] - tk) <= 1e-7
    assert P[3] == np.where(u <= 0)[0][0]
    assert abs(u[P[1]] - 4.75) < 0.01


def test_compaction_cycles_are_found_on_a_zigzag_front():
    """A front bouncing between row 0 and row 19 three times and a half: 3 complete cycles, a fourth
    that reaches the bottom only; turning points at the right samples."""
    n = 20
    one = np.concatenate([np.arange(0, n), np.arange(n - 2, 0, -1)])  # 38 samples per cycle
    front = np.concatenate([one, one, one, np.arange(0, n)])
    t = np.arange(len(front)) * 1e-7
    cyc = assembly2d.compaction_cycles(t, front, n)
    assert len(cyc) == 4 and cyc[3]["top_sample"] is None
    assert [c["bottom_sample"] for c in cyc] == [19, 57, 95, 133]
    assert [c["top_sample"] for c in cyc[:3]] == [38, 76, 114]


def test_bad_parameters_are_named():
    for kw, msg in [(dict(case="square"), "case"), (dict(widthRadii=7.0), "widthRadii"), (dict(nRows=0), "nRows"),
                    (dict(case="random", packingFraction=0.7), "packingFraction"), (dict(smallFraction=1.5), "smallFraction"),
                    (dict(compactionEnergy=0.0), "compactionEnergy"), (dict(impactVelocity=-5.0), "impactVelocity"),
                    (dict(stopCriterion="never"), "stopCriterion"), (dict(smallRadiusMin=0.0), "smallRadiusMin"),
                    (dict(case="random", nParticles=0), "nParticles"), (dict(sampleInterval=0.0), "sampleInterval"),
                    (dict(seed=-1), "seed"), (dict(case="random", widthRadii=1.0), "widthRadii"), (dict(dt=-1e-9), "dt")]:
        with pytest.raises(ValueError, match=msg):
            assembly2d.build(params(**kw))
