"""Regenerate reference_data/<scenario>/ (run with bin/yade; use tools/make_reference.sh):

    bash tools/make_reference.sh chain_1d
"""
import sys

from yade_ext import regression

args = [a for a in sys.argv[1:] if not a.startswith("-")]
if len(args) != 1 or args[0] not in regression.scenarios():
    raise SystemExit(f"usage: make_reference.sh SCENARIO, SCENARIO one of {sorted(regression.scenarios())}")
name = args[0]
cfg = regression.scenarios()[name]
for desc, p in regression.reference_runs(name).items():
    h, series, energies, summary = cfg["module"].run(p)
    d = regression.save(name, desc, summary, series, cfg["summary_keys"], cfg["series_keys"])
    print(f"make_reference: {name}/{desc} -> {d} ({summary['steps']} steps)")
