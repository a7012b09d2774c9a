"""Checkpoints of the 3D die (yade_ext.checkpoint, die3d.run(checkpoint=...)): a run stopped in any
phase and resumed from its last checkpoint gives the run that was never stopped, and a run
with other parameters never resumes from it.

The stopped runs are stopped from inside (a checkpoint that raises once it has written in the
chosen phase); the resumed run is a new run(): it builds nothing, it loads the scene and the Python
state from the files, as a new process does (test_killed_script_resumes does it across processes,
with SIGKILL)."""
import json
import os
import signal
import subprocess
import time
import types
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from yade_ext import checkpoint as ckpt
from yade_ext.scenarios import die3d

ROOT = Path(__file__).resolve().parent.parent
SMALL_QS = dict(nParticles=30, dieRadius=3.0, targetDensity=0.55, punchSpeed=5.0, eject=True, ejectDistance=1.0,
                stateInterval=2e-7)
SMALL_IMPACT = dict(mode="impact", nParticles=30, dieRadius=3.0, compactionEnergy=0.5, strokes=2, restTime=1e-6,
                    punchSpeed=5.0)


def params(**kw):
    p = dict(die3d.DEFAULTS, quiet=True, vtkSnapshots=False)
    p.update(kw)
    return types.SimpleNamespace(description="test", **p)


class Stopped(Exception):
    pass


class StoppingCheckpoint(ckpt.Checkpoint):
    """Due at every sample, writes at the ``after``-th sample of phase ``phase`` (the others are
    skipped: writing all of them made the tests slow) and raises Stopped."""

    def __init__(self, *a, phase, after, **kw):
        super().__init__(*a, **kw)
        self.stop_phase, self.after, self.in_phase = phase, after, 0

    def due(self):
        return True

    def save(self, state, attachments=()):
        if state["compaction"]["phase"] != self.stop_phase:
            return
        self.in_phase += 1
        if self.in_phase == self.after:
            super().save(state, attachments)
            raise Stopped


_NEVER_STOPPED = {}


def never_stopped(**kw):
    """(series, summary) of the run of params(**kw) never stopped, run once per module."""
    key = tuple(sorted(kw.items()))
    if key not in _NEVER_STOPPED:
        _, series, _, summary = die3d.run(params(**kw))
        _NEVER_STOPPED[key] = series, summary
    return _NEVER_STOPPED[key]


def stopped_and_resumed(p, tmp_path, phase, after, vtk_dir=None):
    """The run of ``p`` stopped after its ``after``-th sample of ``phase``, then resumed: (summary, series,
    energies, checkpoint)."""
    ref = die3d.checkpoint(p, root=tmp_path)
    stopping = StoppingCheckpoint("die_3d", p.description, ref.params, 1.0, root=tmp_path, phase=phase, after=after)
    assert stopping.path == ref.path
    with pytest.raises(Stopped):
        die3d.run(p, checkpoint=stopping, vtk_dir=vtk_dir)
    assert ref.exists()
    h, series, energies, summary = die3d.run(p, checkpoint=ref, vtk_dir=vtk_dir)
    return summary, series, energies, ref


def assert_same_trajectory(series_a, series_b, resumed_at, window=3e-6, tol=1e-9):
    """The samples up to the resume are the stopped run's, and those of the next ``window`` s of
    simulated time agree with the never-stopped run to ``tol`` of each series' scale. Not bitwise:
    O.load rebuilds the collider, which orders the interactions anew and so the sums of forces
    (differences of 1e-16 that grow to 1e-11 in 10 µs of pressing and to 1e-8 in 10 µs of a
    hammer impact in these loose packings). A
    state the checkpoint lost (a contact's plastic history, its tangential spring, the law's kept
    histories, a recorder's samples, the punch work) changes forces at once by far more."""
    i0 = int(np.searchsorted(series_a["t"], resumed_at))
    assert 0 < i0 < len(series_a["t"])
    n = min(len(series_b["t"]), int(np.searchsorted(series_a["t"], resumed_at + window)))
    assert_array_equal(series_b["phase"][:n], series_a["phase"][:n])
    assert_allclose(series_b["t"][:n], series_a["t"][:n], rtol=1e-13)
    for key in ("density", "upper_force", "lower_force", "die_force", "max_overlap", "coordination"):
        scale = np.abs(series_a[key][:n]).max()
        assert_allclose(series_b[key][:n], series_a[key][:n], rtol=0, atol=tol * scale, err_msg=key)
    # the recorder's samples (kept in the saved scene) up to the same time
    m = int(np.searchsorted(series_a["rec_t"], series_a["t"][n - 1]))
    assert_allclose(series_b["rec_t"][:m], series_a["rec_t"][:m], rtol=1e-13)
    for key in ("rec_upper_force", "rec_upper_z", "rec_die_force"):
        assert_allclose(series_b[key][:m], series_a[key][:m], rtol=0, atol=tol * np.abs(series_a[key][:m]).max(), err_msg=key)


