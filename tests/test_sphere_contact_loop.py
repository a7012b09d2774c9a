"""SphereContactLoop (cpp/SphereContactLoop.{hpp,cpp}, issue 22): the particle-particle contacts in
flat arrays with a neighbour list of their own, against YADE's generic path (collider +
InteractionLoop + Ig2_Sphere_Sphere_ScGeom + our Ip2/Law2) on the same scene, one thread, same time
step. The two paths share only the law's per-contact step (cpp/ContactStep.hpp, itself checked
against tests/reference_law.py elsewhere); the pair search, the geometry, the contact lifecycle,
the history across separation and the force accumulation are separate code, so a wrong one shows up
here as a trajectory that leaves the generic path's. Only the order in which a body's forces are
summed differs: trajectories agree to 1e-9 of their scale, not bit for bit."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import scenes
from yade_ext import engines, interactions_view, materials, runner, timestep

R = 50e-6
# In the 2-thread re-run (scenes.TWO_THREAD_RUN) the generic path's sums do not repeat from run to run: the
# comparisons use the 1e-9 (before chaos) and 1e-12 of each quantity's scale (save/load); with 1 thread
# they are as strict as written ...
TWO_THREADS = scenes.TWO_THREAD_RUN
EARLY_RTOL = 1e-9 if TWO_THREADS else 1e-12
# ... and after the chaos has grown them, a band of 1e-6: the reordered run's band is itself one draw of
# that noise there (2 of 5 runs measured ours at 2.6e-8 of the velocities against a band of 5e-11 x 100)
LATE_FLOOR = 1e-6 if TWO_THREADS else 1e-12
PARTICLE_MASK, WALL_MASK = 1, 3  # walls share the particles' bit but not their mask


def box_scene(contact_loop, n_side=6, seed=3, friction=True, adhesion=True, friction_model="spring", wall_speed=4.0,
              speed=3.0, spacing=2.02, timestep_factor=0.05):
    """n_side^3 spheres (radii in [0.8 R, R], a third steel, the rest aluminium) on a jittered lattice with
    random velocities and spins, in a box of six walls; the +x wall moves in at ``wall_speed``."""
    from yade import O, utils
    rng = np.random.default_rng(seed)
    O.reset()
    al = materials.aluminium(adhesion=adhesion, friction=friction, friction_model=friction_model)
    st = materials.steel(adhesion=adhesion, friction=friction, friction_model=friction_model)
    wall_mat = materials.loading_steel(friction=friction, mu=0.1 if friction else None, friction_model=friction_model)
    for m in (al, st, wall_mat):
        O.materials.append(m)
    a = spacing * R
    L = n_side * a
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_side):
                c = (np.array([i, j, k]) + 0.5) * a + rng.uniform(-0.01, 0.01, 3) * R
                r = R * rng.uniform(0.8, 1.0)
                b = utils.sphere(tuple(c), r, material=st if rng.random() < 1 / 3 else al)
                b.state.vel = tuple(rng.normal(0, speed, 3))
                b.state.angVel = tuple(rng.normal(0, speed / R, 3))
                b.groupMask = PARTICLE_MASK
                O.bodies.append(b)
    walls = []
    for axis in range(3):
        for side, pos in ((-1, 0.0), (+1, L)):
            w = utils.wall(pos, axis=axis, sense=-side, material=wall_mat)
            w.groupMask = WALL_MASK
            walls.append(O.bodies.append(w))
    O.bodies[walls[1]].state.vel = (-wall_speed, 0, 0)
    O.engines = engines.standard_engines(contact_loop=contact_loop)
    O.dt = timestep.critical_time_step(ft=timestep_factor)
    O.trackEnergy = True
    return walls


def state():
    from yade import O
    bodies = [b for b in O.bodies if b.isStandalone and b.shape.__class__.__name__ == "Sphere"]
    pos = np.array([b.state.pos for b in bodies])
    vel = np.array([b.state.vel for b in bodies])
    ang = np.array([b.state.angVel for b in bodies])
    force = np.array([O.forces.f(b.id) for b in bodies])
    return dict(pos=pos, vel=vel, ang=ang, force=force, energy={k: O.energy[k] for k in O.energy.keys()})


def run_both(steps, **scene):
    out = {}
    for loop in ("generic", "own"):
        box_scene(loop, **scene)
        runner.run_steps(steps)
        out[loop] = state()
    return out["generic"], out["own"]


def divergence(a, b, key):
    return np.abs(b[key] - a[key]).max() / np.abs(a[key]).max()


def assert_same_trajectory(g, o, rtol=1e-9, keys=("pos", "vel", "ang", "force")):
    for key in keys:
        scale = np.abs(g[key]).max()
        assert scale > 0
        assert_allclose(o[key], g[key], rtol=0, atol=rtol * scale, err_msg=key)
    for name, value in g["energy"].items():
        scale = max(abs(v) for v in g["energy"].values())
        assert_allclose(o["energy"].get(name, 0.0), value, rtol=0, atol=rtol * scale, err_msg=name)


def compare_with_band(build, early_steps, steps):
    """Run ``build()`` on the generic path, on the generic path with its interactions reordered every 500
    steps (InteractionOrder: the summation order of the forces changed, nothing else) and on ours.
    After ``early_steps`` ours agrees with the generic path to rounding (1e-12 of each quantity's
    scale); at ``steps`` its divergence from the generic path is within 100x that of the reordered
    run, the band that rounding alone opens in this scene. Returns the three final states."""
    from yade import O
    from yade.wrapper import InteractionOrder
    runs = {}
    for name in ("generic", "reordered", "own"):
        build("own" if name == "own" else "generic")
        if name == "reordered":
            order = next(e for e in O.engines if isinstance(e, InteractionOrder))
            order.minBodies, order.onlyWithThreads, order.iterPeriod = 0, False, 500
        runner.run_steps(early_steps)
        early = state()
        runner.run_steps(steps - early_steps)
        runs[name] = (early, state())
    g, o = runs["generic"], runs["own"]
    assert_same_trajectory(g[0], o[0], rtol=EARLY_RTOL)
    for key in ("pos", "vel", "ang", "force"):
        band = divergence(g[1], runs["reordered"][1], key)
        assert divergence(g[1], o[1], key) <= max(LATE_FLOOR, 100 * band), (key, divergence(g[1], o[1], key), band)
    return g[1], runs["reordered"][1], o[1]


def test_collisions_in_a_compressed_box_follow_the_generic_path():
    """216 spheres of two materials, random velocities and spins, friction and adhesion, compressed by a
    wall: contacts form, yield, unload, separate and re-form (the history resumed), 10 000 steps. This
    collisional scene is chaotic: after ~6500 steps the rounding of the sums grows tenfold every few
    hundred steps, on the generic path reordered as much as on ours (1e-8 of the velocities at 10 000
    steps for both)."""
    from yade import O
    g, _, o = compare_with_band(box_scene, 5000, 10000)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    assert loop.contactCount > 100 and loop.rebuilds > 1
    assert loop.countSeparated() > 0  # histories kept for re-contact
    assert o["energy"]["plasticDissipation"] > 0 and o["energy"]["adhesionWork"] != 0 and o["energy"]["frictionDissipation"] > 0


def test_a_large_box_gathers_in_threads_and_reports_where_its_step_goes():
    """1331 spheres in the box (the loop gathers their state in threads in the 2-thread re-run: its
    gatherPerThread lowered to 512 from 8192), 40 steps with O.timingEnabled: the trajectory is the generic path's (1e-12 of each
    quantity's scale; 1e-9 with 2 threads), and the loop's timingDeltas name the parts of its step, each
    timed (a time above zero) once per step."""
    from yade import O
    steps = 40
    box_scene("generic", n_side=11)
    runner.run_steps(steps)
    g = state()
    box_scene("own", n_side=11)
    next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop").gatherPerThread = 512
    O.timingEnabled = True
    try:
        runner.run_steps(steps)
    finally:
        O.timingEnabled = False
    assert_same_trajectory(g, state(), rtol=EARLY_RTOL)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    parts = {label: (t, n) for label, t, n in loop.timingDeltas.data}
    assert list(parts) == ["gather", "neighbour list", "contacts", "body forces"]
    assert all(n == steps and t > 0 for t, n in parts.values()), parts


def test_forces_added_after_the_loop_add_to_its_contact_forces():
    """The loop writes its body forces into the container's summed forces (addForceUnsynced), so that
    NewtonIntegrator has nothing to sum when no other engine adds one; an engine after it that does
    (a PyRunner pushing every particle along z with a position-dependent force) must add to them, not
    replace them or be lost: 300 steps of the box on both paths, within EARLY_RTOL of the generic path's
    trajectory, and the push visible (the same run without it ends elsewhere)."""
    from yade import O
    from yade.wrapper import PyRunner
    push = ("for b in O.bodies:\n"
            "    if b.shape.__class__.__name__ == 'Sphere': O.forces.addF(b.id, (0, 0, 1e-3 * (1 + b.state.pos[0] / 1e-3)))")
    runs = {}
    for loop, pushed in (("generic", True), ("own", True), ("own", False)):
        box_scene(loop)
        if pushed:
            O.engines = O.engines[:-1] + [PyRunner(command=push, iterPeriod=1)] + O.engines[-1:]
        runner.run_steps(300)
        runs[(loop, pushed)] = state()
    assert_same_trajectory(runs[("generic", True)], runs[("own", True)], rtol=EARLY_RTOL)
    assert divergence(runs[("own", True)], runs[("own", False)], "vel") > 1e-3


@pytest.mark.slow
def test_dense_die_compaction_follows_the_generic_path():
    """The 3D die (200 spheres, radius 5 R, friction) pressed at 10 m/s from its settled fill, 10 000
    steps. The settling packing is chaotic too: a reorder of the generic path's sums alone departs from
    it by 1e-13 after 1000 steps and 1e-7 after 10 000 (measured); ours stays within 1e-12 over the
    first 1000 steps and in that band after."""
    import types
    from yade_ext.scenarios import die3d

    def build(loop):
        die3d.build(types.SimpleNamespace(**dict(die3d.DEFAULTS, quiet=True, vtkSnapshots=False, nParticles=200, dieRadius=5.0,
                                                 punchSpeed=10.0, unload=False, contactLoop=loop)))
    compare_with_band(build, 1000, 10000)


def test_sliding_friction_model_follows_the_generic_path():
    g, o = run_both(4000, friction_model="sliding", adhesion=False)
    assert_same_trajectory(g, o)


def test_no_particle_pair_is_left_in_the_interaction_container():
    from yade import O
    box_scene("own")
    runner.run_steps(500)
    ids = {b.id for b in O.bodies if b.shape.__class__.__name__ == "Sphere"}
    # the container itself (O.interactions would put the loop's contacts in: tests/test_interactions_sync.py)
    pairs = [(i.id1, i.id2) for i in interactions_view.unsynced_interactions() if i.id1 in ids and i.id2 in ids]
    assert pairs == []
    # nor a contact of a particle with a wall: the loop holds those too (the walls out of the collider)
    walls = {b.id for b in O.bodies if b.shape.__class__.__name__ == "Wall"}
    assert not [(i.id1, i.id2) for i in interactions_view.unsynced_interactions() if {i.id1, i.id2} & walls]
    assert all(not O.bodies[w].bounded for w in walls)
    c = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop").contacts()
    both = [k for k, (a, b) in enumerate(zip(c["id1"], c["id2"])) if a in ids and b in ids]
    assert len(both) > 0 and all(c["id1"][k] < c["id2"][k] for k in both)
    # a wall's contacts: the wall first (YADE's order), the normal along its axis, towards the particle
    with_wall = [k for k, a in enumerate(c["id1"]) if a in walls]
    assert len(with_wall) > 0 and all(c["id2"][k] in ids for k in with_wall)
    for k in with_wall:
        w = O.bodies[c["id1"][k]]
        side = np.sign(O.bodies[c["id2"][k]].state.pos[w.shape.axis] - w.state.pos[w.shape.axis])
        assert_allclose(c["normal"][k][w.shape.axis], side, rtol=0, atol=1e-15)
    # Newton's third law and the normal along the centre line, contact by contact
    for a, b, n, fn in zip(*([c[key][k] for k in both] for key in ("id1", "id2", "normal", "normalForce"))):
        d = O.bodies[b].state.pos - O.bodies[a].state.pos
        assert abs(abs(np.dot(np.array(n), np.array(d)) / np.linalg.norm(d)) - 1) < 1e-3  # positions moved by one step since
        assert abs(np.cross(np.array(fn), np.array(n))).max() <= 1e-9 * max(1e-30, np.linalg.norm(fn))


def test_save_and_load_mid_run_continue_identically():
    from yade import O
    box_scene("own")
    runner.run_steps(3000)
    O.saveTmp("scl")
    runner.run_steps(2000)
    straight = state()
    O.loadTmp("scl")
    runner.run_steps(2000)
    resumed = state()
    if TWO_THREADS:
        assert_same_trajectory(straight, resumed, rtol=1e-12)
        return
    for key in ("pos", "vel", "ang", "force"):
        np.testing.assert_array_equal(resumed[key], straight[key], err_msg=key)
    assert resumed["energy"] == straight["energy"]


def test_switching_from_the_generic_path_mid_run_takes_its_contacts():
    """A run started on the generic path (or a scene saved by it) continues on SphereContactLoop with its
    live contacts and kept histories: the same trajectory as the generic path continued."""
    from yade import O
    from yade.wrapper import InteractionLoop, SphereContactLoop
    box_scene("generic")
    runner.run_steps(3000)
    O.saveTmp("switch")
    runner.run_steps(3000)
    g = state()
    O.loadTmp("switch")
    engines.replace_engines(engines.standard_engines(contact_loop="own"))
    runner.run_steps(3000)
    o = state()
    assert_same_trajectory(g, o)


def test_bad_set_ups_are_named():
    from yade import O, utils
    box_scene("own", n_side=2)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    loop.skin = -1e-6
    with pytest.raises(ValueError, match="skin"):
        runner.run_steps(1)
    box_scene("own", n_side=2)
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    loop.gatherPerThread = 0
    with pytest.raises(ValueError, match="gatherPerThread=0"):
        runner.run_steps(1)
    box_scene("own", n_side=2)
    O.engines[0].minInteractionsPerThread = -1
    with pytest.raises(ValueError, match="minInteractionsPerThread=-1"):
        runner.run_steps(1)
    # a wall with the particles' own mask would lose its contacts with them
    box_scene("own", n_side=2)
    w = utils.wall(-R, axis=2, sense=1)
    w.groupMask = PARTICLE_MASK
    wid = O.bodies.append(w)
    with pytest.raises(ValueError, match=f"body {wid} .*groupMask"):
        runner.run_steps(1)
    with pytest.raises(ValueError, match="contact_loop"):
        engines.standard_engines(contact_loop="fast")


def test_stored_die_reference_holds_on_our_loop():
    """The 3D die's stored reference qs_small (60 particles pressed to 0.62 and unloaded: P(D),
    springback, unloading stiffness, energy balance < 1e-4, its measured bands) run with
    contactLoop='own' (a change of the summation order only, hence an allowed override)."""
    from yade_ext import regression
    summary, _ = regression.run_and_compare("die_3d", "qs_small", contactLoop="own")
    assert summary["completed"]


#: the chain's and 2D assemblies' particles do not rotate (blockedDOFs): their angular velocities are 0
PLANAR_KEYS = ("pos", "vel", "force")


def _scenario_states(build, defaults, contact_loop, steps, reordered=False, **overrides):
    """state() of a scenario's scene built with ``contact_loop`` after each 1000 of ``steps`` steps, and the
    deformation its ParticleRecorder recorded (each particle's share of its contacts' overlaps, or of
    their permanent deformation once open: on our loop, read from its pairs, which are not in the
    interaction container) at every sample. ``reordered``: the generic path with its interactions
    reordered every 500 steps (InteractionOrder), the band of compare_with_band."""
    import types
    from yade import O
    from yade.wrapper import InteractionOrder
    h = build(types.SimpleNamespace(**dict(defaults, contactLoop=contact_loop, **overrides)))
    assert (engines.CONTACT_LOOP_LABEL in [e.label for e in O.engines]) == (contact_loop == "own")
    if reordered:
        order = next(e for e in O.engines if isinstance(e, InteractionOrder))
        order.minBodies, order.onlyWithThreads, order.iterPeriod = 0, False, 500
    states = []
    for _ in range(steps // 1000):
        runner.run_steps(1000)
        states.append(state())
    return states, h["series"].arrays()["deformation"]


def test_paper_a_chain_follows_the_generic_path_to_the_bit():
    """The 1D chain (scenarios/chain.py, contactLoop='own', with adhesion) over 10 000 steps: each particle
    has two contacts, and a sum of two terms does not depend on its order, so the loop must give the
    generic path's trajectories and forces to the last bit with 1 thread (1e-12 of their scale with 2);
    the energies, sums over all contacts in another order, and the recorded deformations within 1e-12."""
    from yade_ext.scenarios import chain
    generic, deformation_generic = _scenario_states(chain.build, chain.DEFAULTS, "generic", 10000, nParticles=60, adhesion=True)
    own, deformation_own = _scenario_states(chain.build, chain.DEFAULTS, "own", 10000, nParticles=60, adhesion=True)
    assert np.abs(generic[-1]["vel"][:, 0]).max() > 0, "the shock must have entered the chain"
    assert deformation_generic.max() > 0
    for g, o in zip(generic, own):
        assert_same_trajectory(g, o, rtol=1e-12, keys=PLANAR_KEYS)
        if not TWO_THREADS:
            for key in ("pos", "vel", "ang", "force"):
                np.testing.assert_array_equal(o[key], g[key], err_msg=key)
    assert_allclose(deformation_own, deformation_generic, rtol=0, atol=1e-12 * deformation_generic.max())


def test_paper_d_hex_assembly_follows_the_generic_path():
    """The 2D hexagonal assembly (scenarios/assembly2d, contactLoop='own', friction and adhesion) struck by
    its hammer, over 10 000 steps: trajectories, energies and the recorded deformation within the issue's
    1e-9 of each quantity's scale (six contacts a particle: the order of their sum differs; measured 4e-12
    on the velocities). The net forces, sums of six nearly cancelling terms in another order (their walls
    and hammer are the loop's tools too since session 18), also within 1e-9 over the first 5000 steps
    (measured 2.5e-19 after 10 steps, 2.0e-11 at 3000); after that, as rounding grows in this chaotic
    packing (2.4e-9 at 10 000), within the band a mere reordering of the generic path's sums opens
    (compare_with_band's 100x), as in the box and die tests."""
    from yade_ext.scenarios import assembly2d
    kw = dict(friction=True, adhesion=True, widthRadii=12.0, nRows=12)
    generic, deformation_generic = _scenario_states(assembly2d.build, assembly2d.DEFAULTS, "generic", 10000, **kw)
    reordered, _ = _scenario_states(assembly2d.build, assembly2d.DEFAULTS, "generic", 10000, reordered=True, **kw)
    own, deformation_own = _scenario_states(assembly2d.build, assembly2d.DEFAULTS, "own", 10000, **kw)
    for k, (g, r, o) in enumerate(zip(generic, reordered, own)):
        assert_same_trajectory(g, o, rtol=1e-9, keys=("pos", "vel"))
        # in the 2-thread process, whose generic path does not repeat its own sums, the late band throughout
        if k < 5 and not TWO_THREADS:
            assert_same_trajectory(g, o, rtol=1e-9, keys=("force",))
        else:
            band = divergence(g, r, "force")
            assert divergence(g, o, "force") <= max(1e-9, LATE_FLOOR, 100 * band), (k, divergence(g, o, "force"), band)
        np.testing.assert_array_equal(o["ang"], g["ang"])  # rotations blocked: zero on both
    assert deformation_generic.max() > 0
    assert_allclose(deformation_own, deformation_generic, rtol=0, atol=1e-9 * deformation_generic.max())


def test_recorded_deformation_counts_the_loops_separated_contacts():
    """After the hammer of a small random 2D assembly (friction, adhesion) has left, contacts have opened
    with permanent deformation: the ParticleRecorder's deformation must count them from our loop's pairs
    (those still in its list and those parked outside it) as it counts the generic path's interactions and
    the law's separated contacts. The run is bit for bit the generic path's until 3.4e-5 s (then the
    rounding of a reordered sum grows chaotically, measured): compared up to 3e-5 s, where the particles'
    separated contacts carry a permanent deformation far above the tolerance."""
    import types
    from yade import O
    from yade_ext.scenarios import assembly2d
    kw = dict(case="random", nParticles=16, widthRadii=8.0, friction=True, adhesion=True, stopCriterion="time", maxTime=3e-5)
    out, kept = {}, {}
    for loop in ("generic", "own"):
        h, series, _, _ = assembly2d.run(types.SimpleNamespace(**dict(assembly2d.DEFAULTS, contactLoop=loop, **kw)))
        out[loop] = series["deformation"]
        particles = set(h["ids"])
        # what separated particle pairs add to the deformation at the end (each particle's share: half): the
        # generic Law2's kept histories, or the loop's (engines.separated_history() reads both)
        kept[loop] = {(ph.id1, ph.id2): (ph.residualOverlap, ph.maxOverlap, ph.yielded) for ph in engines.separated_history()
                      if ph.id1 in particles and ph.id2 in particles}
        if loop == "own":
            assert next(e for e in O.engines if e.label == engines.CONTACT_LOOP_LABEL).countSeparated() > 0
    assert out["generic"].max() > 0
    separated_share = sum(hres for hres, _, yielded in kept["generic"].values() if yielded)
    assert separated_share > 1e-3 * out["generic"].max(), "separated particle contacts must carry permanent deformation"
    # the same separated pairs with the same history on both paths (SphereContactLoop.separatedHistory)
    assert sorted(kept["own"]) == sorted(kept["generic"])
    for k, (hres, h0, yielded) in kept["generic"].items():
        assert kept["own"][k][2] == yielded
        assert_allclose(kept["own"][k][:2], (hres, h0), rtol=0, atol=1e-12 * out["generic"].max())
    assert_allclose(out["own"], out["generic"], rtol=0, atol=1e-12 * out["generic"].max())
