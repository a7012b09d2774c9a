"""Parameter sweeps on a Dask cluster: the rows of a yade-batch table, each as its own YADE process.

    bin/yade-sweep TABLE SCRIPT [--scheduler ADDRESS] [--workers N] [--threads-per-job T]
                   [--retries R] [--force] [--nice N] [--scenario NAME]

Each row runs as yade-batch runs it: ``YADE_BATCH=<table>:<line> DISPLAY= bin/yade --threads=T
--nice=10 -n -x SCRIPT`` (T = ``--threads-per-job`` or the row's ``!THREADS`` column), in a subprocess
of a Dask worker, its output in ``out/<scenario>/sweep-logs/<description>.log``. The script writes
``out/<scenario>/<description>/`` through :class:`yade_ext.output.RunDirectory` (atomically, with
``params.json``); ``<scenario>`` is the script's file name without ``.py`` (all scripts of this
project name their results so; ``--scenario`` otherwise).

- Default cluster: a local one (``--workers`` processes, default cores // T, one row at a time each),
  every socket on 127.0.0.1. ``--scheduler ADDRESS``: any running Dask scheduler (README).
- Skipping: a row is done when ``out/<scenario>/<description>/summary.json`` exists and its
  ``params.json`` holds the same row values (as written in the table) and no command-line overrides;
  ``--force`` reruns every row.
- Retries: a row whose process fails (exit status, no new result) or whose worker dies is run again,
  ``--retries`` times (default 1), then reported with its log. A worker's YADE process is killed when
  the worker process dies (``setpriv --pdeathsig``), so a dead worker leaves no orphan writing later.
- Shared or not: a worker that sees this sweep's marker file in the output root writes there directly;
  one that does not (its own file system) runs with a temporary output root and sends the result
  directory (and its log) back, installed here atomically (temporary name, then rename).
- At the end the comparison is refreshed over all rows present (:func:`yade_ext.compare.refresh`).

The worker side (:func:`~yade_ext.sweep.worker.run_row`) uses only the standard library and is sent to workers by value,
so a worker needs Python with Dask and, at the same path as here, a built checkout (bin/yade).

The package, one role a module (each ``yade_ext.sweep.<name>``): ``files`` (the checkout and the names
of a result's files), ``table`` (the rows of a table and whether a row's result is current),
``worker`` (a row run on a worker), ``results`` (a result sent back installed, a killed row's
leftovers removed), ``progress`` (the rows' states, the report, the progress line), ``cluster`` (the
Dask cluster), ``run`` (a whole sweep: :func:`~yade_ext.sweep.run.run_sweep`) and ``cli`` (the
command line; ``python3 -m yade_ext.sweep`` runs it too). The names below are the public API.
"""
from .cli import main  # noqa: F401
from .cluster import start_cluster  # noqa: F401
from .files import COMPARISON_SPEC, LOG_DIR, PARAMS_FILE, ROOT, SUMMARY_FILE  # noqa: F401
from .progress import RowState, SweepReport  # noqa: F401
from .results import install_bundle  # noqa: F401
from .run import DEFAULT_NICE, run_sweep  # noqa: F401
from .table import Row, read_rows, result_is_current, result_name  # noqa: F401
from .worker import LOG_TAIL_LINES, run_row  # noqa: F401