def assert_same_bookkeeping(a, b):
    """The energy booked once (hammers' input, the kinetic energy removed when holding), the same
    strokes, and an energy balance that closes as well as the never-stopped run's."""
    assert_allclose(b["energy_input_J"], a["energy_input_J"], rtol=1e-13)
    assert len(b["stroke_relative_densities"]) == len(a["stroke_relative_densities"])
    assert b["energy_balance_rel_error"] < max(3 * a["energy_balance_rel_error"], 1e-6)
    assert len(b["resumes"]) == 1 and a["resumes"] == []


@pytest.mark.parametrize("phase,after", [("loading", 3), pytest.param("unloading", 2, marks=pytest.mark.slow), ("ejection", 1)])
def test_quasistatic_run_resumed_in_any_phase_is_the_uninterrupted_run(tmp_path, phase, after):
    """The punch is kinematic: the densities are the same to rounding over the whole run, and so
    are the results that integrate over the packing (peak pressure, work, springback). Not the
    ejection force: 1000 times smaller than the pressing force in a 60-particle compact, it is the
    friction of a few particles and as sensitive to rounding as an impact."""
    p = params(**SMALL_QS)
    series_a, a = never_stopped(**SMALL_QS)
    b, series_b, _, cp = stopped_and_resumed(p, tmp_path, phase, after)
    assert_same_trajectory(series_a, series_b, b["resumes"][0]["time_s"])
    assert_same_bookkeeping(a, b)
    assert_array_equal(series_b["phase"], series_a["phase"])
    assert b["steps"] == a["steps"]
    assert_allclose(series_b["density"], series_a["density"], rtol=1e-12)
    for key in ("final_relative_density", "max_upper_punch_pressure_Pa", "punch_work_J", "springback"):
        assert_allclose(b[key], a[key], rtol=1e-4, err_msg=key)


@pytest.mark.parametrize("phase,after", [("rest after stroke 1", 2), ("stroke 2 of 2", 3)])
def test_impact_strokes_resumed_in_a_stroke_or_a_rest_are_the_uninterrupted_run(tmp_path, phase, after):
    """Two strokes: stopped in the rest between them (the hold has happened, the restack not yet) or
    in the second (after the restack; a stop inside a phase is the quasi-static test's too): the
    trajectory continues, the restack and the second hammer's energy are done once. The whole runs
    are not compared: a small impact is chaotic (in a 60-particle one, moving one particle by
    1e-16 R changed the first stroke's density by 0.1 %, its length by 13 %), so rounding alone
    makes two runs part after a few hundred samples."""
    p = params(**SMALL_IMPACT)
    series_a, a = never_stopped(**SMALL_IMPACT)
    b, series_b, _, _ = stopped_and_resumed(p, tmp_path, phase, after)
    assert_same_trajectory(series_a, series_b, b["resumes"][0]["time_s"])
    assert_same_bookkeeping(a, b)
    assert_allclose(b["cumulative_energy_J_per_g"], a["cumulative_energy_J_per_g"], rtol=1e-13)


def test_vtk_snapshots_written_before_the_checkpoint_are_in_the_resumed_run(tmp_path):
    p = params(**SMALL_QS, vtkSnapshots=True)
    vtk = tmp_path / "paraview"
    b, *_ = stopped_and_resumed(p, tmp_path / "ck", "unloading", 1, vtk_dir=vtk)
    # fill, loaded, end: spheres and facets of each, numbered on
    names = sorted(Path(f).name for f in b["vtk_files"])
    assert names == sorted(f"die3d-{kind}-{i:08d}.vtk" for kind in ("spheres", "facets") for i in range(3))
    assert all(Path(f).is_file() and Path(f).stat().st_size > 0 for f in b["vtk_files"])


@pytest.mark.slow
def test_other_parameters_or_resume_false_do_not_resume(tmp_path):
    p = params(**SMALL_QS)
    stopping = StoppingCheckpoint("die_3d", p.description, die3d.checkpoint(p).params, 1.0, root=tmp_path,
                                  phase="unloading", after=1)
    with pytest.raises(Stopped):
        die3d.run(p, checkpoint=stopping)
    other = params(**dict(SMALL_QS, punchSpeed=4.0))
    assert die3d.checkpoint(other, root=tmp_path).path != stopping.path
    assert not die3d.checkpoint(other, root=tmp_path).exists()
    # the same run with resume=False starts anew (and its checkpoints replace the old one)
    fresh = params(**SMALL_QS, resume=False)
    assert die3d.checkpoint(fresh, root=tmp_path).path == stopping.path  # resume does not change results
    s = die3d.run(fresh, checkpoint=die3d.checkpoint(fresh, root=tmp_path))[3]
    assert s["resumes"] == []
    # a checkpoint of another format is not resumed
    meta = json.loads((stopping.path / ckpt.META_FILE).read_text())
    meta["format"] = -1
    (stopping.path / ckpt.META_FILE).write_text(json.dumps(meta))
    with pytest.warns(RuntimeWarning, match="not resumed"):
        assert die3d.checkpoint(p, root=tmp_path).load() is None


