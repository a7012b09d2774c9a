"""A 3D die run's outputs: the summary and series of a finished run, and its ParaView files."""
import numpy as np

from ... import energy, materials, packing3d, paraview
from . import analysis
from .fill import POWDER_PRESETS
from .parameters import DEFAULTS, DENSITY_KEYS


def _bulk_summary(p):
    """The high-density model's state at the end (highDensity='bulk'): confined particles, the largest
    apparent-radius growth, the particles confined by the geometry's limit (nCapped)."""
    if p.highDensity != "bulk":
        return {}
    from yade import O
    from ... import engines
    b = next(e for e in O.engines if e.label == engines.BULK_LABEL)
    return dict(bulk_confined_fraction=b.nActivated / max(b.nParticles, 1), bulk_largest_growth=b.largestGrowth,
                bulk_capped=b.nCapped, bulk_stored_J=b.stored)


def _clump_summary(h):
    """Clump particles (particleShape='clump'): the spheres in the scene, members per clump."""
    if h.get("volume_weights") is None:
        return {}
    return dict(n_spheres=len(h["ids"]), members_per_clump=len(h["ids"]) / len(h["bodies"]))


def summarise(p, h, c, info):
    """(series, energies, summary) of a finished run: the samples of ``c`` (:class:`~yade_ext.scenarios.die3d.sampling.Compaction`)
    and the recorder's series, read as :mod:`~yade_ext.scenarios.die3d.analysis` defines them."""
    from yade import O
    from yade.wrapper import StateArrays
    rows = c.rows
    t = np.array([r["t"] for r in rows])
    D = np.array([r["density"] for r in rows])
    F_up = np.array([r["upper_force"] for r in rows])
    F_low = np.array([r["lower_force"] for r in rows])
    F_die = np.array([r["die_force"] for r in rows])
    ov = np.array([r["max_overlap"] for r in rows])
    Z = np.array([r["coordination"] for r in rows])
    # clump particles: distinct clumps touching a clump (the coordination counts member contacts)
    Zc = np.array([r["clump_neighbours"] for r in rows]) if rows and "clump_neighbours" in rows[0] else None
    phase = np.array([r["phase"] for r in rows])
    A = h["area"]
    P = F_up / A
    loading = np.array([ph in ("loading", "precompaction") or ph.startswith("stroke") for ph in phase])
    sel = analysis.loading_curve(D, loading)
    Ds = D[sel] if len(sel) else np.array([])
    gap = np.array([r["z_upper"] - r["z_lower"] for r in rows])
    inertia = None
    if p.mode == "quasistatic" and len(sel):
        I = analysis.inertia_number(p.punchSpeed, gap[sel], 2 * p.radius, POWDER_PRESETS[p.powder][1]["density"], P[sel])
        inertia = {k: analysis.at_density(Ds, I, k) for k in DENSITY_KEYS}
    at = lambda vals: {k: (analysis.at_density(Ds, vals[sel], k) if len(sel) else None) for k in DENSITY_KEYS}  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(F_up > 0, F_low / np.where(F_up > 0, F_up, 1), 0.0)
    # the final compact: the last sample before an ejection (the upper punch is moved away for it, so
    # the gap between the punch faces no longer bounds the compact)
    i_final = max(i for i, r in enumerate(rows) if r["phase"] != "ejection")
    final = rows[i_final]
    slices = np.array([r["slice_density"] for r in rows])
    stress = np.array([r["slice_stress"] for r in rows])
    final_slices = slices[i_final]
    err = analysis.relative_error_series([r["energy_error"] for r in rows], c.e0 + c.e_in + max(abs(r["work"]) for r in rows))
    # the last sample of every rest phase (compact at rest under held punches)
    rest_ends = [i for i in range(len(rows)) if rows[i]["phase"].startswith("rest")
                 and (i + 1 == len(rows) or rows[i + 1]["phase"] != rows[i]["phase"])]
    # radial rings at the end, up to the largest profile radius; each ring's area is the die's
    # cross-section within it (in a gear die the outer ring holds the teeth and the steel between them)
    pos = np.frombuffer(StateArrays.positions(h["ids"]), dtype=np.float64).reshape(-1, 3)
    r_out = float(np.hypot(h["profile"][:, 0], h["profile"][:, 1]).max())
    if h.get("core_profile") is not None:  # a bushing: rings from the core rod to the die wall
        ring_edges, ring_density = analysis.annulus_rings(pos[:, :2], h["radii"], final["z_upper"] - final["z_lower"],
                                                          h["profile"], h["core_profile"], p.nRings)
    else:
        ring_edges, ring_vol = packing3d.ring_solid_fractions(pos[:, :2], h["radii"], r_out, p.nRings, h["profile"],
                                                              h.get("volume_weights"))
        ring_density = ring_vol / (final["z_upper"] - final["z_lower"])  # radial positions do not change in an ejection
    outside, penetration = analysis.containment(pos[:, :2], h["radii"], h["profile"], h.get("core_profile"))
    # the recorder's punch, hammer and die-wall force histories (sampleInterval)
    s = h["series"].arrays()
    rec = _recorded(h, s)
    phases = c.vars.get("phases", [])
    unfinished = {ph["name"]: ph["reason"] for ph in phases if not ph["finished"]}
    press = _press_curve(p, h, c, info, rec, unfinished)
    strokes = c.stroke_ends
    stroke_densities = [s_["relative_density"] if s_.get("finished", True) else None for s_ in strokes]
    stroke_reasons = [ph["reason"] for ph in phases if not ph["finished"] and ph["name"].startswith(("stroke", "rest"))]
    fr = h["fill"]
    summary = dict(
        mode=p.mode, die=("stl:" + str(p.dieStl)) if p.dieStl else p.die, die_stl=fr["stl_path"], die_area_m2=A,
        n_particles=len(h.get("bodies", h["ids"])), powder_mass_kg=h["powder_mass"], solid_volume_m3=h["solid_volume"],
        fill_relative_density=h["solid_volume"] / (A * h["fill_top"] if not h.get("levels") else
                                                   sum(r["area"] * (h["fill_top"] - r["z0"]) for r in h["levels"])), fill_height_m=h["fill_top"], fill_steps=fr["steps"],
        fill_wall_clock_s=fr["wall_clock_s"], fill_cached=fr["cached"], fill_key=fr["key"],
        final_relative_density=float(final["density"]), max_relative_density=float(D.max()),
        target_reached=info["reached"],
        pressure_at_density_Pa=at(P), bottom_top_force_ratio_at_density=at(ratio),
        max_overlap_over_radius_at_density=at(ov), coordination_at_density=at(Z), inertia_number_at_density=inertia,
        max_upper_punch_pressure_Pa=float(P.max()), max_lower_punch_pressure_Pa=float((F_low / A).max()),
        **press,
        stroke_relative_densities=stroke_densities,
        stroke_relative_densities_reason="; ".join(stroke_reasons) or None,
        cumulative_energy_J_per_g=[s["cumulative_energy_J_per_g"] for s in strokes],
        stroke_upper_punch_gap_m=[s.get("upper_punch_gap_m") for s in strokes],
        axial_density_std_over_mean=float(np.std(final_slices) / np.mean(final_slices)),
        final_slice_relative_density=final_slices.tolist(), final_ring_relative_density=ring_density.tolist(),
        ring_edges_m=ring_edges.tolist(),
        energy_balance_rel_error=float(err.max()), energy_balance_end_rel_error=float(err[-1]),
        energy_balance_at_rest_rel_error=(float(max(err[i] for i in rest_ends)) if rest_ends else None), energies_final_J=energy.energies(), punch_work_J=h["work"].work,
        energy_input_J=c.e_in, energy_removed_J=c.e_removed,
        hammer_mass_kg=h["hammer_mass"], steps=info["steps"], dt_s=O.dt, wall_clock_s=info["wall"],
        wall_clock_total_s=info["wall_total"], steps_per_second=info["steps"] / info["wall"] if info["wall"] > 0 else None,
        us_per_particle_step=(info["wall"] / max(info["steps"], 1) / len(h.get("bodies", h["ids"])) * 1e6), threads=O.numThreads,
        simulated_time_s=O.time, vtk_files=info["snaps"].files if info["snaps"] else [], resumes=c.resumes,
        phases=phases, completed=not unfinished, unfinished_phases=list(unfinished),
        max_element_overlap_over_radius=float(max(r.get("element_overlap", 0.0) for r in rows)),
        parameters={k: getattr(p, k) for k in DEFAULTS},
        largest_overlap_over_radius=float(ov.max()), particles_outside_die=outside, largest_die_wall_penetration_over_radius=penetration,
        **_bulk_summary(p), **_tooling_summary(p, h, c), **_clump_summary(h),
        **({} if Zc is None else dict(clump_neighbours_at_density=at(Zc))),
    )
    series = dict(t=t, density=D, upper_force=F_up, lower_force=F_low, die_force=F_die, pressure=P, max_overlap=ov,
                  coordination=Z, phase=phase.astype(str), stroke=np.array([r["stroke"] for r in rows]),
                  z_upper=np.array([r["z_upper"] for r in rows]), z_lower=np.array([r["z_lower"] for r in rows]),
                  slice_density=slices, slice_stress=stress, energy_error=err, loading_samples=sel,
                  element_overlap=np.array([r.get("element_overlap", 0.0) for r in rows]), **rec)
    if h.get("core_facets"):
        series["core_force"] = np.array([r["core_force"] for r in rows])
    return series, c.energy.arrays(), summary


