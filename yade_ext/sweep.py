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

The worker side (:func:`run_row`) uses only the standard library and is sent to workers by value,
so a worker needs Python with Dask and, at the same path as here, a built checkout (bin/yade).
"""
import argparse
import io
import json
import os
import queue
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SUMMARY_FILE = "summary.json"
PARAMS_FILE = "params.json"  # as yade_ext.output.PARAMS_FILE (not imported: output needs numpy)
COMPARISON_SPEC = ".comparison.json"  # as yade_ext.compare.SPEC_FILE
LOG_DIR = "sweep-logs"
DEFAULT_NICE = 10  # yade-batch's default
LOG_TAIL_LINES = 15


# ----------------------------------------------------------------------------------------- the table

@dataclass
class Row:
    line: int
    description: str  # as yade-batch / read_params name the result directory
    values: dict  # column -> value as written in the table ('description' and '!' columns excluded)
    threads: int = None  # the row's !THREADS / !OMP_NUM_THREADS, None = --threads-per-job


def result_name(description):
    """The result directory's name for a table description (as yade_ext.params.read_params makes it)."""
    return "".join(c if (c.isalnum() or c in "-_=.") else "_" for c in description)


def read_rows(table):
    """The rows of a yade-batch table, read with YADE's own TableParamReader (same parsing, same
    synthesized descriptions, '=' repeats). ValueError for columns yade-sweep cannot honour and for
    two rows that would write the same result directory."""
    from yade.utils import TableParamReader  # YADE's parser; needs YADE's Python package
    table = Path(table)
    if not table.is_file():
        raise ValueError(f"table {str(table)!r} does not exist")
    rows, seen = [], {}
    for line, cols in sorted(TableParamReader(str(table)).paramDict().items()):
        threads = None
        for col, value in cols.items():
            if col in ("!THREADS", "!OMP_NUM_THREADS"):
                try:
                    threads = int(value)
                except ValueError:
                    raise ValueError(f"{table}: line {line}: column {col}={value!r} must be an integer") from None
                if threads < 1:
                    raise ValueError(f"{table}: line {line}: column {col}={value!r} must be >= 1")
            elif col.startswith("!"):
                raise ValueError(f"{table}: line {line}: column {col!r} is not supported by yade-sweep "
                                 "(only !THREADS / !OMP_NUM_THREADS; the script is the command-line argument)")
        name = result_name(cols["description"])
        if name in seen:
            raise ValueError(f"{table}: lines {seen[name]} and {line} both have description {name!r} "
                             "(they would write the same result directory)")
        seen[name] = line
        values = {k: v for k, v in cols.items() if k != "description" and not k.startswith("!")}
        rows.append(Row(line, name, values, threads))
    if not rows:
        raise ValueError(f"table {str(table)!r} has no rows")
    return rows


def result_is_current(result_dir, row):
    """True when ``result_dir`` holds a finished result (summary.json) made for exactly this row's
    values with no command-line overrides (its params.json)."""
    result_dir = Path(result_dir)
    if not (result_dir / SUMMARY_FILE).is_file():
        return False
    try:
        params = json.loads((result_dir / PARAMS_FILE).read_text())
    except (OSError, ValueError):
        return False  # made before params.json existed, or unreadable: parameters unknown, so rerun
    return params.get("row") == row.values and not params.get("argv")


# ------------------------------------------------------------------------------------- worker side

def _die_with_worker(cmd):
    """``cmd`` run through util-linux's setpriv with a parent-death signal: the kernel kills the row's
    YADE process when the worker (the thread that started it) dies, so no orphan finishes a row that
    is being retried elsewhere. (setpriv rather than a preexec_fn: forking a threaded worker and
    running Python code in the child before exec can deadlock.)"""
    setpriv = shutil.which("setpriv")
    return [setpriv, "--pdeathsig", "KILL", "--"] + cmd if setpriv else cmd