def test_existing_lists_a_runs_checkpoints_for_yade_sweep(tmp_path):
    """yade-sweep reports the rows that will resume: checkpoint.existing finds ``<description>-<key>``
    directories with a meta.json, not those of a longer description or without meta.json."""
    from yade import O
    O.dt = 1e-9
    O.run(3, True)  # O.time = 3 ns
    ckpt.Checkpoint("s", "qs", {"a": 1}, 1.0, root=tmp_path).save({"x": 1})
    ckpt.Checkpoint("s", "qs_more", {"a": 1}, 1.0, root=tmp_path).save({"x": 2})
    (tmp_path / "s" / ".checkpoints" / "qs-0123456789abcdef").mkdir()  # no meta.json: not a checkpoint
    found = ckpt.existing(tmp_path / "s", "qs")
    assert len(found) == 1 and found[0]["params"] == {"a": 1} and found[0]["iter"] == 3
    assert found[0]["time_s"] == pytest.approx(3e-9, rel=1e-12)
    assert Path(found[0]["path"]).name.startswith("qs-")
    assert ckpt.existing(tmp_path / "s", "other") == []


def test_bad_checkpoint_interval_is_named():
    with pytest.raises(ValueError, match="checkpointInterval"):
        die3d.run(params(**SMALL_QS, checkpointInterval=-1.0))
    with pytest.raises(ValueError, match="checkpointInterval"):
        ckpt.Checkpoint("die_3d", "x", {}, 0.0)


def test_an_interrupted_write_leaves_the_previous_checkpoint(tmp_path, monkeypatch):
    """The checkpoint is written beside the old one and moved into place when complete: a failure
    while writing (here: the state cannot be pickled) leaves the previous checkpoint as it was."""
    from yade import O
    from yade import utils
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3))
    cp = ckpt.Checkpoint("s", "d", {"a": 1}, 1.0, root=tmp_path)
    cp.save({"step": 1})
    before = (cp.path / ckpt.META_FILE).read_text()
    with pytest.raises(Exception):
        cp.save({"step": 2, "bad": lambda: None})
    assert (cp.path / ckpt.META_FILE).read_text() == before
    state, meta = cp.load()
    assert state == {"step": 1} and meta["params"] == {"a": 1}


def test_a_checkpoint_this_code_cannot_load_is_not_resumed(tmp_path):
    """A scene file O.load refuses (here: not a scene; in practice one naming a class of another version,
    such as session 20's StandaloneNewtonIntegrator): a warning that says why, and the run starts anew."""
    from yade import O, utils
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3))
    cp = ckpt.Checkpoint("s", "d", {"a": 1}, 1.0, root=tmp_path)
    cp.save({"step": 1})
    (cp.path / ckpt.SCENE_FILE).write_bytes(b"not a scene")
    with pytest.warns(RuntimeWarning, match="cannot be loaded by this code.*not resumed"):
        assert cp.load() is None


def test_a_failed_write_warns_and_the_run_goes_on(tmp_path, monkeypatch):
    """Disk full while writing a checkpoint (O.save fails): a warning, no half-written directory, the
    previous checkpoint kept, and the run finishes with the results of a run without checkpoints
    (bit for bit: writing a checkpoint does not disturb the run)."""
    p = params(**SMALL_QS)
    series_a, a = never_stopped(**SMALL_QS)
    cp = die3d.checkpoint(p, root=tmp_path)
    calls, real_save = [], ckpt._save_scene

    def full_disk(path):
        calls.append(path)
        if len(calls) > 1:  # the first one is written
            raise OSError(28, "No space left on device")
        real_save(path)
    monkeypatch.setattr(ckpt, "_save_scene", full_disk)
    cp.request()
    cp.interval = 1e-9  # due at every sample from the first one on
    with pytest.warns(RuntimeWarning, match="No space left on device"):
        _, series_b, _, b = die3d.run(p, checkpoint=cp)
    assert len(calls) > 2 and cp.saved == 1 and cp.exists()
    assert [d.name for d in cp.path.parent.iterdir()] == [cp.path.name]  # no temporary directory left
    assert_array_equal(series_b["density"], series_a["density"])
    assert_array_equal(series_b["upper_force"], series_a["upper_force"])
    assert b["resumes"] == []


