"""The piston-die run analysed (definitions in the package's doc string): SED, SPD, room for
separation, particle separations, first impact velocities, the events P0..., compaction rounds; the
summary and the series."""
import numpy as np

from ... import energy, engines
from .parameters import DEFAULTS

#: The front contact must stay open this long to count as released (filters force flicker) [s].
MIN_OPEN_TIME = 0.5e-6
#: The final expansion has ended when SPD stays within this fraction of its final value.
SETTLE_TOLERANCE = 1e-3
#: A particle counts as separated when its surface gap to its predecessor exceeds this [m].
SEPARATION_THRESHOLD = 1e-9


def _residual_overlaps(h):
    """Permanent deformation h_res of every pair that has been in contact {(id1, id2): h_res}."""
    from yade import O
    hres = {(q.id1, q.id2): (q.residualOverlap if q.yielded else 0.0) for q in engines.separated_history()}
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
