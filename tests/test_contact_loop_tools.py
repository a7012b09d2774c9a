"""SphereContactLoop's contacts of particles with tools (facets, boxes, axis-aligned walls;
cpp/SphereContactLoopTools.cpp, cpp/ToolContactGeometry.hpp), against YADE's generic path: its
Ig2_Facet_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom and Ig2_Wall_Sphere_ScGeom, the collider and the
InteractionLoop, on the same scenes, one thread, same time step. The two share only the law's step
(cpp/ContactStep.hpp), so a wrong geometry, lever arm, candidate list or force on a tool shows here
as a contact or a tool's force that leaves the generic path's."""
import numpy as np
from numpy.testing import assert_allclose

import scenes
from yade_ext import engines, interactions_view, materials, runner, timestep

R = 50e-6
TWO_THREADS = scenes.TWO_THREAD_RUN
RTOL = 1e-9 if TWO_THREADS else 1e-12  # before chaos: rounding of sums taken in another order
PARTICLE_MASK, TOOL_MASK = 1, 3


def _loop():
    from yade import O
    return next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")


def tool_zoo(contact_loop, seed=5, friction=True, adhesion=True, tools_last=False, bulk=False):
    """Spheres thrown at every kind of tool contact: a tilted facet (its face, edges and vertices), a
    tilted, spinning Box (spheres that start with their centre inside it, and outside), and walls of
    sense -1, 0 and +1; friction, adhesion, spins. ``bulk``: the spheres' material has the bulk response
    with psi_b = 0.999, so that one contact confines a sphere and every later contact of it carries a
    bulk force. Returns the tools' ids by kind."""
    from yade import O, utils
    rng = np.random.default_rng(seed)
    O.reset()
    al = materials.aluminium(adhesion=adhesion, friction=friction)
    if bulk:
        al.highDensity, al.psiB = "bulk", 0.999
    st = materials.loading_steel(friction=friction, mu=0.2 if friction else None)
    for m in (al, st):
        O.materials.append(m)
    tools, tool_bodies = {}, []

    def add_tool(b, kind):
        b.groupMask = TOOL_MASK
        tool_bodies.append((b, kind))

    def append_tools():
        for b, kind in tool_bodies:
            tools.setdefault(kind, []).append(O.bodies.append(b))

    # a facet tilted about two axes, at the origin, about 6 R across
    q = np.array([[0, 0, 0], [6 * R, 0, 0.5 * R], [2 * R, 5 * R, -0.7 * R]])
    add_tool(utils.facet([tuple(v) for v in q], material=st), "facet")
    # a Box rotated about (1, 1, 0), spinning slowly, at (20 R, 0, 0)
    box = utils.box((20 * R, 0, 0), (3 * R, 2 * R, 1.5 * R), orientation=utils.Quaternion((1, 1, 0), 0.4), material=st, fixed=True)
    box.state.angVel = (0, 0, 200.0)
    add_tool(box, "box")
    for sense, x in ((-1, -12 * R), (0, 40 * R), (1, 52 * R)):
        add_tool(utils.wall(x, axis=0, sense=sense, material=st), "wall")
    if not tools_last:
        append_tools()
    # spheres around each tool, touching it (0.05 of their radius) and moving slowly into it; some start
    # inside the box (its inside branch). All are thrown off within 200 steps: contacts form, load, unload
    # and end, and their histories stay
    placed = []  # (centre for a radius r, velocity)
    centre_of_facet = q.mean(axis=0)
    n = np.cross(q[1] - q[0], q[2] - q[0])
    n /= np.linalg.norm(n)
    for k in range(8):  # above and below the face
        at, side = centre_of_facet + rng.uniform(-0.25, 0.25, 2) @ np.array([q[1] - q[0], q[2] - q[0]]), rng.choice([-1.0, 1.0])
        placed.append((lambda r, at=at, side=side: at + side * 0.95 * r * n, -side * n * 0.2))
    # beyond its vertices and the middles of its edges
    for k, point in enumerate(list(q) + [(q[i] + q[(i + 1) % 3]) / 2 for i in range(3)]):
        out = (point - centre_of_facet) / np.linalg.norm(point - centre_of_facet)
        d = out + (1 if k % 2 else -1) * n
        d /= np.linalg.norm(d)
        placed.append((lambda r, point=point, d=d: point + 0.95 * r * d, -0.2 * d))
    for k in range(12):
        c = np.array([20 * R, 0, 0]) + rng.uniform(-1, 1, 3) * np.array([4.2, 3.2, 2.6]) * R
        placed.append((lambda r, c=c: c, (np.array([20 * R, 0, 0]) - c) / R * 0.1))
    for x, side in ((-12 * R, 1), (40 * R, -1), (40 * R, 1), (52 * R, -1)):
        for k in range(3):
            placed.append((lambda r, x=x, side=side, k=k: np.array([x + side * 0.95 * r, (k - 1) * 3 * R, 4 * R * side]), np.array([-side * 0.2, 0, 0])))
    for centre, v in placed:
        r = R * rng.uniform(0.85, 1.0)
        b = utils.sphere(tuple(centre(r)), r, material=al)
        b.state.vel = tuple(v + rng.normal(0, 0.05, 3))
        b.state.angVel = tuple(rng.normal(0, 0.2 / R, 3))
        b.groupMask = PARTICLE_MASK
        O.bodies.append(b)
    if tools_last:  # ids above the particles': a tool's contact is (tool, particle) but its history (particle, tool)
        append_tools()
    O.engines = engines.standard_engines(contact_loop=contact_loop)
    O.dt = timestep.critical_time_step(ft=0.05)
    O.trackEnergy = True
    return tools


