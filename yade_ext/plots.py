"""Figures shared by the scenarios (matplotlib, Agg backend: no display needed)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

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
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
