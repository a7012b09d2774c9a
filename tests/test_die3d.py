"""3D die compaction (issue 11): die geometry, density measure, containment, statics, energy,
rate independence and P(D) against an affine estimate. Small packings (100-250 particles in dies
of radius 4-5 R); the settled fills are cached in out/die_3d/.fill_cache like the scenario's."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import scenes
from yade_ext import dies, materials, packing3d
from yade_ext.scenarios import die3d

R = 50e-6


params = scenes.die_params


SMALL = dict(nParticles=200, dieRadius=5.0)
SMALL_GEAR = dict(nParticles=120, die="gear", gearRootRadius=4.5, gearTipRadius=6.0, gearTeeth=5)  # teeth 2.5-2.8 R wide


# --- geometry -----------------------------------------------------------------------------------

def test_gear_die_written_as_stl_and_read_by_ymport_has_the_profiles_area(tmp_path):
    """The package's gear (12 teeth) written as ASCII STL and read back with YADE's ymport.stl: the
    cross-section from the mesh (volume / height) and the recovered profile's shoelace area both
    equal the generating profile's area (1e-6: the STL reader stores floats)."""
    prof = dies.gear_profile(13 * R, 16.5 * R, 12)
    path = dies.write_gear_stl(tmp_path / "gear.stl", 13 * R, 16.5 * R, 12, 0.0, 3 * R)
    tris = dies.load_stl_triangles(path)
    assert len(tris) == 4 * len(prof)  # two side triangles and two cap triangles per profile edge
    a = dies.polygon_area(prof)
    assert_allclose(dies.mesh_cross_section_area(tris), a, rtol=1e-6)
    rec = dies.profile_from_triangles(tris)
    assert len(rec) == len(prof)
    assert_allclose(dies.polygon_area(rec), a, rtol=1e-6)


def test_tall_wall_triangles_cover_the_faces():
    """Each side face is one triangle whose base is the face's top edge and which, at z_bottom,
    covers the face but for slivers of taper/2 of its width at each end."""
    prof = dies.regular_polygon(15 * R, 48)
    tris = dies.wall_triangles(prof, 0.0, 40 * R, taper=0.005)
    for k, t in enumerate(tris):
        a, b = prof[k], prof[(k + 1) % len(prof)]
        assert_allclose(t[0, :2], a, atol=1e-15) and assert_allclose(t[2, :2], b, atol=1e-15)
        depth = 40 * R * (1 / 0.005 - 1)
        assert_allclose(t[1, 2], -depth, rtol=1e-12)
        width_at_bottom = np.linalg.norm(b - a) * depth / (depth + 40 * R)
        assert_allclose(width_at_bottom, (1 - 0.005) * np.linalg.norm(b - a), rtol=1e-12)


@pytest.mark.parametrize("r", [0.5, 1.0, 1.2, 1.4, 2.0])
def test_area_of_a_square_die_within_a_radius_is_the_disc_minus_its_segments(r):
    """Square of half side a = 1 against the closed form: pi r^2 for r <= a (tangent at r = a),
    pi r^2 - 4 (r^2 acos(a/r) - a sqrt(r^2 - a^2)) up to the corners, 4 a^2 beyond."""
    if r <= 1:
        exact = math.pi * r * r
    elif r >= math.sqrt(2):
        exact = 4.0
    else:
        exact = math.pi * r * r - 4 * (r * r * math.acos(1 / r) - math.sqrt(r * r - 1))
    assert_allclose(dies.area_within_radius(dies.square(1.0), r), exact, rtol=1e-12)


@pytest.mark.slow
def test_radial_rings_of_a_gear_die_count_only_its_cross_section():
    """A uniform grid of small spheres filling a 12-tooth gear profile: every ring has the same
    solid fraction (the grid's) when the ring's area is the die's cross-section within it (within
    5e-3: the grid's cells cut by the rings' edges; observed 1.2e-3), while the full annulus reports
    the teeth ring at 40 % of it; the areas add up to the profile's."""
    prof = dies.gear_profile(13.0, 16.5, 12)
    g = np.arange(-16.5, 16.5, 0.05) + 0.025
    xy = np.array([(x, y) for x in g for y in g])
    xy = xy[dies.signed_distance(xy, prof) > 0]
    r = np.full(len(xy), 0.01)
    fraction = 4 / 3 * math.pi * 0.01 ** 3 / 0.05 ** 2  # one sphere per 0.05 x 0.05 cell, per unit height
    r_out = float(np.hypot(prof[:, 0], prof[:, 1]).max())
    edges, per = packing3d.ring_solid_fractions(xy, r, r_out, 5, prof)
    assert_allclose(per, fraction, rtol=5e-3)
    _, annulus = packing3d.ring_solid_fractions(xy, r, r_out, 5)
    assert annulus[-1] < 0.5 * fraction
    rings = np.diff([dies.area_within_radius(prof, e) for e in edges])
    assert_allclose(rings.sum(), dies.polygon_area(prof), rtol=1e-12)


