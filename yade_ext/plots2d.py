"""Figures of the 2D assemblies (thesis Figs 4.8-4.10; matplotlib, Agg backend)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from . import plots  # noqa: E402

P_COLOURS = ("tab:green", "tab:blue", "tab:orange", "tab:red")


def _positions(ax, s, k, width, face0, half_thickness, vmax, title):
    x, y, r = s["x"][k], s["y"][k], s["radii"]
    d = s["deformation"][k] * 1e6
    coll = PatchCollection([Circle((xi * 1e3, yi * 1e3), ri * 1e3) for xi, yi, ri in zip(x, y, r)], cmap="viridis",
                           edgecolor=np.where(s["is_steel"], "k", "none"), linewidth=0.3)
    coll.set_array(d)
    coll.set_clim(0, vmax)
    ax.add_collection(coll)
    W = width * 1e3
    face = (s["hammer_y"][k] - half_thickness) * 1e3
    ax.add_patch(Rectangle((-W / 2, face), W, 0.04 * face0 * 1e3, color="0.4"))
    ax.plot([-W / 2, -W / 2, W / 2, W / 2], [face0 * 1.1e3, 0, 0, face0 * 1.1e3], "k", lw=1.2)
    ax.set_xlim(-W / 2 * 1.05, W / 2 * 1.05)
    ax.set_ylim(-0.03 * face0 * 1e3, face0 * 1.12e3)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    return coll


def positions_and_velocity(path, s, summary, half_thickness, title=""):
    """Figs 4.8 / 4.9a: particle positions at P0..P3 (circles coloured by particle deformation,
    steel particles outlined) and the hammer's downward speed with the detected points marked."""
    P = [int(i) for i in s["P_samples"]]
    t = s["t"] * 1e6
    u = -s["hammer_v"]
    vmax = max(float(s["deformation"][P].max()) * 1e6, 1e-6)
    aspect = summary["initial_height_m"] / summary["container_width_m"]  # tall lattices get a taller figure
    fig = plt.figure(figsize=(16, float(np.clip(2.5 + 1.6 * aspect, 5.2, 9.0))))
    gs = fig.add_gridspec(1, 5, width_ratios=[1, 1, 1, 1, 1.5])
    coll = None
    for j, k in enumerate(P):
        ax = fig.add_subplot(gs[0, j])
        coll = _positions(ax, s, k, summary["container_width_m"], summary["initial_height_m"], half_thickness, vmax,
                          f"P{j}: t = {t[k]:.2f} µs")
    fig.colorbar(coll, ax=fig.axes, location="bottom", fraction=0.04, pad=0.03, label="particle deformation [µm]")
    ax = fig.add_subplot(gs[0, 4])
    ax.plot(t, u, "k", lw=1.2)
    for j, k in enumerate(P):
        ax.plot(t[k], u[k], "o", color=P_COLOURS[j], ms=8)
        ax.annotate(f"P{j}", (t[k], u[k]), textcoords="offset points", xytext=(6, 6))
    ax.axvspan(t[P[0]], t[P[2]], color="0.92", lw=0)
    ax.text(0.5 * (t[P[0]] + t[P[2]]), 0.02, "S1", ha="center")
    ax.text(0.5 * (t[P[2]] + t[P[3]]), 0.02, "S2", ha="center")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("time [µs]")
    ax.set_ylabel("hammer velocity (downward) [m/s]")
    ax.yaxis.set_label_position("right")
    ax.yaxis.tick_right()
    ax.set_title("hammer velocity, points detected")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def deformation_bars(path, s, title=""):
    """Fig 4.9 bar graphs: deformation of every particle at P0..P3 (particles numbered bottom to top)."""
    P = [int(i) for i in s["P_samples"]]
    order = np.lexsort((s["x"][0], s["y"][0]))
    fig, axes = plt.subplots(len(P), 1, figsize=(11, 2.2 * len(P)), sharex=True, sharey=True)
    for j, (ax, k) in enumerate(zip(axes, P)):
        ax.bar(np.arange(1, len(order) + 1), s["deformation"][k][order] * 1e6, width=1.0, color=P_COLOURS[j])
        ax.set_ylabel(f"P{j} [µm]")
    axes[-1].set_xlabel("particle (ordered by initial height, then x)")
    axes[0].set_title(title or "particle deformation at the points P0..P3")
    plots.save(fig, path)


