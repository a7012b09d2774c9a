"""The worker side of a sweep: one table row run as yade-batch runs it, in a YADE process started by a
Dask worker (:func:`run_row`). Standard library only: the client sends this code, with the
:mod:`~yade_ext.sweep.table` and :mod:`~yade_ext.sweep.files` it uses, to the workers by value
(cloudpickle), so that a worker needs no yade_ext on its path."""
import io
import os
import shutil
import socket
import subprocess
import tarfile
import tempfile
import time
from pathlib import Path

from .files import COMPARISON_SPEC, PARAMS_FILE, SUMMARY_FILE
from .table import Row, result_is_current

LOG_TAIL_LINES = 15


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