def _recorded(h, s):
    """The recorder's series by name: time, punch forces (on the compact) and positions, the gap
    between the punch faces, hammers' positions and velocities, the die wall's axial force."""
    n_fac = len(h["facets"])
    half = h["half"][2]
    rec = dict(rec_t=s["t"], rec_upper_force=s["fz"][:, 0], rec_lower_force=-s["fz"][:, 1], rec_upper_z=s["z"][:, 2],
               rec_upper_v=s["vz"][:, 2], rec_lower_z=s["z"][:, 3], rec_lower_v=s["vz"][:, 3],
               rec_gap=(s["z"][:, 0] - half) - (s["z"][:, 1] + half), rec_die_force=-s["fz"][:, -n_fac:].sum(axis=1))
    n_core = len(h.get("core_facets", []))
    if n_core:  # recorded just before the die's facets (scene.build)
        rec["rec_core_force"] = -s["fz"][:, -n_fac - n_core:-n_fac].sum(axis=1)
    n_lev = len(h.get("level_facets", []))
    if n_lev:  # a multi-level part's raised lower punches, just before the core's
        rec["rec_levels_force"] = -s["fz"][:, -n_fac - n_core - n_lev:-n_fac - n_core].sum(axis=1)
    col = 4
    if h["hammer"]:
        rec.update(rec_hammer_z=s["z"][:, col], rec_hammer_v=s["vz"][:, col])
        col += 1
    if h["lower_hammer"]:
        rec.update(rec_lower_hammer_z=s["z"][:, col], rec_lower_hammer_v=s["vz"][:, col])
    return rec


