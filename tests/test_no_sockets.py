"""No run opens a listening socket unless asked.

YADE's launcher starts, in every run, a remote Python prompt (port 9000+, guarded by a 6-letter
cookie drawn from 'yadesucks') and an unauthenticated XML-RPC server (port 21000+) on all
interfaces, and yade-batch an HTTP status page (9080+) that can stop jobs. The patched launchers
(tools/build_plugin.py) start them only with --servers or YADE_EXT_SERVERS=1, on 127.0.0.1.

Each test starts a real process, waits until a probe script inside it says it is running (the
servers, if any, start before the script), reads the LISTEN sockets of that process and its
children from /proc, then lets it finish."""
import json
import os
import socket
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TCP_LISTEN = "0A"  # state column of /proc/net/tcp{,6}

# The probe: builds a one-sphere scene and steps it, records its environment, says it is ready and
# waits for the test to release it. Paths come from the environment so that it also runs as a
# yade-batch job (one file per row, named by the row's description).
PROBE = '''
import json, os, time
from pathlib import Path
from yade import O, utils
from yade_ext import params
p = params.read_params(dict(value=0.0))
O.bodies.append(utils.sphere((0, 0, 0), 1e-3))
O.dt = 1e-6
O.run(10, True)
sync = Path(os.environ["PROBE_DIR"])
(sync / f"result_{p.description}.json").write_text(json.dumps(dict(
    value=p.value, iter=O.iter, pid=os.getpid(),
    env={k: os.environ.get(k) for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "YADE_EXT_SERVERS")})))
(sync / f"ready_{p.description}").touch()
deadline = time.time() + 60
while not (sync / f"release_{p.description}").exists() and time.time() < deadline:
    time.sleep(0.02)
'''


def _address(hex_address):
    host, port = hex_address.split(":")
    raw = bytes.fromhex(host)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1]), int(port, 16)
    # IPv6: four 32-bit words, each in host (little-endian) order
    return socket.inet_ntop(socket.AF_INET6, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))), int(port, 16)


def listening_sockets():
    """inode -> (address, port) of every TCP socket in LISTEN state on the machine."""
    out = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == TCP_LISTEN:
                out[int(f[9])] = _address(f[1])
    return out


def descendants(pid):
    """pid and every process below it (yade-batch runs each job through a shell)."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            parent[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    tree, grew = {pid}, True
    while grew:
        new = {p for p, pp in parent.items() if pp in tree} - tree
        tree |= new
        grew = bool(new)
    return tree


def socket_inodes(pid):
    inodes = set()
    try:
        fds = list(Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return inodes
    for fd in fds:
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    return inodes


def listening_of(pid):
    """(pid, address, port) of every LISTEN socket held by pid or its descendants."""
    listening = listening_sockets()
    return sorted((p, *listening[i]) for p in descendants(pid) for i in socket_inodes(p) if i in listening)


def wait_for(path, proc, timeout=90):
    t0 = time.time()
    while not path.exists():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"process ended (status {proc.returncode}) before {path.name}:\n{out}\n{err}")
        if time.time() - t0 > timeout:
            proc.kill()
            out, err = proc.communicate()
            pytest.fail(f"no {path.name} after {timeout} s:\n{out}\n{err}")
        time.sleep(0.05)


@pytest.fixture
def probe(tmp_path):
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    env = {k: v for k, v in os.environ.items() if k != "YADE_EXT_SERVERS"}
    env["PROBE_DIR"] = str(tmp_path)
    return script, env


def test_listening_socket_reader_sees_a_listening_socket():
    """The reader itself: a socket this process listens on is found, with its address; a bound but
    not listening one is not (else the tests below could pass by never seeing anything)."""
    with socket.socket() as s, socket.socket() as quiet:
        s.bind(("127.0.0.1", 0))
        s.listen()
        quiet.bind(("127.0.0.1", 0))
        found = listening_of(os.getpid())
        assert (os.getpid(), "127.0.0.1", s.getsockname()[1]) in found
        assert not [f for f in found if f[2] == quiet.getsockname()[1]]


def test_pytest_process_listens_nowhere():
    """conftest's plain `import yade` (no launcher) starts no server."""
    from yade import O
    O.run(5, True)
    assert listening_of(os.getpid()) == []