def test_relative_density_of_a_cubic_lattice_block_in_a_square_die():
    """4 x 4 x 3 touching spheres on a cubic lattice in a square die of side 8 R (facets, from an STL
    file read by ymport.stl) between punches touching the block: relative density pi/6 (1e-6, the
    STL's float precision)."""
    from yade import O
    c = packing3d.cubic_block(4, 4, 3, R, origin=(-4 * R, -4 * R, 0.0))
    prof = dies.square(4 * R)
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as d:
        path = dies.write_ascii_stl(Path(d) / "square.stl", dies.prism_triangles(prof, 0.0, R))
        tris = dies.load_stl_triangles(path)
    area = dies.mesh_cross_section_area(tris)
    fr = die3d.fill_from_positions(c, np.full(len(c), R), ["aluminium"] * len(c), dies.profile_from_triangles(tris), area, tris)
    p = params(die="square", dieRadius=4.0, nParticles=len(c))
    h = die3d.build(p, fr)
    comp = die3d.Compaction(p, h)
    assert_allclose(comp.density(), math.pi / 6, rtol=1e-6)
    zu, zl = comp.gap()
    assert_allclose([zl, zu], [0.0, 6 * R], atol=1e-15)
    assert len(h["facets"]) == 4 and O.bodies[h["facets"][0]].shape is not None


# --- filling ------------------------------------------------------------------------------------

def test_fill_is_settled_without_plastic_contacts_and_cached():
    """The settled fill: all particles inside the die, none overlapping another or the wall by more
    than 1e-3 R (elastic fill contacts, relaxed with gravity off), at a random-packing density below
    random close packing (0.64) and above 0.40 (in a narrow die the wall layer and the rough top
    lower the apparent density: 0.458 for these 100 particles in a die of radius 4 R); a second call
    returns the cached positions (the same fill as the static and containment tests')."""
    p = params(nParticles=100, dieRadius=4.0)
    fr = die3d.fill(p)
    fr2 = die3d.fill(p)
    assert fr2["cached"] and np.array_equal(fr["centres"], fr2["centres"])
    c, r = fr["centres"], fr["radii"]
    d = np.linalg.norm(c[:, None] - c[None], axis=-1) - (r[:, None] + r[None])
    np.fill_diagonal(d, np.inf)
    assert d.min() > -1e-3 * R
    assert (dies.signed_distance(c[:, :2], fr["profile"]) - r).min() > -1e-3 * R
    assert (c[:, 2] - r).min() > -1e-3 * R
    D = r.size * 4 / 3 * math.pi * R ** 3 / (fr["area"] * fr["top"])
    assert 0.40 < D < 0.64


def _copy_fill_code(root):
    """The files the fill key hashes (die3d.FILL_CODE), copied under ``root``; their paths there."""
    import shutil
    from yade_ext import codehash
    copied = []
    for pattern in die3d.FILL_CODE:
        for f in sorted(codehash.ROOT.glob(pattern)):
            target = root / f.relative_to(codehash.ROOT)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(f, target)
            copied.append(target)
    return copied


#: a change of code and a change of a comment only, per kind of file the fill key hashes
CODE_CHANGE = {".py": ("\n_changed = 1\n", "\n# a comment\n"), ".hpp": ("\nint changed_;\n", "\n// a comment\n"),
               ".cpp": ("\nint changed_;\n", "\n/* a comment */\n"), ".sh": ("\nCHANGED=1\n", "\n# a comment\n"),
               ".patch": ("\n+changed\n", None)}