def _local_copy(path, text, directory):
    """``path`` if this host has that file with that content, else a copy of ``text`` in ``directory``
    with the same file name (the scenario's name comes from the script's name)."""
    try:
        if Path(path).read_text() == text:
            return Path(path)
    except OSError:
        pass
    copy = Path(directory) / Path(path).name
    copy.parent.mkdir(parents=True, exist_ok=True)
    copy.write_text(text)
    return copy


def _stamp(path):
    try:
        st = os.stat(path)
        return (st.st_ino, st.st_mtime_ns, st.st_size)
    except OSError:
        return None


def _tail(text, n=LOG_TAIL_LINES):
    return "\n".join(text.splitlines()[-n:])


def _worker_directory():
    """The Dask worker's own directory (Dask removes those of dead workers), else the system's."""
    try:
        from distributed import get_worker
        return get_worker().local_directory
    except Exception:
        return None


def _announce(job, **what):
    """Tell the client that this attempt started (the progress line's 'running')."""
    try:
        from distributed import get_worker
        get_worker().log_event(job["topic"], dict(key=job["key"], **what))
    except Exception:  # not inside a Dask worker (unit tests) or the scheduler is gone: progress only
        pass


def run_row(job):
    """Run one table row as yade-batch would, on this worker; return a plain dict (status 'ok' or
    'failed', reason, duration, log tail; plus the result directory and log as bytes when this
    worker does not share the client's output root)."""
    started = time.time()
    host = socket.gethostname()
    result = dict(key=job["key"], host=host, status="failed", reason="", duration=0.0, log_tail="",
                  log_text=None, bundle=None, shared=False)
    launcher = Path(job["root"]) / "bin" / "yade"
    if not launcher.is_file():
        result["reason"] = f"host {host} has no checkout at {job['root']} (bin/yade missing)"
        return result
    marker = Path(job["marker"])
    shared = not job["force_fetch"] and marker.is_file() and marker.read_text() == job["token"]
    result["shared"] = shared
    with tempfile.TemporaryDirectory(prefix="yade-sweep-", dir=_worker_directory()) as tmp:
        table = _local_copy(job["table"], job["table_text"], Path(tmp) / "table")
        script = _local_copy(job["script"], job["script_text"], Path(tmp) / "script")
        out_root = Path(job["out_root"]) if shared else Path(tmp) / "out"
        result_dir = out_root / job["scenario"] / job["description"]
        log = Path(job["log"]) if shared else Path(tmp) / "row.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        before = _stamp(result_dir / SUMMARY_FILE)
        env = dict(os.environ, YADE_BATCH=f"{table}:{job['line']}", DISPLAY="", YADE_EXT_OUT=str(out_root),
                   OMP_NUM_THREADS=str(job["threads"]))
        cmd = [str(launcher), f"--threads={job['threads']}", f"--nice={job['nice']}", "-n", "-x", str(script)]
        cwd = job["cwd"] if Path(job["cwd"]).is_dir() else tmp
        with open(log, "ab" if job["attempt"] > 1 else "wb") as fh:
            this_attempt = fh.tell()  # the log holds the earlier attempts too: judge this one only
            fh.write(f"==== yade-sweep: {job['table']} line {job['line']} ({job['description']}), attempt "
                     f"{job['attempt']}/{job['attempts']} on {host}, {time.asctime()}\n"
                     f"==== YADE_BATCH={env['YADE_BATCH']} YADE_EXT_OUT={out_root} {' '.join(cmd)}\n".encode())
            fh.flush()
            proc = subprocess.Popen(_die_with_worker(cmd), stdout=fh, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, cwd=cwd, env=env)
            _announce(job, event="running", host=host, pid=proc.pid, shared=shared)
            returncode = proc.wait()
            duration = time.time() - started
            fh.write(f"==== exit status {returncode}, {duration:.1f} s\n".encode())
        text = log.read_bytes()[this_attempt:].decode(errors="replace")
        # yade-batch counts a job as done when YADE printed its normal exit, whatever the status
        exited_normally = returncode == 0 or any(l.startswith("Yade: normal exit.") for l in text.splitlines())
        fresh = _stamp(result_dir / SUMMARY_FILE) not in (None, before)
        row = Row(job["line"], job["description"], job["values"])
        if not exited_normally:
            result["reason"] = f"exit status {returncode}"
        elif not fresh:
            result["reason"] = f"the script wrote no new {job['scenario']}/{job['description']}/{SUMMARY_FILE}"
        elif not result_is_current(result_dir, row):
            result["reason"] = f"{job['scenario']}/{job['description']}/{PARAMS_FILE} does not hold this row's values"
        else:
            result["status"] = "ok"
        result.update(duration=duration, log_tail=_tail(text))
        if not shared:
            result["log_text"] = text
            if result["status"] == "ok":
                buf = io.BytesIO()
                with tarfile.open(fileobj=buf, mode="w:gz") as tar:
                    tar.add(result_dir, arcname="result")
                    spec = result_dir.parent / COMPARISON_SPEC
                    if spec.is_file():
                        tar.add(spec, arcname="comparison.json")
                result["bundle"] = buf.getvalue()
    return result


