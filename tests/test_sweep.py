"""yade-sweep (yade_ext/sweep/, bin/yade-sweep): yade-batch tables on a local Dask cluster.

The sweeps run bin/yade-sweep as a user would (local cluster of 2 workers, 127.0.0.1 only) on tiny
1D chains (6 particles, stopped at 20 µs: ~1 s of YADE each)."""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from yade_ext import compare, output, sweep

ROOT = Path(__file__).resolve().parent.parent
CHAIN = ROOT / "scripts" / "chain_1d.py"
# run-to-run differences that are not results: how long the run took on this machine
TIMING_KEYS = {"wall_clock_s", "steps_per_second"}


def _cli(args, out, cwd, timeout=180):
    env = dict(os.environ, YADE_EXT_OUT=str(out))
    return subprocess.run([str(ROOT / "bin" / "yade-sweep"), *map(str, args)], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


def _summary(d):
    s = json.loads((d / "summary.json").read_text())
    return {k: v for k, v in s.items() if k not in TIMING_KEYS}


def _wait_for(path, timeout, proc=None):
    t0 = time.time()
    while not path.exists():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"sweep ended before {path} appeared:\n" + proc.stdout.read())
        if time.time() - t0 > timeout:
            raise AssertionError(f"{path} did not appear within {timeout} s")
        time.sleep(0.2)


def _gone(pid, timeout=10):
    """The process has ended (a zombie waiting to be reaped by init counts as ended)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.1)
    return False


def _pausing_chain_script(directory, marker):
    """scripts/chain_1d.py behind a first attempt that records its pids and then sleeps (to be
    killed); named chain_1d.py so its results go to out/chain_1d/ like the real script's."""
    directory.mkdir()
    script = directory / "chain_1d.py"
    script.write_text(f"""import os, time
marker = {str(marker)!r}
if not os.path.exists(marker):
    with open(marker + ".tmp", "w") as fh:
        fh.write(f"{{os.getppid()}} {{os.getpid()}}")  # the Dask worker's pid, this YADE's pid
    os.rename(marker + ".tmp", marker)
    # as a RunDirectory being written when the process is killed
    os.makedirs(os.path.join(os.environ["YADE_EXT_OUT"], "chain_1d", f".row.tmp-{{os.getpid()}}"))
    time.sleep(300)
exec(compile(open({str(CHAIN)!r}).read(), {str(CHAIN)!r}, "exec"))
""")
    return script


@pytest.fixture(scope="module")
def batch_and_sweep(tmp_path_factory):
    """One table with two good rows and one bad row (nParticles=1.5), run by yade-batch (good rows)
    and by yade-sweep (all rows, 2 workers) into separate output roots."""
    tmp = tmp_path_factory.mktemp("sweep")
    table = tmp / "chain.table"
    table.write_text("description nParticles compactionEnergy maxTime\n"
                     "small_a 6 1.0 20e-6\n"
                     "small_b 6 2.0 20e-6\n"
                     "bad 1.5 1.0 20e-6\n")
    env = dict(os.environ, YADE_EXT_OUT=str(tmp / "batch_out"))
    batch = subprocess.run([str(ROOT / "bin" / "yade-batch"), "--job-threads=1", "-j1", "--disable-pynotify",
                            "--log=@.log", "--lines=2,3", str(table), str(CHAIN)],
                           env=env, capture_output=True, text=True, timeout=180, cwd=tmp, stdin=subprocess.DEVNULL)
    assert batch.returncode == 0, batch.stdout + batch.stderr
    t0 = time.time()
    swept = _cli([table, CHAIN, "--workers", 2], tmp / "sweep_out", tmp)
    return dict(tmp=tmp, table=table, sweep=swept, sweep_s=time.time() - t0)


