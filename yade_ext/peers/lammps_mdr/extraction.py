"""The extraction of the stored curves and their provenance from a finished LAMMPS run directory."""
from __future__ import annotations

import datetime
import hashlib
import json
import math
import platform
from pathlib import Path

import numpy as np

from .parameters import TABLETING200, TRIAXIAL12
from .parsers import parse_dump, parse_log, parse_print, write_csv

# Extraction of the stored curves from a finished run directory

#: Every how many rows of the run's print file (one row per 10 steps) the stored
#: force_displacement.csv keeps: the steps that are multiples of 50 (5e-5 s) in the triaxial run, of 20
#: (8e-5 s) in the tableting run, and each stage's last row. The summaries use every row.
STORE_STRIDE = {"triaxial12": 5, "tableting200": 2}


def _sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


#: particles.csv columns: name -> dump column
PARTICLE_COLUMNS = {"id": "id", "Ro": "c_Ro", "radius": "radius", "psi": "c_psi", "V_elas": "c_Velas",
                    "x": "x", "y": "y", "z": "z", "fx": "fx", "fy": "fy", "fz": "fz",
                    "sigma_xx": "c_sxx", "sigma_yy": "c_syy", "sigma_zz": "c_szz"}


def _particle_rows(frames, keep_steps):
    """Per-particle rows (long format: one row per particle and stored dump step) with R / Ro."""
    by_step = dict(frames)
    cols = {"step": []}
    cols.update({k: [] for k in PARTICLE_COLUMNS})
    cols["R_over_Ro"] = []
    for s in keep_steps:
        f = by_step[s]
        cols["step"].append(np.full(len(f["id"]), s))
        for k, c in PARTICLE_COLUMNS.items():
            cols[k].append(f[c])
        cols["R_over_Ro"].append(f["radius"] / f["c_Ro"])
    return {k: np.concatenate(v) for k, v in cols.items()}


