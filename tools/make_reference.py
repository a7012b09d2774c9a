"""Regenerate reference_data/<scenario>/ (run with bin/yade; use tools/make_reference.sh):

    bash tools/make_reference.sh chain_1d                    # every reference of the scenario
    bash tools/make_reference.sh die_3d qs_cylinder          # only these descriptions
    bash tools/make_reference.sh die_3d --from-out qs_gear   # store the finished run out/die_3d/qs_gear/

``--from-out`` stores the results of a run already made by the scenario script for a yade-batch /
yade-sweep row (hours for the 3D table rows: not run twice) instead of running it again. It is
refused unless the run's params.json names the same row values as the repository's table for that
description, with no command-line overrides; the runs are deterministic on one thread, and the
regression test of the row (tests/test_regression_die3d.py) runs it again to check it.
"""
import json
import sys

import numpy as np

from yade_ext import output, regression

args = [a for a in sys.argv[1:] if not a.startswith("-")]
from_out = "--from-out" in sys.argv[1:]
if not args or args[0] not in regression.scenarios():
    raise SystemExit(f"usage: make_reference.sh SCENARIO [DESCRIPTION ...] [--from-out], SCENARIO one of {sorted(regression.scenarios())}")
name, wanted = args[0], args[1:]
cfg = regression.scenarios()[name]
runs = regression.reference_runs(name)
unknown = [d for d in wanted if d not in runs]
if unknown:
    raise SystemExit(f"make_reference: {unknown} are not references of {name}; they are {sorted(runs)}")
if from_out and not wanted:
    raise SystemExit("make_reference: --from-out needs the descriptions to store")


def stored_run(desc):
    """(summary, series) of the finished run out/<name>/<desc>/, checked to be the table's row."""
    from yade.utils import TableParamReader
    d = output.out_root() / name / desc
    if not (d / "summary.json").exists():
        raise SystemExit(f"make_reference: no finished run in {d}")
    record = json.loads((d / output.PARAMS_FILE).read_text())
    rows = {}
    for table in cfg["tables"]:
        for row in TableParamReader(str(regression.ROOT / "scripts" / "tables" / table)).paramDict().values():
            rows[row["description"]] = output.row_values(row)
    if desc not in rows:
        raise SystemExit(f"make_reference: --from-out is for table rows; {desc} is not one")
    if record.get("row") != rows[desc] or record.get("argv"):
        raise SystemExit(f"make_reference: {d} was run with row {record.get('row')} and arguments {record.get('argv')}, "
                         f"the table's row is {rows[desc]}")
    summary = json.loads((d / "summary.json").read_text())
    with np.load(d / "series.npz") as z:
        series = {k: z[k] for k in z.files}
    return summary, series


for desc, p in runs.items():
    if wanted and desc not in wanted:
        continue
    if from_out:
        summary, series = stored_run(desc)
    else:
        h, series, energies, summary = cfg["module"].run(p)
    d = regression.save(name, desc, summary, series, cfg["summary_keys"], cfg["series_keys"])
    if from_out and hasattr(cfg["module"], "reference_files"):
        import shutil
        for stored_name, source in cfg["module"].reference_files(summary).items():
            if not source.is_file():
                raise SystemExit(f"make_reference: {source} (the {stored_name} of {desc}) is gone: the row cannot be stored")
            shutil.copyfile(source, d / stored_name)
    print(f"make_reference: {name}/{desc} -> {d} ({summary['steps']} steps{', from out/' if from_out else ''})")
