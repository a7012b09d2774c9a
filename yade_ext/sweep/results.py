"""A row's result on the client's side: a result directory sent back by a worker installed atomically
(:func:`install_bundle`), and what a killed row's YADE process left half-written removed."""
import io
import os
import shutil
import socket
import tarfile
import time
from pathlib import Path

from .files import COMPARISON_SPEC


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
