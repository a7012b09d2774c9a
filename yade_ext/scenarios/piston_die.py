"""Piston-die assembly with relaxation assists (thesis 3.3, 4.2; Paper C): build, run, analyse.

Along the x axis, upstream to downstream (Fig 3.4):

    case A:  hammer | particles | die wall
    case B:  hammer | piston | particles | die wall
    case C:  hammer | piston | particles | RA2 | die wall
    case D:  hammer | piston | RA1 | particles | die wall
    case E:  hammer | piston | RA1 | particles | RA2 | die wall

Thesis values (defaults): 100 aluminium particles of diameter 100 µm; hammer mass 1300 x particle
mass, piston 1/2 and each relaxation assist 1/4 of the hammer mass; loading elements of steel that
deform only elastically (high yield stress, contact-law.md); hammer at 3 m/s; adhesion on or off.

Choices the thesis leaves open (all parameters):

- The piston's side struck by the hammer has radius ``contactRadiusRatio`` x R (thesis: 18). We give
  every contact between two loading elements, and RA2's contact with the die wall, that same curved
  face (``assistContactRadiusRatio``, default 18): each element is struck on a curved face and
  strikes with a flat one. Faces touching particles are flat (R0 = R of the particle).
- Sequential start (default): the thesis narrates each case as a sequence of impacts ("the hammer
  strikes the piston which hits the RA1 ...", P0 = the hammer-piston impact). The loading elements
  start ``hammerGap`` = ``elementGap`` = 10 µm apart and 10 µm from particle 1, so each impact is over
  before the next begins: an element-element impact lasts about 1.1 µs (Hertz, steel on the 18 R face
  at 3-5 m/s), during which the struck element moves at most 5 m/s x 1.1 µs = 5.7 µm < 10 µm (tested:
  the contact forces of successive interfaces never overlap). The gaps change neither the compaction
  energy (no gravity, no friction, elastic elements: tested) nor anything but the start times.
  ``hammerGap=0 elementGap=0`` gives the touching start (every element in contact at t = 0, the
  hammer moving), rows ``D_touching``, ``E_touching``. The particles sit against the die
  (``rearGap`` = 0).
- Each element is a rigid YADE clump of a large sphere member (the curved face) and a box member
  (the flat face), with the element's mass; collision masks make each member interact only across
  its own interface, so the members' volumes never touch anything else.

Definitions (thesis 3.3, Fig 3.5):

- front/rear compaction end: the flat face touching particle 1 / the last particle (the rear end
  is the die wall in cases A, B, D, RA2 in C, E); displacements positive towards the particles.
- SED = front-end displacement + rear-end displacement (both towards the particles), each measured
  from where that end first touches the particles (the initial gaps subtracted).
- SPD = sum of particle deformations, each particle's deformation being its share of its contacts'
  deformation (half of a particle-particle contact, all of a contact with a flat face; the overlap
  while closed, the permanent deformation h_res once open). SPD is then the sum of all contact
  deformations, equal to SED during loading while no gap is open; a separated contact keeps its
  permanent deformation. Room for separation = SPD - SED (>= 0 when gaps open).
- Particle separation: the surface gap between a particle and its predecessor (the front face for
  particle 1), taking permanent flattening into account: h_res - h when the contact is open.
- First impact velocities: each element's velocity when the first impact sequence between loading
  elements has ended, i.e. when their mutual contact forces first return to zero.
- Compaction rounds: the number of times the front element is stopped by the particles (P1, P4...);
  the evenness of the compaction over the rounds (Fig 4.6a) is reported as the SPD reached at the end
  of each round and the fraction of the final SPD reached in the first (``first_round_SPD_fraction``);
  ``particle_deformation_cv`` (std/mean of the final particle deformations) measures evenness along
  the chain.
- Final SED, SPD, room for separation and particle separations: at the end of the final expansion,
  when the particles' deformation has settled (SPD within 0.1 % of its final value for the rest of
  the run); afterwards the elements and separated particles only fly apart at constant velocities.
  The values at the end of the run are reported too (``*_end_of_run_m``). By construction
  room for separation = total particle separation + the gap at the rear face (tested).

Stop criterion: the run ends ``afterReleaseTransits`` chain transit times after no further impact
between the front elements is possible (all of hammer, piston, RA1 moving back, each upstream one
at least as fast as the next, their mutual contacts and the front face contact open), or at maxTime.
"""
import numpy as np

from .. import builders, energy, engines, materials, params, recorders, runner, timestep

