"""Comparison across the runs of one scenario (the rows of a yade-batch table).

Each run calls :func:`update` when its own results are in place, so after the last row of a batch
``out/<scenario>/comparison.csv`` and ``comparison.png`` cover every row. Files are replaced
atomically (write to a temporary name, then rename), so parallel jobs never leave a torn file."""
import csv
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
    tmp_png = base / f".comparison.tmp-{os.getpid()}.png"
    plots.comparison(tmp_png, rows, quantities)
    os.replace(tmp_png, base / "comparison.png")
    if extra_plot is not None:
        name, func = extra_plot
        tmp = base / f".{name}.tmp-{os.getpid()}.png"
        func(tmp, rows)
        os.replace(tmp, base / name)
    return base / "comparison.csv"