def tool_contacts(tools):
    """Every real contact of a tool read through O.interactions: {(tool, particle): (normal, contact point,
    overlap, radius1, radius2, normal force, shear force)}."""
    from yade import O
    out = {}
    for t in tools:
        for I in O.interactions.withBody(t):
            if not I.isReal:
                continue
            assert I.id1 == t, "a tool's contact has the tool as body 1 (YADE's Ig2 order)"
            g, p = I.geom, I.phys
            out[(I.id1, I.id2)] = np.concatenate([g.normal, g.contactPoint, [g.penetrationDepth, g.refR1, g.refR2], p.normalForce, p.shearForce])
    return out


def tool_loads(tools):
    from yade import O
    return np.array([np.concatenate([O.forces.f(t, sync=True), O.forces.t(t, sync=True)]) for t in tools])


def tool_bulk_forces(tools):
    """The bulk response's force of every real tool contact (read through O.interactions)."""
    from yade import O
    return {(I.id1, I.id2): I.phys.bulkForce for t in tools for I in O.interactions.withBody(t) if I.isReal}


def run_zoo(contact_loop, checkpoints, bulk=False):
    """Contacts and tool loads at each of the steps ``checkpoints``, and the particles' states."""
    from yade import O
    tools = tool_zoo(contact_loop, bulk=bulk)
    ids = sorted(t for v in tools.values() for t in v)
    out, done = [], 0
    for n in checkpoints:
        runner.run_steps(n - done)
        done = n
        particles = [b for b in O.bodies if b.shape.__class__.__name__ == "Sphere"]
        out.append(dict(contacts=tool_contacts(ids), loads=tool_loads(ids), bulk=tool_bulk_forces(ids),
                        pos=np.array([b.state.pos for b in particles]), vel=np.array([b.state.vel for b in particles])))
    return tools, out