CASES = {
    "A": ("hammer",),
    "B": ("hammer", "piston"),
    "C": ("hammer", "piston"),
    "D": ("hammer", "piston", "RA1"),
    "E": ("hammer", "piston", "RA1"),
}
#: The front contact must stay open this long to count as released (filters force flicker) [s].
MIN_OPEN_TIME = 0.5e-6
#: The final expansion has ended when SPD stays within this fraction of its final value.
SETTLE_TOLERANCE = 1e-3
#: A particle counts as separated when its surface gap to its predecessor exceeds this [m].
SEPARATION_THRESHOLD = 1e-9
REAR = {"A": False, "B": False, "C": True, "D": False, "E": True}  # RA2 behind the particles?

DEFAULTS = params.Defaults(
    case="B",                     # A..E (Fig 3.4)
    nParticles=100,
    radius=50e-6,                 # particle radius [m]
    adhesion=False,               # w = 0.5 J/m^2 between particles
    hammerMassRatio=1300.0,       # hammer mass / particle mass
    pistonMassFraction=0.5,       # piston mass / hammer mass
    assistMassFraction=0.25,      # each relaxation assist's mass / hammer mass
    hammerVelocity=3.0,           # [m/s]
    contactRadiusRatio=18.0,      # radius of the piston's face struck by the hammer / particle radius
    assistContactRadiusRatio=18.0,  # same for RA1's face struck by the piston and RA2's face on the die
    hammerGap=10e-6,              # initial gap hammer - next element [m] (sequential impacts, see below)
    elementGap=10e-6,             # initial gaps between the other loading elements and to particle 1 [m]
    rearGap=0.0,                  # initial gaps last particle - die wall / RA2, RA2 - die wall [m]
    dt=0.0,                       # [s]; 0 = eq. (3.3)
    timestepFactor=0.01,     # f_t of eq. (3.3) when dt = 0 (0.01: the thesis's; see the time-step study)
    sampleInterval=50e-9,         # [s]
    afterReleaseTransits=2.0,
    maxTime=3e-3,                 # [s]
)

REFERENCES = dict(
    name="piston_die", tables=["piston_die_paper_c.table"], extra={},
    summary_keys=["first_impact_velocities_m_s", "SED_m", "SPD_m", "room_for_separation_m", "total_particle_separation_m",
                  "final_hammer_velocity_m_s", "steps", "compaction_rounds", "separated_particles", "first_round_SPD_fraction",
                  "energy_balance_rel_error"],
    series_keys=["element_v", "SED", "SPD"])


#: Allowed values of every parameter (yade_ext.params.check_ranges), checked in this order before
#: anything is built (maxTime before the intervals bounded by it).
PARAMETER_RANGES = dict(
    case=params.OneOf(*sorted(CASES)),
    nParticles=params.at_least(2),
    radius=params.positive(),
    adhesion=params.flag(),
    hammerMassRatio=params.positive(),
    pistonMassFraction=params.positive(),
    assistMassFraction=params.positive(),
    hammerVelocity=params.positive(),  # towards the particles
    contactRadiusRatio=params.positive(),
    assistContactRadiusRatio=params.positive(),
    hammerGap=params.non_negative(),
    elementGap=params.non_negative(),
    rearGap=params.non_negative(),
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    timestepFactor=params.interval(0, 1, low_open=True),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    afterReleaseTransits=params.non_negative(),
)


DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES."""
    return params.check_ranges(p, PARAMETER_RANGES)


def build(p):
    """Build the scene in O; returns handles (ids of elements, members, particles; initial data)."""
    from yade import O, utils
    check(p)
    O.reset()
    R, n = p.radius, int(p.nParticles)
    al = materials.aluminium(adhesion=p.adhesion, friction=False)
    steel = materials.loading_steel(label="loading_elements")
    O.materials.append([al, steel])
    PARTICLE_BIT = 1
    # particles: particle 1 touches x = 0
    ids = builders.add_chain([R] * n, [al] * n)
    for i in ids:
        O.bodies[i].groupMask = PARTICLE_BIT
    x0 = np.array([O.bodies[i].state.pos[0] for i in ids])
    m_p = O.bodies[ids[0]].state.mass
    M_h = p.hammerMassRatio * m_p
    masses = {"hammer": M_h, "piston": p.pistonMassFraction * M_h, "RA1": p.assistMassFraction * M_h, "RA2": p.assistMassFraction * M_h}
    radii = {"piston": p.contactRadiusRatio * R, "RA1": p.assistContactRadiusRatio * R, "RA2": p.assistContactRadiusRatio * R}
    upstream = CASES[p.case]
    elements, members = {}, {}
    # build upstream elements from the particles outwards; interface bits 2, 4, 8...
    next_bit = 2
    x_face = -p.elementGap
    mask_towards_particles = PARTICLE_BIT
    struck_force_member = {}  # element -> member that is struck by the upstream element
    for name in reversed(upstream):
        if name == "hammer":
            L = R
            b = utils.box((x_face - L, 0, 0), (L, L, L), material=steel)
            b.groupMask = mask_towards_particles
            hid = O.bodies.append(b)
            hb = O.bodies[hid]
            hb.state.mass, hb.state.inertia = M_h, (1, 1, 1)
            hb.state.blockedDOFs, hb.state.vel, hb.dynamic = builders.ONLY_X, (p.hammerVelocity, 0, 0), True
            elements[name], members[name] = hid, (hid, None)
            break
        bit = next_bit
        next_bit *= 2
        e = builders.add_faced_element(x_face, +1, masses[name], steel, (R, R, R), curved_radius=radii[name],
                                       mask_flat=mask_towards_particles, mask_curved=bit)
        elements[name], members[name], pole = e["id"], (e["flat"], e["curved"]), e["back"]
        struck_force_member[name] = e["curved"]
        mask_towards_particles = bit
        gap = p.hammerGap if upstream[upstream.index(name) - 1] == "hammer" else p.elementGap
        x_face = pole - gap
    # rear end
    x_end = x0[-1] + R
    if REAR[p.case]:
        bit = next_bit
        next_bit *= 2
        e = builders.add_faced_element(x_end + p.rearGap, -1, masses["RA2"], steel, (R, R, R), curved_radius=radii["RA2"],
                                       mask_flat=PARTICLE_BIT, mask_curved=bit)
        elements["RA2"], members["RA2"], pole = e["id"], (e["flat"], e["curved"]), e["back"]
        die = O.bodies.append(utils.wall((pole + p.rearGap, 0, 0), axis=0, material=steel))
        O.bodies[die].groupMask = bit
    else:
        die = O.bodies.append(utils.wall((x_end + p.rearGap, 0, 0), axis=0, material=steel))
        O.bodies[die].groupMask = PARTICLE_BIT
    order = list(upstream) + (["RA2"] if REAR[p.case] else [])
    front = upstream[-1]
    record = ids + [elements[e] for e in order] + [struck_force_member[e] for e in order if e in struck_force_member] + [die]
    series = recorders.ParticleSeries(record, p.sampleInterval, every_step=getattr(p, "sampleEveryStep", False))
    O.engines = engines.standard_engines(extra=[series.engine])
    O.dt = timestep.scene_time_step(p, coordination=2)
    O.trackEnergy = True
    return dict(case=p.case, ids=ids, x0=x0, elements=elements, members=members, order=order, front=front, die=die, series=series,
                rear_id=members["RA2"][0] if REAR[p.case] else die,
                record=record, struck=struck_force_member, masses={e: masses[e] for e in order}, particle_mass=m_p,
                e0=0.5 * M_h * p.hammerVelocity ** 2)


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


def _residual_overlaps(h):
    """Permanent deformation h_res of every pair that has been in contact {(id1, id2): h_res}."""
    from yade import O
    hres = {(q.id1, q.id2): (q.residualOverlap if q.yielded else 0.0) for q in engines.contact_law().separatedHistory()}
    for I in O.interactions:
        if I.isReal:
            hres[(min(I.id1, I.id2), max(I.id1, I.id2))] = I.phys.residualOverlap if I.phys.yielded else 0.0
    return hres


def particle_separations(h, x, front_face, rear_face, hres=None):
    """Surface gaps of the particles at positions ``x`` (centres along the chain): of each particle
    to its predecessor (the front face for particle 1), with permanent flattening: h_res - h of an
    open contact, 0 for a closed one; and the gap of the last particle to the rear face [m]."""
    from yade import O
    hres = _residual_overlaps(h) if hres is None else hres
    ids = h["ids"]
    R = [O.bodies[i].shape.radius for i in ids]
    front_id, rear_id = h["members"][h["front"]][0], h["rear_id"]
    key = lambda a, b: (min(a, b), max(a, b))
    seps = []
    for k, i in enumerate(ids):
        if k == 0:
            overlap, pair = front_face - (x[0] - R[0]), key(front_id, i)
        else:
            overlap, pair = R[k - 1] + R[k] - (x[k] - x[k - 1]), key(ids[k - 1], i)
        seps.append(max(0.0, hres.get(pair, 0.0) - overlap))
    rear_overlap = x[-1] + R[-1] - rear_face
    rear_gap = max(0.0, hres.get(key(ids[-1], rear_id), 0.0) - rear_overlap)
    return seps, rear_gap


def _first_sustained(mask, start, length):
    """First index >= start from which ``mask`` stays True for ``length`` samples (None if never)."""
    run = 0
    for k in range(start, len(mask)):
        run = run + 1 if mask[k] else 0
        if run >= length:
            return k - length + 1
    return None


def _events(t, pressing, struck, front_v, min_open):
    """Points P0, P1... on the front element's history (Figs 4.4, 4.5): the end of the first impact
    sequence, then repeatedly 'front element stops' (velocity <= 0 while pressing the particles),
    'particles push it free' (its contact with particle 1 open for at least ``min_open`` samples),
    'struck again' (the force from the upstream element reappears)."""
    ev = []
    k = 0
    if struck.any():
        first_on = int(np.argmax(struck))
        off = np.where(~struck[first_on:])[0]
        if len(off):
            k = first_on + int(off[0])
            ev.append(("impact sequence ends", t[k]))
    while k < len(t) - 1:
        nxt = np.where((front_v[k:] <= 0) & pressing[k:])[0]
        if not len(nxt):
            break
        k += int(nxt[0])
        ev.append(("front element stops", t[k]))
        free = _first_sustained(~pressing, k, min_open)
        if free is None:
            break
        k = free
        ev.append(("particles push it free", t[k]))
        onsets = np.where(struck[k + 1:] & ~struck[k:-1])[0] if struck.any() else []
        if not len(onsets):
            break
        k += 1 + int(onsets[0])
        ev.append(("struck again", t[k]))
        forward = np.where(front_v[k:] > 0)[0]  # it stops again only after moving forward again
        if not len(forward):
            break
        k += int(forward[0])
    return [(f"P{i}", name, float(tt)) for i, (name, tt) in enumerate(ev)]


def _analyse(p, h, energies, wall, t_free):
    from yade import O
    s = h["series"].arrays()
    n = len(h["ids"])
    order = h["order"]
    col = {bid: k for k, bid in enumerate(h["record"])}
    t = s["t"]
    element_x = np.column_stack([s["x"][:, col[h["elements"][e]]] for e in order])
    element_v = np.column_stack([s["vx"][:, col[h["elements"][e]]] for e in order])
    element_ke = 0.5 * element_v ** 2 * np.array([h["masses"][e] for e in order])
    front_disp = element_x[:, order.index(h["front"])] - element_x[0, order.index(h["front"])]
    rear_disp = -(element_x[:, order.index("RA2")] - element_x[0, order.index("RA2")]) if "RA2" in order else np.zeros_like(t)
    # compaction ends measured from where they touch the particles (the initial gaps subtracted):
    # negative before the front face first reaches particle 1
    SED = front_disp + rear_disp - p.elementGap - p.rearGap
    SPD = s["deformation"][:, :n].sum(axis=1)
    # force of the upstream element on each struck (curved) face, >= 0 in compression
    interface = {e: s["fx"][:, col[m]] for e, m in h["struck"].items()}
    # force of the front face on particle 1: minus (front element's total force - the force from upstream)
    fe = s["fx"][:, col[h["elements"][h["front"]]]]
    upstream_force = s["fx"][:, col[h["struck"][h["front"]]]] if h["front"] in h["struck"] else 0.0
    face_force = -(fe - upstream_force)  # force the front face exerts on particle 1 (>= 0 in compression)
    pressing = face_force > 1e-2 * max(face_force.max(), 1e-300)
    # end of the first impact sequence between elements: every element-element interface has been
    # loaded once and all their forces are back to zero (with gaps the impacts come one after the
    # other; touching, they are simultaneous)
    loaded = [interface[e] > 0 for e in ("piston", "RA1") if e in interface]
    first_impact = {}
    if loaded and all(m.any() for m in loaded):
        on = max(int(np.argmax(m)) for m in loaded)
        mutual = np.logical_or.reduce(loaded)
        off = np.where(~mutual[on:])[0]
        k_end = on + off[0] if len(off) else len(t) - 1
    else:
        k_end = 1
    for j, e in enumerate(order):
        first_impact[e] = float(element_v[k_end, j])
    struck = interface[h["front"]] > 0 if h["front"] in interface else np.zeros_like(t, bool)
    min_open = max(2, int(round(MIN_OPEN_TIME / p.sampleInterval)))
    events = _events(t, pressing, struck, element_v[:, order.index(h["front"])], min_open)
    rounds = sum(1 for e in events if e[1] == "front element stops")
    # "final" values: at the end of the final expansion, when the particles' deformation has settled
    # (SPD within SETTLE_TOLERANCE of its final value for the rest of the run); later the loading
    # elements and separated particles only fly apart at constant velocities
    off = np.abs(SPD - SPD[-1]) > SETTLE_TOLERANCE * max(abs(SPD[-1]), 1e-300)
    k_fin = int(np.where(off)[0][-1]) + 1 if off.any() else 0
    k_fin = min(k_fin, len(t) - 1)
    hres = _residual_overlaps(h)

    front_box = O.bodies[h["members"][h["front"]][0]]
    j_front = order.index(h["front"])
    front_offset = front_box.state.pos[0] + front_box.shape.extents[0] - O.bodies[h["elements"][h["front"]]].state.pos[0]
    front_face = element_x[:, j_front] + front_offset
    if "RA2" in order:
        rb = O.bodies[h["members"]["RA2"][0]]
        rear_face = element_x[:, order.index("RA2")] + (rb.state.pos[0] - rb.shape.extents[0] - O.bodies[h["elements"]["RA2"]].state.pos[0])
    else:
        rear_face = np.full_like(t, O.bodies[h["die"]].state.pos[0])
    x_p = s["x"][:, :n]
    seps, rear_gap = particle_separations(h, x_p[k_fin], front_face[k_fin], rear_face[k_fin], hres)
    seps_end, rear_gap_end = particle_separations(h, x_p[-1], front_face[-1], rear_face[-1], hres)
    # compaction evenness over time (Fig 4.6a): SPD reached at the end of each round (each release)
    spd_rounds = [float(np.interp(tt, t, SPD)) for _, name, tt in events if name == "particles push it free"]
    hammer_v = float(O.bodies[h["elements"]["hammer"]].state.vel[0])
    final_def = s["deformation"][-1, :n]
    summary = dict(
        case=p.case, adhesion=p.adhesion, n_particles=n, dt_s=O.dt, steps=O.iter, wall_clock_s=wall, simulated_time_s=O.time,
        elements=order, element_masses_kg=[h["masses"][e] for e in order], hammer_velocity_m_s=p.hammerVelocity,
        first_impact_velocities_m_s=first_impact, first_impact_end_s=float(t[k_end]),
        final_expansion_end_s=float(t[k_fin]),
        SED_m=float(SED[k_fin]), SPD_m=float(SPD[k_fin]), room_for_separation_m=float(SPD[k_fin] - SED[k_fin]),
        SED_end_of_run_m=float(SED[-1]), SPD_end_of_run_m=float(SPD[-1]), room_for_separation_end_of_run_m=float(SPD[-1] - SED[-1]),
        max_SED_m=float(SED.max()), max_SPD_m=float(SPD.max()),
        particle_separation_m=seps, total_particle_separation_m=float(sum(seps)), rear_gap_m=rear_gap,
        total_particle_separation_end_of_run_m=float(sum(seps_end)), rear_gap_end_of_run_m=rear_gap_end,
        separated_particles=int(sum(1 for x in seps if x > SEPARATION_THRESHOLD)),
        final_particle_deformation_m=[float(x) for x in final_def],
        particle_deformation_cv=float(np.std(final_def) / np.mean(final_def)) if np.mean(final_def) > 0 else None,
        SPD_after_rounds_m=spd_rounds, first_round_SPD_fraction=spd_rounds[0] / float(SPD[k_fin]) if spd_rounds and SPD[k_fin] > 0 else None,
        compaction_rounds=rounds, events=events, free_time_s=t_free,
        final_hammer_velocity_m_s=hammer_v,
        final_element_velocities_m_s={e: float(O.bodies[h["elements"][e]].state.vel[0]) for e in order},
        energy_initial_J=h["e0"], energy_balance_rel_error=abs(energy.total_on_step() - h["e0"]) / h["e0"],
        energies_final_J=energy.energies(), parameters={k: getattr(p, k) for k in DEFAULTS},
    )
    series = dict(t=t, element_x=element_x, element_v=element_v, element_ke=element_ke, front_displacement=front_disp,
                  rear_displacement=rear_disp, SED=SED, SPD=SPD, room_for_separation=SPD - SED, face_force=face_force,
                  die_force=s["fx"][:, col[h["die"]]],
                  particle_deformation=s["deformation"][:, :n], particle_velocity=s["vx"][:, :n],
                  **{f"interface_force_{e}": f for e, f in interface.items()})
    return series, energies.arrays(), summary
