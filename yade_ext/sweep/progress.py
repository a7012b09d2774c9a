"""The client's book-keeping of a sweep: each row's state over its attempts (:class:`RowState`), the
sweep's outcome (:class:`SweepReport`) and the progress line with its ETA."""
import time
from dataclasses import dataclass, field
from pathlib import Path

from .table import Row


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
