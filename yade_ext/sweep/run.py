"""A sweep from start to end (:func:`run_sweep`): the table's rows read, those already done skipped,
the others submitted to the cluster and retried, the results sent back installed, the comparison
refreshed."""
import os
import queue
import sys
import time
import uuid
from pathlib import Path

from .cluster import start_cluster
from .files import LOG_DIR, ROOT
from .progress import RowState, SweepReport, _Progress
from .results import _remove_leftovers, install_bundle
from .table import read_rows, result_is_current
from .worker import _tail, run_row

DEFAULT_NICE = 10  # yade-batch's default


def run_sweep(table, script, scheduler=None, workers=None, threads_per_job=1, retries=1, force=False,
              nice=DEFAULT_NICE, scenario=None, out_root=None, force_fetch=False, echo=print):
    """Run every row of ``table`` with ``script`` on a Dask cluster; return a :class:`~yade_ext.sweep.progress.SweepReport`."""
    if threads_per_job < 1:
        raise ValueError(f"--threads-per-job={threads_per_job} must be >= 1")
    if retries < 0:
        raise ValueError(f"--retries={retries} must be >= 0")
    if workers is not None and workers < 1:
        raise ValueError(f"--workers={workers} must be >= 1")
    table, script = Path(table).resolve(), Path(script).resolve()
    if not script.is_file():
        raise ValueError(f"script {str(script)!r} does not exist")
    rows = read_rows(table)
    scenario = scenario or script.stem
    out_root = Path(out_root or os.environ.get("YADE_EXT_OUT", "out")).resolve()
    report = SweepReport(scenario, out_root)
    todo = []
    for row in rows:
        if not force and result_is_current(out_root / scenario / row.description, row):
            report.skipped.append(row.description)
        else:
            todo.append(row)
    echo(f"yade-sweep: {len(rows)} rows of {table} with {script}; results in {out_root / scenario}")
    if report.skipped:
        echo(f"yade-sweep: skipping {len(report.skipped)} rows already done with the same parameters "
             f"({', '.join(report.skipped)}; --force reruns them)")
    from .. import checkpoint
    for row in todo:
        for cp in checkpoint.existing(out_root / scenario, row.description):
            echo(f"yade-sweep: {row.description} has a checkpoint (t = {cp.get('time_s', 0) * 1e6:.2f} µs, step "
                 f"{cp.get('iter')}, written {cp.get('written')}): the script resumes from it if its parameters are the row's")
    if todo:
        _run_rows(todo, table, script, scenario, out_root, report, scheduler, workers, threads_per_job,
                  retries, nice, force_fetch, echo)
    if not report.interrupted:
        from .. import compare
        report.comparison = compare.refresh(scenario, out_root)
        if report.comparison:
            echo(f"yade-sweep: comparison refreshed: {report.comparison}")
    for st in report.failed:
        echo(f"yade-sweep: FAILED line {st.row.line} ({st.row.description}) after {st.attempt} attempt(s): "
             f"{'; '.join(st.reasons)}\n  log: {st.log}\n" + "\n".join("  | " + l for l in st.log_tail.splitlines()))
    echo(f"yade-sweep: {len(report.done)} done, {len(report.skipped)} skipped, {len(report.failed)} failed"
         + (", interrupted (finished rows are kept; run again to resume)" if report.interrupted else ""))
    return report