def test_scripted_run_listens_nowhere(probe, tmp_path):
    script, env = probe
    proc = subprocess.Popen([str(ROOT / "bin" / "yade"), "-n", "-x", str(script), "value=2.5"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    try:
        wait_for(tmp_path / "ready_default_value=2.5", proc)
        assert listening_of(proc.pid) == []
    finally:
        (tmp_path / "release_default_value=2.5").touch()
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, out + err
    assert "auth cookie" not in out + err and "XMLRPC info provider" not in out + err


@pytest.mark.parametrize("how", ["default", "--servers", "YADE_EXT_SERVERS=1"])
def test_console_servers_only_on_request_and_on_loopback(probe, tmp_path, how):
    """The console (stdin from a pipe) opens no socket by default; asked, it opens YADE's two servers,
    bound to 127.0.0.1 only."""
    script, env = probe
    args = [str(ROOT / "bin" / "yade"), "-n"]
    if how == "--servers":
        args.append("--servers")
    elif how != "default":
        env["YADE_EXT_SERVERS"] = "1"
    commands = tmp_path / "console_input.txt"
    commands.write_text(f"exec(open({str(script)!r}).read())\nexit()\n")
    with open(commands) as stdin:
        proc = subprocess.Popen(args, env=env, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for(tmp_path / "ready_default", proc)
        found = listening_of(proc.pid)
    finally:
        (tmp_path / "release_default").touch()
        out, err = proc.communicate(timeout=60)
    if how == "default":
        assert found == [], found
    else:
        assert len(found) == 2, (found, out, err)  # the Python prompt and the XML-RPC server
        assert {a for _, a, _ in found} == {"127.0.0.1"}, found
        assert "auth cookie" in out + err and "XMLRPC info provider" in out + err


def test_yade_batch_and_its_jobs_listen_nowhere_and_run_every_row(probe, tmp_path):
    """yade-batch (status page off by default) and each job (a YADE launched by yade-batch) hold no
    LISTEN socket while the job runs; both rows' results appear, with the row's value; every job
    gets the default wait policy through yade-batch's environment."""
    script, env = probe
    table = tmp_path / "two.table"
    table.write_text("description value\nrow_a 1.5\nrow_b -4.0\n")
    env = {k: v for k, v in env.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    proc = subprocess.Popen([str(ROOT / "bin" / "yade-batch"), "--job-threads=1", "-j1", "--disable-pynotify", "--log=@.log",
                             str(table), str(script)], env=env, cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    try:
        for row in ("row_a", "row_b"):
            wait_for(tmp_path / f"ready_{row}", proc)
            job_pid = json.loads((tmp_path / f"result_{row}.json").read_text())["pid"]
            tree = descendants(proc.pid)
            assert job_pid in tree  # the job is really yade-batch's child, so the check below covers it
            assert listening_of(proc.pid) == []
            (tmp_path / f"release_{row}").touch()
        out, err = proc.communicate(timeout=60)
    finally:
        for row in ("row_a", "row_b"):
            (tmp_path / f"release_{row}").touch()
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, out + err
    assert "shows batch summary" not in out + err
    results = {row: json.loads((tmp_path / f"result_{row}.json").read_text()) for row in ("row_a", "row_b")}
    assert results["row_a"]["value"] == 1.5 and results["row_b"]["value"] == -4.0
    assert results["row_a"]["iter"] == results["row_b"]["iter"] == 10
    for r in results.values():
        assert r["env"] == {"OMP_WAIT_POLICY": "passive", "GOMP_SPINCOUNT": None, "YADE_EXT_SERVERS": None}
