"""Regenerate reference_data/<scenario>/ (run with bin/yade; use tools/make_reference.sh):

    bash tools/make_reference.sh chain_1d                    # every reference of the scenario
    bash tools/make_reference.sh die_3d qs_cylinder          # only these descriptions
    bash tools/make_reference.sh die_3d --from-out qs_gear   # store the finished run out/die_3d/qs_gear/

``--bands K`` (chaotic references that define ``perturbed_run``, e.g. the 3D die's small cases) also
runs the reference K times from starting positions perturbed by the scenario's PERTURBATION and
stores the measured bands (bands.json, yade_ext.regression.measure_bands) against which a run on
another machine is compared. A reference that keeps the packing it started from (fill.npz) is run
again from it.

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

argv = sys.argv[1:]
n_bands = 0
if "--bands" in argv:
    i = argv.index("--bands")
    try:
        n_bands = int(argv[i + 1])
    except (IndexError, ValueError):
        raise SystemExit("make_reference: --bands needs a number of perturbed runs, e.g. --bands 5") from None
    if n_bands < 2:
        raise SystemExit(f"make_reference: --bands {n_bands}: at least 2 perturbed runs")
    del argv[i:i + 2]
args = [a for a in argv if not a.startswith("-")]
from_out = "--from-out" in argv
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
    module = cfg["module"]
    if n_bands and not hasattr(module, "perturbed_run"):
        raise SystemExit(f"make_reference: {name} has no perturbed_run: its references are not chaotic")
    if from_out:
        summary, series = stored_run(desc)
    else:
        if hasattr(module, "seed_reference"):  # the packing the stored reference started from
            module.seed_reference(p, regression.REFERENCE_DIR / name / desc)
        h, series, energies, summary = module.run(p)
        perturbed = []
        for k in range(n_bands):
            _, s_series, _, s_summary = module.perturbed_run(p, seed=k)
            perturbed.append((s_summary, s_series))
            print(f"make_reference: {name}/{desc} perturbed run {k + 1} of {n_bands} done", flush=True)
    d = regression.save(name, desc, summary, series, cfg["summary_keys"], cfg["series_keys"])
    if hasattr(module, "reference_files"):  # the packing it started from, stored beside it
        import shutil
        for stored_name, source in cfg["module"].reference_files(summary).items():
            if not source.is_file():
                raise SystemExit(f"make_reference: {source} (the {stored_name} of {desc}) is gone: the row cannot be stored")
            shutil.copyfile(source, d / stored_name)
    if not from_out and n_bands:
        floors = module.band_floors(p, summary, series) if hasattr(module, "band_floors") else None
        bands = regression.measure_bands(summary, series, perturbed, cfg["summary_keys"], cfg["series_keys"], floors)
        bands["perturbation_R"] = module.PERTURBATION
        (d / "bands.json").write_text(json.dumps(bands, indent=1, sort_keys=True) + "\n")
    elif not from_out and (d / "bands.json").exists():
        (d / "bands.json").unlink()  # bands measured around another reference run
        print(f"make_reference: {name}/{desc}: its bands.json was removed (regenerate it with --bands K)")
    print(f"make_reference: {name}/{desc} -> {d} ({summary['steps']} steps{', from out/' if from_out else ''}"
          f"{f', bands from {n_bands} perturbed runs' if n_bands else ''})")
