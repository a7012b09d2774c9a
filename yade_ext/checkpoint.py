"""Checkpoints of long runs: the YADE scene (``O.save``) and the scenario's Python state, written
every ``interval`` seconds of wall clock, so that a run stopped by a crash, a reboot or the end of
a batch allocation continues where it was instead of starting again.

A checkpoint lives in ``out/<scenario>/.checkpoints/<description>-<key>/`` where ``key`` hashes the
run's parameters (those that change its results): a run with other parameters never resumes from
it. It holds ``scene.yade.gz`` (bodies, interactions with their contact histories, the law's kept
histories of separated contacts, the engines with the recorders' samples, ``O.energy``, ``O.time``,
``O.iter``), ``state.pickle`` (what the scenario keeps in Python: its samples, the phase it was in,
its energy bookkeeping), ``attachments/`` (files the run wrote so far, e.g. ParaView snapshots) and
``meta.json`` (parameters, time, step, the code that wrote it). A new
checkpoint is written beside the old one and moved into its place only when complete, so an
interruption while writing leaves the previous checkpoint intact. The scenario script removes the
checkpoint once the run's results are written.

What does not carry over: the resumed run continues on the scene as ``O.load`` rebuilds it; YADE's
collider starts anew from it, so the order in which interactions are visited (and with it the
rounding of the sums of forces) can differ from a run that was never stopped: results agree to
rounding at first, and a granular packing amplifies such differences over many steps as any two
runs on different thread counts do (tests/test_checkpoint.py bounds the difference on small runs).
"""
import hashlib
import json
import os
import pickle
import shutil
import subprocess
import time
from pathlib import Path

from . import output

SCENE_FILE, STATE_FILE, META_FILE, ATTACHMENTS = "scene.yade.gz", "state.pickle", "meta.json", "attachments"
#: bump when what a checkpoint holds changes (older checkpoints are then not resumed)
FORMAT_VERSION = 1