def test_fill_key_changes_with_the_code_that_settles_the_fill(tmp_path):
    """A cached fill is served only to the code that settled it: the key hashes the fill's
    parameters (a compaction parameter leaves it) and the code of every file in die3d.FILL_CODE
    (fill, die geometry, materials, packing, engines, integration, time step, our C++, YADE's
    version, options and patches). The same code elsewhere gives the same key; a change to any one
    of those files' code gives another key; a changed comment does not."""
    p = params(nParticles=100, dieRadius=4.0)
    key = die3d.fill_key(p)
    assert die3d.fill_key(params(nParticles=100, dieRadius=4.0, punchSpeed=7.0)) == key
    assert die3d.fill_key(params(nParticles=100, dieRadius=4.0, wallFriction=0.2)) != key
    files = _copy_fill_code(tmp_path)
    kinds = {f.suffix for f in files}
    assert {".py", ".hpp", ".cpp", ".sh", ".patch"} <= kinds
    assert any(f.name == "ElastoPlasticAdhesive.cpp" for f in files) and any(f.name == "fill.py" for f in files)
    assert die3d.fill_key(p, root=tmp_path) == key
    for f in files:
        original = f.read_text()
        code, comment = CODE_CHANGE[f.suffix]
        f.write_text(original + code)
        assert die3d.fill_key(p, root=tmp_path) != key, f"a code change in {f.relative_to(tmp_path)} kept the key"
        if comment is not None:
            f.write_text(original + comment)
            assert die3d.fill_key(p, root=tmp_path) == key, f"a comment in {f.relative_to(tmp_path)} changed the key"
        f.write_text(original)
    files[0].unlink()
    with pytest.raises(FileNotFoundError, match="no file matches"):
        die3d.fill_key(p, root=tmp_path)


# --- containment --------------------------------------------------------------------------------

@pytest.mark.parametrize("kw,density", [(dict(nParticles=60, dieRadius=3.0), 0.60),  # in the default run
                                        pytest.param(SMALL_GEAR, 0.58, marks=pytest.mark.full_regression)],  # 30 s
                         ids=["cylinder", "gear"])
@pytest.mark.slow
def test_no_particle_leaves_the_die(kw, density):
    """Pressed at 2 m/s (cylinder: 60 particles in a 3 R die to relative density 0.60, gear to 0.58),
    every particle stays inside the die's profile up to an overlap with the facets of 0.1 R (observed
    0.046 R; 100 particles in a 4 R die: 0.06 R; the gear at
    0.60: 0.103 R, particles wedged in the tooth corners), and between the punch faces up to the
    largest contact overlap the run reports (no particle passes through a punch). The wall and punch
    contacts yield like particle contacts (sigma_y = min) with F = k h, and force chains put the
    largest overlaps at 3-4 times the mean: 0.21 R (cylinder) and 0.30 R (gear) at these densities,
    0.39 R pressed at 10 m/s to 0.65, beyond the law's validity, which is why the summary reports
    the largest overlap at each density."""
    from yade import O
    p = params(**kw, targetDensity=density, punchSpeed=2.0, unload=False)
    h, s, e, summary = die3d.run(p)
    assert summary["final_relative_density"] >= density
    pos = np.array([tuple(O.bodies[i].state.pos) for i in h["ids"]])
    r = h["radii"]
    zu, zl = s["z_upper"][-1], s["z_lower"][-1]
    wall_overlap = -(dies.signed_distance(pos[:, :2], h["profile"]) - r).min()
    largest = s["max_overlap"][-1] * r.max()
    print(f"largest wall overlap {wall_overlap / R:.4f} R, largest overlap {largest / R:.4f} R")
    assert wall_overlap < 0.1 * R
    assert (pos[:, 2] - r).min() > zl - largest * (1 + 1e-9) and (pos[:, 2] + r).max() < zu + largest * (1 + 1e-9)


# --- statics ------------------------------------------------------------------------------------

def _held_at_rest(p, density):
    """Press to ``density``, hold the upper punch, relax the particles to rest (tests/scenes.py)."""
    return scenes.die_held_at_rest(p, density)