# ------------------------------------------------------------------------------------- client side

def install_bundle(bundle, out_root, scenario, description):
    """Put a result sent back by a worker into out_root/scenario/description/ atomically: unpack under
    a hidden temporary name, then rename (the previous result stays until the new one is complete)."""
    base = Path(out_root) / scenario
    base.mkdir(parents=True, exist_ok=True)
    tmp = base / f".{description}.fetch-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    with tarfile.open(fileobj=io.BytesIO(bundle), mode="r:gz") as tar:
        for member in tar.getmembers():
            parts = Path(member.name).parts
            if member.name.startswith("/") or ".." in parts or not (member.isfile() or member.isdir()):
                raise ValueError(f"refusing result member {member.name!r} of row {description!r}")
        tar.extractall(tmp)
    spec = tmp / "comparison.json"
    if spec.is_file():
        os.replace(spec, base / COMPARISON_SPEC)
    final, old = base / description, base / f".{description}.old-{os.getpid()}"
    if final.exists():
        final.rename(old)
    (tmp / "result").rename(final)
    shutil.rmtree(tmp)
    if old.exists():
        shutil.rmtree(old)
    return final


def _process_ended(pid, wait=5.0):
    """True once process ``pid`` of this host has ended (a zombie counts), waiting up to ``wait`` s."""
    t0 = time.time()
    while True:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (OSError, IndexError):
            return True
        if state in ("Z", "X"):
            return True
        if time.time() - t0 > wait:
            return False
        time.sleep(0.1)


def _remove_leftovers(st, out_root, scenario):
    """The hidden temporary directory of a RunDirectory whose YADE process was killed (worker died,
    sweep interrupted): removed when that process ran here on this host, wrote to this output root
    and has ended for sure. Never a result: results are directories without a leading dot."""
    if not (st.pid and st.shared and st.host == socket.gethostname()) or not _process_ended(st.pid):
        return
    # setpriv execs bin/yade, which execs YADE: the worker's child pid is YADE's, RunDirectory's suffix
    shutil.rmtree(Path(out_root) / scenario / f".{st.row.description}.tmp-{st.pid}", ignore_errors=True)