def test_every_tool_contact_follows_the_ig2_functors():
    """The loop's contacts with a tilted facet (face, edges, vertices), a tilted spinning Box (centres
    outside and inside it) and walls of each sense, read through O.interactions, equal the generic path's
    interactions: the same pairs, geometry, forces; the forces and torques on the tools too."""
    from yade import O
    checkpoints = (1, 50, 300, 1200)
    tools, own = run_zoo("own", checkpoints)
    assert _loop().toolCount == 5 and _loop().toolsGenericBecause == ""
    assert all(not O.bodies[t].bounded for v in tools.values() for t in v)
    _, generic = run_zoo("generic", checkpoints)
    kinds = set()
    for n, g, o in zip(checkpoints, generic, own):
        assert set(o["contacts"]) == set(g["contacts"]), n
        for pair, v in g["contacts"].items():
            w = o["contacts"][pair]
            scale = np.array([1.0] * 3 + [R] * 6 + [max(1e-30, np.abs(v[9:]).max())] * 6)
            # the first step's geometry is the same arithmetic on the same numbers; later, sums in another order
            tol = (RTOL if n == 1 else 1e-9) * scale
            assert np.all(np.abs(w - v) <= tol), (pair, n, np.abs(w - v) / scale)
            kinds.add(pair[0])
        load_scale = np.abs(g["loads"]).max()
        assert_allclose(o["loads"], g["loads"], rtol=0, atol=1e-9 * load_scale, err_msg=f"tool loads at step {n}")
        assert_allclose(o["pos"], g["pos"], rtol=0, atol=RTOL * np.abs(g["pos"]).max())
    # every tool had contacts, and the facet's were at its face and beyond it (normal off its own)
    assert kinds == {t for v in tools.values() for t in v}
    facet = tools["facet"][0]
    normals = [v[:3] for step in generic for (t, _), v in step["contacts"].items() if t == facet]
    b = O.bodies[facet]
    vertices = [np.array(b.state.pos + b.state.ori * v) for v in b.shape.vertices]
    fn = np.cross(vertices[1] - vertices[0], vertices[2] - vertices[0])
    fn /= np.linalg.norm(fn)
    off_face = [abs(abs(np.dot(nv, fn)) - 1) > 1e-6 for nv in normals]
    assert any(off_face) and not all(off_face)


def test_bulk_response_at_tool_contacts_follows_the_generic_path():
    """With the bulk response (highDensity='bulk', BulkResponse) the loop still holds the tools: the
    bulk forces of their contacts (read through O.interactions), the forces and torques on the tools (a
    flat body takes the bulk force's torque about its contact point) and the spheres' motion equal the
    generic path's, where the tools' contacts are interactions of the container. The bulk sums are taken
    in another order (the loop's tool pairs come after its particle pairs): to 1e-9 of their scale."""
    from yade import O
    checkpoints = (1, 10, 20, 30, 40, 60, 300)  # the bulk forces act while the first contacts last (about 40 steps)
    _, own = run_zoo("own", checkpoints, bulk=True)
    assert _loop().toolCount == 5 and _loop().toolsGenericBecause == ""
    bulk_engine = next(e for e in O.engines if e.__class__.__name__ == "BulkResponse")
    assert bulk_engine.nActivated > 0
    _, generic = run_zoo("generic", checkpoints, bulk=True)
    carried = 0
    for n, g, o in zip(checkpoints, generic, own):
        assert set(o["bulk"]) == set(g["bulk"]), n
        scale = max(1e-30, max(abs(v) for v in g["bulk"].values()) if g["bulk"] else 0)
        for pair, f in g["bulk"].items():
            assert abs(o["bulk"][pair] - f) <= 1e-9 * scale, (n, pair, o["bulk"][pair], f)
        carried += sum(1 for f in g["bulk"].values() if f > 0)
        assert_allclose(o["loads"], g["loads"], rtol=0, atol=1e-9 * np.abs(g["loads"]).max(), err_msg=f"tool loads at step {n}")
        assert_allclose(o["pos"], g["pos"], rtol=0, atol=1e-9 * np.abs(g["pos"]).max())
    assert carried > 10, "tool contacts must carry bulk forces for the comparison to mean something"


def _tool_ids(tools):
    return sorted(t for v in tools.values() for t in v)