@pytest.mark.slow
@pytest.mark.parametrize("frictionless", [False, pytest.param(True, marks=pytest.mark.full_regression)])
def test_static_balance_under_a_held_upper_punch(frictionless):
    """At rest under a held punch (100 particles, die radius 4 R), the forces on the compact balance:
    upper punch force = lower punch force + axial die-wall force within 1e-6 of the upper force
    (observed 3e-13 with friction, the wall carrying 24 % of the load). Frictionless spheres are only
    jammed above random close packing (about 0.64; at 0.58 they keep flowing), so that case is held
    at 0.68; the die then carries nothing axially but through contacts with the facets' edges
    (the tall triangles' slanted sides near the corners, normals tilted by ~1e-3): |die force| and
    |upper - lower| < 1e-5 of the upper force (observed ~1e-6)."""
    kw = dict(nParticles=100, dieRadius=4.0, punchSpeed=10.0)
    if frictionless:
        kw.update(friction=False, wallFriction=0.0)
    h, comp = _held_at_rest(params(**kw), 0.68 if frictionless else 0.58)
    f_up, f_low, f_die = comp.forces()
    assert f_up > 0
    assert abs(f_up - f_low - f_die) < 1e-6 * f_up
    if frictionless:
        assert abs(f_die) < 1e-5 * f_up and abs(f_up - f_low) < 1e-5 * f_up
    else:
        assert f_die > 0.05 * f_up


# --- energy -------------------------------------------------------------------------------------

TINY = dict(nParticles=100, dieRadius=4.0)


@pytest.mark.slow
def test_energy_balance_of_a_frictionless_impact():
    """Hammer impact on the upper punch (stroke, rest with held punch, unloading; 100 particles, 2 J/g):
    kinetic at the force step + contact energies = initial + hammer input + punch work - removed
    kinetic energy, within 1e-4 of the input at every sample (observed 3.9e-6 during the stroke,
    1.9e-5 over the run; 8.5e-4 before yade_ext.energy.kinetic_on_step stopped counting the clumped
    punch's member forces twice)."""
    p = params(**TINY, mode="impact", friction=False, wallFriction=0.0, compactionEnergy=2.0, restTime=1e-6)
    h, s, e, summary = die3d.run(p)
    assert summary["final_relative_density"] > summary["fill_relative_density"] + 0.05
    assert summary["energies_final_J"]["plasticDissipation"] > 0.9 * summary["energy_input_J"]
    assert summary["energy_balance_at_rest_rel_error"] < 1e-4
    assert summary["energy_balance_end_rel_error"] < 1e-4
    assert summary["energy_balance_rel_error"] < 1e-4


def test_energy_balance_of_an_impact_with_friction():
    """With friction (particles and walls, mu = 0.1) and free rotations, 60 particles, one 2 J/g
    stroke, rest and unloading: the tangential bookkeeping is exact for the leapfrog scheme
    (contact-law.md, issue 12), so the balance holds within 1e-4 of the input at every sample
    (observed ~1e-5) while friction dissipates more than 1 % of it."""
    p = params(nParticles=60, dieRadius=3.0, mode="impact", compactionEnergy=2.0, restTime=1e-6, punchSpeed=5.0)
    h, s, e, summary = die3d.run(p)
    assert summary["completed"]
    assert summary["energies_final_J"]["frictionDissipation"] > 1e-2 * summary["energy_input_J"]
    assert summary["energy_balance_rel_error"] < 1e-4


# --- quasi-static P(D) ----------------------------------------------------------------------------

def _column_pressure(D, nz, columns, area):
    """Static P(D) of ``columns`` frictionless columns of ``nz`` touching Al spheres (radius R) between
    two steel punches, from contact-law.md alone: every contact of a column carries the same force F
    (statics), loaded monotonically: Hertz F = 4/3 E* sqrt(R0) h^1.5 up to the yield overlap, then
    F = 6 pi c^2 sigma_y R0 h (eq. 2.4-2.7); nz - 1 sphere-sphere contacts (R0 = R/2, E* of Al-Al)
    and 2 sphere-punch contacts (R0 = R, E* of Al-steel) in series share the shortening
    H0 - H, H0 = 2 R nz; D = solid volume / (area H)."""
    from scipy.optimize import brentq
    al, st = materials.ALUMINIUM, materials.STEEL
    sy, c2 = al["yieldStress"], materials.THESIS_C2

    def estar(a, b):
        return 1.0 / ((1 - a["poisson"] ** 2) / a["young"] + (1 - b["poisson"] ** 2) / b["young"])

    def overlap(F, R0, E):
        h_yield = R0 * (9 * math.pi * c2 * sy / (2 * E)) ** 2
        Fy = 6 * math.pi * c2 * sy * R0 * h_yield
        return (3 * F / (4 * E * math.sqrt(R0))) ** (2 / 3) if F <= Fy else F / (6 * math.pi * c2 * sy * R0)

    solid = columns * nz * 4 / 3 * math.pi * R ** 3
    H = solid / (area * D)
    shortening = 2 * R * nz - H
    F = brentq(lambda F: (nz - 1) * overlap(F, R / 2, estar(al, al)) + 2 * overlap(F, R, estar(al, st)) - shortening, 0.0, 1e3)
    return columns * F / area


