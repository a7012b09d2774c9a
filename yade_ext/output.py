"""Run directories and result files that are either complete or absent.

Results of one run go to ``out/<scenario>/<description>/`` (``out`` = $YADE_EXT_OUT or ./out).
They are written into a hidden temporary directory first and moved into place only when the run
finished without error, so an interrupted or failed run never leaves half-written output where a
result is expected (the previous result, if any, stays until a new one is complete).

Every result directory holds ``params.json`` (unless the script wrote its own): the yade-batch table
row it was run for (table, line, description, the row's values as written in the table) and the
script's command-line arguments. ``yade-sweep`` compares it with the table to decide whether a row
is already done for the same parameters (:mod:`yade_ext.sweep`).
"""
import json
import math
import os
import shutil
import sys
from pathlib import Path

import numpy as np


def out_root():
    return Path(os.environ.get("YADE_EXT_OUT", "out"))


PARAMS_FILE = "params.json"


def row_values(row):
    """A yade-batch table row's parameter values as written (YADE's TableParamReader dict): without
    the description and the ``!`` columns (environment, not parameters). What params.json records
    and what yade-sweep and make_reference compare with it."""
    return {k: v for k, v in row.items() if k != "description" and not k.startswith("!")}


def run_parameters():
    """What this run was started with: the yade-batch row named by $YADE_BATCH (``table:line``, as
    YADE's readParamsFromTable reads it) with its values as written in the table (``!`` columns and
    the description excluded), and the script's arguments (name=value overrides)."""
    batch = os.environ.get("YADE_BATCH", "")
    record = {"table": None, "line": None, "description": None, "row": None, "argv": list(sys.argv[1:])}
    if batch:
        from yade.utils import TableParamReader
        table, line = batch.rsplit(":", 1)
        values = TableParamReader(table).paramDict()[int(line)]
        record.update(table=os.path.abspath(table), line=int(line), description=values["description"],
                      row=row_values(values))
    return record


def _check_finite(obj, path="summary"):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{path} is {obj}: refusing to write a non-finite result")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_finite(v, f"{path}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_finite(v, f"{path}[{i}]")


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


class RunDirectory:
    """Context manager: ``with RunDirectory('law_demo', 'default') as d: d.path / 'x.png' ...``"""

    def __init__(self, scenario, description="default", root=None):
        self.final = Path(root or out_root()) / scenario / description
        self.tmp = self.final.parent / f".{description}.tmp-{os.getpid()}"

    def __enter__(self):
        if self.tmp.exists():
            shutil.rmtree(self.tmp)
        self.tmp.mkdir(parents=True)
        self.path = self.tmp
        self.parameters = run_parameters()  # now, while the table is surely there (YADE just read it)
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            failed = self.final.parent / f".{self.final.name}.failed"
            if failed.exists():
                shutil.rmtree(failed)
            self.tmp.rename(failed)
            return False
        if not (self.tmp / PARAMS_FILE).exists():
            self.write_json(PARAMS_FILE, self.parameters)
        old = self.final.parent / f".{self.final.name}.old-{os.getpid()}"
        if self.final.exists():
            self.final.rename(old)
        self.tmp.rename(self.final)
        if old.exists():
            shutil.rmtree(old)
        self.path = self.final
        return False

    def write_json(self, name, obj):
        obj = _plain(obj)
        _check_finite(obj, name)
        (self.path / name).write_text(json.dumps(obj, indent=2, sort_keys=True, allow_nan=False) + "\n")

    def write_rows(self, name, rows):
        """A CSV table from a list of dicts (the keys of the first row as columns)."""
        import csv
        rows = [_plain(r) for r in rows]
        _check_finite(rows, name)
        with open(self.path / name, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)

    def save_npz(self, name, **arrays):
        for k, v in arrays.items():
            a = np.asarray(v)
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                raise ValueError(f"{name}:{k} contains non-finite values")
        np.savez_compressed(self.path / name, **arrays)

    def save_results(self, summary, series, energies, float32=()):
        """The standard files of a scenario run: summary.json and series.npz (time series plus the
        energies, prefixed ``energy_``); the series named in ``float32`` (large per-particle or
        per-slice arrays) are stored in single precision."""
        self.write_json("summary.json", summary)
        series = {k: (np.asarray(v, dtype=np.float32) if k in float32 else v) for k, v in series.items()}
        self.save_npz("series.npz", **series, **{"energy_" + k: v for k, v in energies.items()})

    def final_paths(self, paths):
        """Paths written inside the temporary directory, as they will be once the run succeeded."""
        return [str(f).replace(str(self.path), str(self.final)) for f in paths]

    def save_csv(self, name, header, columns):
        cols = [np.asarray(c, dtype=float) for c in columns]
        data = np.column_stack(cols)
        if not np.all(np.isfinite(data)):
            raise ValueError(f"{name} contains non-finite values")
        np.savetxt(self.path / name, data, delimiter=",", header=",".join(header), comments="", fmt="%.10e")
