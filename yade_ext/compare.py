"""Comparison across the runs of one scenario (the rows of a yade-batch table).

Each run calls :func:`update` when its own results are in place, so after the last row of a batch
``out/<scenario>/comparison.csv`` and ``comparison.png`` cover every row. Files are replaced
atomically (write to a temporary name, then rename), so parallel jobs never leave a torn file.

:func:`update` also records what it was asked for in ``out/<scenario>/.comparison.json``, so that
:func:`refresh` can redo the comparison later without the script (``yade-sweep`` does, at the end of
a sweep, when rows finished in parallel or on other machines)."""
import csv
import importlib
import json
import os

from . import output, plots


def summaries(scenario, root=None):
    base = (root or output.out_root()) / scenario
    rows = []
    for d in sorted(base.iterdir()) if base.is_dir() else []:
        f = d / "summary.json"
        if d.is_dir() and not d.name.startswith(".") and f.is_file():
            rows.append((d.name, json.loads(f.read_text())))
    return rows


def update(scenario, quantities, root=None, extra_plot=None):
    """quantities: [(summary key, label, scale)] -> comparison.csv (raw values) and comparison.png."""
    base = (root or output.out_root()) / scenario
    rows = summaries(scenario, root)
    if not rows:
        return None
    tmp_csv = base / f".comparison.csv.tmp-{os.getpid()}"
    with open(tmp_csv, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["description"] + [q[0] for q in quantities])
        for name, s in rows:
            w.writerow([name] + [s.get(q[0]) for q in quantities])
    os.replace(tmp_csv, base / "comparison.csv")
    _write_spec(base, quantities, extra_plot)
    tmp_png = base / f".comparison.tmp-{os.getpid()}.png"
    plots.comparison(tmp_png, rows, quantities)
    os.replace(tmp_png, base / "comparison.png")
    if extra_plot is not None:
        name, func = extra_plot
        tmp = base / f".{name}.tmp-{os.getpid()}.png"
        func(tmp, rows)
        os.replace(tmp, base / name)
    return base / "comparison.csv"


SPEC_FILE = ".comparison.json"


def _write_spec(base, quantities, extra_plot):
    spec = {"quantities": [list(q) for q in quantities], "extra_plot": None}
    if extra_plot is not None:
        name, func = extra_plot
        qualname = getattr(func, "__qualname__", "")
        if "<" not in qualname:  # a lambda or local function cannot be found again by name
            spec["extra_plot"] = [name, f"{func.__module__}:{qualname}"]
    tmp = base / f".{SPEC_FILE}.tmp-{os.getpid()}"
    tmp.write_text(json.dumps(spec, indent=2) + "\n")
    os.replace(tmp, base / SPEC_FILE)


def refresh(scenario, root=None):
    """Redo the comparison of ``scenario`` as its last :func:`update` call did (same quantities and
    extra plot) over the rows present now; None if no run ever made one."""
    base = (root or output.out_root()) / scenario
    spec_file = base / SPEC_FILE
    if not spec_file.is_file():
        return None
    spec = json.loads(spec_file.read_text())
    extra_plot = None
    if spec.get("extra_plot"):
        name, where = spec["extra_plot"]
        module, qualname = where.split(":")
        func = importlib.import_module(module)
        for part in qualname.split("."):
            func = getattr(func, part)
        extra_plot = (name, func)
    return update(scenario, [tuple(q) for q in spec["quantities"]], root=root, extra_plot=extra_plot)
