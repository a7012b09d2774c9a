"""engines.standard_engines(contact_loop='auto') (issue 22: "chosen automatically ... when the scene
allows it, the generic path kept for everything else"): SphereContactLoop with ``automatic``, which at
its first step either takes the particle contacts or, for a scene it cannot take, leaves every contact
to the InteractionLoop and says why. Checked by what each run does: the trajectory of a scene left to
the generic path is bit for bit the generic path's, and one taken runs on the loop."""
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from test_sphere_contact_loop import box_scene, state
from yade_ext import engines, materials, runner, timestep

R = 50e-6


def loop_engine():
    from yade import O
    from yade.wrapper import SphereContactLoop
    return next(e for e in O.engines if isinstance(e, SphereContactLoop))


def periodic_pair(contact_loop):
    """Two aluminium spheres approaching each other in a periodic cell."""
    from yade import O, utils
    O.reset()
    O.periodic = True
    O.cell.setBox(10 * R, 10 * R, 10 * R)
    mat = materials.aluminium(adhesion=True, friction=True)
    O.materials.append(mat)
    a = O.bodies.append(utils.sphere((3 * R, 5 * R, 5 * R), R, material=mat))
    b = O.bodies.append(utils.sphere((5.1 * R, 5.2 * R, 5 * R), R, material=mat))
    O.bodies[a].state.vel = (2.0, 0, 0)
    O.bodies[b].state.vel = (-2.0, 0, 0)
    O.engines = engines.standard_engines(contact_loop=contact_loop)
    O.dt = timestep.critical_time_step(ft=0.05)


def test_a_periodic_scene_is_left_to_the_generic_path():
    from yade import O
    runs = {}
    for loop in ("generic", "auto"):
        periodic_pair(loop)
        runner.run_steps(3000)
        runs[loop] = [np.array(O.bodies[i].state.pos) for i in (0, 1)] + [np.array(O.bodies[i].state.vel) for i in (0, 1)]
        if loop == "auto":
            e = loop_engine()
            assert e.dead and "periodic" in e.genericBecause
    assert np.abs(runs["generic"][2] - [2.0, 0, 0]).max() > 0.1, "the spheres must have collided"
    for g, o in zip(runs["generic"], runs["auto"]):
        assert_array_equal(o, g)


def test_a_tool_with_the_particles_mask_is_left_to_the_generic_path():
    """The box whose walls keep the particles' groupMask (the collider would skip their contacts with the
    particles on the loop): 'auto' names the body and runs the generic path, bit for bit."""
    from yade import O
    runs = {}
    for loop in ("generic", "auto"):
        walls = box_scene(loop)
        for w in walls:
            O.bodies[w].groupMask = 1
        # bit for bit needs a repeatable generic step: with 2 threads InteractionLoop's guided schedule
        # hands the contacts to the threads in a different way each run (failed 4 of 6 runs so)
        next(e for e in O.engines if e.__class__.__name__ == "InteractionLoop").ompThreads = 1
        runner.run_steps(500)
        runs[loop] = state()
        if loop == "auto":
            e = loop_engine()
            assert e.dead and f"body {walls[0]}" in e.genericBecause and "groupMask" in e.genericBecause
    for key in ("pos", "vel", "ang", "force"):
        assert_array_equal(runs["auto"][key], runs["generic"][key], err_msg=key)


def test_a_scene_that_allows_it_runs_on_the_loop():
    """The box with its walls marked: 'auto' is 'own', step for step."""
    runs = {}
    for loop in ("own", "auto"):
        box_scene(loop)
        runner.run_steps(500)
        runs[loop] = state()
        e = loop_engine()
        assert not e.dead and e.genericBecause == "" and e.contactCount > 0
    for key in ("pos", "vel", "ang", "force"):
        assert_array_equal(runs["auto"][key], runs["own"][key], err_msg=key)


def test_other_functors_take_the_generic_path_and_own_refuses_them():
    from yade.wrapper import SphereContactLoop
    functors = engines.hertz_mindlin_functors()
    assert not any(isinstance(e, SphereContactLoop) for e in engines.standard_engines(functors=functors, contact_loop="auto"))
    with pytest.raises(ValueError, match="contact_loop='own'"):
        engines.standard_engines(functors=functors, contact_loop="own")
    with pytest.raises(ValueError, match="contact_loop='fast'"):
        engines.standard_engines(contact_loop="fast")


def test_own_raises_where_auto_gives_way():
    """Without ``automatic`` the same periodic scene is an error that says what to use."""
    from yade import O
    periodic_pair("own")
    with pytest.raises(ValueError, match="periodic scenes are not supported"):
        O.step()
