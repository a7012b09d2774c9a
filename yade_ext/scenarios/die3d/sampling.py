"""One compaction run's state between the steps: the samples (densities, forces, overlaps, slice
stresses, energy balance), the energy bookkeeping, the phase it is in, progress lines, and the
holding and releasing of loading elements. Everything a resumed run needs besides the scene is in
:attr:`Compaction.PICKLED`."""
import math
import time

import numpy as np

from ... import energy, packing3d, recorders, runner
from . import clumpfill, level_punches, wall_friction
from .parameters import state_interval
from .tooling import core_force


class Progress:
    """A progress line every ``interval`` s of wall clock: phase, value against target, steps/s, ETA."""

    def __init__(self, interval, quiet):
        self.interval, self.quiet = interval, quiet
        self.t_last = time.perf_counter()
        self.iter_last = None
        self.hist = {}

    def __call__(self, phase, text, value=None, target=None):
        if self.quiet:
            return
        from yade import O
        now = time.perf_counter()
        if self.iter_last is None:
            self.iter_last, self.t_last = O.iter, now
            self.hist[phase] = (now, value)
            return
        if now - self.t_last < self.interval:
            return
        rate = (O.iter - self.iter_last) / (now - self.t_last)
        eta = ""
        t0, v0 = self.hist.get(phase, (None, None))
        if value is not None and target is not None and v0 is not None and value != v0 and now > t0:
            speed = (value - v0) / (now - t0)
            remaining = (target - value) / speed
            if remaining >= 0:
                eta = f", ETA {remaining:.0f} s"
        if phase not in self.hist:
            self.hist[phase] = (now, value)
        print(f"die_3d: {phase}: {text}, {rate:.0f} steps/s{eta}", flush=True)
        self.iter_last, self.t_last = O.iter, now


