"""Smoke test: every scenario script in scripts/ runs through the real launcher (bin/yade -x) with
small parameters and produces its declared outputs."""
import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def smoke_arguments(script):
    """Every scenario script declares its small smoke-test parameters in a line '# smoke: a=1 b=2'."""
    for line in (ROOT / "scripts" / script).read_text().splitlines():
        if line.startswith("# smoke:"):
            return line[len("# smoke:"):].split()
    return None


SMALL = {p.name: smoke_arguments(p.name) for p in sorted((ROOT / "scripts").glob("*.py"))}


def test_every_script_has_small_parameters():
    assert SMALL, "no scenario scripts"
    missing = [s for s, a in SMALL.items() if a is None]
    assert not missing, f"scripts without a '# smoke: ...' line: {missing}"


@pytest.mark.parametrize("script", sorted(s for s, a in SMALL.items() if a is not None))
def test_script_runs(script, tmp_path):
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path))
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-x", str(ROOT / "scripts" / script)] + SMALL[script], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    runs = [p for p in tmp_path.glob("*/*") if p.is_dir() and not p.name.startswith(".")]
    assert len(runs) == 1, (runs, r.stdout, r.stderr)
    summary = json.loads((runs[0] / "summary.json").read_text())
    assert summary
    assert any(p.suffix == ".png" and p.stat().st_size > 1000 for p in runs[0].iterdir())


def test_law_demo_outputs_are_physical(tmp_path):
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path))
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-x", str(ROOT / "scripts" / "law_demo.py"), "steps=100"], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    run = tmp_path / "law_demo" / "default_steps=100"
    s = json.loads((run / "summary.json").read_text())
    assert s["min_force_with_adhesion_N"] < 0  # adhesion makes the end of unloading tensile
    # permanent deformation after reloading to 12 h_y (law_demo's default): 0 < h_res < 12 h_y
    assert 0 < s["residual_overlap_m"] < 12 * s["yield_overlap_m"]
    import numpy as np
    data = np.loadtxt(run / "force_overlap.csv", delimiter=",", skiprows=1)
    assert data.shape == (400, 5) and np.all(data[:, 1] >= 0)


def test_console_has_our_classes_and_package():
    """The YADE console started by bin/yade knows the plugin's classes and yade_ext's submodules."""
    cmd = ("m = yade_ext.materials.aluminium(); law = Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive(); "
           "print('CONSOLE', m.yieldStress, yade_ext.timestep.DEFAULT_FT, law.keepSeparated)\nexit()\n")
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n"], input=cmd, capture_output=True, text=True, timeout=120)
    assert "CONSOLE 146000000.0 0.01 False" in r.stdout, r.stdout + r.stderr


@pytest.mark.slow
def test_yade_batch_runs_every_row(tmp_path):
    """bin/yade-batch runs a script once per table row; each row's results land in its own
    out/<scenario>/<description>/ and the comparison covers both rows."""
    table = tmp_path / "two.table"
    table.write_text("description nParticles compactionEnergy\nsmall_a 6 1.0\nsmall_b 6 2.0\n")
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"))
    # logs in tmp_path ('@' = the row's description); a failing job can leave yade-batch waiting, hence the timeout
    r = subprocess.run([str(ROOT / "bin" / "yade-batch"), "--job-threads=1", "-j1", "--disable-pynotify", "--log=@.log",
                        str(table), str(ROOT / "scripts" / "chain_1d.py")],
                       env=env, capture_output=True, text=True, timeout=180, cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, r.stdout + r.stderr
    out = tmp_path / "out" / "chain_1d"
    a = json.loads((out / "small_a" / "summary.json").read_text())
    b = json.loads((out / "small_b" / "summary.json").read_text())
    assert a["compaction_energy_J_per_g"] == 1.0 and b["compaction_energy_J_per_g"] == 2.0
    assert b["loading_mass_kg"] == pytest.approx(2 * a["loading_mass_kg"], rel=1e-12)  # M = 2 E_c m / v^2
    rows = (out / "comparison.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["small_a", "small_b"]