def _press_curve(p, h, c, info, rec, unfinished):
    """Springback, unloading stiffness and ejection force from the recorder's press curve, each None
    with a ``*_reason`` when its phase did not run or did not finish (a cut-off unloading would
    report the gap at that moment as the unloaded height, a cut-off ejection a partial push)."""
    out = dict(springback=None, springback_reason=None, unloading_stiffness_N_per_m=None, unloading_modulus_Pa=None,
               ejection_force_N=None, ejection_sliding_force_N=None, ejection_force_reason=None)
    t = rec["rec_t"]
    off = [s_["reason"] for s_ in c.stroke_ends if s_.get("reason")]
    if not p.unload:
        out["springback_reason"] = "unload=False"
    elif off:  # the unloaded height would be the gap to a punch held off the compact
        out["springback_reason"] = off[-1]
    elif "unloading" in unfinished:
        out["springback_reason"] = unfinished["unloading"]
    else:
        t0 = c.vars["t_unload"]
        t_end = next(ph["t_end_s"] for ph in c.vars["phases"] if ph["name"] == "unloading")
        # the recorder's samples of the unloading, closed by the state sample that ended it
        last = [r for r in c.rows if r["phase"] == "unloading"][-1:]
        # strictly before the end: the recorder's sample at t_end may already hold the upper punch
        # lifted for an ejection (springback 0.82 instead of 0.018 in an impact compact at f_t 0.05)
        window = (t >= t0) & (t < t_end)
        tt = np.concatenate([t[window], [r["t"] for r in last]])
        gap = np.concatenate([rec["rec_gap"][window], [r["z_upper"] - r["z_lower"] for r in last]])
        force = np.concatenate([rec["rec_upper_force"][window], [r["upper_force"] for r in last]])
        before = t <= t0
        H_min = float(min(rec["rec_gap"][before].min(), info["H_min"])) if before.any() else info["H_min"]
        H0, k = analysis.unloading_crossing(tt, gap, force, t0)
        prior = [r for r in c.rows if r["t"] <= t0][-1:]
        if H0 is None and t_end <= t0 and prior:
            # the unloading ended as it began: the punch carried no load (the compact had sprung back from
            # it in the stroke's rebound); the compact's unloaded height is the gap then
            H0 = float(prior[0]["z_upper"] - prior[0]["z_lower"])
        out["springback"] = analysis.springback(H_min, H0)
        if out["springback"] is None:
            out["springback_reason"] = "the upper punch force never reached zero in the recorded unloading"
        out["unloading_stiffness_N_per_m"] = k
        out["unloading_modulus_Pa"] = None if k is None else k * H_min / h["area"]
    if not p.eject:
        out["ejection_force_reason"] = "eject=False"
    elif "ejection" in unfinished:
        out["ejection_force_reason"] = unfinished["ejection"]
    else:
        t0, t_full = c.vars["t_eject"], c.vars.get("t_full_speed", c.vars["t_eject"])
        # every lower punch pushes: the base and a multi-level part's raised ones
        lower = rec["rec_lower_force"] + rec.get("rec_levels_force", 0.0)
        ej = [r["lower_force"] + sum(r.get("level_forces", ())) for r in c.rows if r["phase"] == "ejection"]
        out["ejection_force_N"] = analysis.ejection_force(np.concatenate([lower[t >= t0], ej]))
        # at the full, constant speed: no inertia of the compact in it (the ramp's acceleration is over)
        steady = lower[t >= t_full]
        out["ejection_sliding_force_N"] = float(np.mean(steady)) if len(steady) else None
        # the friction of each wall against the compact pushed up (the wall's force on it points down)
        walls = [("die_wall", rec["rec_die_force"])] + ([("core_rod", rec["rec_core_force"])] if "rec_core_force" in rec else [])
        for name, f in walls:
            out[f"ejection_{name}_force_N"] = analysis.ejection_force(-f[t >= t0])
            out[f"ejection_{name}_sliding_force_N"] = float(np.mean(-f[t >= t_full])) if (t >= t_full).any() else None
    return out


