"""yade_ext.runner.run_steps runs the steps in the calling thread (C++ StepRunner): the same steps
as YADE's O.run(n, True), bit for bit, without its 40 ms polling of the simulation thread."""
import threading
import time

import pytest

import scenes
from yade_ext import runner


def _collision_state(run):
    """An oblique frictional, adhesive collision of two spheres run through ``run(n)`` in three
    pieces; returns every number of the final state and the energies."""
    from yade import O
    O.reset()
    id1, id2, _ = scenes.two_sphere_collision(1.0, adhesion=True, friction=True)
    O.bodies[id2].state.vel = (-0.5, 0.2, 0.05)
    for n in (1, 2500, 17499):
        run(n)
    state = [O.iter, O.time]
    for i in (id1, id2):
        s = O.bodies[i].state
        state += [*s.pos, *s.vel, *s.angVel, *O.forces.f(i), *O.forces.t(i)]
    return state, dict(O.energy.items())


def test_same_steps_as_yades_run_and_wait():
    from yade import O
    ours, e_ours = _collision_state(runner.run_steps)
    yades, e_yade = _collision_state(lambda n: O.run(n, True))
    assert ours[0] == 20000
    assert ours == yades  # bit-identical: the same engines in the same order
    assert e_ours == e_yade
    assert e_ours["frictionDissipation"] > 0 and e_ours["adhesionWork"] > 0  # history-dependent parts ran


def test_steps_run_in_the_calling_thread_and_python_engines_see_each():
    from yade import O
    from yade.wrapper import PyRunner
    import __main__
    scenes.two_sphere_collision(1.0)
    __main__._step_threads = []
    O.engines = O.engines + [PyRunner(command="_step_threads.append(__import__('threading').get_ident())", iterPeriod=1)]
    runner.run_steps(37)
    assert O.iter == 37
    assert len(__main__._step_threads) >= 36  # every step but the first (a PeriodicEngine's first call only starts its clock)
    assert set(__main__._step_threads) == {threading.get_ident()}


def test_zero_steps_and_bad_counts():
    from yade import O
    scenes.two_sphere_collision(1.0)
    runner.run_steps(0)
    assert O.iter == 0
    with pytest.raises(ValueError, match="n=-3"):
        runner.run_steps(-3)


def test_refused_while_the_simulation_thread_runs():
    from yade import O
    scenes.two_sphere_collision(1.0)
    O.run()  # background, no wait
    try:
        with pytest.raises(RuntimeError, match="simulation thread is running"):
            runner.run_steps(10)
    finally:
        O.pause()
        time.sleep(0.2)  # pause() only asks: YADE's thread finishes the step in flight (so does O.step())
    i = O.iter
    runner.run_steps(10)
    assert O.iter == i + 10


def test_timed_steps_runs_the_steps_and_times_the_engines_within_them():
    """runner.timed_steps (the benchmarks' timer): the same steps as run_steps, bit for bit, and each
    engine's time a part of the wall-clock time; the timing is switched off afterwards."""
    from yade import O
    ours, e_ours = _collision_state(lambda n: runner.timed_steps(n, list(O.engines)))
    theirs, e_theirs = _collision_state(runner.run_steps)
    assert ours == theirs and e_ours == e_theirs
    wall, per_engine = runner.timed_steps(2000, list(O.engines))
    assert not O.timingEnabled
    assert all(t >= 0 for t in per_engine) and 0 < sum(per_engine) <= wall
