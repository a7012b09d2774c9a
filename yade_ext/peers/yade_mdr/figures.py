"""Side-by-side figures of YADE runs (ours) against LAMMPS's stored mdr curves.

``figure(path, case, runs)``: ``runs`` is a list of (label, series) of our runs (series: the columns of
:mod:`yade_ext.peers.yade_mdr.run`); LAMMPS's curve is drawn in black under them. Triaxial: mean wall force against the wall
displacement and against the relative density, and the particle state (R/Ro, psi min); tableting:
upper punch force against time and against the relative density, the bottom and die forces while
pressing, and the particle state."""
import numpy as np

from .. import lammps_mdr as lm
from . import scenes
from .summary import WALLS

COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:orange")


def _mean(s):
    return np.mean([s[k] for k in WALLS], axis=0)


def _pressing(s):
    """Rows of the compression stage up to the deepest punch position."""
    c = np.flatnonzero(s["phase"] == 1)
    if len(c) == 0:
        return np.zeros(len(s["phase"]), bool)
    deepest = c[np.argmin(s["z_upper"][c] - s["z_lower"][c])]
    keep = np.zeros(len(s["phase"]), bool)
    keep[c[0]:deepest + 1] = True
    return keep


def figure(path, case, runs, title=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ref = lm.load_reference(scenes.ROOT / "reference_data" / "lammps_mdr" / case)["force_displacement"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    if case == "triaxial12":
        ax[0].plot(ref["disp"], _mean(ref) / 1e6, "k", lw=2, label="LAMMPS mdr, mean of 6 walls")
        ax[1].plot(ref["rel_density"], _mean(ref) / 1e6, "k", lw=2, label="LAMMPS mdr")
        ax[2].plot(ref["rel_density"], ref["RRo_max"], "k", lw=2, label="LAMMPS max R/Ro")
        ax[2].plot(ref["rel_density"], ref["psi_min"], "k--", lw=2, label="LAMMPS min psi")
        for (label, s), c in zip(runs, COLOURS):
            m = _mean(s)
            ax[0].plot(s["disp"], m / 1e6, c=c, lw=1.2, label=f"YADE {label}, mean")
            lo, hi = np.min([s[k] for k in WALLS], axis=0), np.max([s[k] for k in WALLS], axis=0)
            ax[0].fill_between(s["disp"], lo / 1e6, hi / 1e6, color=c, alpha=0.12, lw=0)
            ax[1].plot(s["rel_density"], m / 1e6, c=c, lw=1.2, label=f"YADE {label}")
            if "psi_min" in s and np.all(np.isfinite(s["psi_min"])):
                ax[2].plot(s["rel_density"], s["RRo_max"], c=c, lw=1.2, label=f"YADE {label} max R/Ro")
                ax[2].plot(s["rel_density"], s["psi_min"], c=c, ls="--", lw=1.2, label=f"YADE {label} min psi")
        ax[0].set(xlabel="wall displacement (m), each wall inward", ylabel="wall force on the particles (MN)",
                  title="triaxial12: mean (band: min-max of the 6 walls)")
        ax[1].set(xlabel="relative density", ylabel="mean wall force (MN)", yscale="log", ylim=(0.1, None))
        ax[2].axhline(lm.TRIAXIAL12["psi_b"], c="gray", ls=":", lw=0.8)
        ax[2].set(xlabel="relative density", title="particle state")
    else:
        ax[0].plot(ref["time"] * 1e3, ref["F_upper"], "k", lw=2, label="LAMMPS mdr, upper punch")
        ax[0].plot(ref["time"] * 1e3, ref["F_lower"], "k:", lw=1.5, label="LAMMPS lower punch")
        c1 = _pressing(ref)
        ax[1].plot(ref["rel_density"][c1], ref["F_upper"][c1], "k", lw=2, label="LAMMPS upper")
        ax[1].plot(ref["rel_density"][c1], ref["F_lower"][c1] + ref["F_die_cap"][c1], "k:", lw=1.5,
                   label="LAMMPS bottom (punch + cap)")
        ax[1].plot(ref["rel_density"][c1], ref["F_die_radial"][c1], "k--", lw=1.2, label="LAMMPS die radial")
        ax[2].plot(ref["rel_density"][c1], ref["RRo_max"][c1], "k", lw=2, label="LAMMPS max R/Ro")
        ax[2].plot(ref["rel_density"][c1], ref["RRo_ave"][c1], "k-.", lw=1.5, label="LAMMPS mean R/Ro")
        ax[2].plot(ref["rel_density"][c1], ref["n_bulk"][c1] / 200, "k--", lw=2, label="LAMMPS fraction psi < psi_b")
        for (label, s), c in zip(runs, COLOURS):
            ax[0].plot(s["time"] * 1e3, s["F_upper"], c=c, lw=1.0, label=f"YADE {label}")
            ax[0].plot(s["time"] * 1e3, s["F_lower"], c=c, ls=":", lw=1.0)
            cc = _pressing(s)
            ax[1].plot(s["rel_density"][cc], s["F_upper"][cc], c=c, lw=1.2, label=f"YADE {label} (same styles)")
            ax[1].plot(s["rel_density"][cc], s["F_lower"][cc] + s["F_die_cap"][cc], c=c, ls=":", lw=1.2)
            ax[1].plot(s["rel_density"][cc], s["F_die_radial"][cc], c=c, ls="--", lw=1.0)
            if "psi_min" in s and np.all(np.isfinite(s["psi_min"])):
                ax[2].plot(s["rel_density"][cc], s["RRo_max"][cc], c=c, lw=1.2, label=f"YADE {label} max R/Ro")
                ax[2].plot(s["rel_density"][cc], s["RRo_ave"][cc], c=c, ls="-.", lw=1.2, label=f"YADE {label} mean R/Ro")
                ax[2].plot(s["rel_density"][cc], s["n_bulk"][cc] / 200, c=c, ls="--", lw=1.2,
                           label=f"YADE {label} fraction psi < psi_b")
        for t in scenes.tableting_stages()[:3]:
            ax[0].axvline(t * 1e3, c="gray", ls=":", lw=0.8)
        ax[0].set(xlabel="time (ms): settle | press, release | eject | float", ylabel="punch force on the particles (N)",
                  title="tableting200: upper (solid) and lower (dotted) punch", yscale="log", ylim=(1e-3, 100))
        ax[1].set(xlabel="relative density between the punches", ylabel="force on the particles (N)",
                  yscale="log", ylim=(1e-2, None), title="pressing (to the deepest point)")
        ax[2].set(xlabel="relative density", title="particle state while pressing")
    for a in ax:
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