def _hms(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


@dataclass
class RowState:
    row: Row
    attempt: int = 0
    state: str = "left"  # left, running, done, failed
    duration: float = None
    host: str = None
    pid: int = None
    shared: bool = False  # the current attempt writes to this output root directly
    started: float = None  # when the current attempt started running (client's clock)
    reasons: list = field(default_factory=list)
    log: Path = None
    log_tail: str = ""


@dataclass
class SweepReport:
    scenario: str
    out_root: Path
    done: list = field(default_factory=list)  # descriptions run and finished in this sweep
    skipped: list = field(default_factory=list)  # already finished for the same parameters
    failed: list = field(default_factory=list)  # RowState of rows that failed every attempt
    comparison: Path = None
    interrupted: bool = False

    @property
    def ok(self):
        return not self.failed and not self.interrupted


class _Progress:
    """One line per change: counts and an ETA: the mean duration of the finished rows for each row
    left, minus what the running rows have done already, shared over the cluster's row slots (never
    less than one row's remaining time: a row cannot be split)."""

    def __init__(self, states, echo, slots):
        self.states, self.echo, self.slots, self.t0 = states, echo, slots, time.time()

    def line(self, what):
        count = {s: sum(1 for r in self.states.values() if r.state == s) for s in ("done", "running", "failed", "left")}
        durations = [r.duration for r in self.states.values() if r.state == "done"]
        if not count["running"] + count["left"]:
            eta = "0:00:00"
        elif durations:
            mean, now = sum(durations) / len(durations), time.time()
            running = [max(mean - (now - r.started), 0.0) for r in self.states.values() if r.state == "running"]
            work = sum(running) + mean * count["left"]
            eta = _hms(max(work / max(self.slots(), 1), max(running, default=0.0), mean if count["left"] else 0.0))
        else:
            eta = "?"
        self.echo(f"[{time.strftime('%H:%M:%S')}] done {count['done']}/{len(self.states)}  running {count['running']}  "
                  f"failed {count['failed']}  left {count['left']}  ETA {eta}  | {what}")


def _dashboard_available():
    import importlib.util
    return importlib.util.find_spec("bokeh") is not None


def start_cluster(scheduler=None, workers=None, threads_per_job=1, echo=print):
    """(client, cluster, dashboard message). cluster is None for an external scheduler."""
    import dask
    from distributed import Client, LocalCluster
    if scheduler:
        client = Client(scheduler, timeout="30s")
        cluster = None
        services = client.scheduler_info().get("services", {})
        dashboard_msg = (f"Dask dashboard: {client.dashboard_link}" if "dashboard" in services
                         else "Dask dashboard: not served by this scheduler")
    else:
        workers = workers or max(1, (os.cpu_count() or 1) // threads_per_job)
        # A worker that dies mid-row fails its task at once (KilledWorker) so that --retries, not
        # Dask's silent rescheduling (3 by default), decides and the progress shows the retry.
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            # Every socket on 127.0.0.1, the scheduler's HTTP server included: it is started even
            # without bokeh, and dashboard_address=None would put it on 0.0.0.0:8787.
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0",
                                   memory_limit=0, silence_logs=40)  # logging.ERROR: we report dead workers
            client = Client(cluster)
        dashboard_msg = (f"Dask dashboard: {client.dashboard_link}" if _dashboard_available() else
                         "Dask dashboard: unavailable (it needs bokeh, which is not installed; "
                         "Debian bookworm does not package it)")
    return client, cluster, dashboard_msg


def run_sweep(table, script, scheduler=None, workers=None, threads_per_job=1, retries=1, force=False,
              nice=DEFAULT_NICE, scenario=None, out_root=None, force_fetch=False, echo=print):
    """Run every row of ``table`` with ``script`` on a Dask cluster; return a :class:`SweepReport`."""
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
    from . import checkpoint
    for row in todo:
        for cp in checkpoint.existing(out_root / scenario, row.description):
            echo(f"yade-sweep: {row.description} has a checkpoint (t = {cp.get('time_s', 0) * 1e6:.2f} µs, step "
                 f"{cp.get('iter')}, written {cp.get('written')}): the script resumes from it if its parameters are the row's")
    if todo:
        _run_rows(todo, table, script, scenario, out_root, report, scheduler, workers, threads_per_job,
                  retries, nice, force_fetch, echo)
    if not report.interrupted:
        from . import compare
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
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import yade_ext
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


# -------------------------------------------------------------------------------------------- CLI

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


if __name__ == "__main__":
    sys.exit(main())