def test_pressure_of_sphere_columns_is_the_static_solution_at_either_punch_speed():
    """2 x 2 columns of 6 touching Al spheres in a square die (side 4.004 R: no lateral contact),
    frictionless, pressed quasi-statically from D = pi/6 = 0.5236 to 0.57: the upper-punch pressure
    follows the static series solution of the contact law (_column_pressure) within 2 % from
    D = 0.53 on, at 1 m/s and at 0.5 m/s, and the two speeds agree within 2 % (rate independence
    where no rearrangement makes the runs diverge). Checks the 3D pipeline as a whole: punch force,
    die area, the density measure, flat-contact R0 = R, the elastic-plastic branches. (Measured
    deviations are printed; the punch speed excites the column's elastic waves, whose force
    amplitude ~ v sqrt(k m) is the rate effect.)"""
    nz, gap = 6, 1.001
    xy = [(-gap * R, -gap * R), (gap * R, -gap * R), (-gap * R, gap * R), (gap * R, gap * R)]
    centres = [(x, y, R + 2 * R * k) for x, y in xy for k in range(nz)]
    prof = dies.square(2 * gap * R + 0.001 * R)
    fr = die3d.fill_from_positions(centres, np.full(len(centres), R), ["aluminium"] * len(centres), prof)
    curves = {}
    for v in (1.0, 0.5):
        p = params(die="square", dieRadius=(2 * gap + 0.001), nParticles=len(centres), friction=False, wallFriction=0.0,
                   targetDensity=0.57, punchSpeed=v, unload=False)
        h, s, e, summary = die3d.run(p, fill_result=fr)
        sel = s["loading_samples"]
        curves[v] = (s["density"][sel], s["pressure"][sel])
    area = dies.polygon_area(prof)
    for d in (0.53, 0.54, 0.55, 0.56, 0.57):
        static = _column_pressure(d, nz, 4, area)
        P = {v: float(np.interp(d, *curves[v])) for v in curves}
        print(f"D {d}: static {static:.4e} Pa, 1 m/s {P[1.0]:.4e} ({P[1.0] / static - 1:+.4f}), "
              f"0.5 m/s {P[0.5]:.4e} ({P[0.5] / static - 1:+.4f})")
        for v in curves:
            assert abs(P[v] - static) < 0.02 * static, (d, v, P[v], static)
        assert abs(P[1.0] - P[0.5]) < 0.02 * P[0.5]


def affine_tangent_dP_dD(Z):
    """Affine (Voigt) estimate of the tangent dP/dD of uniaxial compaction for equal spheres whose Z
    contacts per particle (isotropic normals) all load plastically, F = k h with k = 6 pi c^2 sigma_y R0,
    R0 = R/2 (contact-law.md, eq. 2.5-2.7). Love-Weber: sigma_zz = (N_c / V) <F 2R n_z^2>, N_c/V = Z D / (2 v),
    v = 4/3 pi R^3. An affine axial strain increment d eps shortens each branch by 2R n_z^2 d eps, so
    dF = k 2R n_z^2 d eps and, with <n_z^4> = 1/5, d sigma_zz = Z D k 4 R^2 d eps / (10 v) = 0.9 Z D c^2 sigma_y d eps.
    With d eps = dD / D (the height shrinks, the mass stays): dP/dD = 0.9 Z c^2 sigma_y."""
    return 0.9 * Z * materials.THESIS_C2 * materials.ALUMINIUM["yieldStress"]


RATE_SEEDS = (1, 2, 3)