def wall_forces(path, s, title=""):
    """Forces exerted by the particles on the container walls and on the hammer vs time."""
    t = s["t"] * 1e6
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, s["wall_force_left"], label="left wall, $F_x$")
    ax.plot(t, s["wall_force_right"], label="right wall, $F_x$")
    ax.plot(t, s["wall_force_bottom"], label="bottom wall, $F_y$")
    ax.plot(t, s["hammer_force"], "k--", lw=1, label="hammer, $F_y$")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("time [µs]")
    ax.set_ylabel("force [N]")
    ax.set_title(title or "forces on the container")
    ax.legend(fontsize=8)
    plots.save(fig, path)


def compact_vs_displacement(path, s, title=""):
    """Compact deformation (sum of particle deformations) vs hammer displacement."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(s["hammer_displacement"] * 1e6, s["compact_deformation"] * 1e6, "k", lw=1.2)
    P = [int(i) for i in s["P_samples"]]
    for j, k in enumerate(P):
        ax.plot(s["hammer_displacement"][k] * 1e6, s["compact_deformation"][k] * 1e6, "o", color=P_COLOURS[j], label=f"P{j}")
    ax.set_xlabel("hammer displacement (downward) [µm]")
    ax.set_ylabel("compact deformation [µm]")
    ax.set_title(title or "compact deformation vs hammer displacement")
    ax.legend(fontsize=8)
    plots.save(fig, path)


def row_spacetime(path, s, summary, title=""):
    """Row-averaged net force (y), velocity (y) and deformation over time and rows (row 1 touches
    the hammer): the incident and reflected shocks; the tracked front and the detected ends of the
    compaction cycles (dashed) are overlaid."""
    markers = [c["t_top_s"] for c in summary.get("compaction_cycles", []) if c.get("t_top_s") is not None]
    plots.spacetime_maps(path, s["t"], s["row_force"], s["row_velocity"], s["row_deformation"], s["row_front"],
                         ("row mean net force $F_y$ [mN]", "row mean velocity $v_y$ [m/s]", "row mean particle deformation [µm]"),
                         ("(a) shock: incident and reflected", "(b) velocity", "(c) deformation"), "row (1 = at the hammer)",
                         title, downward=True, markers=markers)


def cycle_profiles(path, summary, title=""):
    """Row-averaged particle deformation at the end of each detected compaction cycle."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    cycles = [c for c in summary.get("compaction_cycles", []) if c.get("row_deformation_m") is not None]
    cmap = plt.get_cmap("plasma")
    for j, c in enumerate(cycles):
        d = np.asarray(c["row_deformation_m"]) * 1e6
        ax.plot(np.arange(1, len(d) + 1), d, "-o", ms=2, color=cmap(j / max(1, len(cycles))),
                label=f"end of cycle {j + 1} ({c['t_top_s'] * 1e6:.1f} µs)")
    ax.set_xlabel("row (1 = at the hammer)")
    ax.set_ylabel("row mean particle deformation [µm]")
    ax.set_title(title or "particle deformation at the end of each compaction cycle")
    if cycles:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no complete cycle detected", transform=ax.transAxes, ha="center")
    plots.save(fig, path)


