"""Running a scene: in chunks of steps, checking a stop event between chunks."""
import math
import time


def run_steps(n):
    """``O.run(n, True)`` that never loses a fault of the contact law: YADE's ``O.wait()`` returns
    without raising when the run stopped (on an exception) before it began waiting, which happens
    when the fault is in the run's first step."""
    from yade import O
    from yade.wrapper import ElastoPlasticAdhesiveFaultCheck
    ElastoPlasticAdhesiveFaultCheck.takeRaised()  # forget an old one
    try:
        O.run(int(n), True)
    except RuntimeError:
        ElastoPlasticAdhesiveFaultCheck.takeRaised()
        raise
    missed = ElastoPlasticAdhesiveFaultCheck.takeRaised()
    if missed:
        raise RuntimeError(missed)


def run_until_event(max_time, event, linger, chunk=2000, energies=None):
    """Run O until ``max_time`` [s], or until ``linger`` [s] after ``event()`` first returned True
    (checked after each chunk of ``chunk`` steps). ``energies`` (a recorders.EnergySeries) is sampled
    before the first and after every chunk. Returns (time of the event or None, wall-clock seconds
    spent stepping)."""
    from yade import O
    if not max_time > 0:
        raise ValueError(f"maxTime={max_time} must be > 0")
    if energies is not None:
        energies.sample()
    t_event, wall0 = None, time.perf_counter()
    while O.time < max_time:
        run_steps(min(chunk, max(1, int(math.ceil((max_time - O.time) / O.dt)))))
        if energies is not None:
            energies.sample()
        if t_event is None and event():
            t_event = O.time
        if t_event is not None and O.time >= t_event + linger:
            break
    return t_event, time.perf_counter() - wall0
