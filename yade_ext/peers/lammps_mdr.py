"""LAMMPS GRANULAR ``mdr`` as a peer of our contact law (issue 21, check 2).

Two scenes of LAMMPS's own MDR examples (``examples/granular/in.triaxial.compaction.12`` and
``in.tableting.200``), set up by our inputs in ``benchmarks/lammps_mdr/`` and run by
``tools/make_lammps_reference.sh``. This module holds, in pure Python + numpy (no YADE, no LAMMPS):

- the two packings those inputs read (:func:`triaxial12_packing`, :func:`tableting200_packing`), made
  by us with the example's particle counts, sizes, densities and containers (the example's own data
  files are not copied), written and read as LAMMPS data files (:func:`write_data`, :func:`read_data`);
  a YADE scene reads the same files to start from the same positions;
- parsers of what LAMMPS writes: the thermo blocks of a log (:func:`parse_log`), ``fix print`` files
  (:func:`parse_print`) and ``dump custom`` files (:func:`parse_dump`), each into numpy arrays;
- the extraction of the stored curves (:func:`extract_case`: CSV files plus ``provenance.json`` in
  ``reference_data/lammps_mdr/<case>/``) and a reader of them (:func:`load_reference`).

Command line (what tools/make_lammps_reference.sh calls)::

    python3 -m yade_ext.peers.lammps_mdr make-data benchmarks/lammps_mdr
    python3 -m yade_ext.peers.lammps_mdr extract CASE RUN_DIR OUT_DIR --input IN --command CMD --wall-time S [--date D]

Sign convention of the stored forces: the force a wall exerts on the particles along the wall's
inward normal, so compression is positive.
"""
from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import platform
from pathlib import Path

import numpy as np

#: Version of LAMMPS the references were made with (the PyPI wheel lammps==2025.7.22.4.0).
LAMMPS_VERSION = "22 Jul 2025 - Update 4"

# ------------------------------------------------------------------------------------------------
# The two scenes: the parameters of LAMMPS's examples as shipped with stable 22 Jul 2025 (the
# versions whose logs are log.4Feb25.*.g++.1). Our inputs set the same numbers; the tests and the
# documentation read them from here.

TRIAXIAL12 = {
    "n": 12,
    # diameters of the example's 12 spheres (m): six 0.8, two 1.0, four 1.2
    "diameters": (0.8,) * 6 + (1.0,) * 2 + (1.2,) * 4,
    "density": 1000.0,          # kg/m3
    "box_half_width": 1.5,      # m: the six walls start at +-1.5
    "wall_rate": 1e-5,          # m per step, each wall inward (10 m/s at dt = 1e-6 s)
    "disp_max": 0.499,          # m, each wall: the box goes from 3 m to 2.002 m
    "dt": 1e-6,
    "steps": 49900,
    "E": 1e9, "nu": 0.3, "Y": 50e6, "gamma": 0.0, "psi_b": 0.5, "eta_n0": 0.2, "damping_type": 1,
    "R_ref": 0.5,               # the radius in k_t = 2/7 E R
    "x_gamma_t": 0.0, "mu_s": 0.5,
}

TABLETING200 = {
    "n": 200,
    "d_min": 0.88e-3, "d_max": 1.32e-3,   # m: uniform diameters, 1.1 mm +-20 %
    "density": 1560.0,
    "die_radius": 4e-3, "die_height": 1e-2,
    "dt": 4e-6,
    "settling_steps": 5000,               # round(0.02 s / dt)
    "stroke": 0.7e-2,                     # 0.7 die heights: upper punch from 10 mm down to 3 mm
    "vel_upper": 0.25,                    # m/s, sets the compression length below
    "compression_steps": 14000,           # 2 round(stroke / vel / dt): down (7000) and back up (7000)
    "ejection_steps": 14000,              # lower punch up by one die height, upper punch 0.9 of it
    "free_float_steps": 5000,
    "E": 5e6, "nu": 0.4, "Y": 1.9e5, "gamma": 2.0, "gamma_wall": 0.0, "psi_b": 0.5, "eta_n0": 0.2,
    "damping_type": 1,
    "R_ref": 0.44e-3 * 1.25,              # 0.55 mm, in k_t and k_roll
    "x_gamma_t": 1.0, "mu_s": 0.7, "mu_s_wall": 0.1,
    "mu_roll": 0.6, "gamma_roll": 0.0,    # k_roll = 2.25 mu_roll^2 E R_ref
    "gravity": 9.81,
}