@pytest.mark.slow
def test_sweep_results_equal_yade_batch_and_bad_row_is_reported(batch_and_sweep):
    tmp, r = batch_and_sweep["tmp"], batch_and_sweep["sweep"]
    assert r.returncode == 1, r.stdout + r.stderr  # a row failed
    batch_dir, sweep_dir = tmp / "batch_out" / "chain_1d", tmp / "sweep_out" / "chain_1d"
    for name, energy in (("small_a", 1.0), ("small_b", 2.0)):
        a, b = batch_dir / name, sweep_dir / name
        assert _summary(b) == _summary(a)  # every result key (speeds, energies, steps...) identical
        assert _summary(b)["compaction_energy_J_per_g"] == energy and _summary(b)["n_particles"] == 6
        with np.load(a / "series.npz") as sa, np.load(b / "series.npz") as sb:
            assert sorted(sa.files) == sorted(sb.files)
            for k in sa.files:
                assert np.array_equal(sa[k], sb[k]), k  # same YADE run, 1 thread: bit-identical
        pa, pb = (json.loads((d / "params.json").read_text()) for d in (a, b))
        assert pa["row"] == pb["row"] == {"nParticles": "6", "compactionEnergy": str(energy), "maxTime": "20e-6"}
        assert pb["line"] == {"small_a": 2, "small_b": 3}[name] and pb["argv"] == []
        assert "small_a" in r.stdout and (sweep_dir / "sweep-logs" / f"{name}.log").is_file()
    # the bad row: reported with its line and log, retried once (default --retries 1), no result
    assert not (sweep_dir / "bad").exists()
    log = sweep_dir / "sweep-logs" / "bad.log"
    assert "FAILED line 4 (bad) after 2 attempt(s)" in r.stdout and f"log: {log}" in r.stdout
    assert "nParticles=1.5 must be an integer" in r.stdout  # the log's tail, in the report
    text = log.read_text()
    assert "attempt 1/2" in text and "attempt 2/2" in text and text.count("nParticles=1.5 must be an integer") >= 2
    assert "2 done, 0 skipped, 1 failed" in r.stdout
    # progress: one line per change, with the counts
    assert "done 2/3  running 0  failed 1  left 0  ETA 0:00:00" in r.stdout
    assert "Dask dashboard:" in r.stdout
    # comparison refreshed at the end over both good rows
    rows = (sweep_dir / "comparison.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in rows[1:]] == ["small_a", "small_b"]


@pytest.mark.slow
def test_second_sweep_skips_finished_rows_and_reruns_changed_ones(batch_and_sweep):
    tmp = batch_and_sweep["tmp"]
    sweep_dir = tmp / "sweep_out" / "chain_1d"
    before = {n: os.stat(sweep_dir / n / "summary.json").st_mtime_ns for n in ("small_a", "small_b")}
    table = tmp / "changed.table"  # small_a as before, small_b with another compaction energy
    table.write_text("description nParticles compactionEnergy maxTime\n"
                     "small_a 6 1.0 20e-6\n"
                     "small_b 6 3.0 20e-6\n")
    r = _cli([table, CHAIN, "--workers", 1], tmp / "sweep_out", tmp)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "skipping 1 rows already done with the same parameters (small_a;" in r.stdout
    assert "1 done, 1 skipped, 0 failed" in r.stdout
    assert os.stat(sweep_dir / "small_a" / "summary.json").st_mtime_ns == before["small_a"]
    assert _summary(sweep_dir / "small_b")["compaction_energy_J_per_g"] == 3.0
    # everything done: nothing runs, no cluster is started
    r = _cli([table, CHAIN], tmp / "sweep_out", tmp)
    assert r.returncode == 0 and "0 done, 2 skipped, 0 failed" in r.stdout and "scheduler" not in r.stdout


def _stop_if_running(proc):
    """After a failed test: stop the sweep as a user would (SIGTERM), so that it stops its cluster."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.mark.slow
def test_row_of_a_killed_worker_is_retried_and_finishes(tmp_path):
    """The worker running a row is killed (SIGKILL) mid-row: its YADE process dies with it, the row
    runs again on a worker, finishes, and its result is sent back (--fetch) and installed."""
    marker = tmp_path / "first_attempt"
    script = _pausing_chain_script(tmp_path / "pausing", marker)
    table = tmp_path / "one.table"
    table.write_text("description nParticles maxTime\nrow 6 20e-6\n")
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"))
    proc = subprocess.Popen([str(ROOT / "bin" / "yade-sweep"), str(table), str(script), "--workers", "2", "--fetch"],
                            env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            stdin=subprocess.DEVNULL)
    try:
        _wait_for(marker, 60, proc)
        worker_pid, yade_pid = map(int, marker.read_text().split())
        os.kill(worker_pid, signal.SIGKILL)
        assert _gone(yade_pid), "the row's YADE process outlived its worker"
        stdout, _ = proc.communicate(timeout=120)
    finally:
        _stop_if_running(proc)
    assert proc.returncode == 0, stdout
    assert "row failed (its worker died), retrying (attempt 2/2)" in stdout
    assert "1 done, 0 skipped, 0 failed" in stdout
    result = tmp_path / "out" / "chain_1d" / "row"
    assert _summary(result)["n_particles"] == 6
    assert json.loads((result / "params.json").read_text())["row"] == {"nParticles": "6", "maxTime": "20e-6"}
    log = (tmp_path / "out" / "chain_1d" / "sweep-logs" / "row.log").read_text()
    assert "attempt 1 of line 2 lost: its worker died" in log and "attempt 2/2" in log
    assert not [p for p in (tmp_path / "out" / "chain_1d").iterdir() if p.name.startswith(".row")]
    # the comparison's recipe came back with the result, so the comparison was redone here
    assert (tmp_path / "out" / "chain_1d" / "comparison.csv").read_text().splitlines()[1].startswith("row,")


@pytest.mark.slow
def test_interrupted_sweep_leaves_no_result_and_resumes(tmp_path):
    """SIGTERM to yade-sweep while a row runs: the row's YADE process is stopped, no result
    directory appears (nor its temporary one), and the next sweep runs the row to the end."""
    marker = tmp_path / "first_attempt"
    script = _pausing_chain_script(tmp_path / "pausing", marker)
    table = tmp_path / "one.table"
    table.write_text("description nParticles maxTime\nrow 6 20e-6\n")
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"))
    proc = subprocess.Popen([str(ROOT / "bin" / "yade-sweep"), str(table), str(script), "--workers", "1"],
                            env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            stdin=subprocess.DEVNULL)
    try:
        _wait_for(marker, 60, proc)
        yade_pid = int(marker.read_text().split()[1])
        proc.send_signal(signal.SIGTERM)
        stdout, _ = proc.communicate(timeout=60)
    finally:
        _stop_if_running(proc)
    assert proc.returncode == 130, stdout
    assert "interrupted (finished rows are kept; run again to resume)" in stdout
    assert _gone(yade_pid), "the row's YADE process outlived the interrupted sweep"
    assert not (tmp_path / "out" / "chain_1d" / "row").exists()
    # the killed row's temporary directory is removed (the process that wrote it has ended)
    assert not [p.name for p in (tmp_path / "out" / "chain_1d").iterdir() if p.name.startswith(".row")]
    r = _cli([table, script, "--workers", 1], tmp_path / "out", tmp_path)
    assert r.returncode == 0 and "1 done, 0 skipped, 0 failed" in r.stdout, r.stdout + r.stderr
    assert _summary(tmp_path / "out" / "chain_1d" / "row")["n_particles"] == 6


# ---------------------------------------------------------------------------- pieces, without Dask

def test_read_rows_as_yade_batch_reads_them(tmp_path):
    table = tmp_path / "t.table"
    table.write_text("# comment\nnParticles! maxTime !THREADS\n10 1e-5 2\n12 = 1\n")
    rows = sweep.read_rows(table)
    # YADE's reader: '=' repeats the value above, the description is made from the '!' columns
    assert [(r.line, r.description, r.values, r.threads) for r in rows] == [
        (3, "nParticles=10", {"nParticles": "10", "maxTime": "1e-5"}, 2),
        (4, "nParticles=12", {"nParticles": "12", "maxTime": "1e-5"}, 1)]


def test_read_rows_errors(tmp_path):
    t = tmp_path / "t.table"
    t.write_text("description a\nx 1\nx 2\n")
    with pytest.raises(ValueError, match="lines 2 and 3 both have description 'x'"):
        sweep.read_rows(t)
    t.write_text("description a !EXEC\nx 1 foo\n")
    with pytest.raises(ValueError, match="column '!EXEC' is not supported"):
        sweep.read_rows(t)
    t.write_text("description a !THREADS\nx 1 two\n")
    with pytest.raises(ValueError, match="!THREADS='two' must be an integer"):
        sweep.read_rows(t)
    with pytest.raises(ValueError, match="does not exist"):
        sweep.read_rows(tmp_path / "missing.table")


def test_result_is_current_compares_the_rows_values(tmp_path):
    row = sweep.Row(2, "a", {"nParticles": "6"})
    d = tmp_path / "a"
    assert not sweep.result_is_current(d, row)  # no result
    d.mkdir()
    (d / "summary.json").write_text("{}")
    assert not sweep.result_is_current(d, row)  # a result of unknown parameters
    (d / "params.json").write_text(json.dumps({"row": {"nParticles": "6"}, "argv": []}))
    assert sweep.result_is_current(d, row)
    assert not sweep.result_is_current(d, sweep.Row(2, "a", {"nParticles": "7"}))
    assert not sweep.result_is_current(d, sweep.Row(2, "a", {"nParticles": "6", "seed": "2"}))
    (d / "params.json").write_text(json.dumps({"row": {"nParticles": "6"}, "argv": ["seed=2"]}))
    assert not sweep.result_is_current(d, row)  # made with a command-line override


def test_run_directory_records_the_table_row(tmp_path, monkeypatch):
    table = tmp_path / "t.table"
    table.write_text("description nParticles sizes\nx 6 '75e-6@1,2'\n")
    monkeypatch.setenv("YADE_BATCH", f"{table}:2")
    with output.RunDirectory("s", "x", root=tmp_path / "out") as run:
        run.write_json("summary.json", {"v": 1.0})
    p = json.loads((tmp_path / "out" / "s" / "x" / "params.json").read_text())
    assert p["table"] == str(table) and p["line"] == 2 and p["description"] == "x"
    assert p["row"] == {"nParticles": "6", "sizes": "'75e-6@1,2'"}
    monkeypatch.setenv("YADE_BATCH", "")  # not a batch run: no row, the arguments only
    with output.RunDirectory("s", "default", root=tmp_path / "out") as run:
        run.write_json("summary.json", {"v": 1.0})
    p = json.loads((tmp_path / "out" / "s" / "default" / "params.json").read_text())
    assert p["row"] is None and p["table"] is None


def test_compare_refresh_redoes_the_last_comparison(tmp_path):
    for name, v in (("r1", 1.0), ("r2", 2.0)):
        with output.RunDirectory("s", name, root=tmp_path) as run:
            run.write_json("summary.json", {"speed": v})
        if name == "r1":  # a comparison made by the first row only, as a row running in parallel may leave it
            compare.update("s", [("speed", "speed [m/s]", 1.0)], root=tmp_path)
    assert len((tmp_path / "s" / "comparison.csv").read_text().splitlines()) == 2
    assert compare.refresh("s", root=tmp_path) == tmp_path / "s" / "comparison.csv"
    assert (tmp_path / "s" / "comparison.csv").read_text().splitlines() == ["description,speed", "r1,1.0", "r2,2.0"]
    assert compare.refresh("nothing", root=tmp_path) is None


def test_install_bundle_replaces_a_result_atomically_and_refuses_escapes(tmp_path):
    import io
    import tarfile
    src = tmp_path / "src"
    src.mkdir()
    (src / "summary.json").write_text('{"new": true}')
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        tar.add(src, arcname="result")
    old = tmp_path / "out" / "s" / "x"
    old.mkdir(parents=True)
    (old / "summary.json").write_text('{"new": false}')
    (old / "stale.png").write_text("")
    final = sweep.install_bundle(buf.getvalue(), tmp_path / "out", "s", "x")
    assert final == old and json.loads((final / "summary.json").read_text()) == {"new": True}
    assert not (final / "stale.png").exists() and sorted(p.name for p in (tmp_path / "out" / "s").iterdir()) == ["x"]
    evil = io.BytesIO()
    with tarfile.open(fileobj=evil, mode="w:gz") as tar:
        tar.add(src / "summary.json", arcname="../escaped.json")
    with pytest.raises(ValueError, match="refusing result member '../escaped.json'"):
        sweep.install_bundle(evil.getvalue(), tmp_path / "out", "s", "y")
    assert not (tmp_path / "out" / "escaped.json").exists()


def test_bad_options_are_named(tmp_path):
    t = tmp_path / "t.table"
    t.write_text("description a\nx 1\n")
    for kw, msg in ((dict(threads_per_job=0), "--threads-per-job=0"), (dict(retries=-1), "--retries=-1"),
                    (dict(workers=0), "--workers=0")):
        with pytest.raises(ValueError, match=msg):
            sweep.run_sweep(t, CHAIN, out_root=tmp_path / "out", echo=lambda s: None, **kw)
    with pytest.raises(ValueError, match="script .* does not exist"):
        sweep.run_sweep(t, tmp_path / "none.py", out_root=tmp_path / "out", echo=lambda s: None)