@pytest.mark.full_regression
def test_quasistatic_pressure_of_random_packings_is_rate_independent_on_average_and_below_the_affine_estimate():
    """P(D) of random packings at the default punch speed 1 m/s and at half of it (200 particles,
    die radius 5 R, friction 0.1, to D = 0.70), seeds 1-3: the seed means at D = 0.60, 0.65, 0.70
    differ by < 2 % (observed +1.2 %, +0.4 %, +0.8 %). Seed by seed they differ by up to 3-4 %, as
    much as two seeds at one speed do after their rearrangements diverge (seed-to-seed scatter
    8 % at 0.60, 3.5 % at 0.65, 2.5 % at 0.70: standard errors of the mean difference 7.9 %, 2.9 %,
    1.5 %), so at this size rate independence can be shown on the mean only; pointwise it is shown
    on the sphere columns (test above). The tangent dP/dD near 0.65 (0.5 m/s, each seed) lies below
    the affine estimate (an upper bound: it ignores the non-affine relaxation of the particles,
    which lowers the stiffness of a network of springs) and above a tenth of it (observed 0.72,
    0.76, 0.69 of it, Z = 5.9, 6.1, 5.8). 25 min on this machine with two other runs going."""
    curves = {}
    for seed in RATE_SEEDS:
        for v in (1.0, 0.5):
            h, s, e, summary = die3d.run(params(**SMALL, targetDensity=0.70, punchSpeed=v, unload=False, seed=seed))
            sel = s["loading_samples"]
            curves[seed, v] = (s["density"][sel], s["pressure"][sel], s["coordination"][sel])
    for d in (0.60, 0.65, 0.70):
        P = {v: np.array([np.interp(d, *curves[seed, v][:2]) for seed in RATE_SEEDS]) for v in (1.0, 0.5)}
        diff = P[1.0].mean() / P[0.5].mean() - 1
        print(f"P({d}): 1 m/s {P[1.0] / 1e6} MPa, 0.5 m/s {P[0.5] / 1e6} MPa, seed means differ by {diff:+.4f}")
        assert abs(diff) < 0.02, (d, P)
    for seed in RATE_SEEDS:
        D, P, Z = curves[seed, 0.5]
        slope = (np.interp(0.67, D, P) - np.interp(0.63, D, P)) / 0.04
        affine = affine_tangent_dP_dD(float(np.interp(0.65, D, Z)))
        print(f"seed {seed}: dP/dD {slope:.3e} Pa, affine {affine:.3e} Pa (Z {np.interp(0.65, D, Z):.2f}), ratio {slope / affine:.3f}")
        assert 0.1 * affine < slope < affine


# --- bad input ----------------------------------------------------------------------------------

def test_bad_parameters_are_named():
    for kw, msg in [(dict(mode="fast"), "mode"), (dict(die="hexagon"), "die"), (dict(dieMesh="x"), "dieMesh"),
                    (dict(nParticles=0), "nParticles"), (dict(targetDensity=1.2), "targetDensity"),
                    (dict(punchSpeed=0.0), "punchSpeed"), (dict(strokes=0), "strokes"), (dict(assists=-1), "assists"),
                    (dict(timestepFactor=0.0), "timestepFactor"), (dict(fillDamping=1.0), "fillDamping"),
                    (dict(wallFriction=-0.1), "wallFriction"), (dict(seed=-1), "seed"), (dict(dieStl="/nonexistent.stl"), "dieStl"),
                    (dict(restEnergyFraction=1.0), "restEnergyFraction")]:
        with pytest.raises(ValueError, match=msg):
            die3d.build(params(**kw))


# --- double acting --------------------------------------------------------------------------------

DOUBLE_ACTING_SEEDS = (1, 2, 3)


def _axial_profile(summary):
    """(std/mean of the slice densities, top-half minus bottom-half mean slice density)."""
    s = np.asarray(summary["final_slice_relative_density"])
    half = len(s) // 2
    return summary["axial_density_std_over_mean"], float(s[half:].mean() - s[:half].mean())


