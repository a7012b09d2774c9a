"""Multi-level parts (issue 23): the punch faces (cpp/FlatAnnulus.hpp) against YADE's facet contact,
the levels' geometry and parameters (die3d.levels), and a two-level die pressed with the punches
fixed and moved by the powder-metallurgy rule (die3d.level_punches)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import scenes
from yade_ext import dies, engines, materials, runner
from yade_ext.scenarios import die3d
from yade_ext.scenarios.die3d import levels

R = 50e-6


params = scenes.die_params


# --- geometry (pure numpy) ----------------------------------------------------------------------

def test_region_areas_sum_to_the_compact_cross_section():
    die = dies.regular_polygon(10 * R, 48)
    core = dies.regular_polygon(2 * R, 24)
    areas = levels.region_areas(die, core, [5 * R, 7 * R])
    assert_allclose(areas.sum(), dies.polygon_area(die) - dies.polygon_area(core), rtol=1e-12)
    assert_allclose(areas[1], dies.polygon_area(dies.regular_polygon(7 * R, 48)) - dies.polygon_area(dies.regular_polygon(5 * R, 48)),
                    rtol=1e-12)


def test_the_rule_shrinks_every_level_in_the_same_ratio():
    """Upper face at H0 - S t, a level's face at z0 + v t with v = rule_speed: its height over its fill
    height equals the base level's (H0 - S t) / H0 at every t (fill ratio = compacted ratio)."""
    S, H0 = 1.0, 30 * R
    for z0 in (2 * R, 9 * R):
        v = levels.rule_speed(S, z0, H0)
        for t in np.linspace(0, 0.5 * H0 / S, 7):
            assert_allclose(((H0 - S * t) - (z0 + v * t)) / (H0 - z0), (H0 - S * t) / H0, rtol=1e-12)


def test_exchange_force_counts_only_the_contacts_across_the_boundary():
    p1 = np.array([[1.0, 0, 0], [1.0, 0, 0], [3.0, 0, 0], [0.5, 0, 0]]) * R
    p2 = np.array([[3.0, 0, 0], [1.5, 0, 0], [1.0, 0, 0], [0.0, 2.5, 0]]) * R
    f1 = np.array([[0, 0, 2.0], [0, 0, 100.0], [0, 0, 5.0], [0, 0, -1.0]])
    # pair 0: inner sphere 1 pushed up by 2; pair 2: the inner one is sphere 2, pushed by -5; pair 3: inner pushed -1
    assert_allclose(levels.exchange_force(p1, p2, f1, 2 * R), 2.0 - 5.0 - 1.0, rtol=1e-15)


def test_bad_levels_are_named_before_anything_is_built():
    cases = [(dict(levelRadii="5", levelHeights="0"), "levelHeights"),
             (dict(levelRadii="5,4", levelHeights="0,1,2"), "levelRadii"),
             (dict(levelRadii="5", levelHeights="1,2"), "levelHeights"),
             (dict(levelRadii="5", levelHeights="0,-2"), "levelHeights"),
             (dict(levelRadii="5", levelHeights="0,3", levelMotions="fixed,jump"), "levelMotions"),
             (dict(levelRadii="5", levelHeights="0,3", levelMotions="fixed"), "levelMotions"),
             (dict(levelRadii="5", levelHeights="0,3", levelMotions="speed=-1,fixed"), "levelMotions"),
             (dict(levelRadii="5", levelHeights="0,3", levelMotions="fixed,speed=2"), "levelMotions"),
             (dict(levelRadii="5", levelHeights="0,3", levelMotions="fixed,rule", mode="impact"), "levelMotions"),
             (dict(levelRadii="14", levelHeights="0,3"), "levelRadii"),
             (dict(levelRadii="0.5", levelHeights="0,3"), "levelRadii"),
             (dict(levelRadii="2.5", levelHeights="0,3", coreRadius=1.5), "levelRadii"),
             (dict(levelRadii="a", levelHeights="0,3"), "levelRadii"),
             (dict(levelRadii="5", levelHeights="0,3", particleShape="clump"), "levelRadii")]
    for kw, name in cases:
        with pytest.raises(ValueError, match=name):
            die3d.check(params(**kw))
    die3d.check(params(levelRadii="5", levelHeights="0,3", levelMotions="fixed,rule"))  # a valid one


# --- FlatAnnulus: a punch face over a disc or a ring ---------------------------------------------

