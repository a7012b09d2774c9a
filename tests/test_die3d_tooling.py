"""Tooling of the 3D die (issue 23): core rods (bushings), precompaction before the impact strokes,
density-dependent die-wall friction. Small packings (100-150 particles); the settled fills are
cached in out/die_3d/.fill_cache like the scenario's."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import scenes
from yade_ext import dies, engines, materials, runner
from yade_ext.scenarios import die3d
from yade_ext.scenarios.die3d import analysis, wall_friction

R = 50e-6


params = scenes.die_params


BUSHING = dict(nParticles=150, dieRadius=6.0, coreRadius=2.0)


# --- geometry (pure numpy) ----------------------------------------------------------------------

def _keyhole_area(outer, inner):
    """Shoelace area of the annulus written as ONE polygon: the outer loop counter-clockwise, a cut
    to the inner loop, the inner loop clockwise, back along the cut (the cut's two passes cancel)."""
    loop = np.vstack([outer, outer[:1], inner[:1], inner[::-1], inner[:1], outer[:1]])
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def test_annulus_area_is_the_shoelace_area_of_the_die_with_its_hole():
    """The compact's cross-section with a core rod (die area minus core area, as scene.build takes
    it) equals the shoelace area of the single keyhole polygon of the annulus and the closed form
    n/2 r^2 sin(2 pi/n) of the two regular polygons (1e-12)."""
    die, core = dies.regular_polygon(6 * R, 48), dies.regular_polygon(2 * R, 24)
    annulus = dies.polygon_area(die) - dies.polygon_area(core)
    closed = 24 * (6 * R) ** 2 * math.sin(2 * math.pi / 48) - 12 * (2 * R) ** 2 * math.sin(2 * math.pi / 24)
    assert_allclose(_keyhole_area(die, core), annulus, rtol=1e-12)
    assert_allclose(annulus, closed, rtol=1e-12)


def test_annulus_rings_of_a_uniform_grid_have_the_grid_fraction():
    """A uniform grid of small spheres filling the annulus between a 48-gon die of radius 15 and a
    24-gon core of radius 5: every ring reads the grid's solid fraction (within 5e-3: the cells cut
    by the rings' edges), the ring areas add up to the annulus."""
    die, core = dies.regular_polygon(15.0, 48), dies.regular_polygon(5.0, 24)
    g = np.arange(-15, 15, 0.05) + 0.025
    xy = np.array([(x, y) for x in g for y in g])
    xy = xy[(dies.signed_distance(xy, die) > 0) & (dies.signed_distance(xy, core) < 0)]
    r = np.full(len(xy), 0.01)
    fraction = 4 / 3 * math.pi * 0.01 ** 3 / 0.05 ** 2
    edges, D = analysis.annulus_rings(xy, r, 1.0, die, core, 5)
    assert_allclose(D, fraction, rtol=5e-3)
    assert_allclose(edges[[0, -1]], [5.0, 15.0], rtol=1e-12)


def test_annulus_rings_keep_the_solid_volume_of_large_spheres():
    """Spheres as large as the rings are wide (radius 1 in rings of width 2): the rings' densities
    weighted by their areas give back the compact's mean density (volume conserved, 1e-12), and a
    layer of spheres centred on a ring boundary puts half its volume in each of the two rings (the
    volume is shared by the rings it spans, not put where the centre is)."""
    die, core = dies.regular_polygon(15.0, 48), dies.regular_polygon(5.0, 24)
    rng = np.random.default_rng(3)
    ang, rad = rng.uniform(0, 2 * math.pi, 300), rng.uniform(6.2, 13.8, 300)
    xy = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    r = np.full(300, 1.0)
    annulus = dies.polygon_area(die) - dies.polygon_area(core)
    edges, D = analysis.annulus_rings(xy, r, 4.0, die, core, 5)
    area = np.diff([0.0] + [dies.area_within_radius(die, e) - dies.area_within_radius(core, e) for e in edges[1:]])
    assert_allclose((D * area).sum() / annulus, 300 * 4 / 3 * math.pi / (annulus * 4.0), rtol=1e-12)
    layer = 9.0 * np.column_stack([np.cos(np.arange(25) * 2 * math.pi / 25), np.sin(np.arange(25) * 2 * math.pi / 25)])
    _, one = analysis.annulus_rings(layer, np.full(25, 1.0), 2.0, die, core, 5)
    # the layer's centres on the boundary r = 9 between rings [7, 9] and [9, 11]: half its volume in each
    assert_allclose(one[1] * area[1], one[2] * area[2], rtol=1e-9)
    assert one[0] == 0 and one[3:].sum() == 0


# --- bad input ----------------------------------------------------------------------------------

def _stl(path, triangles):
    return str(dies.write_ascii_stl(path, triangles))


def test_bad_tooling_is_named_before_the_fill(tmp_path):
    """A core rod touching or outside the die, an open STL, a tapered (not prismatic) STL, an STL in
    millimetres (a die of 15 mm written as 15 m): each a ValueError naming the parameter, raised by fill() before anything settles."""
    from yade import O
    prism = dies.prism_triangles(dies.regular_polygon(2 * R, 12), 0.0, R)
    off_centre = dies.prism_triangles(dies.regular_polygon(2 * R, 12) + [3.5 * R, 0], 0.0, R)
    frustum = []
    lo, hi = dies.regular_polygon(2 * R, 12), dies.regular_polygon(1.5 * R, 12)
    for i in range(12):
        j = (i + 1) % 12
        frustum += [((*lo[i], 0), (*lo[j], 0), (*hi[j], R)), ((*lo[i], 0), (*hi[j], R), (*hi[i], R)),
                    ((0, 0, 0), (*lo[j], 0), (*lo[i], 0)), ((0, 0, R), (*hi[i], R), (*hi[j], R))]
    cases = [(dict(coreRadius=5.0), "coreRadius"),  # 0.97 R to the wall of a 6 R die
             (dict(coreStl=_stl(tmp_path / "open.stl", prism[[k for k in range(len(prism)) if k % 4 != 3]])), "coreStl.*not closed"),
             (dict(coreStl=_stl(tmp_path / "taper.stl", np.array(frustum))), "coreStl.*not a prism"),
             (dict(coreStl=_stl(tmp_path / "off.stl", off_centre)), "coreStl.*core rod leaves only"),
             (dict(dieStl=_stl(tmp_path / "mm.stl", dies.prism_triangles(dies.regular_polygon(7.5, 24), 0.0, 1.0))),
              "dieStl.*millimetres")]
    for kw, msg in cases:
        O.reset()
        with pytest.raises(ValueError, match=msg):
            die3d.fill(params(**dict(BUSHING, fillCache=False, **kw)))
        assert len(O.bodies) == 0 and O.iter == 0  # nothing was built or run (ymport only reads)


# --- a bushing pressed quasi-statically, ejected --------------------------------------------------

@pytest.fixture(scope="module")
def bushing_qs():
    from yade import O
    p = params(**BUSHING, targetDensity=0.62, punchSpeed=5.0, eject=True, ejectDistance=1.0, ejectSpeed=2.0, ejectRampTime=5e-6)
    h, s, e, summary = die3d.run(p)
    pos = np.array([tuple(O.bodies[i].state.pos) for i in h["ids"]])
    return p, h, s, summary, pos


@pytest.mark.slow
def test_bushing_particles_stay_between_the_core_rod_and_the_die(bushing_qs):
    """After pressing to 0.62 and ejecting, no particle reaches into the core rod or out of the die
    by more than 0.1 R (the containment bound of the die without a core); the fill placed none in
    the core; the relative density's area is the annulus."""
    p, h, s, summary, pos = bushing_qs
    assert summary["completed"], summary["unfinished_phases"]
    r = h["radii"]
    core = dies.regular_polygon(p.coreRadius * R, p.coreSegments)
    into_core = (r + dies.signed_distance(pos[:, :2], core)).max()  # > 0: overlapping the core's wall
    out_of_die = -(dies.signed_distance(pos[:, :2], h["profile"]) - r).min()
    fill_into_core = (r + dies.signed_distance(h["fill"]["centres"][:, :2], core)).max()
    print(f"into core {into_core / R:.4f} R, out of die {out_of_die / R:.4f} R, fill into core {fill_into_core / R:.2e} R")
    assert into_core < 0.1 * R and out_of_die < 0.1 * R and fill_into_core < 1e-3 * R
    assert_allclose(summary["die_area_m2"], dies.polygon_area(h["profile"]) - dies.polygon_area(core), rtol=1e-12)


@pytest.mark.slow
def test_bushing_ejection_is_resisted_by_both_walls(bushing_qs):
    """Pushed out, the compact rubs on the die wall and on the core rod: both walls' axial forces
    resist the motion (> 0) and together stay below the lower punch's push (the rest accelerates the
    compact: at 2 m/s after a 5 µs ramp its momentum still grows over the 1 R of travel); the rings
    run from the core to the die."""
    p, h, s, summary, pos = bushing_qs
    die, core, push = (summary[k] for k in ("ejection_die_wall_sliding_force_N", "ejection_core_rod_sliding_force_N",
                                            "ejection_sliding_force_N"))
    print(f"ejection: lower punch {push:.4e} N, die wall {die:.4e} N, core rod {core:.4e} N; rings "
          f"{np.round(summary['final_ring_relative_density'], 4)}")
    assert die > 0 and core > 0 and die + core < push
    assert len(summary["final_ring_relative_density"]) == p.nRings
    assert_allclose(summary["ring_edges_m"][0], p.coreRadius * R, rtol=1e-12)


SMALL_BUSHING = dict(nParticles=100, dieRadius=5.0, coreRadius=1.5)


@pytest.mark.slow
def test_static_balance_of_a_bushing_counts_both_walls():
    """At rest under a held upper punch (100 particles, die 5 R, core 1.5 R, pressed to 0.58, then
    relaxed as in test_die3d's static test): upper punch force = lower punch force + die-wall force +
    core-rod force within 1e-6 of the upper force, the core carrying a part (> 1 %) of the load."""
    from yade import O
    h, comp = scenes.die_held_at_rest(params(**SMALL_BUSHING, punchSpeed=10.0), 0.58)
    f_up, f_low, f_die = comp.forces()
    f_core = -sum(O.forces.f(i)[2] for i in h["core_facets"])  # independent of tooling.core_force
    print(f"upper {f_up:.6e} N = lower {f_low:.6e} + die {f_die:.6e} + core {f_core:.6e} N "
          f"(residual {(f_up - f_low - f_die - f_core) / f_up:.2e})")
    assert f_core > 0.01 * f_up
    assert abs(f_up - f_low - f_die - f_core) < 1e-6 * f_up


@pytest.mark.slow
def test_energy_balance_of_an_impact_on_a_bushing():
    """One 1 J/g stroke on a bushing (100 particles, die 5 R, core 1.5 R, friction on), rest and
    unloading: the balance closes within 1e-4 of the input at every sample, as without a core."""
    p = params(**SMALL_BUSHING, mode="impact", compactionEnergy=1.0, restTime=1e-6, punchSpeed=5.0)
    h, s, e, summary = die3d.run(p)
    assert summary["completed"], summary["unfinished_phases"]
    print(f"energy balance {summary['energy_balance_rel_error']:.2e}, D {summary['final_relative_density']:.4f}")
    assert summary["final_relative_density"] > summary["fill_relative_density"] + 0.02
    assert summary["energy_balance_rel_error"] < 1e-4


# --- precompaction ------------------------------------------------------------------------------

@pytest.mark.slow
def test_precompaction_reaches_its_density_then_the_stroke_keeps_the_energy_balance():
    """Impact mode with precompactDensity = fill + 0.04 (100 particles, die 4 R): the press phase
    ends at the target (above it by less than one state sample of punch travel: 1e-3 here), the
    stroke compacts further, and the energy balance closes within 1e-4 of the input across both
    phases; the stroke's energy is booked once (cumulative energy = compactionEnergy)."""
    base = dict(nParticles=100, dieRadius=4.0)
    D_fill = die3d.fill(params(**base))
    D_fill = float(np.sum(4 / 3 * math.pi * D_fill["radii"] ** 3) / (D_fill["area"] * D_fill["top"]))
    target = round(D_fill + 0.04, 3)
    p = params(**base, mode="impact", precompactDensity=target, compactionEnergy=1.0, restTime=1e-6, punchSpeed=5.0)
    h, s, e, summary = die3d.run(p)
    assert summary["completed"], summary["unfinished_phases"]
    D_pre = summary["precompact_relative_density"]
    print(f"fill {D_fill:.4f}, precompacted {D_pre:.4f} / {target}, after the stroke {summary['stroke_relative_densities']}, "
          f"energy balance {summary['energy_balance_rel_error']:.2e}")
    assert target <= D_pre < target + 1e-3
    assert summary["stroke_relative_densities"][0] > D_pre + 0.01
    assert summary["cumulative_energy_J_per_g"][-1] == pytest.approx(1.0, rel=1e-12)
    assert summary["energy_balance_rel_error"] < 1e-4


# --- density-dependent die-wall friction ---------------------------------------------------------

def test_friction_table_is_linear_between_the_modnet_points_and_clamped():
    table = wall_friction.parse_table(die3d.DEFAULTS["wallFrictionTable"])
    assert [wall_friction.mu_of_density(r, table) for r in (3.0, 4.0, 5.75, 7.5, 8.0)] == pytest.approx(
        [0.14, 0.14, 0.105, 0.07, 0.07], rel=1e-12)


def test_a_sliding_sphere_follows_a_changed_friction_coefficient():
    """An Al sphere pressed into a fixed steel box (constant overlap) and moved along x at constant
    speed: once it slides, the box's tangential force is mu |F_n| for the mu set on the live contact
    by wall_friction.apply_mu: 0.1 (the pair's), then 0.05 (drops at the next step) and 0.14 (above
    the particles' 0.1: the law follows it). Force on the body, 1e-9."""
    from yade import O, utils
    O.reset()
    al = materials.aluminium(adhesion=False, friction=True)
    wall = materials.loading_steel(label="die", friction=True, mu=0.1)
    O.materials.append(al)
    O.materials.append(wall)
    box = O.bodies.append(utils.box((0, 0, -R), (10 * R, 10 * R, R), material=wall, fixed=True))
    sphere = utils.sphere((0, 0, R - 0.02 * R), R, material=al)
    sphere.dynamic = False
    sid = O.bodies.append(sphere)
    O.engines = engines.standard_engines()
    O.dt = 1e-9
    runner.run_steps(1)
    O.bodies[sid].state.vel = (0.5, 0, 0)

    def slide_and_read():
        runner.run_steps(4000)  # 1 µm of slip: far beyond the tangential spring's elastic range
        f = O.forces.f(box)
        return abs(f[0]) / abs(f[2])
    assert slide_and_read() == pytest.approx(0.1, rel=1e-9)
    for mu in (0.05, 0.14):
        assert wall_friction.apply_mu(mu, [box]) == 1
        ratio = slide_and_read()
        print(f"mu {mu}: |Ft|/|Fn| = {ratio:.12f}")
        assert ratio == pytest.approx(mu, rel=1e-9)


@pytest.mark.slow
def test_density_law_sets_the_table_mu_on_every_live_wall_contact():
    """Iron powder pressed to 0.70 with wallFrictionLaw='density' (60 particles, die 3 R): at the end
    every live contact of the die's facets and the punch faces carries the table's μ at the compact's
    mean density of the last update (powder mass / (A x gap), g/cm^3), below the fill's μ of 0.14."""
    from yade import O
    p = params(nParticles=60, dieRadius=3.0, powder="iron", wallFrictionLaw="density", targetDensity=0.70, punchSpeed=5.0,
               unload=False)
    h, s, e, summary = die3d.run(p)
    rho = h["powder_mass"] / (h["area"] * (s["z_upper"][-1] - s["z_lower"][-1])) * 1e-3
    mu = float(np.interp(rho, [4.0, 7.5], [0.14, 0.07]))
    live = [I.phys.tangensOfFrictionAngle for b in h["facets"] + [h["upper"]["flat"], h["lower"]["flat"]]
            for I in O.interactions.withBody(b) if I.isReal]
    print(f"rho {rho:.3f} g/cm3, mu {mu:.4f}, {len(live)} wall contacts, summary mu {summary['wall_friction_final_mu']:.4f}")
    assert len(live) > 20 and mu < 0.12
    assert_allclose(live, mu, rtol=1e-12)
    assert_allclose(summary["wall_friction_final_mu"], mu, rtol=1e-12)


@pytest.mark.slow
def test_core_rod_moving_with_the_lower_punch_in_the_ejection():
    """coreMotion='withLower' (100 particles, die 5 R, core 1.5 R, pressed to 0.58, unloaded, ejected
    by 0.5 R): the core's facets travel with the lower punch (displacements equal to 1e-9 R), the
    energy balance closes within 1e-4 of the largest input with the core's work counted."""
    from yade import O
    p = params(**SMALL_BUSHING, coreMotion="withLower", targetDensity=0.58, punchSpeed=10.0, eject=True, ejectDistance=0.5,
               ejectSpeed=2.0, ejectRampTime=2e-6)
    h = die3d.build(p)
    z_core0 = O.bodies[h["core_facets"][0]].state.pos[2]
    z_low0 = O.bodies[h["lower"]["id"]].state.pos[2]
    h, s, e, summary = die3d.run(p, fill_result=h["fill"])
    assert summary["completed"], summary["unfinished_phases"]
    moved_core = O.bodies[h["core_facets"][0]].state.pos[2] - z_core0
    moved_lower = O.bodies[h["lower"]["id"]].state.pos[2] - z_low0
    print(f"lower punch moved {moved_lower / R:.4f} R, core {moved_core / R:.4f} R, energy balance "
          f"{summary['energy_balance_rel_error']:.2e}, core work share {summary['punch_work_J']:.3e} J")
    assert moved_lower >= 0.5 * R
    assert abs(moved_core - moved_lower) < 1e-9 * R
    assert summary["energy_balance_rel_error"] < 1e-4