class Compaction:
    """State sampling and phases of one compaction run. Everything a resumed run needs besides
    the scene is in :data:`PICKLED` (:meth:`state` returns it; ``Compaction(p, h, state)`` restores it)."""

    #: the attributes a checkpoint keeps (the samples, the energy bookkeeping, where the run is)
    PICKLED = ("rows", "e0", "e_in", "e_removed", "phase", "stroke", "stroke_ends", "phase_index", "vars",
               "done_at_checkpoint", "wall_steps_s", "wall_total_s", "iter0", "resumes")

    def __init__(self, p, h, state=None):
        from yade import O
        self.p, self.h = p, h
        self.energy = recorders.EnergySeries()
        self.member_clump = None  # body id -> clump index (clump particles: distinct neighbours)
        if h.get("volume_weights") is not None:
            self.member_clump = np.full(max(h["ids"]) + 1, -1)
            self.member_clump[h["ids"]] = h["fill"]["clump_of"]
        self.progress = Progress(p.progressInterval, p.quiet)
        self.chunk = max(1, int(round(state_interval(p) / O.dt)))
        self.radii_list = h["radii"].tolist()  # once: StateArrays.contactStats takes a list
        # the faces by which loading elements touch each other (collision masks keep particles off them)
        self.element_faces = element_faces(h)
        self.checkpoint, self.snaps = None, None
        self.start_clocks(time.perf_counter())
        if state is not None:
            for k in self.PICKLED:
                setattr(self, k, state[k])
            self.energy.rows = state["energy_rows"]
            return
        self.rows = []
        # the energy before anything moves: the hammers' kinetic energy is booked as input (e_in)
        self.e0 = energy.total_on_step() - h["e_stroke"]
        self.e_in = h["e_stroke"]  # the first stroke's hammer energy; later strokes add theirs
        self.e_removed = 0.0
        self.phase, self.stroke = "start", 0
        self.stroke_ends = []
        # the run's phases (run()): the index of the one started last, and what phases keep between
        # their start and their end (limits, targets, results)
        self.phase_index, self.vars, self.done_at_checkpoint = -1, {}, None
        # wall clock of the steps and of the whole run in earlier segments (resumed runs), the first step
        self.wall_steps_s, self.wall_total_s, self.iter0 = 0.0, 0.0, O.iter
        self.resumes = []

    def state(self):
        """The picklable state of the run (with the time spent so far in this segment)."""
        s = {k: getattr(self, k) for k in self.PICKLED}
        now = time.perf_counter()
        s.update(wall_steps_s=self.wall_steps_s + now - self.t_steps, wall_total_s=self.wall_total_s + now - self.t_total,
                 energy_rows=self.energy.rows)
        return s

    def start_clocks(self, t_total):
        """This segment's clocks: the whole run's from ``t_total``, the steps' from now."""
        self.t_total, self.t_steps = t_total, time.perf_counter()

    def wall_clock(self):
        """(wall clock of the steps, of the whole run) [s], over every segment of a resumed run."""
        now = time.perf_counter()
        return self.wall_steps_s + now - self.t_steps, self.wall_total_s + now - self.t_total

    def save_checkpoint(self):
        handles = {k: v for k, v in self.h.items() if k not in ("series", "work")}
        vtk = self.snaps.state() if self.snaps else None
        self.checkpoint.save(dict(compaction=self.state(), handles=handles, vtk=vtk),
                             attachments=self.snaps.files if self.snaps else ())

    def gap(self):
        from yade import O
        h = self.h
        zu = O.bodies[h["upper"]["flat"]].state.pos[2] - h["half"][2]
        zl = O.bodies[h["lower"]["flat"]].state.pos[2] + h["half"][2]
        return zu, zl

    def density(self, gap=None):
        """Relative density: solid volume / (cross-section x gap between the punch faces); a
        multi-level part: / the sum of each region's area x its height (level_punches)."""
        zu, zl = self.gap() if gap is None else gap
        if self.h.get("levels"):
            return self.h["solid_volume"] / level_punches.compact_volume(self.h["levels"], zu, zl)
        return self.h["solid_volume"] / (self.h["area"] * (zu - zl))

    def forces(self):
        """(upper punch force pressing the compact, lower punch force, axial die-wall force) [N]:
        positive when they push the compact downwards / upwards / upwards (die: the force the wall
        exerts on the particles, i.e. minus the facets' z force)."""
        from yade import O
        h = self.h
        f_up = O.forces.f(h["upper"]["flat"])[2]      # particles push the upper punch up: > 0
        f_low = -O.forces.f(h["lower"]["flat"])[2]    # particles push the lower punch down: > 0
        f_die = -sum(O.forces.f(i)[2] for i in h["facets"])  # friction holding the compact up: > 0
        return f_up, f_low, f_die

    def sample(self):
        from yade import O
        from yade.wrapper import StateArrays
        h, p = self.h, self.p
        zu, zl = self.gap()
        ids = h["ids"]
        pos = np.frombuffer(StateArrays.positions(ids), dtype=np.float64).reshape(-1, 3)
        # largest overlap / radius (of the smaller sphere of a pair, or of the sphere against a wall)
        # and the particle contacts, in C++: a Python loop over 12 000 dense contacts took ~60 ms a
        # sample, 4-11 % of a dense impact run sampled every 83 steps (tests/test_state_arrays.py checks
        # it against that loop)
        max_ov, n_pp = StateArrays.contactStats(ids, self.radii_list)
        # axial slices between the punch faces: solid fraction and mean stress (compression > 0)
        edges = np.linspace(zl, zu, p.nSlices + 1)
        weights = h.get("volume_weights")
        vs = packing3d.slice_solid_volumes(pos[:, 2], h["radii"], edges, weights)
        vol_slice = h["area"] * (zu - zl) / p.nSlices
        # the mean stress of each particle (YADE's bodyStressTensors: Love-Weber), times its volume; the
        # traces in C++ (reading 3000 Python matrices took 7-10 ms a dense sample)
        trace = np.frombuffer(StateArrays.stressTraces(ids), dtype=np.float64)
        vol = 4.0 / 3.0 * math.pi * h["radii"] ** 3
        p_i = -trace / 3.0 * vol
        k = np.clip(((pos[:, 2] - zl) / (zu - zl) * p.nSlices).astype(int), 0, p.nSlices - 1)
        slice_stress = np.bincount(k, weights=p_i, minlength=p.nSlices) / vol_slice
        f_up, f_low, f_die = self.forces()
        bal = energy.total_of(self.energy.sample()) - (self.e0 + self.e_in + h["work"].work - self.e_removed)
        self.rows.append(dict(t=O.time, iter=O.iter, phase=self.phase, stroke=self.stroke, z_upper=zu, z_lower=zl,
                              density=self.density((zu, zl)), upper_force=f_up, lower_force=f_low,
                              die_force=f_die, max_overlap=max_ov, coordination=2.0 * n_pp / len(h.get("bodies", ids)),
                              slice_density=(vs / vol_slice).astype(np.float32), slice_stress=slice_stress.astype(np.float32),
                              energy_error=bal, e_in=self.e_in, work=h["work"].work,
                              element_overlap=self.element_overlap() / p.radius,
                              **({} if self.member_clump is None else
                                 dict(clump_neighbours=2.0 * clumpfill.neighbour_pairs(self.member_clump) / len(h["bodies"])))))
        if h.get("core_facets"):
            self.rows[-1]["core_force"] = core_force(h)
        if h.get("levels"):  # the raised lower punches: their forces and faces
            self.rows[-1].update(level_forces=level_punches.forces(h["levels"]),
                                 level_z=[level_punches.face_z(r, zl) for r in h["levels"]])

    def element_overlap(self):
        """The largest overlap [m] of a contact between two loading elements (punch, assists, hammers)."""
        from yade import O
        worst = 0.0
        for i in self.element_faces:
            for I in O.interactions.withBody(i):
                if I.isReal and I.id1 in self.element_faces and I.id2 in self.element_faces:
                    worst = max(worst, I.geom.penetrationDepth)
        return worst

    def advance(self, phase, done, max_time, describe, during=None):
        """Run in chunks (sampling after each) until done() or max_time [s]; returns True if done.
        ``during()``, if given, runs after every chunk (a phase's own control, e.g. a velocity ramp)."""
        from yade import O
        self.phase = phase
        t_limit = min(max_time, self.p.maxTime)
        # a resumed run takes done() as it was when the checkpoint was written: the conditions read
        # O.forces, which O.load does not restore (they are zero until the next step)
        finished = done() if self.done_at_checkpoint is None else self.done_at_checkpoint
        self.done_at_checkpoint = None
        while not finished:
            if O.time >= t_limit:
                return False
            runner.run_steps(self.chunk)
            if during is not None:
                during()
            wall_friction.update(self)  # the density law's die-wall friction (a no-op with the constant law)
            self.sample()
            text, value, target = describe()
            self.progress(phase, text, value, target)
            finished = done()
            if self.checkpoint is not None and self.checkpoint.due():
                self.done_at_checkpoint = finished
                self.save_checkpoint()
                self.done_at_checkpoint = None
        return True

    # --- element handling
    def hold(self, element):
        """Stop a dynamic element (the machine holds it): book its kinetic energy as removed."""
        from yade import O
        b = O.bodies[element["id"]]
        self.e_removed += 0.5 * b.state.mass * b.state.vel.squaredNorm()
        b.state.vel = (0, 0, 0)
        b.dynamic = False

    def move_away(self, elements, dz):
        """Hold ``elements`` (hammers, assists) and move them by ``dz`` [m] along z, out of the way
        of punches about to move kinematically (their kinetic energy and the contacts this opens are
        booked as removed: :meth:`hold`, :meth:`book_opened_contacts`)."""
        for e in elements:
            self.hold(e)
        self.book_opened_contacts(elements)
        for e in elements:
            shift_element(e, dz)

    def book_opened_contacts(self, elements):
        """Before ``elements`` are moved together by hand: the elastic energy of their contacts with
        bodies that do not move with them (those contacts open) is booked as removed."""
        from yade import O
        moved = set()
        for e in elements:
            b = O.bodies[e["id"]]
            moved.update(b.shape.members.keys() if b.isClump else [b.id])
        for i in moved:
            for I in O.interactions.withBody(i):
                other = I.id2 if I.id1 == i else I.id1
                if I.isReal and other not in moved:
                    self.e_removed += I.phys.elasticEnergy

    def release(self, element):
        from yade import O
        b = O.bodies[element["id"]]
        b.dynamic = True
        b.state.blockedDOFs = "xyXYZ"



def element_faces(h):
    """Ids of the members by which loading elements touch each other: the curved faces of the
    punches and assists, the flat faces of the assists and hammers."""
    faces = [e["curved"] for e in [h["upper"], h["lower"]] + h["stack"] if e["curved"] is not None]
    faces += [e["flat"] for e in h["stack"] + [x for x in (h["hammer"], h["lower_hammer"]) if x]]
    return frozenset(faces)


def shift_element(e, dz):
    """Translate a loading element (a body or a clump with its members) by ``dz`` [m] along z."""
    from yade import O
    b = O.bodies[e["id"]]
    b.state.pos = b.state.pos + type(b.state.pos)(0, 0, dz)
    if b.isClump:
        for mid in b.shape.members:
            m = O.bodies[mid]
            m.state.pos = m.state.pos + type(m.state.pos)(0, 0, dz)