def _pressed(face, centre, r_in=3 * R, r_out=8 * R):
    """A fixed elastic sphere of radius R at ``centre`` against a face at z = 0: 'ring' a FlatAnnulus
    between r_in and r_out, 'facet' one large YADE Facet (its edge along y = -2 R: the independent
    reference of a face contact and of an edge contact). Returns (force on the sphere after one step,
    number of its contacts)."""
    from yade import O, utils
    from yade.wrapper import Body, FlatAnnulus
    O.reset()
    wall = materials.loading_steel(label="wall", friction=False)
    O.materials.append(wall)
    ball = materials.aluminium(label="ball", friction=False, adhesion=False, yieldStress=materials.LOADING_ELEMENT_YIELD_STRESS)
    O.materials.append(ball)
    if face == "ring":
        b = Body()
        b.shape = FlatAnnulus(innerRadius=r_in, outerRadius=r_out)
        utils._commonBodySetup(b, 0.0, utils.Vector3(0, 0, 0), material=wall, pos=utils.Vector3(0, 0, 0), fixed=True)
        O.bodies.append(b)
    else:
        O.bodies.append(utils.facet([(-100 * R, -2 * R, 0), (100 * R, -2 * R, 0), (0, 100 * R, 0)], material=wall))
    s = O.bodies.append(utils.sphere(tuple(centre), R, material=ball, fixed=True))
    O.engines = engines.standard_engines()
    O.dt = 1e-9
    runner.run_steps(1)
    return np.array(O.forces.f(s)), sum(1 for I in O.interactions.withBody(s) if I.isReal)


def test_a_sphere_on_a_ring_face_is_a_face_contact_from_either_side():
    """Over the ring (centre 5 R from the axis), 0.02 R deep from above and from below: the force of
    the same sphere on a single YADE facet (an independent face contact), along the normal."""
    ref, n_ref = _pressed("facet", (3 * R, 1 * R, 0.98 * R))
    for z, sign in ((0.98 * R, 1), (-0.98 * R, -1)):
        f, n = _pressed("ring", (4 * R, 3 * R, z))
        assert n == n_ref == 1
        assert_allclose(f, sign * ref, rtol=1e-12, atol=1e-12 * abs(ref[2]))


def test_a_sphere_beyond_a_rim_touches_the_rim_circle():
    """Inside the inner circle and outside the outer one, near the rim: one contact whose force equals
    a YADE facet's edge contact at the same distance from the edge (its magnitude) and points from the
    nearest rim point to the centre; at the axis of a disc it is a face contact; beyond the reach of
    the rim, no contact."""
    d_plane, d_in = 0.5 * R, 0.7 * R  # below the plane / in from the rim: 0.86 R from the rim circle
    ref, _ = _pressed("facet", (0.0, -2 * R - d_in, d_plane))  # beyond the facet's edge y = -2 R
    for rho, outward in ((3 * R - d_in, -1.0), (8 * R + d_in, 1.0)):
        f, n = _pressed("ring", (rho * 0.6, rho * 0.8, d_plane))
        assert n == 1
        assert_allclose(np.linalg.norm(f), np.linalg.norm(ref), rtol=1e-12)
        direction = np.array([outward * 0.6 * d_in, outward * 0.8 * d_in, d_plane]) / math.hypot(d_in, d_plane)
        assert_allclose(f / np.linalg.norm(f), direction, atol=1e-12)
    disc, n_disc = _pressed("ring", (0.0, 0.0, 0.98 * R), r_in=0.0)
    ref_face, _ = _pressed("facet", (3 * R, 1 * R, 0.98 * R))
    assert n_disc == 1
    assert_allclose(disc, ref_face, rtol=1e-12, atol=1e-12 * ref_face[2])
    assert _pressed("ring", (0.0, 3 * R - 0.9 * R, 0.5 * R))[1] == 0  # 1.03 R from the rim circle


# --- a two-level die ----------------------------------------------------------------------------

TWO_LEVEL = dict(nParticles=150, dieRadius=5.0, levelRadii="2.9", levelHeights="0,2")


