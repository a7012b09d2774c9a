"""The phases of a run, in a fixed order set by the parameters (so that a resumed run finds its
place by index): loading or impact strokes with their rests, unloading, ejection; each with its
start, its end test and its finish. Whether each phase finished (its end test met before its time
limit) is kept in ``c.vars['phases']``: a quantity of a phase that did not finish is not reported
(:mod:`~yade_ext.scenarios.die3d.output`)."""
import numpy as np

from . import level_punches
from .sampling import shift_element
from .tooling import follow_lower

#: how far the upper punch is lifted for the ejection [R]: clear of the compact
EJECT_LIFT = 20.0
#: hammers and assists are moved this far beyond the punch's travel before it moves kinematically [R]
STACK_CLEARANCE = 10.0


def _elements_released(c, stroke_input):
    """End of a stroke: hammers and assists move away from the compact (or stand still) with no
    contact among the loading elements, every two neighbours of the stacks (punch, assists, hammer)
    separating, and each free punch moves away from the compact; or the compact and the punches are
    at rest: their kinetic energy, translational and rotational, is below ``restEnergyFraction`` of
    the stroke's input ``stroke_input`` [J]. (Without gravity and without a press holding it, a punch
    over a loose compact can drift on it for a long time at a few % of the impact speed, pushing a
    few particles: that is the end of the impact, not a part of it.)"""
    from yade import O
    h = c.h
    vz = lambda e: O.bodies[e["id"]].state.vel[2]  # noqa: E731
    upper_side = h["stack"] + ([h["hammer"]] if h["hammer"] else [])
    for e in upper_side:
        if vz(e) < 0:
            return False
    if h["lower_hammer"] and vz(h["lower_hammer"]) > 0:
        return False
    # neighbours closing on each other (a punch rebounding faster than the hammer above it) strike again
    stack = [h["upper"]] + upper_side
    if any(vz(below) > vz(above) for below, above in zip(stack, stack[1:])):
        return False
    if h["lower_hammer"] and vz(h["lower_hammer"]) > vz(h["lower"]):
        return False
    curved = [e["curved"] for e in [h["upper"], h["lower"]] + h["stack"] if e["curved"] is not None]
    if any(O.forces.f(m).norm() > 0 for m in curved):
        return False
    up, low = O.bodies[h["upper"]["id"]], O.bodies[h["lower"]["id"]]
    if not ((up.dynamic and up.state.vel[2] < 0) or (low.dynamic and low.state.vel[2] > 0)):
        return True
    from yade.wrapper import StateArrays
    # the particles' sums in C++: a Python loop over 3000 bodies took ~20 ms at every sample
    kinetic = StateArrays.translationalKinetic([b.id for b in (up, low) if b.dynamic])
    moving = h.get("bodies", h["ids"])  # the clumps, not their members
    kinetic += StateArrays.translationalKinetic(moving) + StateArrays.rotationalKinetic(moving)
    return kinetic < c.p.restEnergyFraction * stroke_input


def _punch_off_compact(c):
    """After a stroke's rest: how far [m] the upper punch face stands above the highest particle, 0 if
    it touches the compact (within the overlaps). A punch that rebounded (through assists, say) is held
    where it stopped; the gap between the punch faces then is not the compact's height, and the
    stroke's density read from it is too low (60 particles, 2 J/g through two assists: the punch
    1.7 R above the highest particle): it is reported None with this reason."""
    from yade.wrapper import StateArrays
    h = c.h
    pos = np.frombuffer(StateArrays.positions(h["ids"]), dtype=np.float64).reshape(-1, 3)
    return max(float(c.gap()[0] - (pos[:, 2] + h["radii"]).max()), 0.0)


def _restack(c):
    """Before a new stroke: assists and hammer back at rest on the (held) upper punch's curved face,
    the hammer at the impact velocity; the lower hammer likewise under the lower punch. The kinetic
    energy they had is booked as removed, the new hammer energy as input."""
    from yade import O
    h, p = c.h, c.p

    def place(e, face, direction, vel):
        b = O.bodies[e["id"]]
        c.e_removed += 0.5 * b.state.mass * b.state.vel.squaredNorm()
        c.book_opened_contacts([e])
        flat = O.bodies[e["flat"]]
        shift_element(e, face - (flat.state.pos[2] + direction * h["half"][2]))
        b.state.vel = (0, 0, vel)

    face = _pole(h["upper"], +1)
    for e in h["stack"]:
        place(e, face, -1, 0.0)
        face = _pole(e, +1)
    place(h["hammer"], face, -1, -p.impactVelocity)
    c.e_in += 0.5 * h["hammer_mass"] * p.impactVelocity ** 2
    if h["lower_hammer"]:
        face = _pole(h["lower"], -1) - p.impactVelocity * p.lowerDelay
        place(h["lower_hammer"], face, +1, +p.impactVelocity)
        c.e_in += 0.5 * h["hammer_mass"] * p.lowerEnergyFraction * p.impactVelocity ** 2