def _run_rows(todo, table, script, scenario, out_root, report, scheduler, workers, threads_per_job, retries,
              nice, force_fetch, echo):
    import cloudpickle
    from distributed import KilledWorker
    # the whole package by value (run_row and the table's Row it uses): workers need not import yade_ext
    cloudpickle.register_pickle_by_value(sys.modules[__package__])
    token = uuid.uuid4().hex
    topic = f"yade-sweep-{token}"
    log_dir = out_root / scenario / LOG_DIR
    log_dir.mkdir(parents=True, exist_ok=True)
    marker = out_root / f".yade-sweep-{token}"
    marker.write_text(token)
    table_text, script_text = table.read_text(), script.read_text()
    states = {}
    futures = {}
    events = queue.Queue()
    client = cluster = None

    def submit(st):
        st.attempt += 1
        key = f"yade-sweep-{token[:8]}-line{st.row.line}-attempt{st.attempt}"
        job = dict(key=key, topic=topic, token=token, marker=str(marker), force_fetch=force_fetch, root=str(ROOT),
                   table=str(table), table_text=table_text, script=str(script), script_text=script_text,
                   line=st.row.line, description=st.row.description, values=st.row.values, scenario=scenario,
                   threads=st.row.threads or threads_per_job, nice=nice, out_root=str(out_root),
                   log=str(st.log), cwd=os.getcwd(), attempt=st.attempt, attempts=retries + 1)
        states[key] = st
        futures[key] = client.submit(run_row, job, key=key, pure=False)
        st.state = "left"

    try:
        client, cluster, dashboard_msg = start_cluster(scheduler, workers, threads_per_job, echo)
        slots = lambda: sum(client.nthreads().values())  # noqa: E731
        echo(f"yade-sweep: scheduler {client.scheduler.address}, {len(client.nthreads())} workers, {slots()} row slots; "
             f"{dashboard_msg}")
        client.subscribe_topic(topic, lambda event: events.put(event[1]))
        row_states = {row.description: RowState(row, log=log_dir / f"{row.description}.log") for row in todo}
        progress = _Progress(row_states, echo, slots)
        for st in row_states.values():
            submit(st)
        progress.line(f"{len(todo)} rows submitted")
        while futures:
            finished = [k for k, f in futures.items() if f.done()]
            if not finished and events.empty():
                time.sleep(0.2)
                continue
            for key in finished:
                future, st = futures.pop(key), states[key]
                try:
                    res = future.result()
                except KilledWorker:
                    res = dict(status="failed", reason="its worker died", log_tail="", log_text=None, shared=True,
                               duration=None)
                    _remove_leftovers(st, out_root, scenario)
                except Exception as exc:  # lost connection, cancelled...: the attempt is lost, retry
                    res = dict(status="failed", reason=f"{type(exc).__name__}: {exc}", log_tail="", log_text=None,
                               shared=True, duration=None)
                if res.get("log_text") is not None:  # the worker's own log, sent back
                    with open(st.log, "a" if st.attempt > 1 else "w") as fh:
                        fh.write(res["log_text"])
                elif res["reason"] and not res.get("log_tail"):
                    with open(st.log, "a") as fh:
                        fh.write(f"==== yade-sweep: attempt {st.attempt} of line {st.row.line} lost: {res['reason']}\n")
                if res["status"] == "ok" and res.get("bundle"):
                    install_bundle(res["bundle"], out_root, scenario, st.row.description)
                if res["status"] == "ok":
                    st.state, st.duration = "done", res["duration"]
                    report.done.append(st.row.description)
                    progress.line(f"{st.row.description} done in {res['duration']:.1f} s on {res['host']}")
                    continue
                st.reasons.append(f"attempt {st.attempt}: {res['reason']}")
                if not res.get("log_tail") and st.log.is_file():  # the worker died: its log is here if shared
                    res["log_tail"] = _tail(st.log.read_text(errors="replace"))
                st.log_tail = res.get("log_tail") or st.log_tail
                if st.attempt <= retries:
                    submit(st)
                    progress.line(f"{st.row.description} failed ({res['reason']}), retrying "
                                  f"(attempt {st.attempt}/{retries + 1})")
                else:
                    st.state = "failed"
                    report.failed.append(st)
                    progress.line(f"{st.row.description} FAILED ({res['reason']}), log {st.log}")
            # after the finished rows, so that a row started in a slot just freed is not counted
            # as running beside the row that freed it
            while not events.empty():
                ev = events.get()
                st = states.get(ev.get("key"))
                if st is not None and ev.get("event") == "running" and st.state == "left" and ev["key"] in futures:
                    st.state, st.host, st.pid, st.started = "running", ev.get("host"), ev.get("pid"), time.time()
                    st.shared = bool(ev.get("shared"))
                    progress.line(f"{st.row.description} running on {st.host} (attempt {st.attempt})")
    except KeyboardInterrupt:
        report.interrupted = True
        echo("yade-sweep: interrupted; stopping the rows still running (their results are not written)")
    finally:
        if client is not None:
            for f in futures.values():
                f.cancel()
            client.close()
        if cluster is not None:
            cluster.close()  # stops the workers: their YADE processes die with them (parent-death signal)
            for st in {id(st): st for st in states.values()}.values():
                if st.state == "running":
                    _remove_leftovers(st, out_root, scenario)
        marker.unlink(missing_ok=True)
