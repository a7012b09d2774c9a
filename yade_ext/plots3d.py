"""Figures of the 3D die compaction (yade_ext.scenarios.die3d)."""
import numpy as np

from .plots import plt, save


def pressure_density(path, s, summary, title=""):
    """Upper-punch pressure vs relative density: loading (strokes) and unloading."""
    fig, ax = plt.subplots(figsize=(7.5, 5))
    D, P, ph = s["density"], s["pressure"] * 1e-6, s["phase"]
    load = np.array([x == "loading" or x.startswith("stroke") for x in ph])
    ax.plot(D[load], P[load], ".-", ms=2, lw=0.8, label="loading")
    unl = ph == "unloading"
    if unl.any():
        ax.plot(D[unl], P[unl], ".-", ms=2, lw=0.8, label="unloading")
    # no ejection here: the upper punch is lifted away by then, so neither its pressure nor the gap
    # density means anything (the ejection force is in punch_forces and the summary)
    lower = s["lower_force"] / summary["die_area_m2"] * 1e-6
    ax.plot(D[load], lower[load], ":", lw=0.8, label="lower punch (loading)")
    ax.set_xlabel("relative density")
    ax.set_ylabel("punch pressure [MPa]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    save(fig, path)


def punch_forces(path, s, title=""):
    """Punch and die-wall axial forces vs time (the C++ recorder's samples)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    t = s["rec_t"] * 1e6
    ax.plot(t, s["rec_upper_force"], lw=0.8, label="upper punch")
    ax.plot(t, s["rec_lower_force"], lw=0.8, label="lower punch")
    ax.plot(t, s["rec_die_force"], lw=0.8, label="die wall (axial, on the compact)")
    ax.set_xlabel("time [µs]")
    ax.set_ylabel("force [N]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    save(fig, path)


def density_energy(path, rows):
    """Relative density at the end of each stroke vs cumulative compaction energy, one line per run
    (rows = [(description, summary)]; quasi-static rows are skipped)."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for name, s in rows:
        e, d = s.get("cumulative_energy_J_per_g") or [], s.get("stroke_relative_densities") or []
        if not e:
            continue
        # a stroke that did not finish has no density after it (None): a gap in the line
        d = [np.nan if x is None else x for x in d]
        ax.plot([0] + list(e), [s["fill_relative_density"]] + d, "o-", label=name)
    ax.set_xlabel("cumulative compaction energy [J/g]")
    ax.set_ylabel("relative density after the stroke")
    ax.legend(fontsize=8)
    save(fig, path)


def density_profiles(path, summary, title=""):
    """Final solid fraction in axial slices (bottom to top) and in radial rings."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.5))
    d = np.asarray(summary["final_slice_relative_density"])
    n = len(d)
    a.plot(d, (np.arange(n) + 0.5) / n, "o-")
    a.set_xlabel("relative density of the slice")
    a.set_ylabel("height / compact height (0 = lower punch)")
    a.set_title(f"axial, std/mean {summary['axial_density_std_over_mean']:.3f}")
    edges = np.asarray(summary["ring_edges_m"]) * 1e6
    ring = np.asarray(summary["final_ring_relative_density"])
    b.step(edges, np.append(ring, ring[-1]), where="post")
    b.set_xlabel("distance from the axis [µm]")
    b.set_ylabel("relative density of the ring (by centre)")
    b.set_title("radial")
    fig.suptitle(title, fontsize=9)
    save(fig, path)


def stress_spacetime(path, s, title=""):
    """Mean stress in axial slices (0 = lower punch) vs time: the shock in 3D."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    st = np.asarray(s["slice_stress"], dtype=float) * 1e-6
    t = s["t"] * 1e6
    n = st.shape[1]
    im = ax.imshow(st.T, aspect="auto", origin="lower", extent=[t[0], t[-1], 0, 1], cmap="magma",
                   interpolation="nearest")
    ax.set_xlabel("time [µs]")
    ax.set_ylabel(f"height / compact height ({n} slices)")
    fig.colorbar(im, ax=ax, label="mean stress in the slice [MPa]")
    ax.set_title(title)
    save(fig, path)