def parameters_key(params):
    """16 hex digits of the sha256 of ``params`` (a dict of plain values) as sorted JSON."""
    return hashlib.sha256(json.dumps(params, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _save_scene(path):
    """``O.save`` with YADE's I/O failures as OSError (it raises RuntimeError)."""
    from yade import O
    try:
        O.save(str(path))
    except RuntimeError as e:
        raise OSError(f"O.save({str(path)!r}): {e}") from e


def code_version():
    """The git commit of the yade_ext clone (with ``+modified`` if its tree differs), or None."""
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return (commit + ("+modified" if dirty else "")) if commit else None


def existing(scenario_dir, description):
    """The checkpoints a run ``description`` left in ``scenario_dir``/.checkpoints/ (any parameters):
    their meta.json contents, each with its ``path``; for tools that report what will resume."""
    found = []
    for meta in sorted((Path(scenario_dir) / ".checkpoints").glob(f"{description}-*/{META_FILE}")):
        if meta.parent.name[len(description) + 1:].isalnum():  # <description>-<key>, not a longer description
            try:
                found.append(dict(json.loads(meta.read_text()), path=str(meta.parent)))
            except (OSError, ValueError):
                continue  # being replaced, or not ours
    return found


class Checkpoint:
    """Checkpoints of one run. ``interval`` [s of wall clock] between checkpoints (> 0);
    ``params``: the parameters that identify the run (a dict of plain values)."""

    def __init__(self, scenario, description, params, interval, root=None):
        if not interval > 0:
            raise ValueError(f"checkpointInterval={interval} s must be > 0 (0 in a scenario turns checkpoints off)")
        self.params = dict(params)
        self.interval = float(interval)
        key = parameters_key(self.params)
        self.path = Path(root or output.out_root()) / scenario / ".checkpoints" / f"{description}-{key}"
        self.t_last = time.perf_counter()
        self.saved = 0
        self.requested = False
        # the code this process runs, read now: the clone's HEAD may move while a long run goes on
        self.code = code_version()

    def due(self):
        """True when ``interval`` s of wall clock have passed since the last checkpoint (or the
        start), or a checkpoint was requested (:meth:`request`, :meth:`write_on_signal`)."""
        return self.requested or time.perf_counter() - self.t_last >= self.interval

    def request(self):
        """Ask for a checkpoint at the run's next chance (its next state sample)."""
        self.requested = True

    def write_on_signal(self, signum=None):
        """Request a checkpoint when the process receives ``signum`` (default SIGUSR1): ``kill -USR1
        <pid>`` before a planned shutdown loses nothing but the steps since the run's last sample.
        Only the main thread can install a handler; elsewhere this warns and does nothing."""
        import signal
        import warnings
        signum = signal.SIGUSR1 if signum is None else signum
        try:
            signal.signal(signum, lambda *_: self.request())
        except ValueError as e:  # not the main thread
            warnings.warn(f"checkpoint: no handler for signal {signum}: {e}")

    def exists(self):
        return (self.path / META_FILE).is_file()

    def save(self, state, attachments=()):
        """Write the scene and ``state`` (picklable) as the run's checkpoint, replacing the previous
        one; ``attachments``: files the run wrote so far (copied, :meth:`restore_attachments`).
        Returns True when written. A write that fails for the file system (OSError: disk full, quota,
        permissions; YADE's error from ``O.save``) warns and returns False, leaving the previous
        checkpoint: a long run goes on rather than dying for its checkpoint. Any other error (a state
        that cannot be pickled: a bug) is raised. Nothing half-written is left either way."""
        import warnings
        tmp = self.path.parent / f".{self.path.name}.tmp-{os.getpid()}"
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if tmp.exists():
                shutil.rmtree(tmp)
            tmp.mkdir()
            self._write(tmp, state, attachments)
            self._replace(tmp)
        except OSError as e:
            warnings.warn(f"checkpoint: could not write {self.path} ({e}); the run goes on, the previous checkpoint "
                          f"({'kept' if self.exists() else 'none'}) stays; next try in {self.interval:g} s", RuntimeWarning)
            self.t_last, self.requested = time.perf_counter(), False
            return False
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
        self.t_last = time.perf_counter()
        self.saved += 1
        self.requested = False
        return True

    def _write(self, tmp, state, attachments):
        from yade import O
        _save_scene(tmp / SCENE_FILE)
        with open(tmp / STATE_FILE, "wb") as f:
            pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
        if attachments:
            (tmp / ATTACHMENTS).mkdir()
            for f in attachments:
                shutil.copy2(f, tmp / ATTACHMENTS / Path(f).name)
        meta = dict(format=FORMAT_VERSION, params=self.params, time_s=O.time, iter=O.iter, code=self.code,
                    written=time.strftime("%Y-%m-%d %H:%M:%S"))
        # meta.json last: a directory without it is not a checkpoint
        (tmp / META_FILE).write_text(json.dumps(meta, indent=1, sort_keys=True, default=str) + "\n")

    def _replace(self, tmp):
        """The complete ``tmp`` in place of the checkpoint (the old one back if the swap fails)."""
        old = self.path.parent / f".{self.path.name}.old-{os.getpid()}"
        if self.path.exists():
            self.path.rename(old)
        try:
            tmp.rename(self.path)
        except OSError:
            if old.exists():
                old.rename(self.path)
            raise
        if old.exists():
            shutil.rmtree(old)

    def load(self):
        """Load the checkpoint's scene into O and return (state, meta); None if there is no usable
        checkpoint (none; or, with a warning, one of another format or other parameters, the key
        making the last a hash collision, or one this code cannot load, e.g. its scene names a class
        of another version). The run then starts anew and its first checkpoint
        replaces the unusable one."""
        import warnings
        from yade import O
        if not self.exists():
            return None
        meta = json.loads((self.path / META_FILE).read_text())
        if meta.get("format") != FORMAT_VERSION or meta.get("params") != json.loads(json.dumps(self.params, default=str)):
            warnings.warn(f"checkpoint: {self.path} is of format {meta.get('format')} (this is {FORMAT_VERSION}) or of other "
                          "parameters: not resumed, the run starts anew", RuntimeWarning)
            return None
        try:
            with open(self.path / STATE_FILE, "rb") as f:
                state = pickle.load(f)
            O.load(str(self.path / SCENE_FILE))
        except Exception as e:  # e.g. written by a version with a class this one no longer has
            warnings.warn(f"checkpoint: {self.path} cannot be loaded by this code ({type(e).__name__}: {e}): not resumed, "
                          "the run starts anew", RuntimeWarning)
            return None
        self.t_last = time.perf_counter()
        return state, meta

    def restore_attachments(self, directory):
        """Copy the checkpoint's attachments into ``directory``."""
        src = self.path / ATTACHMENTS
        if src.is_dir():
            Path(directory).mkdir(parents=True, exist_ok=True)
            for f in src.iterdir():
                shutil.copy2(f, Path(directory) / f.name)

    def discard(self):
        """Remove the checkpoint (the run's results are written)."""
        if self.path.exists():
            shutil.rmtree(self.path)