def small_die(contact_loop):
    """The 3D die (60 spheres, radius 3 R: 48 facets and two punch Boxes), its upper punch pressing at
    10 m/s from the settled fill: contacts with the facets and the punches that last. Returns the ids of
    its facets and punches."""
    from yade import O
    from yade_ext.scenarios import die3d
    die3d.build(scenes.die_params(nParticles=60, dieRadius=3.0, punchSpeed=10.0, unload=False, contactLoop=contact_loop))
    return sorted(b.id for b in O.bodies if b.shape.__class__.__name__ in ("Facet", "Box"))


def _particle_state():
    from yade import O
    particles = [b for b in O.bodies if b.shape.__class__.__name__ == "Sphere"]
    return np.array([np.concatenate([b.state.pos, b.state.vel, b.state.angVel]) for b in particles])


def test_save_and_load_with_tools_continue_identically():
    """O.saveTmp mid-run with contacts on the die's facets and punches, O.loadTmp: the loaded scene's
    loop takes its tools back (they were saved in the collider) at its first step and continues bit for
    bit; the running scene's loop takes them out of the collider again at its next step too."""
    from yade import O
    tools = small_die("own")
    runner.run_steps(300)
    assert len(tool_contacts(tools)) > 5
    O.saveTmp("tools")
    assert all(O.bodies[t].bounded for t in tools), "saved in the collider"
    runner.run_steps(1)
    assert all(not O.bodies[t].bounded for t in tools)
    runner.run_steps(399)
    straight = (_particle_state(), tool_loads(tools))
    O.loadTmp("tools")
    assert all(O.bodies[t].bounded for t in tools)
    runner.run_steps(1)
    assert all(not O.bodies[t].bounded for t in tools)
    assert not any(particle_tool_pairs_in_container(tools)), "the collider's pairs of the first step left the container"
    runner.run_steps(399)
    assert _loop().toolCount == len(tools)
    resumed = (_particle_state(), tool_loads(tools))
    for a, b in zip(straight, resumed):
        if TWO_THREADS:
            assert_allclose(b, a, rtol=0, atol=1e-12 * np.abs(a).max())
        else:
            np.testing.assert_array_equal(b, a)


def particle_tool_pairs_in_container(tools):
    """(tool, particle) interactions in the container itself (not asking the loop)."""
    held = set(tools)
    return [(I.id1, I.id2) for I in interactions_view.unsynced_interactions() if I.id1 in held or I.id2 in held]


def _continued_after_a_switch(switch, steps):
    """The small die on the loop for 300 steps, saved (O.saveTmp), run ``steps`` more; loaded again,
    ``switch(tools)`` (to the generic path), run ``steps``: the two continuations agree to 1e-9 of each
    quantity's scale. Returns the tools."""
    from yade import O
    tools = small_die("own")
    runner.run_steps(300)
    O.saveTmp("switch")
    runner.run_steps(steps)
    on_loop = (_particle_state(), tool_loads(tools))
    O.loadTmp("switch")
    switch(tools)
    runner.run_steps(steps)
    generic = (_particle_state(), tool_loads(tools))
    for a, b in zip(on_loop, generic):
        assert_allclose(b, a, rtol=0, atol=1e-9 * np.abs(a).max())
    return tools


def test_a_saved_scene_given_generic_engines_by_hand_meets_its_tools():
    """A scene saved while the loop held the die's tools, loaded and given the generic path's engines by
    hand (O.engines = ..., not engines.replace_engines): its tools are in the collider (saved there), so
    the particles keep meeting the die wall and the punches: the same run as on the loop, to rounding.
    Until session 19 the file kept them out of the collider: new contacts with them never formed."""
    from yade import O

    def by_hand(tools):
        O.engines = engines.standard_engines(contact_loop="generic")

    tools = _continued_after_a_switch(by_hand, 400)
    assert sum(1 for t in tools for I in O.interactions.withBody(t) if I.isReal) > 5