def friction_adhesion(path, rows):
    """Fig 4.10: (a) hammer velocity and (b) compact deformation vs time of the random-assembly runs
    (rows = [(description, summary)]), with the P2 point of each (end of stage S1) marked."""
    runs = [(name, s) for name, s in rows if s.get("case") == "random" and "curves" in s]
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.8))
    for name, s in runs:
        c = s["curves"]
        t = np.asarray(c["t_s"]) * 1e6
        lab = f"{name} (μ {'on' if s['friction'] else 'off'}, w {'on' if s['adhesion'] else 'off'})"
        line, = a.plot(t, c["hammer_speed_m_s"], lw=1.2, label=lab)
        b.plot(t, np.asarray(c["compact_deformation_m"]) * 1e6, lw=1.2, color=line.get_color(), label=lab)
        p2 = s["points"]["P2"]
        a.plot(p2["t_s"] * 1e6, p2["hammer_speed_m_s"], "o", color=line.get_color())
        b.plot(p2["t_s"] * 1e6, p2["compact_deformation_m"] * 1e6, "o", color=line.get_color())
    a.axhline(0, color="k", lw=0.5)
    a.set_xlabel("time [µs]")
    a.set_ylabel("hammer velocity (downward) [m/s]")
    a.set_title("(a) hammer velocity (dots: P2, end of S1)")
    b.set_xlabel("time [µs]")
    b.set_ylabel("compact deformation [µm]")
    b.set_title("(b) compact deformation")
    a.legend(fontsize=7)
    if not runs:
        a.text(0.5, 0.5, "no random-assembly runs yet", transform=a.transAxes, ha="center")
    plots.save(fig, path)


def friction_models(path, rows, curves, summary, seed):
    """Fig 4.10 with both friction models: (a) the hammer's downward speed u(t) of every
    configuration for one seed, (b) the compact deformation at P3 and at the end relative to the
    run without the added effect (each seed a dot, the mean a bar), (c) the mean energy split."""
    fig, axes = plt.subplots(1, 3, figsize=(17, 5))
    ax = axes[0]
    for name, c in curves.items():
        ax.plot(np.asarray(c["t_s"]) * 1e6, c["hammer_speed_m_s"], label=name, lw=1.2)
    ax.set(xlabel="t [µs]", ylabel="hammer speed u [m/s]", title=f"(a) hammer speed, seed {seed} (S1: rearrangement, S2: dense)")
    ax.legend(fontsize=8)
    ax = axes[1]
    cfgs = [c for c in summary if "compact_P3_m_ratio" in summary[c]]
    x = np.arange(len(cfgs))
    for j, (key, label) in enumerate((("compact_P3_m", "at P3"), ("compact_end_m", "at the end"))):
        means = [summary[c][f"{key}_ratio"]["mean"] for c in cfgs]
        ax.bar(x + (j - 0.5) * 0.38, means, 0.36, label=label, alpha=0.7)
        by = {(r["config"], r["seed"]): r for r in rows}
        for i, c in enumerate(cfgs):
            base = summary[c][f"{key}_ratio"]["baseline"]
            vals = [by[(c, s)][key] / by[(base, s)][key] for (cc, s) in by if cc == c and (base, s) in by]
            ax.plot(np.full(len(vals), i + (j - 0.5) * 0.38), vals, "k.", ms=4)
    ax.axhline(1, color="k", lw=0.8)
    ax.set_xticks(x, [f"{c}\n/ {summary[c]['compact_P3_m_ratio']['baseline']}" for c in cfgs], fontsize=7, rotation=20, ha="right")
    ax.set(ylabel="compact deformation ratio", title="(b) effect on the compact deformation (dots: seeds)")
    ax.legend(fontsize=8)
    ax = axes[2]
    parts = (("plastic_fraction", "plastic"), ("friction_fraction", "friction"), ("adhesion_fraction", "adhesion work"),
             ("stored_fraction", "stored"), ("kinetic_fraction", "kinetic left"))
    names = list(summary)
    bottom_pos, bottom_neg = np.zeros(len(names)), np.zeros(len(names))
    for key, label in parts:
        v = np.array([summary[c][key] for c in names])
        b = np.where(v >= 0, bottom_pos, bottom_neg)
        ax.bar(np.arange(len(names)), v, 0.6, bottom=b, label=label)
        bottom_pos += np.where(v >= 0, v, 0)
        bottom_neg += np.where(v < 0, v, 0)
    ax.set_xticks(np.arange(len(names)), names, rotation=30, ha="right", fontsize=7)
    ax.set(ylabel="fraction of the hammer's energy (mean over seeds)", title="(c) energy split at the end")
    ax.legend(fontsize=8)
    plots.save(fig, path)
