"""Running a scene: in chunks of steps, checking a stop event between chunks."""
import math
import time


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
        O.run(min(chunk, max(1, int(math.ceil((max_time - O.time) / O.dt)))), True)
        if energies is not None:
            energies.sample()
        if t_event is None and event():
            t_event = O.time
        if t_event is not None and O.time >= t_event + linger:
            break
    return t_event, time.perf_counter() - wall0
