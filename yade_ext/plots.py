"""Figures shared by the scenarios (matplotlib, Agg backend: no display needed)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, path):
    """Lay out, write (PNG, 110 dpi) and close a figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def per_particle_lines(ax, rows, key, ylabel, scale=1e6):
    """One line per row of a per-particle list in the rows' summaries (rows = [(name, summary)])."""
    for name, summ in rows:
        d = np.asarray(summ[key]) * scale
        ax.plot(np.arange(1, len(d) + 1), d, lw=1, label=name)
    ax.set_xlabel("particle")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)


BRANCH_NAMES = {0: "open", 1: "elastic (2.4)", 2: "plastic (2.5)", 3: "unloading (2.11)"}


def force_overlap(path, curves, title="", hy=None):
    """Force-overlap figure of the contact law.

    curves: list of (label, record) where record has arrays 'h' [m], 'Fn' [N] and 'branch'.
    The second panel zooms on the end of unloading, where adhesion makes the force tensile."""
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(11, 4.5))
    for label, rec in curves:
        h_um, F_mN = np.asarray(rec["h"]) * 1e6, np.asarray(rec["Fn"]) * 1e3
        for a in (ax, zoom):
            a.plot(h_um, F_mN, lw=1.2, label=label)
    if hy is not None:
        for a in (ax, zoom):
            a.axvline(hy * 1e6, color="0.6", ls=":", lw=1)
        ax.text(hy * 1e6, ax.get_ylim()[1] * 0.95, " $h_y$", color="0.4", va="top")
    for a in (ax, zoom):
        a.axhline(0, color="k", lw=0.5)
        a.set_xlabel("overlap h [µm]")
        a.set_ylabel("normal force $F_n$ [mN]")
    ax.set_title(title or "load - unload - reload - separate")
    # zoom on the tensile part
    allF = np.concatenate([np.asarray(r["Fn"]) for _, r in curves]) * 1e3
    fmin = min(allF.min(), 0.0)
    zoom.set_ylim(1.5 * fmin - 0.02 * allF.max(), 0.06 * allF.max())
    zoom.set_title("zoom: end of unloading (adhesion)")
    ax.legend(fontsize=8)
    save(fig, path)


def _particle_selection(n, count=10):
    return sorted(set(np.linspace(0, n - 1, count).round().astype(int)))


def chain_curves(path, s, title=""):
    """Fig 4.1 style: (a) net force, (b) velocity, (c) deformation of selected particles vs time."""
    t = s["t"] * 1e6
    n = s["net_force"].shape[1]
    sel = _particle_selection(n)
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    cmap = plt.get_cmap("viridis")
    for j, i in enumerate(sel):
        c = cmap(j / max(1, len(sel) - 1))
        axes[0].plot(t, s["net_force"][:, i] * 1e3, color=c, lw=0.8, label=f"particle {i + 1}")
        axes[1].plot(t, s["velocity"][:, i], color=c, lw=0.8)
        axes[2].plot(t, s["deformation"][:, i] * 1e6, color=c, lw=0.8)
    axes[1].plot(t, s["tool_v"], "k--", lw=1, label="loading element")
    axes[0].set_ylabel("(a) net force [mN]")
    axes[1].set_ylabel("(b) velocity [m/s]")
    axes[2].set_ylabel("(c) deformation [µm]")
    axes[2].set_xlabel("time [µs]")
    axes[0].legend(fontsize=6, ncol=2)
    axes[1].legend(fontsize=7)
    axes[0].set_title(title)
    save(fig, path)