def test_replace_engines_gives_the_tools_back_with_their_contacts():
    """engines.replace_engines from the loop to the generic path: the tools are in the collider again, their
    contacts in the container continue there (the same run as on the loop, to rounding)."""
    from yade import O

    def replace(tools):
        live = len(tool_contacts(tools))
        engines.replace_engines(engines.standard_engines(contact_loop="generic"))
        assert all(O.bodies[t].bounded for t in tools)
        assert sum(1 for t in tools for I in interactions_view.unsynced_interactions().withBody(t) if I.isReal) == live > 5

    _continued_after_a_switch(replace, 200)


def test_a_tool_that_meets_another_sphere_stays_on_the_generic_path():
    """A sphere that is not a particle (another groupMask) sharing a bit with one of the walls: the collider
    must pair it with that wall, so the wall stays there (toolsGenericBecause says which) while the loop
    holds the other tools, and the run is the generic path's."""
    from yade import O, utils

    def build(loop):
        from yade.wrapper import FrictMat
        tools = tool_zoo(loop)
        O.bodies[tools["wall"][0]].groupMask = 5  # the particles' bit and a bit of the other sphere's
        plain = O.materials.append(FrictMat(young=70e9, poisson=0.3, density=2700, frictionAngle=0.1))
        other = utils.sphere((0, 0, 80 * R), R, material=plain)
        other.groupMask = 4
        O.bodies.append(other)
        return tools

    tools = build("own")
    runner.run_steps(300)
    loop = _loop()
    shared = tools["wall"][0]
    assert loop.toolCount == 4 and f"tool {shared} " in loop.toolsGenericBecause and "not a particle" in loop.toolsGenericBecause
    assert [b.id for b in O.bodies if not b.bounded] == sorted(t for v in tools.values() for t in v if t != shared)
    own = _particle_state()
    build("generic")
    runner.run_steps(300)
    assert_allclose(own, _particle_state(), rtol=0, atol=RTOL * np.abs(own).max())


def test_a_coulomb_coefficient_set_on_a_read_tool_contact_is_the_contacts():
    """The density-dependent die-wall friction sets phys.tangensOfFrictionAngle on the live contacts of
    the tools (read through O.interactions): the loop takes it back for those contacts, as the generic
    path keeps it in their physics. Both paths with the change agree; without it the run differs."""
    from yade import O

    def run(loop, mu):
        tools = small_die(loop)
        runner.run_steps(300)
        if mu is not None:
            for t in tools:
                for I in O.interactions.withBody(t):
                    if I.isReal:
                        I.phys.tangensOfFrictionAngle = mu
        runner.run_steps(400)
        return tool_loads(tools)

    g, o, unchanged = run("generic", 0.6), run("own", 0.6), run("own", None)
    scale = np.abs(g).max()
    assert_allclose(o, g, rtol=0, atol=1e-9 * scale)
    assert np.abs(unchanged - g).max() > 1e-6 * scale


def test_tool_contacts_that_ended_keep_their_history_as_on_the_generic_path():
    """The zoo's contacts with the tools have all ended by step 400 (the spheres thrown off): the histories
    kept for them (engines.separated_history(): the loop's, or the generic Law2's) are the same pairs, by
    (smaller, larger) id as the Law2 keys them (the tools' ids above the particles' here), with the same
    residual and largest overlaps."""
    def kept(loop):
        tools = set(_tool_ids(tool_zoo(loop, tools_last=True)))
        runner.run_steps(400)
        return {(ph.id1, ph.id2): (ph.residualOverlap, ph.maxOverlap, float(ph.yielded))
                for ph in engines.separated_history() if {ph.id1, ph.id2} & tools}

    g, o = kept("generic"), kept("own")
    assert len(g) > 10 and all(a < b for a, b in g)
    assert set(o) == set(g)
    for pair, v in g.items():
        assert_allclose(o[pair], v, rtol=0, atol=1e-9 * R, err_msg=str(pair))
    assert max(v[1] for v in g.values()) > 0