def _clear_the_stacks(c):
    """Before the punches move kinematically after impacts: hammers and assists are held and moved
    out of their way (up above the upper punch, down below a double-acting lower punch), farther
    than the punches can travel: the compact's height (a springback is less), the ejection lift and
    ``STACK_CLEARANCE`` R. (A hammer still close above the punch would otherwise be pushed by its
    curved face, and the ejection's lift would put the punch into it.)"""
    h, R = c.h, c.p.radius
    zu, zl = c.gap()
    travel = (zu - zl) + (EJECT_LIFT + STACK_CLEARANCE) * R
    c.move_away(h["stack"] + [h["hammer"]], +travel)
    if h["lower_hammer"]:
        c.move_away([h["lower_hammer"]], -travel)


def _pole(e, side):
    """z of the curved face's pole of element ``e`` (side +1: the top of an upper element, -1: the
    bottom of a lower one)."""
    from yade import O
    s = O.bodies[e["curved"]]
    return s.state.pos[2] + side * s.shape.radius


class _Phase:
    """One phase of a run: ``start(c)`` (the actions that begin it; skipped when a run resumes inside
    it), run until ``done(c)`` or simulated time ``limit(c)`` (the parameter ``limit_name`` sets it,
    or maxTime if it comes first), then ``finish(c, reached)``."""

    def __init__(self, name, done, limit, describe, start=None, finish=None, limit_name="maxTime", during=None):
        self.name, self.done, self.limit, self.describe, self.limit_name = name, done, limit, describe, limit_name
        self.start, self.finish = start or (lambda c: None), finish or (lambda c, ok: None)
        self.during = during or (lambda c: None)


