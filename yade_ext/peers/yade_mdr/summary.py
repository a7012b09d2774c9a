"""The key numbers of a YADE run under the names of LAMMPS's stored summaries
(``reference_data/lammps_mdr/<case>/provenance.json``, :mod:`yade_ext.peers.lammps_mdr`), computed the
same way from the same columns, and the two side by side.

A shortened run (endTime, stroke) has no value for what it did not reach (None). Without the bulk
option our law has no free-surface ratio: the psi keys are None, the radius ratios 1."""
import math

import numpy as np

from .. import lammps_mdr as lm

WALLS = ("F_xlo", "F_xhi", "F_ylo", "F_yhi", "F_zlo", "F_zhi")
#: Wall displacements of the LAMMPS triaxial table (docs/peers/lammps_mdr.md) [m].
TRIAXIAL_DISPLACEMENTS = (0.1, 0.2, 0.3, 0.4, 0.45, 0.499)
#: Upper punch displacements of the LAMMPS tableting table [m] (downwards).
TABLETING_DISPLACEMENTS = (4e-3, 5e-3, 6e-3, 6.5e-3, 7e-3)


def _at(x, y, x0):
    """y at the first x >= x0 (None when x never reaches x0)."""
    idx = np.flatnonzero(np.asarray(x) >= x0 - 1e-12)
    return None if len(idx) == 0 else float(np.asarray(y)[idx[0]])


def _first(mask, values):
    idx = np.flatnonzero(mask)
    return None if len(idx) == 0 else float(values[idx[0]])


def triaxial(s, psi_b=0.5):
    """Summary of a triaxial series (ours or LAMMPS's force_displacement columns)."""
    F = np.column_stack([s[k] for k in WALLS])
    mean = F.mean(1)
    has_psi = "psi_min" in s and np.all(np.isfinite(s["psi_min"]))
    out = {
        "final_disp_m": float(s["disp"][-1]),
        "final_relative_density": float(s["rel_density"][-1]),
        "peak_mean_wall_force_N": float(mean.max()),
        "disp_at_peak_mean_wall_force_m": float(s["disp"][np.argmax(mean)]),
        "final_mean_wall_force_N": float(mean[-1]),
        "final_mean_R_over_Ro": float(s["RRo_ave"][-1]),
        "final_max_R_over_Ro": float(s["RRo_max"][-1]),
        "final_min_psi": float(s["psi_min"][-1]) if has_psi else None,
        "final_n_bulk": int(s["n_bulk"][-1]) if has_psi else None,
        "first_contact_disp_m": _first(mean > 0, s["disp"]),
        "first_bulk_rel_density": _first(s["psi_min"] < psi_b, s["rel_density"]) if has_psi else None,
        "max_kinetic_energy_J": float(s["ke"].max()),
        "final_kinetic_energy_J": float(s["ke"][-1]),
    }
    for rho in (0.5, 0.6, 0.7):
        out[f"mean_wall_force_at_rel_density_{rho}_N"] = _at(s["rel_density"], mean, rho)
    for d in TRIAXIAL_DISPLACEMENTS:
        out[f"mean_wall_force_at_disp_{d}_N"] = _at(s["disp"], mean, d)
        out[f"wall_forces_at_disp_{d}_N"] = None if _at(s["disp"], mean, d) is None else \
            [float(v) for v in F[np.flatnonzero(s["disp"] >= d - 1e-12)[0]]]
    # how far the six walls are from balance: spread of the six forces over their mean, at the peak
    k = int(np.argmax(mean))
    out["wall_force_spread_at_peak"] = float((F[k].max() - F[k].min()) / mean[k]) if mean[k] > 0 else None
    return out