@pytest.mark.slow
@pytest.mark.parametrize("motions", ["fixed,fixed", "fixed,rule"])
def test_two_level_die_balances_its_forces(motions):
    """A two-level die (150 particles, die 5 R, the outer annulus from 2.9 R, its punch raised 2 R) pressed
    to 0.6 and relaxed under the held punches: the forces on the punches and walls and the net force on
    the particles balance exactly (upper - base - raised - die = minus the particles' net axial force,
    to 1e-9 of the upper force: the faces' forces reach the bodies), that net force is small (< 1e-4 of
    the upper force: at rest), each lower punch carries > 5 %, no particle has passed the raised face or
    overlaps it by 0.2 R, and the compact's density is the solid volume over the two columns."""
    from yade import O
    # a plastic packing at D 0.6 relaxes slowly near the top: its last rattlers still move at ~1 mm/s
    h, comp = scenes.die_held_at_rest(params(**TWO_LEVEL, levelMotions=motions, punchSpeed=10.0), 0.6, max_speed=1e-2)
    f_up, f_low, f_die = comp.forces()
    f_lev = -sum(O.forces.f(i)[2] for i in h["level_facets"])
    net = sum(O.forces.f(i)[2] for i in h["ids"])
    residual = f_up - f_low - f_lev - f_die
    print(f"upper {f_up:.6e} = base {f_low:.6e} + raised {f_lev:.6e} + die {f_die:.6e} "
          f"(residual {residual / f_up:.2e}, particles' net force {net / f_up:.2e})")
    assert abs(residual + net) < 1e-9 * f_up
    assert abs(net) < 1e-4 * f_up
    assert f_lev > 0.05 * f_up and f_low > 0.05 * f_up
    pos = np.array([tuple(O.bodies[i].state.pos) for i in h["ids"]])
    d = np.hypot(pos[:, 0], pos[:, 1])
    outer = h["levels"][1]
    z_face = O.bodies[outer["face"]].state.pos[2]
    over_outer = d > outer["r_in"] + h["radii"]  # wholly over the raised face: none has passed it
    assert (pos[over_outer, 2] > z_face).all()
    assert (z_face - (pos[over_outer, 2] - h["radii"][over_outer])).max() < 0.2 * R
    zu, zl = comp.gap()
    volume = outer["area"] * (zu - z_face) + h["levels"][0]["area"] * (zu - zl)
    assert_allclose(comp.density(), h["solid_volume"] / volume, rtol=1e-12)


@pytest.fixture(scope="module")
def two_level_runs():
    """The small two-level part pressed to 0.62 at 5 m/s, unloaded and ejected, with the outer punch
    fixed and moved by the rule (150 particles: seconds each)."""
    out = {}
    for motions in ("fixed,fixed", "fixed,rule"):
        p = params(**TWO_LEVEL, levelMotions=motions, targetDensity=0.62, punchSpeed=5.0, eject=True, ejectDistance=1.0,
                   ejectSpeed=2.0, ejectRampTime=5e-6)
        out[motions] = die3d.run(p)[3]
    return out


@pytest.mark.slow
def test_two_level_runs_keep_the_energy_balance_and_follow_the_rule(two_level_runs):
    """Both runs complete with the energy balance within 1e-4 of the input (the raised punch's work
    counted, moving or not); with the rule the outer punch has moved down by its fill height x the
    upper punch's relative stroke (z = z0 H / H0, to 1e-3 of z0), fixed it has not moved; every lower
    punch pushes in the ejection."""
    for motions, s in two_level_runs.items():
        lv = s["levels_loaded"]
        print(f"{motions}: D {s['max_relative_density']:.4f}, levels {np.round(lv['relative_density'], 4)} (fill "
              f"{np.round(s['levels_fill']['relative_density'], 4)}), faces "
              f"{np.round(np.array(lv['face_z_m']) / R, 4)} R, step force {lv['step_force_N']}, energy {s['energy_balance_rel_error']:.2e}, "
              f"ejection {s['ejection_force_N']:.3e} N")
        assert s["completed"], s["unfinished_phases"]
        assert s["energy_balance_rel_error"] < 1e-4
        assert s["ejection_force_N"] > 0
        # the levels' solid volumes add up to the compact's (the densities weighted by the columns' volumes)
        for state in (s["levels_fill"], lv):
            volumes = [a * (state["upper_face_z_m"] - z) for a, z in zip(s["level_areas_m2"], state["face_z_m"])]
            assert_allclose(np.dot(state["relative_density"], volumes), s["solid_volume_m3"], rtol=1e-9)
        z0 = s["level_fill_heights_m"][1]
        if motions == "fixed,fixed":
            assert_allclose(lv["face_z_m"][1], z0, rtol=1e-12)
        else:  # the base punch's face is z = 0: the upper face's height is the base level's
            assert_allclose(lv["face_z_m"][1], z0 * lv["upper_face_z_m"] / s["fill_height_m"], rtol=1e-3)