def _phases(p, c):
    """The phases of a run of ``p`` (their order is fixed by ``p``, so that a resumed run finds its
    place by index); what a phase keeps from its start to its end is in ``c.vars`` (checkpointed)."""
    from yade import O
    h, R = c.h, p.radius
    snapshot = lambda label: c.snaps.snapshot(label) if c.snaps else None  # noqa: E731
    phases = []
    if p.mode == "quasistatic":
        if p.targetPressure > 0:
            done = lambda c: c.forces()[0] / h["area"] >= p.targetPressure  # noqa: E731
        else:
            done = lambda c: c.density() >= p.targetDensity  # noqa: E731

        def load(c):  # a multi-level part: each level as filled; its lower punches start their motions
            zu, zl = c.gap()
            if h.get("levels"):
                c.vars["levels_fill"] = level_punches.state_of_levels(c)
            level_punches.start_loading(p, h.get("levels"), zu - zl)

        def loaded(c, ok):
            c.vars["reached"] = ok
            if h.get("levels"):
                level_punches.hold(h["levels"])
                c.vars["levels_loaded"] = level_punches.state_of_levels(c)
            snapshot("loaded")
        phases.append(_Phase("loading", done, lambda c: p.maxTime,
                             lambda c: (f"relative density {c.density():.4f} / {p.targetDensity}", c.density(), p.targetDensity),
                             start=load, finish=loaded,
                             during=lambda c: level_punches.during_loading(p, h.get("levels"), c.gap()[1], c.chunk * O.dt)))
    else:
        if p.precompactDensity > 0:  # the industrial cycle: a press stroke to a density first
            from .precompaction import precompaction_phase
            phases.append(precompaction_phase(p, c, _Phase))
        for k in range(p.strokes):
            def strike(c, k=k):
                c.stroke = k + 1
                if k > 0 or p.precompactDensity > 0:  # punches held: after a stroke, or after the precompaction
                    c.release(h["upper"])
                    if p.doubleActing:
                        c.release(h["lower"])
                    _restack(c)
                c.vars["t_end"] = O.time + p.strokeMaxTime

            def struck(c, ok):
                c.vars["reached"] = c.vars.get("reached", True) and ok
                c.hold(h["upper"])
                if p.doubleActing:
                    c.hold(h["lower"])

            def rest(c):
                c.vars["t_rest"] = O.time + p.restTime

            def rested(c, ok, k=k):
                # a stroke counts as finished when its impact ended and the compact rested its restTime
                finished = ok and c.vars["phases"][-2]["finished"]
                off = _punch_off_compact(c)
                if off:  # the rest's record (appended before its finish): not a rest of the compact under the punch
                    c.vars["phases"][-1].update(finished=False, reason=(
                        f"rest after stroke {k + 1}: the upper punch rebounded and was held {off / R:.3g} R above the compact"))
                c.stroke_ends.append(dict(stroke=k + 1, relative_density=c.density(), t_s=O.time, finished=finished and not off,
                                          cumulative_energy_J_per_g=c.e_in / (h["powder_mass"] * 1e3), upper_punch_gap_m=off or 0.0,
                                          reason=(f"stroke {k + 1}: the upper punch rebounded and was held {off / R:.3g} R above the "
                                                  "compact: the gap between the punch faces is not its height") if off else None))
                if k + 1 == p.strokes:
                    snapshot("struck")
            phases.append(_Phase(f"stroke {k + 1} of {p.strokes}", lambda c: _elements_released(c, h["e_stroke"]),
                                 lambda c: c.vars["t_end"],
                                 lambda c: (f"t {O.time * 1e6:.1f} µs, relative density {c.density():.4f}", None, None),
                                 start=strike, finish=struck, limit_name="strokeMaxTime"))
            phases.append(_Phase(f"rest after stroke {k + 1}", lambda c: O.time >= c.vars["t_rest"],
                                 lambda c: c.vars["t_rest"] + O.dt,
                                 lambda c: (f"t {O.time * 1e6:.1f} µs", O.time, c.vars["t_rest"]), start=rest, finish=rested,
                                 limit_name="restTime"))
    if p.unload:
        def unload(c):
            if p.mode == "impact":
                _clear_the_stacks(c)
            ub = O.bodies[h["upper"]["id"]]
            ub.dynamic = False
            ub.state.vel = (0, 0, +p.punchSpeed)
            c.vars["t_unload"] = O.time

        def unloaded(c, ok):
            O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
            if h.get("levels"):
                c.vars["levels_unloaded"] = level_punches.state_of_levels(c)
        phases.append(_Phase("unloading", lambda c: c.forces()[0] <= 0.0, lambda c: p.maxTime,
                             lambda c: (f"upper punch force {c.forces()[0]:.3e} N", None, None), start=unload, finish=unloaded))
    if p.eject:
        def eject(c):
            # the upper punch out of the way (its contacts carry no force after unloading; what
            # elastic energy they still hold is booked as they open)
            c.book_opened_contacts([h["upper"]])
            shift_element(h["upper"], EJECT_LIFT * R)
            lb = O.bodies[h["lower"]["id"]]
            lb.dynamic = False
            c.vars["t_eject"] = O.time
            ramp(c)
            c.vars["z_start"] = c.gap()[1]
            c.vars["eject_target"] = c.vars["z_start"] + p.ejectDistance * R

        def ramp(c):
            # the lower punch's speed rises linearly to ejectSpeed over ejectRampTime (one step per
            # state sample): started at once, the push hits the compact like an impact, and its
            # peak force grows as the speed squared (0.19 / 0.044 / 0.013 N at 1 / 0.5 / 0.25 m/s
            # on 300 particles, all within the first 0.1 R, the sliding force ~1e-4 N)
            t = O.time - c.vars["t_eject"] + c.chunk * O.dt  # the speed of the coming chunk
            f = 1.0 if not p.ejectRampTime > 0 else min(1.0, t / p.ejectRampTime)
            O.bodies[h["lower"]["id"]].state.vel = (0, 0, f * p.ejectSpeed)
            follow_lower(c)  # a core rod moving with the lower punch (coreMotion='withLower')
            level_punches.follow(h.get("levels"), f * p.ejectSpeed)  # a multi-level part's lower punches
            if f >= 1.0 and "t_full_speed" not in c.vars:
                c.vars["t_full_speed"] = O.time

        def ejected(c, ok):
            O.bodies[h["lower"]["id"]].state.vel = (0, 0, 0)
            follow_lower(c)
            level_punches.follow(h.get("levels"), 0.0)
        phases.append(_Phase("ejection", lambda c: c.gap()[1] >= c.vars["eject_target"], lambda c: p.maxTime,
                             lambda c: (f"lower punch {(c.gap()[1] - c.vars['z_start']) / R:.2f} / {p.ejectDistance} R",
                                        c.gap()[1], c.vars["eject_target"]), start=eject, finish=ejected, during=ramp))
    return phases


