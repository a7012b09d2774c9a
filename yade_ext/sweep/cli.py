"""yade-sweep's command line (bin/yade-sweep): the options, SIGTERM taken as an interrupt, the exit
status (0 every row done, 1 a row failed, 2 bad arguments, 130 interrupted)."""
import argparse
import signal
import sys

from .run import DEFAULT_NICE, run_sweep


def main(argv=None):
    ap = argparse.ArgumentParser(prog="yade-sweep", description="Run the rows of a yade-batch TABLE with SCRIPT "
                                 "on a Dask cluster (default: a local one), resumable, with retries.")
    ap.add_argument("table")
    ap.add_argument("script")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://host:8786 "
                    "(default: a local cluster on this machine)")
    ap.add_argument("--workers", type=int, metavar="N", help="local cluster: worker processes, each running one "
                    "row at a time (default: cores // threads-per-job)")
    ap.add_argument("--threads-per-job", type=int, default=1, metavar="T", help="OpenMP threads of each row "
                    "(yade-batch's --job-threads; a !THREADS column overrides it), default 1")
    ap.add_argument("--retries", type=int, default=1, metavar="R", help="attempts after the first for a row that "
                    "fails or whose worker dies (default 1)")
    ap.add_argument("--force", action="store_true", help="rerun rows whose results exist")
    ap.add_argument("--nice", type=int, default=DEFAULT_NICE, help=f"nice value of the rows (default {DEFAULT_NICE})")
    ap.add_argument("--scenario", help="the results' out/<scenario>/ (default: the script's name without .py)")
    ap.add_argument("--fetch", action="store_true", help="always send results back from the workers, even "
                    "when they share this output directory (for tests; detected automatically otherwise)")
    a = ap.parse_args(argv)

    def stop(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, stop)
    try:
        report = run_sweep(a.table, a.script, scheduler=a.scheduler, workers=a.workers,
                           threads_per_job=a.threads_per_job, retries=a.retries, force=a.force, nice=a.nice,
                           scenario=a.scenario, force_fetch=a.fetch, echo=lambda s: print(s, flush=True))
    except ValueError as exc:
        print(f"yade-sweep: error: {exc}", file=sys.stderr)
        return 2
    return 0 if report.ok else (130 if report.interrupted else 1)
