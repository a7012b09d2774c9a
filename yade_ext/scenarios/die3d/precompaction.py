"""The industrial HVC cycle's first step (issue 23): before the impact strokes, the press pushes
the upper punch down at ``punchSpeed`` (position-controlled, as the quasi-static loading) until the
compact reaches ``precompactDensity``; the punch then stops and stays on the compact, held in place
(not unloaded), until the first stroke releases it as the hammer arrives, the way a hydraulic HVC
press (e.g. Hydropulsor's) precompacts the powder with the ram and then strikes it without lifting
the ram first. The compact's elastic energy stays in it; the stroke begins from the held state.

Energy bookkeeping: the hammers were launched at build time (their kinetic energy is the first
stroke's input); for the precompaction they are stopped where they are and that energy leaves the
input again (not a removal: it never reached the compact), and the first stroke puts them back on
the punch stack at the impact velocity, booking it anew (phases._restack). A double-acting lower
punch is held (fixed) while the upper one presses. The press's work is counted by KinematicWork as
for any kinematic punch."""


def precompaction_phase(p, c, phase_class):
    """The precompaction phase (a phases._Phase) of run ``c``."""
    from yade import O
    h = c.h

    def start(c):
        for e in [h["hammer"]] + ([h["lower_hammer"]] if h["lower_hammer"] else []):
            b = O.bodies[e["id"]]
            c.e_in -= 0.5 * b.state.mass * b.state.vel.squaredNorm()
            b.state.vel = (0, 0, 0)
        if p.doubleActing:
            c.hold(h["lower"])
        ub = O.bodies[h["upper"]["id"]]
        ub.dynamic = False
        ub.state.vel = (0, 0, -p.punchSpeed)

    def finish(c, ok):
        O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)  # held on the compact until the first stroke
        c.vars["precompact_density"] = c.density()
        c.vars["reached"] = c.vars.get("reached", True) and ok

    return phase_class("precompaction", lambda c: c.density() >= p.precompactDensity, lambda c: p.maxTime,
                       lambda c: (f"relative density {c.density():.4f} / {p.precompactDensity}", c.density(), p.precompactDensity),
                       start=start, finish=finish)