def extract_case(case, run_dir, out_dir, input_path, command, wall_time, date=None):
    """Write the stored curves of ``case`` (``triaxial12`` or ``tableting200``) from a finished run in
    ``run_dir`` (its log.lammps, print and dump files) into ``out_dir``: the CSV files and
    ``provenance.json``. Returns the summary dict stored in the provenance."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for old in out_dir.glob("*.csv"):
        old.unlink()
    blocks = parse_log(run_dir / "log.lammps")
    series = parse_print(run_dir / f"{case}.series")
    # fix print writes a row at the set-up of every run too: the second row of a step (same state,
    # the next stage's label) is dropped
    dup = np.r_[False, np.diff(series["step"]) == 0]
    series = {k: v[~dup] for k, v in series.items()}
    frames = parse_dump(run_dir / f"{case}.dump")
    log_text = (run_dir / "log.lammps").read_text(errors="replace")
    version = log_text.splitlines()[0].strip() if log_text else ""
    stride = STORE_STRIDE[case]
    keep_rows = series["step"] % (10 * stride) == 0
    keep_rows[-1] = True
    if "phase" in series:       # the last row of each stage too
        keep_rows[np.flatnonzero(np.diff(series["phase"]) != 0)] = True
    write_csv(out_dir / "force_displacement.csv", {k: v[keep_rows] for k, v in series.items()})
    thermo = {}
    for k, b in enumerate(blocks):
        for n, v in b.items():
            thermo.setdefault(n, []).append(v)
        thermo.setdefault("run", []).append(np.full(len(next(iter(b.values()))), k))
    write_csv(out_dir / "thermo.csv", {n: np.concatenate(v) for n, v in thermo.items()})

    if case == "triaxial12":
        keep = [s for s, _ in frames]
        summary = _summary_triaxial12(series)
    elif case == "tableting200":
        summary = _summary_tableting200(series)
        steps = np.array([s for s, _ in frames])
        # key instants: start, end of settling, peak compression, end of release, end of ejection, end
        p = TABLETING200
        marks = np.cumsum([0, p["settling_steps"], p["compression_steps"] // 2, p["compression_steps"] // 2,
                           p["ejection_steps"], p["free_float_steps"]])
        keep = sorted({int(steps[np.argmin(abs(steps - m))]) for m in marks})
    else:
        raise ValueError(f"unknown case {case!r}")
    write_csv(out_dir / "particles.csv", _particle_rows(frames, keep))

    prov = {
        "case": case,
        "lammps_version": version,
        "lammps_package": "PyPI lammps==2025.7.22.4.0 (wheel unpacked by tools/lammps.sh)",
        "command": command,
        "date": date or datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "wall_time_s": round(float(wall_time), 2),
        "loop_times_s": [float(t) for t in _loop_times(log_text)],
        "cpu_model": _cpu_model(),
        "input": f"benchmarks/lammps_mdr/{Path(input_path).name}",
        "input_sha256": _sha256(input_path),
        "data_file": f"benchmarks/lammps_mdr/{'spheres12.data' if case == 'triaxial12' else 'spheres200.data'}",
        "data_sha256": _sha256(Path(input_path).parent / ('spheres12.data' if case == 'triaxial12' else 'spheres200.data')),
        "series_rows_per_10_steps_stride": stride,
        "dump_steps_stored_in_particles_csv": keep,
        "summary": summary,
    }
    (out_dir / "provenance.json").write_text(json.dumps(prov, indent=2) + "\n")
    return summary


def _loop_times(log_text):
    out = []
    for line in log_text.splitlines():
        if line.startswith("Loop time of"):
            out.append(float(line.split()[3]))
    return out


def _at(x, y, x0):
    """y at the first x >= x0 (None when x never reaches x0)."""
    idx = np.flatnonzero(x >= x0)
    return None if len(idx) == 0 else float(y[idx[0]])


def _summary_triaxial12(s):
    wall_forces = np.column_stack([s[k] for k in ("F_xlo", "F_xhi", "F_ylo", "F_yhi", "F_zlo", "F_zhi")])
    mean_force = wall_forces.mean(1)
    out = {
        "final_disp_m": float(s["disp"][-1]),
        "final_box_width_m": float(s["box_width"][-1]),
        "final_relative_density": float(s["rel_density"][-1]),
        "peak_mean_wall_force_N": float(mean_force.max()),
        "final_mean_wall_force_N": float(mean_force[-1]),
        "final_mean_R_over_Ro": float(s["RRo_ave"][-1]),
        "final_max_R_over_Ro": float(s["RRo_max"][-1]),
        "final_min_psi": float(s["psi_min"][-1]),
        "final_n_bulk": int(s["n_bulk"][-1]),
        "final_atoms": int(s["atoms"][-1]),
    }
    first_force = np.flatnonzero(mean_force > 0)
    out["first_contact_disp_m"] = float(s["disp"][first_force[0]]) if len(first_force) else None
    for rho in (0.5, 0.6, 0.7):
        out[f"mean_wall_force_at_rel_density_{rho}_N"] = _at(s["rel_density"], mean_force, rho)
    idx = np.flatnonzero(s["psi_min"] < TRIAXIAL12["psi_b"])
    out["first_bulk_rel_density"] = float(s["rel_density"][idx[0]]) if len(idx) else None
    return out


def _summary_tableting200(s):
    comp = s["phase"] == 1
    out = {}
    F = s["F_upper"][comp]
    h = s["z_upper"][comp] - s["z_lower"][comp]
    rho = s["rel_density"][comp]
    k = int(np.argmax(F))
    out["peak_upper_punch_force_N"] = float(F[k])
    out["peak_lower_punch_force_N"] = float(s["F_lower"][comp].max())
    out["peak_die_cap_force_N"] = float(s["F_die_cap"][comp].max())
    out["peak_die_radial_force_N"] = float(s["F_die_radial"][comp].max())
    out["upper_punch_disp_at_peak_m"] = float(s["disp_upper"][comp][k])
    out["rel_density_at_peak"] = float(rho[k])
    out["max_rel_density"] = float(rho.max())
    out["min_compact_height_m"] = float(h.min())
    out["upper_punch_pressure_at_peak_Pa"] = float(F[k] / (math.pi * TABLETING200["die_radius"] ** 2))
    loading = np.arange(len(F)) <= int(np.argmin(h))
    for r0 in (0.6, 0.7, 0.8, 0.9):
        out[f"upper_punch_force_at_rel_density_{r0}_N"] = _at(rho[loading], F[loading], r0)
    area = math.pi * TABLETING200["die_radius"] ** 2
    settled = s["phase"] == 0
    out["rel_density_between_punches_after_settling"] = float(s["rel_density"][settled][-1])
    # the bed's own height (highest z + R above the lower punch): R is the mdr apparent radius
    h_bed = float(s["bed_top"][settled][-1] - s["z_lower"][settled][-1])
    out["bed_height_after_settling_m"] = h_bed
    out["rel_density_of_bed_after_settling"] = float(s["V_solid"][0] / (area * h_bed))
    h_rel = float(s["bed_top"][comp][-1] - s["z_lower"][comp][-1])
    out["compact_height_after_release_m"] = h_rel
    out["rel_density_of_compact_after_release"] = float(s["V_solid"][0] / (area * h_rel))
    out["springback_after_release"] = float(h_rel / h.min() - 1.0)
    out["residual_die_radial_force_after_release_N"] = float(s["F_die_radial"][comp][-1])
    out["residual_upper_punch_force_end_of_release_N"] = float(F[-1])
    out["peak_ejection_lower_punch_force_N"] = float(s["F_lower"][s["phase"] == 2].max())
    out["max_R_over_Ro"] = float(s["RRo_max"].max())
    out["mean_R_over_Ro_at_peak"] = float(s["RRo_ave"][comp][k])
    out["min_psi_at_peak"] = float(s["psi_min"][comp][k])
    out["n_bulk_at_peak"] = int(s["n_bulk"][comp][k])
    first = np.flatnonzero(s["n_bulk"][comp] > 0)
    out["first_bulk_rel_density"] = float(rho[first[0]]) if len(first) else None
    out["upper_punch_disp_at_first_contact_m"] = float(s["disp_upper"][comp][np.flatnonzero(F > 0)[0]])
    out["upper_punch_disp_at_release_m"] = float(s["disp_upper"][comp][np.flatnonzero(F > 0)[-1]])
    out["final_atoms"] = int(s["atoms"][-1])
    return out
