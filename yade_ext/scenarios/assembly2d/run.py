"""A 2D assembly run (:func:`run`): the scene built (with ParaView snapshots if asked), run to the
stop criterion, and its summary and series made."""
import numpy as np

from ... import analysis, energy, recorders, runner  # analysis: yade_ext's shock front (not this package's)
from .analysis import compaction_cycles, detect_points, row_averages
from .parameters import DEFAULTS, WALLS, width_radii
from .scene import build
from .snapshots import VTKSnapshots


def _hammer_released(hammer):
    from yade import O
    if O.bodies[hammer].state.vel[1] <= 0:
        return False
    for I in O.interactions.withBody(hammer):
        if I.isReal and I.phys.branch != 0:
            return False
    return True


def run(p, vtk_dir=None, chunk=2000):
    """Build and run; returns (scene handles, series dict, energies dict, summary dict)."""
    from yade import O
    h = build(p)
    ids, hammer = h["ids"], h["hammer"]
    vtk = None
    if vtk_dir is not None and p.vtkInterval > 0:
        vtk = VTKSnapshots(vtk_dir, ids, hammer, h["hammer_half_thickness"], p.vtkInterval)
        O.engines = O.engines[:-1] + vtk.engines + O.engines[-1:]
    es = recorders.EnergySeries()
    released = (lambda: _hammer_released(hammer)) if p.stopCriterion == "release" else (lambda: False)
    t_release, wall = runner.run_until_event(p.maxTime, released, p.afterRelease, chunk, es)
    s = h["series"].arrays()
    n = len(ids)
    col = {"hammer": n, "left": n + 1, "right": n + 2, "bottom": n + 3}
    t = s["t"]
    series = dict(t=t, x=s["x"][:, :n], y=s["y"][:, :n], vel_x=s["vx"][:, :n], vel_y=s["vy"][:, :n],
                  net_force_x=s["fx"][:, :n], net_force_y=s["fy"][:, :n], deformation=s["deformation"][:, :n],
                  hammer_y=s["y"][:, col["hammer"]], hammer_v=s["vy"][:, col["hammer"]], hammer_force=s["fy"][:, col["hammer"]],
                  wall_force_left=s["fx"][:, col["left"]], wall_force_right=s["fx"][:, col["right"]],
                  wall_force_bottom=s["fy"][:, col["bottom"]])
    series["compact_deformation"] = series["deformation"].sum(axis=1)
    series["hammer_displacement"] = series["hammer_y"][0] - series["hammer_y"]
    u = -series["hammer_v"]
    P = detect_points(t, u)
    e = es.arrays()
    total = energy.total_of(e)
    balance_series = np.abs(total - h["e0"]) / h["e0"]
    pts = {f"P{k}": dict(sample=int(i), t_s=float(t[i]), hammer_speed_m_s=float(u[i]),
                         hammer_displacement_m=float(series["hammer_displacement"][i]),
                         compact_deformation_m=float(series["compact_deformation"][i])) for k, i in enumerate(P)}
    n_curve = min(len(t), 400)
    ci = np.unique(np.linspace(0, len(t) - 1, n_curve).round().astype(int))
    summary = dict(
        case=p.case, friction=p.friction, friction_model=p.frictionModel if p.friction else None, adhesion=p.adhesion, n_particles=n, n_steel=sum(k == "steel" for k in h["kind"]),
        container_width_m=h["width"], container_width_radii=width_radii(p), initial_height_m=h["face0"],
        initial_packing_fraction=h["packing_fraction"], radius_min_m=float(h["radii"].min()), radius_max_m=float(h["radii"].max()),
        dt_s=O.dt, steps=O.iter, wall_clock_s=wall, steps_per_second=O.iter / wall if wall > 0 else None, threads=O.numThreads,
        simulated_time_s=O.time, release_time_s=t_release, stop_criterion=p.stopCriterion,
        compaction_energy_J_per_g=p.compactionEnergy, impact_velocity_m_s=p.impactVelocity, powder_mass_kg=h["powder_mass"],
        hammer_mass_kg=h["mass"], energy_initial_J=h["e0"],
        final_compact_deformation_m=float(series["compact_deformation"][-1]),
        max_compact_deformation_m=float(series["compact_deformation"].max()),
        final_hammer_velocity_m_s=float(O.bodies[hammer].state.vel[1]),
        max_hammer_displacement_m=float(series["hammer_displacement"].max()),
        max_wall_force_N={w: float(np.abs(series[f"wall_force_{w}"]).max()) for w in WALLS},
        max_hammer_force_N=float(np.abs(series["hammer_force"]).max()),
        energy_balance_rel_error=float(balance_series.max()), energy_balance_final_rel_error=float(balance_series[-1]),
        energies_final_J=energy.energies(),
        points=pts, t_P2_s=pts["P2"]["t_s"], t_P3_s=pts["P3"]["t_s"],
        stage_S1_compact_deformation_m=pts["P2"]["compact_deformation_m"],
        stage_S2_compact_deformation_m=pts["P3"]["compact_deformation_m"] - pts["P2"]["compact_deformation_m"],
        curves=dict(t_s=t[ci], hammer_speed_m_s=u[ci], compact_deformation_m=series["compact_deformation"][ci],
                    hammer_displacement_m=series["hammer_displacement"][ci]),
        vtk_files=[str(f) for f in vtk.files] if vtk else [], vtk_times_s=vtk.times if vtk else [],
        parameters={k: getattr(p, k) for k in DEFAULTS},
    )
    for w in WALLS:
        summary[f"max_wall_force_{w}_N"] = summary["max_wall_force_N"][w]
    if p.case in ("hex", "nonhomog"):
        n_rows = int(h["rows"].max()) + 1
        ra = row_averages(series, h["rows"], n_rows)
        series.update(ra)
        front = analysis.shock_front(ra["row_force"])
        depth = h["face0"] - np.array([h["y0"][h["rows"] == j].mean() for j in range(n_rows - 1, -1, -1)])
        v_pass, v_cycle, events = analysis.shock_speeds(t, front, depth)
        reasons = {k: events.pop(f"{k}_reason") for k in ("first_pass", "first_cycle")}  # why a speed is None
        # cycles during loading only (to P3): once the hammer turns back the front is noise
        cycles = compaction_cycles(t[:P[3] + 1], front[:P[3] + 1], n_rows)
        for c in cycles:
            k = c["top_sample"]
            if k is not None:
                c["compact_deformation_m"] = float(series["compact_deformation"][k])
                c["row_deformation_m"] = ra["row_deformation"][k].tolist()
        series["row_front"] = front
        series["row_depth"] = depth
        summary.update(n_rows=n_rows, shock_speed_first_pass_m_s=v_pass, shock_speed_first_cycle_m_s=v_cycle,
                       shock_speed_first_pass_reason=reasons["first_pass"], shock_speed_first_cycle_reason=reasons["first_cycle"],
                       shock_events_s=events, compaction_cycles=cycles, n_complete_cycles=sum(c["top_sample"] is not None for c in cycles))
    series["P_samples"] = np.array(P)
    series["radii"] = h["radii"]
    series["rows"] = h["rows"]
    series["is_steel"] = np.array([k == "steel" for k in h["kind"]])
    return h, series, e, summary
