"""Where a sweep's files are: the checkout whose bin/yade the workers run, and the names of the files
a row's result and log use."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # yade_ext/sweep/files.py -> the checkout
SUMMARY_FILE = "summary.json"
PARAMS_FILE = "params.json"  # as yade_ext.output.PARAMS_FILE (not imported: output needs numpy)
COMPARISON_SPEC = ".comparison.json"  # as yade_ext.compare.SPEC_FILE
LOG_DIR = "sweep-logs"