def kt(params):
    """Tangential stiffness k_t = 2/7 E R_ref of the examples (N/m)."""
    return 2.0 / 7.0 * params["E"] * params["R_ref"]


def k_roll(params):
    """Rolling stiffness k_roll = 2.25 mu_roll^2 E R_ref of in.tableting.200 (N/m)."""
    return 2.25 * params["mu_roll"] ** 2 * params["E"] * params["R_ref"]


def bulk_modulus(params):
    """kappa = E / (3 (1 - 2 nu)): the bulk modulus the mdr model uses for its bulk response."""
    return params["E"] / (3.0 * (1.0 - 2.0 * params["nu"]))


def plane_strain_modulus(params):
    """E / (1 - nu^2): the modulus of one particle against a rigid flat in the mdr model."""
    return params["E"] / (1.0 - params["nu"] ** 2)


# ------------------------------------------------------------------------------------------------
# LAMMPS data files (atom_style sphere: id type diameter density x y z)

def write_data(path, diameters, densities, positions, box, comment="yade_ext packing"):
    """Write a LAMMPS data file for ``atom_style sphere`` (one atom type).

    ``box`` is ((xlo, xhi), (ylo, yhi), (zlo, zhi)). Ids are 1..N in the order given."""
    diameters = np.asarray(diameters, float)
    densities = np.broadcast_to(np.asarray(densities, float), diameters.shape)
    positions = np.asarray(positions, float)
    lines = [f"# {comment}", f"{len(diameters)} atoms", "", "1 atom types", ""]
    for (lo, hi), ax in zip(box, "xyz"):
        lines.append(f"{lo:.10g} {hi:.10g} {ax}lo {ax}hi")
    lines += ["", "Atoms # sphere", ""]
    for i, (d, rho, x) in enumerate(zip(diameters, densities, positions), start=1):
        lines.append(f"{i} 1 {d:.10g} {rho:.10g} {x[0]:.10g} {x[1]:.10g} {x[2]:.10g}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_data(path):
    """Read a LAMMPS data file of ``atom_style sphere`` into numpy arrays.

    Returns a dict with ``id``, ``type`` (int arrays), ``diameter``, ``density`` (N), ``x`` (N, 3),
    ``box`` (3, 2), sorted by id."""
    box = np.zeros((3, 2))
    rows = []
    section = None
    for raw in Path(path).read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if len(words) == 4 and words[2].endswith("lo") and words[3].endswith("hi"):
            box["xyz".index(words[2][0])] = float(words[0]), float(words[1])
            continue
        if words[0] in ("Atoms", "Velocities", "Masses"):
            section = words[0]
            continue
        if section == "Atoms":
            rows.append([float(w) for w in words[:7]])
    a = np.array(rows)
    a = a[np.argsort(a[:, 0])]
    return {"id": a[:, 0].astype(int), "type": a[:, 1].astype(int), "diameter": a[:, 2],
            "density": a[:, 3], "x": a[:, 4:7], "box": box}


# ------------------------------------------------------------------------------------------------
# Our packings

def _pair_overlaps(x, r):
    diff = x[:, None, :] - x[None, :, :]
    dist = np.sqrt((diff ** 2).sum(-1))
    np.fill_diagonal(dist, np.inf)
    return diff, dist, r[:, None] + r[None, :] - dist


def triaxial12_packing(seed=12):
    """A compact cluster of the example's 12 spheres without overlaps, inside the 3 m box.

    The diameters are the example's (six 0.8, two 1.0, four 1.2 m, in a random order); the cluster is
    made by pulling random positions towards the centre while pushing overlapping spheres apart, then
    relaxing the overlaps and widening every distance by 1e-4 so that no two spheres overlap at the
    start (the mdr model warns about initial overlaps: it handles plasticity incrementally), all
    inside a cube of half-width 1.42 m (the example's cluster reaches 1.43 m). The
    pair given ids 1 and 12 is a touching 0.8 / 1.2 pair, as in the example (whose contact area the
    input prints). Returns (diameters, positions)."""
    rng = np.random.default_rng(seed)
    d = rng.permutation(np.array(TRIAXIAL12["diameters"]))
    r = d / 2
    x = rng.uniform(-1.0, 1.0, (len(d), 3))
    half = 1.42          # soft cube the cluster is pressed into (the walls start at 1.5)
    for it in range(8000):
        attract = 0.02 if it < 5000 else 0.0
        diff, dist, ov = _pair_overlaps(x, r)
        push = np.where(ov > 0, ov, 0.0)[:, :, None] * diff / dist[:, :, None]
        out = np.maximum(np.abs(x) + r[:, None] - half, 0.0) * np.sign(x)
        x += 0.5 * push.sum(1) - attract * x - out
    _, dist, ov = _pair_overlaps(x, r)
    assert ov.max() < 1e-9, ov.max()
    x -= x.mean(0)
    x *= 1.0 + 1e-4
    # ids 1 and 12: the closest 0.8 / 1.2 pair
    _, dist, ov = _pair_overlaps(x, r)
    small, large = np.flatnonzero(d == 0.8), np.flatnonzero(d == 1.2)
    sub = ov[np.ix_(small, large)]
    i, j = np.unravel_index(np.argmax(sub), sub.shape)
    i, j = small[i], large[j]
    order = [i] + [k for k in range(len(d)) if k not in (i, j)] + [j]
    d, x = d[order], x[order]
    reach = (np.abs(x) + d[:, None] / 2).max()
    assert reach < TRIAXIAL12["box_half_width"] - 0.02, reach
    return d, x


def tableting200_packing(seed=200):
    """200 spheres of diameters uniform in [0.88, 1.32] mm placed at random without overlaps (gap at
    least 1 um) in the example's die: radius 4 mm, from the lower punch (z = 0) to the upper punch
    (z = 10 mm), largest first. Returns (diameters, positions) in metres."""
    p = TABLETING200
    rng = np.random.default_rng(seed)
    d = np.sort(rng.uniform(p["d_min"], p["d_max"], p["n"]))[::-1]
    gap = 1e-6
    R, H = p["die_radius"], p["die_height"]
    x = np.zeros((len(d), 3))
    for k, dk in enumerate(d):
        rk = dk / 2
        for _ in range(200000):
            rho = math.sqrt(rng.uniform()) * (R - rk - gap)
            th = rng.uniform(0, 2 * math.pi)
            c = np.array([rho * math.cos(th), rho * math.sin(th), rng.uniform(rk + gap, H - rk - gap)])
            if k == 0 or (np.sqrt(((x[:k] - c) ** 2).sum(1)) - d[:k] / 2 - rk).min() >= gap:
                x[k] = c
                break
        else:
            raise RuntimeError(f"no place found for sphere {k}")
    return d, x


def make_data(directory):
    """Write spheres12.data and spheres200.data (our packings) into ``directory``."""
    directory = Path(directory)
    d, x = triaxial12_packing()
    write_data(directory / "spheres12.data", d, TRIAXIAL12["density"], x,
               ((-10, 10), (-10, 10), (-10, 10)),
               "yade_ext: 12 spheres for in.triaxial12 (yade_ext.peers.lammps_mdr.triaxial12_packing)")
    d, x = tableting200_packing()
    write_data(directory / "spheres200.data", d, TABLETING200["density"], x,
               ((-0.005, 0.005), (-0.005, 0.005), (-0.001, 0.020)),
               "yade_ext: 200 spheres for in.tableting200 (yade_ext.peers.lammps_mdr.tableting200_packing)")


# ------------------------------------------------------------------------------------------------
# Parsers of LAMMPS output

def _floats(words):
    try:
        return [float(w) for w in words]
    except ValueError:
        return None


def parse_log(path):
    """The thermo blocks of a LAMMPS log (or screen output): a list, one dict per ``run``, mapping each
    thermo column name (as LAMMPS prints it) to a numpy array. Lines inside a block that are not rows
    of numbers of the header's length (warnings) are skipped."""
    blocks, names, rows = [], None, None
    expect_header = False
    for line in Path(path).read_text(errors="replace").splitlines():
        if line.startswith("Per MPI rank memory allocation"):
            expect_header = True
            continue
        if expect_header:
            names, rows, expect_header = line.split(), [], False
            continue
        if names is None:
            continue
        if line.startswith("Loop time of"):
            blocks.append({n: np.array([r[i] for r in rows]) for i, n in enumerate(names)})
            names = None
            continue
        vals = _floats(line.split())
        if vals is not None and len(vals) == len(names):
            rows.append(vals)
    if names is not None and rows:          # a run cut short: keep what it printed
        blocks.append({n: np.array([r[i] for r in rows]) for i, n in enumerate(names)})
    return blocks


def parse_print(path):
    """A ``fix print`` file whose title line is ``# name1 name2 ...``: a dict name -> numpy array."""
    lines = Path(path).read_text().splitlines()
    names = lines[0].lstrip("#").split()
    rows = [v for v in (_floats(line.split()) for line in lines[1:] if line.strip()) if v is not None]
    a = np.array(rows, float).reshape(-1, len(names))
    return {n: a[:, i] for i, n in enumerate(names)}


def parse_dump(path):
    """A ``dump custom`` file: a list of (timestep, dict column -> numpy array) per snapshot, rows sorted
    by ``id`` where there is one."""
    frames = []
    lines = Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            cols = lines[k + 8].split()[2:]
            a = np.array([[float(w) for w in line.split()] for line in lines[k + 9:k + 9 + n]]).reshape(n, len(cols))
            frame = {c: a[:, i] for i, c in enumerate(cols)}
            if "id" in frame:
                o = np.argsort(frame["id"])
                frame = {c: v[o] for c, v in frame.items()}
            frames.append((step, frame))
            k += 9 + n
        else:
            k += 1
    return frames


# ------------------------------------------------------------------------------------------------
# CSV files

def write_csv(path, columns, fmt="%.9g"):
    """Write a dict of equal-length 1D arrays as a CSV file with a header line."""
    names = list(columns)
    a = np.column_stack([np.asarray(columns[n], float) for n in names])
    np.savetxt(path, a, delimiter=",", header=",".join(names), comments="", fmt=fmt)


def read_csv(path):
    """Read a CSV file written by :func:`write_csv` into a dict name -> numpy array."""
    with open(path) as f:
        names = f.readline().strip().split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: a[:, i] for i, n in enumerate(names)}


def load_reference(case_dir):
    """The stored curves of one case: dict file stem -> (dict column -> array), plus ``provenance``."""
    case_dir = Path(case_dir)
    out = {p.stem: read_csv(p) for p in sorted(case_dir.glob("*.csv"))}
    out["provenance"] = json.loads((case_dir / "provenance.json").read_text())
    return out


# ------------------------------------------------------------------------------------------------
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


# ------------------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m yade_ext.peers.lammps_mdr", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("make-data", help="write spheres12.data and spheres200.data (our packings)")
    a.add_argument("directory")
    b = sub.add_parser("extract", help="store a finished run's curves")
    b.add_argument("case", choices=("triaxial12", "tableting200"))
    b.add_argument("run_dir")
    b.add_argument("out_dir")
    b.add_argument("--input", required=True)
    b.add_argument("--command", required=True)
    b.add_argument("--wall-time", type=float, required=True)
    b.add_argument("--date", help="when the run started (ISO 8601; default: now)")
    args = ap.parse_args(argv)
    if args.cmd == "make-data":
        make_data(args.directory)
    else:
        summary = extract_case(args.case, args.run_dir, args.out_dir, args.input, args.command, args.wall_time,
                               date=args.date)
        print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
