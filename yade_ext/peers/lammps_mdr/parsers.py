"""Parsers of LAMMPS's output (log thermo blocks, fix print, dump custom) and the CSV files of the stored curves."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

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