def _tooling_summary(p, h, c):
    """The core rod's area, the density after a precompaction, the density law's wall μ at the end
    (frozen in the ejection) and its smallest value (at the largest density)."""
    out = {}
    if h.get("core_profile") is not None:
        from ... import dies
        out.update(core_area_m2=dies.polygon_area(h["core_profile"]), die_outer_area_m2=h["fill"]["area"])
    if "precompact_density" in c.vars:
        out["precompact_relative_density"] = c.vars["precompact_density"]
    if h.get("levels"):  # a multi-level part: each level at the end of loading and unloaded (level_punches)
        out.update(level_radii_m=[r["r_out"] for r in h["levels"][:-1]], level_fill_heights_m=[r["z0"] for r in h["levels"]],
                   level_areas_m2=[r["area"] for r in h["levels"]], level_motions=[list(r["motion"]) for r in h["levels"]],
                   levels_fill=c.vars.get("levels_fill"), levels_loaded=c.vars.get("levels_loaded"),
                   levels_unloaded=c.vars.get("levels_unloaded"))
    if h.get("wall_friction") is not None:
        law = h["wall_friction"]
        out.update(wall_friction_final_mu=law["mu"], wall_friction_min_mu=law.get("mu_min", law["mu"]))
    return out


class VTKSnapshots:
    """ParaView files of the particles (radius, velocity) and of the die facets at the ends of the
    phases; the punch faces' heights are in each file's comment. ``state`` (of :meth:`state`)
    continues the numbering of a checkpointed run."""

    def __init__(self, directory, h, gap, state=None):
        self.h, self.gap = h, gap  # gap(): (upper, lower) punch face heights (sampling.Compaction.gap)
        self.writer = paraview.ParaViewWriter(directory, "die3d", state)

    @property
    def files(self):
        return self.writer.files

    def state(self):
        return self.writer.state()

    def snapshot(self, label):
        from yade import O
        h = self.h
        zu, zl = self.gap()
        comment = f"yade_ext die_3d {label} t={O.time:.6e} s upper_face_z={zu:.6e} m lower_face_z={zl:.6e} m"
        self.writer.spheres(h["ids"], what=dict(velocity="b.state.vel"), comment=comment)
        self.writer.facets(list(h["facets"]) + list(h.get("core_facets", [])), comment=comment)