def spacetime_maps(path, t, force, velocity, deformation, front, labels, titles, ylabel, title="", t_max=None,
                   downward=False, markers=()):
    """Three space-time maps (time x particle or row): net force (diverging colours, symmetric),
    velocity, deformation; the tracked shock front (index per sample, -1 = none) is overlaid on the
    force map, ``markers`` (times [s]) as dashed lines. Units: t [s], force [N] (shown in mN),
    deformation [m] (shown in µm). ``downward``: index 1 at the top (rows below a hammer)."""
    tu = np.asarray(t) * 1e6
    n = force.shape[1]
    ext = [tu[0], tu[-1], n + 0.5, 0.5] if downward else [tu[0], tu[-1], 0.5, n + 0.5]
    F = np.asarray(force) * 1e3
    lim = np.abs(F).max() or 1.0
    fig, axes = plt.subplots(1, 3, figsize=(16, 5), sharey=True)
    maps = [(F, "RdBu_r", -lim, lim), (velocity, "viridis", None, None), (np.asarray(deformation) * 1e6, "magma", None, None)]
    for ax, (a, cmap, lo, hi), label, name in zip(axes, maps, labels, titles):
        im = ax.imshow(np.asarray(a).T, aspect="auto", origin="upper" if downward else "lower", extent=ext, cmap=cmap, vmin=lo,
                       vmax=hi, interpolation="nearest")
        fig.colorbar(im, ax=ax, label=label)
        for m in markers:
            ax.axvline(m * 1e6, color="k" if cmap == "RdBu_r" else "w", ls="--", lw=0.8)
        ax.set_xlabel("time [µs]")
        ax.set_title(name)
        if t_max:
            ax.set_xlim(tu[0], t_max * 1e6)
    ok = np.asarray(front) >= 0
    axes[0].plot(tu[ok], np.asarray(front)[ok] + 1, "k.", ms=0.8)
    axes[0].set_ylabel(ylabel)
    fig.suptitle(title)
    save(fig, path)


def chain_spacetime(path, s, title="", t_max=None):
    """Space-time maps (time x particle index) of net force, velocity and deformation of a chain;
    the tracked shock front (largest ``|net force|``) is overlaid on the force map."""
    spacetime_maps(path, s["t"], s["net_force"], s["velocity"], s["deformation"], s["front"],
                   ("net force [mN]", "velocity [m/s]", "deformation [µm]"),
                   ("(a) shock propagation", "(b) particle velocity", "(c) particle deformation"), "particle", title, t_max)


def energies(path, e, title=""):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    t = e["t"] * 1e6
    total = np.zeros_like(t)
    for k in ("kinetic", "elasticStored", "plasticDissipation", "adhesionWork", "frictionDissipation"):
        if k in e and np.any(e[k] != 0):
            ax.plot(t, e[k] * 1e6, label=k)
            total = total + e[k]
    ax.plot(t, total * 1e6, "k--", label="sum")
    ax.set_xlabel("time [µs]")
    ax.set_ylabel("energy [µJ]")
    ax.set_title(title or "energy bookkeeping")
    ax.legend(fontsize=8)
    save(fig, path)


def comparison(path, rows, quantities):
    """Bar charts of summary quantities across rows: rows = [(description, summary dict)],
    quantities = [(key, label, scale)]."""
    fig, axes = plt.subplots(1, len(quantities), figsize=(4.5 * len(quantities), 4.5))
    axes = np.atleast_1d(axes)
    names = [r[0] for r in rows]
    for a, (key, label, scale) in zip(axes, quantities):
        vals = [(r[1].get(key) if r[1].get(key) is not None else np.nan) * scale for r in rows]
        a.bar(range(len(rows)), vals, color="tab:blue")
        a.set_xticks(range(len(rows)))
        a.set_xticklabels(names, rotation=45, ha="right", fontsize=8)
        a.set_ylabel(label)
    save(fig, path)


def deformation_profiles(path, rows):
    fig, ax = plt.subplots(figsize=(9, 4.5))
    per_particle_lines(ax, rows, "final_particle_deformation_m", "final deformation [µm]")
    save(fig, path)


