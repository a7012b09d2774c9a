"""Running a scene: in chunks of steps, checking a stop event between chunks."""
import math
import time


def run_steps(n):
    """Run ``n`` steps now, in this thread (C++ ``StepRunner.run``): the same steps as
    ``O.run(n, True)``, without its cost and its hole. YADE's ``O.wait()`` polls the simulation
    thread every 40 ms, so a run sampled every few hundred steps spent most of its wall clock asleep;
    and ``O.wait()`` returned without raising when a fault stopped the run before it began waiting
    (a fault in the first step). Here a step's exception reaches the caller as it is raised."""
    from yade import O  # noqa: F401  (the scene)
    from yade.wrapper import ElastoPlasticAdhesiveFaultCheck, StepRunner
    n = int(n)
    if n < 0:
        raise ValueError(f"run_steps: n={n} must be >= 0")
    ElastoPlasticAdhesiveFaultCheck.takeRaised()  # forget an old one
    try:
        StepRunner.run(n)
    finally:
        ElastoPlasticAdhesiveFaultCheck.takeRaised()  # it was raised (or there was none)


def timed_steps(n, engines=()):
    """Run ``n`` steps (run_steps) with O.timingEnabled; returns the wall-clock seconds per step and the
    seconds per step of each engine in ``engines`` (their Engine.execTime over these steps). For benchmarks."""
    from yade import O
    O.timingEnabled = True
    for e in engines:
        e.execTime = 0
    t0 = time.perf_counter()
    try:
        run_steps(n)
    finally:
        O.timingEnabled = False
    wall = (time.perf_counter() - t0) / n
    return wall, [e.execTime * 1e-9 / n for e in engines]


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