def tableting(s, psi_b=0.5):
    """Summary of a tableting series (ours or LAMMPS's columns), the keys of LAMMPS's where reached."""
    has_psi = "psi_min" in s and np.all(np.isfinite(s["psi_min"]))
    out = {}
    comp = s["phase"] == 1
    settled = s["phase"] == 0
    area = math.pi * lm.TABLETING200["die_radius"] ** 2
    if settled.any():
        h_bed = float(s["bed_top"][settled][-1] - s["z_lower"][settled][-1])
        out["bed_height_after_settling_m"] = h_bed
        out["rel_density_of_bed_after_settling"] = float(s["V_solid"][0] / (area * h_bed))
        out["kinetic_energy_end_of_settling_J"] = float(s["ke"][settled][-1])
    if not comp.any():
        return out
    F = s["F_upper"][comp]
    rho = s["rel_density"][comp]
    h = s["z_upper"][comp] - s["z_lower"][comp]
    k = int(np.argmax(F))
    loading = np.arange(len(F)) <= int(np.argmin(h))
    out.update({
        "peak_upper_punch_force_N": float(F[k]),
        "peak_lower_punch_force_N": float(s["F_lower"][comp].max()),
        "peak_die_cap_force_N": float(s["F_die_cap"][comp].max()),
        "peak_die_radial_force_N": float(s["F_die_radial"][comp].max()),
        "upper_punch_disp_at_peak_m": float(s["disp_upper"][comp][k]),
        "rel_density_at_peak": float(rho[k]),
        "max_rel_density": float(rho.max()),
        "min_compact_height_m": float(h.min()),
        "upper_punch_pressure_at_peak_Pa": float(F[k] / area),
        "max_R_over_Ro": float(s["RRo_max"].max()),
        "mean_R_over_Ro_at_peak": float(s["RRo_ave"][comp][k]),
        "min_psi_at_peak": float(s["psi_min"][comp][k]) if has_psi else None,
        "n_bulk_at_peak": int(s["n_bulk"][comp][k]) if has_psi else None,
        "first_bulk_rel_density": _first(s["n_bulk"][comp] > 0, rho) if has_psi else None,
        "upper_punch_disp_at_first_contact_m": _first(F > 0, s["disp_upper"][comp]),
    })
    for r0 in (0.6, 0.7, 0.8, 0.9):
        out[f"upper_punch_force_at_rel_density_{r0}_N"] = _at(rho[loading], F[loading], r0)
    for d in TABLETING_DISPLACEMENTS:
        dd = -s["disp_upper"][comp][loading]
        i = np.flatnonzero(dd >= d - 1e-9)
        out[f"forces_at_upper_disp_{d}_N"] = None if len(i) == 0 else {
            "rel_density": float(rho[loading][i[0]]), "F_upper": float(F[loading][i[0]]),
            "F_lower": float(s["F_lower"][comp][loading][i[0]]), "F_die_cap": float(s["F_die_cap"][comp][loading][i[0]]),
            "F_die_radial": float(s["F_die_radial"][comp][loading][i[0]]),
            "F_die_axial": float(s["F_die_axial"][comp][loading][i[0]]),
            "n_bulk": int(s["n_bulk"][comp][loading][i[0]]) if has_psi else None}
    released = not loading[-1]           # the run went past the deepest point
    if released and s["time"][comp][-1] >= 0.076 * (1 - 1e-9):
        last = np.flatnonzero(F > 0)
        out["upper_punch_disp_at_release_m"] = float(s["disp_upper"][comp][last[-1]]) if len(last) else None
        h_rel = float(s["bed_top"][comp][-1] - s["z_lower"][comp][-1])
        out["compact_height_after_release_m"] = h_rel
        out["rel_density_of_compact_after_release"] = float(s["V_solid"][0] / (area * h_rel))
        out["springback_after_release"] = float(h_rel / h.min() - 1.0)
        out["residual_die_radial_force_after_release_N"] = float(s["F_die_radial"][comp][-1])
    ej = s["phase"] == 2
    if ej.any():
        out["peak_ejection_lower_punch_force_N"] = float(s["F_lower"][ej].max())
        full = ej & (s["time"] > 0.076 + 0.01) & (s["time"] < 0.132 - 0.01)
        if full.any():
            out["mean_ejection_lower_punch_force_N"] = float(s["F_lower"][full].mean())
    fl = s["phase"] == 3
    if fl.any():
        out["free_float_lower_punch_force_N"] = float(s["F_lower"][fl][-1])
        out["free_float_die_radial_force_N"] = float(s["F_die_radial"][fl][-1])
    return out


def lammps_summary(case):
    """LAMMPS's stored series summarised by the same function as ours (so both sides have every key)."""
    from . import scenes
    ref = lm.load_reference(scenes.ROOT / "reference_data" / "lammps_mdr" / case)
    return (triaxial if case == "triaxial12" else tableting)(ref["force_displacement"])


def side_by_side(case, ours):
    """{key: {'yade': ours, 'lammps': theirs, 'ratio': ours / theirs}} over the keys both have (numbers)."""
    theirs = lammps_summary(case)
    out = {}
    for k, v in ours.items():
        t = theirs.get(k)
        if isinstance(v, (int, float)) and isinstance(t, (int, float)) and not isinstance(v, bool):
            out[k] = {"yade": v, "lammps": t, "ratio": (v / t) if t != 0 else None}
        elif v is not None or t is not None:
            out[k] = {"yade": v, "lammps": t}
    return out
