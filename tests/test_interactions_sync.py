"""O.interactions with SphereContactLoop (cpp/SphereContactLoopMirror.cpp, yade_ext/interactions_view.py;
issue 22: "O.interactions readable from Python, synchronised on demand").

The loop's particle contacts are put into the interaction container when Python reads it. Checked
against the generic path, where the container holds every contact itself: the same contacts with the
same geometry and physics, the same erase semantics (the contact ends, its history stays), and a run
whose contacts are read is bit for bit the run whose are not, across O.save/O.load too."""
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import reference_law as ref
from test_history_lifecycle import PAIR, _set_overlap, _two_spheres
from test_sphere_contact_loop import assert_same_trajectory, box_scene, state
from yade_ext import engines, interactions_view, runner

ATTRS = ("normalForce", "shearForce", "kn", "ks", "maxOverlap", "maxContactRadius", "contactRadius", "overlap", "elasticEnergy",
         "plasticDissipation", "adhesionWork", "frictionDissipation", "normalForceNoAdhesion", "adhesionForce", "residualOverlap", "R0",
         "Estar")


def sphere_contacts():
    """{(id1, id2): values} of the real sphere-sphere interactions, read through O.interactions (vectors
    as on body 2 of id1 < id2)."""
    from yade import O
    out = {}
    for I in O.interactions:
        if not I.isReal or type(O.bodies[I.id1].shape).__name__ != "Sphere" or type(O.bodies[I.id2].shape).__name__ != "Sphere":
            continue
        sign = 1.0 if I.id1 < I.id2 else -1.0
        v = {a: np.array(getattr(I.phys, a), dtype=float) for a in ATTRS}
        for a in ("normalForce", "shearForce"):
            v[a] = sign * v[a]
        v.update(depth=I.geom.penetrationDepth, normal=sign * np.array(I.geom.normal), point=np.array(I.geom.contactPoint),
                 branch=I.phys.branch, yielded=I.phys.yielded)
        out[(min(I.id1, I.id2), max(I.id1, I.id2))] = v
    return out