SCRIPT_ARGS = ["nParticles=30", "dieRadius=3.0", "targetDensity=0.55", "punchSpeed=5.0", "quiet=True", "vtkSnapshots=False",
               "stateInterval=2e-7"]
YADE = [str(ROOT / "bin" / "yade"), "-n", "-x", str(ROOT / "scripts" / "die_3d.py")]


@pytest.fixture(scope="module")
def script_reference(tmp_path_factory):
    """The small script run never stopped (no checkpoints): (summary, output root with its fill cache)."""
    out = tmp_path_factory.mktemp("ckpt_out")
    r = subprocess.run(YADE + SCRIPT_ARGS + ["checkpointInterval=0"], env=dict(os.environ, YADE_EXT_OUT=str(out)),
                       capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, r.stdout + r.stderr
    (ref_dir,) = [d for d in (out / "die_3d").iterdir() if d.is_dir() and not d.name.startswith(".")]
    return json.loads((ref_dir / "summary.json").read_text()), out


def _kill_when(args, out, written, poke=None):
    """Start the script with ``args``; SIGKILL it once ``written(checkpoint directory)`` is true
    (``poke(proc)`` is called while waiting); returns the checkpoints' directory."""
    checkpoints = out / "die_3d" / ".checkpoints"
    proc = subprocess.Popen(YADE + args, env=dict(os.environ, YADE_EXT_OUT=str(out)), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    try:
        while time.time() < deadline and proc.poll() is None:
            metas = list(checkpoints.glob("*/meta.json")) if checkpoints.is_dir() else []
            if metas and written(metas[0].parent):
                os.killpg(proc.pid, signal.SIGKILL)
                break
            if poke:
                poke(proc)
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before it could be killed"
    return checkpoints


def _rerun_and_compare(args, out, checkpoints, ref):
    r = subprocess.run(YADE + args, env=dict(os.environ, YADE_EXT_OUT=str(out)), capture_output=True, text=True,
                       timeout=300, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, r.stdout + r.stderr
    runs = [d for d in (out / "die_3d").iterdir() if d.is_dir() and not d.name.startswith(".")]
    run_dir = max(runs, key=lambda d: (d / "summary.json").stat().st_mtime)  # the run just made
    got = json.loads((run_dir / "summary.json").read_text())
    assert len(got["resumes"]) == 1
    assert got["steps"] == ref["steps"]
    for key in ("final_relative_density", "max_upper_punch_pressure_Pa", "springback"):
        assert_allclose(got[key], ref[key], rtol=1e-4, err_msg=key)
    assert not [d for d in checkpoints.iterdir() if not d.name.startswith(".")], "checkpoint left after the results"
    return got


@pytest.mark.slow
def test_killed_script_resumes(script_reference):
    """scripts/die_3d.py through bin/yade, killed (SIGKILL) once it has written a checkpoint in the
    unloading phase, started again with the same arguments: it resumes, its results are those of a
    run that was never killed, and it removes the checkpoint once its results are written."""
    ref, out = script_reference
    args = SCRIPT_ARGS + ["checkpointInterval=1e-9"]  # a checkpoint after every sample
    checkpoints = _kill_when(args, out, lambda d: "unloading" in _pickled_phase(d))
    _rerun_and_compare(args, out, checkpoints, ref)


@pytest.mark.slow
def test_sigusr1_writes_a_checkpoint_at_once(script_reference):
    """With checkpoints an hour apart, ``kill -USR1`` makes the running script write one at its next
    sample; killed after it, the script resumes from it."""
    ref, out = script_reference
    args = SCRIPT_ARGS + ["checkpointInterval=3600"]
    sent = []

    def poke(proc):
        # once the script has its run directory it has installed the handler (without one, SIGUSR1
        # would end the process)
        if not sent and list((out / "die_3d").glob(f".*.tmp-{proc.pid}")):
            os.kill(proc.pid, signal.SIGUSR1)
            sent.append(time.time())
    checkpoints = _kill_when(args, out, lambda d: bool(_pickled_phase(d)), poke)
    assert sent
    got = _rerun_and_compare(args, out, checkpoints, ref)
    assert got["resumes"][0]["iter"] > 0


def _pickled_phase(directory):
    import pickle
    try:
        with open(directory / ckpt.STATE_FILE, "rb") as f:
            return pickle.load(f)["compaction"]["phase"]
    except (OSError, EOFError, pickle.UnpicklingError, KeyError):
        return ""  # being replaced
