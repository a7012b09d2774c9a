"""A piston-die run (:func:`run`): the scene built, run until no further impact between the front
elements is possible and ``afterReleaseTransits`` chain transit times more (or ``maxTime``), then
analysed."""
from ... import materials, recorders, runner, timestep
from .analysis import _analyse
from .parameters import CASES
from .scene import build


def _no_more_front_impacts(h):
    """True when hammer, piston, RA1 all move back, each upstream one at least as fast as the next
    (so they never meet again), and none touches its neighbour or the particles."""
    from yade import O
    vs = [O.bodies[h["elements"][e]].state.vel[0] for e in CASES[h["case"]]]
    if any(v > 0 for v in vs) or any(vs[k] > vs[k + 1] for k in range(len(vs) - 1)):
        return False
    if any(O.forces.f(m, sync=True).norm() > 0 for m in h["struck"].values()):
        return False
    return not _touching_front(h)


def _touching_front(h):
    from yade import O
    box = h["members"][h["front"]][0]
    first = h["ids"][0]
    if O.interactions.has(box, first):
        I = O.interactions[box, first]
        return I.isReal and I.phys.branch != 0
    return False


def run(p, chunk=2000):
    """Build and run; returns (scene handles, series dict, energies dict, summary dict)."""
    h = build(p)
    ids = h["ids"]
    al = materials.ALUMINIUM
    t_transit = len(ids) * timestep.plastic_wave_transit_time(p.radius, al["density"], al["yieldStress"])
    energies = recorders.EnergySeries()
    t_free, wall = runner.run_until_event(p.maxTime, lambda: _no_more_front_impacts(h), p.afterReleaseTransits * t_transit, chunk,
                                          energies)
    return h, *_analyse(p, h, energies, wall, t_free)