def test_the_loop_contacts_read_as_the_generic_path_interactions():
    """After 900 steps of the box (friction, adhesion, plastic contacts): O.interactions holds the same
    sphere contacts on both paths, each with its geometry and physics within 1e-9 of the quantity's scale
    (the paths differ only in the order a body's forces are summed); countReal, withBody and Body.intrs()
    agree too."""
    from yade import O
    read = {}
    for loop in ("generic", "own"):
        box_scene(loop)
        runner.run_steps(900)
        contacts = sphere_contacts()
        some = sorted(contacts)[len(contacts) // 2][0]
        read[loop] = dict(contacts=contacts, real=O.interactions.countReal(), some=some,
                          with_body=sorted((I.id1, I.id2) for I in O.interactions.withBody(some) if I.isReal),
                          intrs=sorted((I.id1, I.id2) for I in O.bodies[some].intrs() if I.isReal))
    g, o = read["generic"], read["own"]
    assert len(g["contacts"]) > 30
    assert set(o["contacts"]) == set(g["contacts"])
    assert o["real"] == g["real"]
    assert any(v["yielded"] for v in g["contacts"].values()), "the box must have plastic contacts"
    for key in ATTRS + ("depth", "normal", "point"):
        gv = np.array([g["contacts"][k][key] for k in sorted(g["contacts"])])
        ov = np.array([o["contacts"][k][key] for k in sorted(g["contacts"])])
        assert_allclose(ov, gv, rtol=0, atol=1e-9 * np.abs(gv).max() + 1e-300, err_msg=key)
    for key in ("branch", "yielded"):
        assert [o["contacts"][k][key] for k in sorted(g["contacts"])] == [g["contacts"][k][key] for k in sorted(g["contacts"])]
    assert o["some"] == g["some"] and o["with_body"] == g["with_body"] and o["intrs"] == g["intrs"]
    assert len(o["with_body"]) > 0


def test_reading_the_contacts_changes_no_trajectory():
    """The box on the loop, its contacts read before every 25 steps (iteration, has/[], withBody, Body.intrs,
    len): after 1000 steps the state is bit for bit that of the run never read, and the container holds
    the same interactions in the same order (InteractionOrder sorting it, with the contacts read in it, at
    the step after each read). Contacts left in the container would be counted twice by the
    InteractionLoop; the others reordered would change the order the forces are summed in."""
    from yade import O
    from yade.wrapper import InteractionOrder
    runs = {}
    for read in (False, True):
        box_scene("own")
        # the container sorted in space order at the first step after each read, the contacts read still in it
        order = next(e for e in O.engines if isinstance(e, InteractionOrder))
        order.minBodies, order.onlyWithThreads, order.iterPeriod = 0, False, 25
        for _ in range(40):
            pairs = [(I.id1, I.id2) for I in O.interactions if I.isReal] if read else []
            if pairs:
                a, b = pairs[len(pairs) // 3]
                assert O.interactions.has(a, b) and O.interactions[a, b].isReal
                assert len(O.interactions.withBody(a)) == len(O.bodies[a].intrs())
                assert len(O.interactions) >= len(pairs)
            runner.run_steps(25)  # its first step takes the contacts read out of the container again
        runs[read] = state()
        runs[read]["order"] = [(I.id1, I.id2) for I in interactions_view.unsynced_interactions()]
        if read:
            assert len(pairs) > 30
    for key in ("pos", "vel", "ang", "force"):
        assert_array_equal(runs[True][key], runs[False][key], err_msg=key)
    assert runs[True]["energy"] == runs[False]["energy"]
    assert runs[True]["order"] == runs[False]["order"]


def test_save_and_load_with_the_contacts_read_continues_identically():
    """Read the contacts (they are in the container), O.saveTmp, run 300 steps; O.loadTmp, run 300 steps:
    the same state, bit for bit; the loaded scene's mirrors leave the container at its first step."""
    from yade import O
    box_scene("own")
    runner.run_steps(300)
    O.saveTmp("sync")
    runner.run_steps(300)
    first = state()
    O.loadTmp("sync")
    loop = next(e for e in O.engines if type(e).__name__ == "SphereContactLoop")
    runner.run_steps(1)
    ids = {b.id for b in O.bodies if type(b.shape).__name__ == "Sphere"}
    assert not any(I.id1 in ids and I.id2 in ids for I in interactions_view.unsynced_interactions())
    runner.run_steps(299)
    second = state()
    assert loop.contactCount > 0
    for key in ("pos", "vel", "ang", "force"):
        assert_array_equal(second[key], first[key], err_msg=key)


def test_erasing_a_read_contact_ends_it_as_on_the_generic_path():
    """The box: at step 300 one particle contact is erased through O.interactions on both paths (the
    generic container's own interaction, the loop's mirror), and at step 500 O.interactions.clear(). The
    trajectories stay within 1e-9 of their scale 200 steps after each: the loop ends the contacts and
    resumes their history at the next touch, as the generic path does."""
    from yade import O
    runs = {}
    for loop in ("generic", "own"):
        box_scene(loop)
        runner.run_steps(300)
        pairs = sorted((min(I.id1, I.id2), max(I.id1, I.id2)) for I in O.interactions
                       if I.isReal and type(O.bodies[I.id1].shape).__name__ == "Sphere" and type(O.bodies[I.id2].shape).__name__ == "Sphere")
        erased = pairs[len(pairs) // 2]
        O.interactions.erase(*erased)  # YADE's erase: the interaction is made non-real, the collider deletes it
        assert not (O.interactions.has(*erased) and O.interactions[erased].isReal)
        runner.run_steps(200)
        after_erase = state()
        O.interactions.clear()
        runner.run_steps(200)
        runs[loop] = (erased, after_erase, state())
    assert runs["own"][0] == runs["generic"][0]
    assert_same_trajectory(runs["generic"][1], runs["own"][1], rtol=1e-9)
    assert_same_trajectory(runs["generic"][2], runs["own"][2], rtol=1e-9)


@pytest.mark.parametrize("how", ["erase", "clear"])
def test_history_survives_erase_of_a_loop_contact(how):
    """tests/test_history_lifecycle's check on the loop: a plastic contact (h0 = 5 h_y) erased through
    O.interactions resumes h0 at its next contact, so at 4 h_y the force is on the unloading curve."""
    from yade import O
    (id1, id2), _ = _two_spheres()
    O.engines = engines.standard_engines(integrator=False, contact_loop="own")
    O.dt = 1e-9
    for h in np.linspace(0, 5 * PAIR.hy, 50):
        _set_overlap(id1, id2, h)
    assert O.interactions.has(id1, id2)  # the mirror of the loop's contact
    if how == "erase":
        O.interactions.erase(id1, id2)
    else:
        O.interactions.clear()
    assert not (O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal)
    # without a NewtonIntegrator nothing syncs YADE's per-thread force buffers, which then add up over the
    # steps until read with sync=True (ForceContainerParallel.cpp): flushed here, so that the next read is one step's
    O.forces.f(id2, sync=True)
    phys = _set_overlap(id1, id2, 4 * PAIR.hy)
    Fu, _ = ref.unloading(PAIR, 5 * PAIR.hy, 4 * PAIR.hy)
    assert phys.maxOverlap == pytest.approx(5 * PAIR.hy, rel=1e-12)
    assert_allclose(phys.normalForce.norm(), Fu, rtol=1e-9)
    # and the force the bodies feel is that one, once (not also from a mirror counted by InteractionLoop)
    assert_allclose(np.linalg.norm(O.forces.f(id2, sync=True)), Fu, rtol=1e-9)


def test_reading_while_o_run_steps_in_another_thread_is_refused():
    """Putting contacts into the container while O.run() steps the scene would race with the step: the
    error says what to do; after O.pause() the read works."""
    from yade import O
    box_scene("own")
    runner.run_steps(300)
    O.run()
    try:
        with pytest.raises(RuntimeError, match=r"O.pause\(\)"):
            len(O.interactions)
    finally:
        O.pause()
        O.wait()
    # paused: the read works, and lists the loop's contacts with the walls' (those in the container itself)
    loop = next(e for e in O.engines if e.label == engines.CONTACT_LOOP_LABEL)
    in_container = sum(1 for I in interactions_view.unsynced_interactions() if I.isReal)
    assert loop.contactCount > 0
    assert O.interactions.countReal() == loop.contactCount + in_container


def test_an_engine_between_the_loop_and_interaction_loop_is_refused():
    """An engine between them could read O.interactions with the loop's contacts in it, which the
    InteractionLoop would count a second time: refused, naming the engine."""
    from yade import O
    from yade.wrapper import PyRunner, SphereContactLoop
    box_scene("own", n_side=3)
    i = next(k for k, e in enumerate(O.engines) if isinstance(e, SphereContactLoop))
    O.engines = O.engines[:i + 1] + [PyRunner(command="pass", iterPeriod=1)] + O.engines[i + 1:]
    with pytest.raises(ValueError, match="right before the InteractionLoop.*PyRunner"):
        O.step()


@pytest.mark.parametrize("to", ["own", "generic"])
def test_replace_engines_hands_the_loop_contacts_and_histories_over(to):
    """engines.replace_engines from engines with SphereContactLoop (to a new loop, or to the generic path): a
    plastic contact in progress (h0 = 5 h_y) and the kept history of a separated pair (h0 = 6 h_y) go to
    the new engines: at 4 h_y both forces lie on their unloading curves (reference_law.py), not on the
    plastic curve a fresh contact would follow."""
    from yade import O, utils
    from test_history_lifecycle import AL, R
    from yade_ext import materials
    mat = materials.aluminium(adhesion=False, friction=False)
    O.materials.append(mat)
    pairs = []
    for y in (0.0, 10 * R):
        pairs.append(O.bodies.append([utils.sphere((0, y, 0), R, material=mat, fixed=True),
                                      utils.sphere((10 * R, y, 0), R, material=mat, fixed=True)]))
    O.engines = engines.standard_engines(integrator=False, contact_loop="own")
    O.dt = 1e-9

    def set_overlaps(hs):
        for (a, b), h in zip(pairs, hs):
            O.bodies[b].state.pos = O.bodies[a].state.pos + (2 * R - h, 0, 0)
        O.step()

    for h in np.linspace(0, 6 * PAIR.hy, 60):
        set_overlaps((min(h, 5 * PAIR.hy), h))
    set_overlaps((5 * PAIR.hy, -0.5 * R))  # the second pair opens: its history is kept by the loop
    set_overlaps((5 * PAIR.hy, -8 * R))
    assert next(e for e in O.engines if e.label == engines.CONTACT_LOOP_LABEL).countSeparated() == 1
    engines.replace_engines(engines.standard_engines(integrator=False, contact_loop=to))
    set_overlaps((4 * PAIR.hy, -8 * R))
    set_overlaps((4 * PAIR.hy, 4 * PAIR.hy))
    for (a, b), h0 in zip(pairs, (5 * PAIR.hy, 6 * PAIR.hy)):
        I = O.interactions[a, b]
        Fu, _ = ref.unloading(PAIR, h0, 4 * PAIR.hy)
        assert I.phys.maxOverlap == pytest.approx(h0, rel=1e-12)
        assert_allclose(I.phys.normalForce.norm(), Fu, rtol=1e-9)
        assert Fu < 0.9 * ref.plastic(PAIR, 4 * PAIR.hy)
