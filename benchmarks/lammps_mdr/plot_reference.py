"""Figures of the stored LAMMPS mdr curves (reference_data/lammps_mdr/) for docs/peers/lammps_mdr.md.

    /usr/bin/python3 benchmarks/lammps_mdr/plot_reference.py      # writes docs/figures/lammps_mdr/*.png
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from yade_ext.peers import lammps_mdr as lm  # noqa: E402

OUT = ROOT / "docs" / "figures" / "lammps_mdr"


def triaxial():
    r = lm.load_reference(ROOT / "reference_data" / "lammps_mdr" / "triaxial12")
    s = r["force_displacement"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for k in ("F_xlo", "F_xhi", "F_ylo", "F_yhi", "F_zlo", "F_zhi"):
        ax[0].plot(s["disp"], s[k] / 1e6, lw=0.8, label=k[2:])
    mean = np.mean([s[k] for k in ("F_xlo", "F_xhi", "F_ylo", "F_yhi", "F_zlo", "F_zhi")], axis=0)
    ax[0].plot(s["disp"], mean / 1e6, "k", lw=2, label="mean")
    ax[0].set(xlabel="wall displacement (m), each wall inward", ylabel="wall force (MN)",
              title="12 spheres, six walls at 10 m/s")
    ax[0].legend(fontsize=8)
    ax[1].plot(s["rel_density"], mean / 1e6, "k")
    ax[1].axvline(s["rel_density"][np.argmax(s["n_bulk"] > 0)], ls=":", c="gray", label="first particle with psi < psi_b")
    ax[1].set(xlabel="relative density (solid volume / box volume)", ylabel="mean wall force (MN)")
    ax[1].legend(fontsize=8)
    ax[2].plot(s["rel_density"], s["RRo_ave"], label="mean R/Ro")
    ax[2].plot(s["rel_density"], s["RRo_max"], label="max R/Ro")
    ax[2].plot(s["rel_density"], s["psi_min"], label="min psi")
    ax[2].plot(s["rel_density"], s["psi_ave"], label="mean psi")
    ax[2].axhline(lm.TRIAXIAL12["psi_b"], ls=":", c="gray")
    ax[2].set(xlabel="relative density", title="mdr particle state")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "triaxial12.png", dpi=90)


def tableting():
    r = lm.load_reference(ROOT / "reference_data" / "lammps_mdr" / "tableting200")
    s = r["force_displacement"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for k, lab in (("F_upper", "upper punch"), ("F_lower", "lower punch"), ("F_die_cap", "die lower cap (= lower punch)"),
                   ("F_die_radial", "die side, radial"), ("F_die_axial", "die side, axial")):
        ax[0].plot(s["time"] * 1e3, s[k], lw=0.9, label=lab)
    for t in np.cumsum([5000, 14000, 14000]) * lm.TABLETING200["dt"] * 1e3:
        ax[0].axvline(t, c="gray", ls=":", lw=0.8)
    ax[0].set(xlabel="time (ms): settle | press, release | eject | float", ylabel="force on the particles (N)",
              title="200 spheres in a 8 mm die")
    ax[0].legend(fontsize=8)
    c = s["phase"] == 1
    ax[1].plot(s["rel_density"][c], s["F_upper"][c], "k", label="upper punch")
    ax[1].plot(s["rel_density"][c], s["F_lower"][c], "C1", label="lower punch (= die lower cap)")
    ax[1].set(xlabel="relative density (solid volume / die volume between the punches)",
              ylabel="force (N)", title="press (7 mm) and release")
    ax[1].legend(fontsize=8)
    ax[2].plot(s["time"] * 1e3, s["RRo_ave"], label="mean R/Ro")
    ax[2].plot(s["time"] * 1e3, s["RRo_max"], label="max R/Ro")
    ax[2].plot(s["time"] * 1e3, s["psi_min"], label="min psi")
    ax[2].plot(s["time"] * 1e3, s["n_bulk"] / 200, label="fraction with psi < psi_b")
    ax[2].set(xlabel="time (ms)", title="mdr particle state")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "tableting200.png", dpi=90)


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    triaxial()
    tableting()
    print(OUT)
