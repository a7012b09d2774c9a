"""Energy bookkeeping from YADE's energy tracker (O.trackEnergy must be True).

The contact law reports ``elasticStored`` (reset every step), ``plasticDissipation``,
``adhesionWork`` and ``frictionDissipation`` (cumulative); NewtonIntegrator reports ``kinetic``.
Kinetic + these is conserved: :func:`total` at any time equals the initial kinetic energy
(plus work of gravity/imposed motions, which our scenes do not have unless stated).
"""
from . import ENERGY_NAMES

ALL_NAMES = ("kinetic",) + ENERGY_NAMES


def energies(omega=None):
    """Dict of the tracked energies [J] (missing ones are 0)."""
    if omega is None:
        from yade import O as omega
    d = dict(omega.energy.items())
    return {n: float(d.get(n, 0.0)) for n in ALL_NAMES}


def total(omega=None):
    """Kinetic + stored + dissipated energy [J]."""
    return sum(energies(omega).values())


def relative_balance_error(initial, omega=None):
    """|total - initial| / initial."""
    if not initial > 0:
        raise ValueError(f"initial energy {initial} must be > 0")
    return abs(total(omega) - initial) / initial