def piston_die_history(path, s, summary, title=""):
    """Figs 4.4/4.5 style: (a) loading-element velocities, (b) SED, SPD and room for separation vs
    time, with the detected points P0, P1... marked."""
    t = s["t"] * 1e6
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    for j, name in enumerate(summary["elements"]):
        a.plot(t, s["element_v"][:, j], lw=1.2, label=name)
    b.plot(t, s["SED"] * 1e6, label="SED")
    b.plot(t, s["SPD"] * 1e6, label="SPD")
    b.plot(t, s["room_for_separation"] * 1e6, label="room for separation = SPD - SED")
    for label, name, tt in summary["events"]:
        for ax in (a, b):
            ax.axvline(tt * 1e6, color="0.7", lw=0.8, ls=":")
        a.annotate(label, (tt * 1e6, a.get_ylim()[1]), fontsize=8, ha="center", va="bottom")
    a.set_ylabel("velocity [m/s]")
    b.set_ylabel("[µm]")
    b.set_xlabel("time [µs]")
    a.legend(fontsize=8)
    b.legend(fontsize=8)
    a.set_title(title, pad=14)
    save(fig, path)


def particle_separation_bars(path, rows):
    """Fig 4.7 style: (a) particle separation per particle for each row, (b) total per row."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.5))
    per_particle_lines(a, rows, "particle_separation_m", "separation from its predecessor [µm]")
    b.bar(range(len(rows)), [r[1]["total_particle_separation_m"] * 1e6 for r in rows])
    b.set_xticks(range(len(rows)))
    b.set_xticklabels([r[0] for r in rows], rotation=45, ha="right", fontsize=8)
    b.set_ylabel("total particle separation [µm]")
    save(fig, path)


def timestep_study(path, results, deviations, best):
    """Relative deviation of every quantity from the smallest factor's run, and the energy balance,
    against the factor f_t of eq. (3.3)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5))
    for case, d in deviations.items():
        fs = sorted(d)
        for q in d[fs[0]]:
            ys = [d[f][q] if d[f][q] is not None else np.nan for f in fs]
            ax1.loglog(fs, np.maximum(ys, 1e-12), ".-", label=f"{case}: {q}", lw=1)
    ax1.axhline(5e-3, color="k", ls="--", lw=0.8)
    for case, r in results.items():
        fs = sorted(f for f in r if "quantities" in r[f])
        ax2.loglog(fs, [max(r[f]["energy_balance_rel_error"], 1e-16) for f in fs], "o-", label=case)
        refused = sorted(f for f in r if "refused" in r[f])
        if refused:
            ax2.plot(refused, [1e-1] * len(refused), "rx", ms=9)
    ax2.axhline(1e-4, color="k", ls="--", lw=0.8)
    for ax in (ax1, ax2):
        if best is not None:
            ax.axvline(best, color="g", lw=1)
        ax.set_xlabel("timestepFactor f_t (eq. 3.3)")
    ax1.set(ylabel="relative deviation from the smallest f_t", title="quantities (dashed: 0.5 %)")
    ax2.set(ylabel="energy balance error", title="energy balance (dashed: 1e-4; x: refused, above the stability limit)")
    ax1.legend(fontsize=6)
    ax2.legend(fontsize=8)
    save(fig, path)


def bulk_cell_curves(path, rows):
    """The periodic-cell check of the high-density model (scripts/bulk_cell.py): (a) the stress against
    the relative density, with and without the bulk response; (b) the solid volume each run keeps:
    the apparent volume of the bulk model, and for the pairwise law the particles' volume less what
    its overlaps count twice."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    for name, s in rows:
        c = s.get("curve")
        if not c:
            continue
        d = np.asarray(c["relative_density"])
        key = "axial_stress_Pa" if s.get("loading") == "die" else "mean_stress_Pa"
        style = "-" if s.get("highDensity") == "bulk" else "--"
        a.plot(d, np.asarray(c[key]) / 1e6, style, label=f"{name} ({'axial' if key.startswith('axial') else 'mean'})")
        kept = np.asarray(c["apparent_volume"]) if "apparent_volume" in c else 1 - np.asarray(c["counted_twice"])
        b.plot(d, kept, style, label=name)
    a.set_xlabel("relative density D")
    a.set_ylabel("stress [MPa]")
    a.set_yscale("log")
    a.legend(fontsize=7)
    b.set_xlabel("relative density D")
    b.set_ylabel("solid volume kept / particles' volume")
    b.axhline(1, color="k", lw=0.5)
    b.legend(fontsize=7)
    save(fig, path)