@pytest.mark.full_regression
def test_double_acting_compacts_more_uniformly_than_single_acting_at_the_same_energy():
    """One 3 J/g stroke on the upper punch against 1.5 J/g from above and 1.5 J/g from below at the
    same moment (300 particles, die radius 5 R, fill height ~ 2.3 die diameters, wall and particle
    friction 0.1; 6 slices). With friction on the die wall the single-acting compact is densest at
    the struck end (top half denser than the bottom half, on every seed); striking from both ends
    makes the profile symmetric: its top-bottom difference is smaller and its axial std/mean
    smaller, on every seed. Observed (seeds 1-3): std/mean 0.038, 0.037, 0.048 single against
    0.024, 0.018, 0.028 double; top - bottom +0.031, +0.036, +0.028 against +0.002, +0.005, -0.004;
    final D 0.619, 0.617, 0.611 against 0.624, 0.622, 0.614 (~8 min here)."""
    single, double = [], []
    for seed in DOUBLE_ACTING_SEEDS:
        base = dict(nParticles=300, dieRadius=5.0, mode="impact", restTime=2e-6, nSlices=6, seed=seed, unload=False)
        s1 = die3d.run(params(**base, compactionEnergy=3.0))[3]
        s2 = die3d.run(params(**base, compactionEnergy=1.5, doubleActing=True))[3]
        single.append(_axial_profile(s1))
        double.append(_axial_profile(s2))
        print(f"seed {seed}: single std/mean {single[-1][0]:.4f} top-bottom {single[-1][1]:+.4f} "
              f"final D {s1['final_relative_density']:.4f} | double std/mean {double[-1][0]:.4f} "
              f"top-bottom {double[-1][1]:+.4f} final D {s2['final_relative_density']:.4f}")
        assert s1["cumulative_energy_J_per_g"][-1] == pytest.approx(s2["cumulative_energy_J_per_g"][-1], rel=1e-12)
    single, double = np.array(single), np.array(double)
    assert (single[:, 1] > 0).all()
    assert (np.abs(double[:, 1]) < single[:, 1]).all()
    assert (double[:, 0] < single[:, 0]).all()


def test_pressed_reaches_the_density_and_stops_the_punch():
    """die3d.pressed (the benchmarks' dense states): the compact at or just past the asked density
    (within one state sample of punch travel) and the upper punch at rest."""
    from yade import O
    p = params(nParticles=60, dieRadius=3.0, punchSpeed=5.0, unload=False)
    h, c = die3d.pressed(p, 0.6)
    assert 0.6 <= c.density() < 0.62
    assert O.bodies[h["upper"]["id"]].state.vel.norm() == 0.0


def test_dense_state_of_the_benchmarks_is_keyed_and_loaded_as_asked(tmp_path, monkeypatch):
    """yade_ext.dense_state (the speed benchmarks' packing): the file is keyed by size and density in the
    output directory; a pressed 60-particle die saved by make() loads as each kind asks (frozen: every
    particle blocked and still, energy off; moving: the upper punch at 1 m/s down, energy on; relaxing:
    punch stopped, particles free), on the loop engines; an unknown kind is refused by name before
    anything is loaded."""
    from yade import O
    from yade_ext import dense_state
    monkeypatch.setenv("YADE_EXT_OUT", str(tmp_path))
    state, meta = dense_state.paths(60, 0.6)
    assert state == tmp_path / "bench_contact_loop" / "dense_N60_0.6.yade.bz2" and meta.name == "dense_N60_0.6.yade.json"
    monkeypatch.setattr(dense_state, "die_params", lambda n: params(nParticles=n, dieRadius=3.0, punchSpeed=5.0, unload=False))
    dense_state.make(60, 0.6)
    with pytest.raises(ValueError, match="kind='pressing'"):
        dense_state.load(60, 0.6, "pressing")
    for kind in dense_state.KINDS:
        m = dense_state.load(60, 0.6, kind)
        assert 0.6 <= m["density"] < 0.62 and len(m["ids"]) == 60
        assert any(type(e).__name__ == "SphereContactLoop" for e in O.engines)
        blocked = {O.bodies[i].state.blockedDOFs for i in m["ids"]}
        assert blocked == ({"xyzXYZ"} if kind == "frozen" else {""})
        assert O.trackEnergy == (kind == "moving")
        assert tuple(O.bodies[m["upper"]].state.vel) == ((0, 0, -1.0) if kind == "moving" else (0, 0, 0))
    # the packing as LIGGGHTS's input: every particle at its place, the planes at the punches' inner faces
    import re
    work = tmp_path / "liggghts"
    work.mkdir()
    assert dense_state.write_liggghts_input(work, m, 10, False, 5, "test", "hertz") == 60
    atoms = np.array((work / "packing.data").read_text().split("Atoms")[1].split(), dtype=float).reshape(-1, 7)
    np.testing.assert_allclose(atoms[:, 4:], [tuple(O.bodies[i].state.pos) for i in m["ids"]], rtol=1e-11)
    up, low = O.bodies[m["upper"]], O.bodies[m["lower"]]
    planes = [float(z) for z in re.findall(r"zplane ([0-9.eE+-]+)", (work / "bench.in").read_text())]
    np.testing.assert_allclose(planes, [low.state.pos[2] + low.shape.extents[2], up.state.pos[2] - up.shape.extents[2]], rtol=1e-9)
