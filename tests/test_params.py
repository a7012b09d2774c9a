"""Scenario parameters from the command line (name=value) and their checks."""
import pytest

from yade_ext import params

DEFAULTS = dict(nParticles=100, adhesion=False, velocity=10.0, material="aluminium")


def test_parse_and_types():
    v = params.parse_assignments(["nParticles=50", "adhesion=True", "velocity=2*pi", "material=steel"], DEFAULTS)
    v = params.check_types(dict(DEFAULTS, **v), DEFAULTS)
    assert v["nParticles"] == 50 and v["adhesion"] is True and abs(v["velocity"] - 6.283185307179586) < 1e-15
    assert v["material"] == "steel"


@pytest.mark.parametrize("arg,message", [("nParticle=3", "unknown parameter 'nParticle'"), ("nParticles", "name=value")])
def test_bad_arguments_named(arg, message):
    with pytest.raises(ValueError, match=message):
        params.parse_assignments([arg], DEFAULTS)


@pytest.mark.parametrize("name,value", [("nParticles", 2.5), ("adhesion", 1), ("velocity", "fast"), ("velocity", float("inf"))])
def test_bad_types_named(name, value):
    with pytest.raises(ValueError, match=name):
        params.check_types(dict(DEFAULTS, **{name: value}), DEFAULTS)


def test_read_params_default_description():
    p = params.read_params(DEFAULTS, argv=["nParticles=7"])
    assert p.nParticles == 7 and p.description == "default_nParticles=7"


BAD_TABLE = """# a comment line: line numbers are those of the file
description  nParticles  material     velocity
good         20          'steel'      2*pi

not_quoted   20          steel        5.0
not_number   20          'steel'      'fast'
"""


def _table(tmp_path, text=BAD_TABLE):
    path = tmp_path / "t.table"
    path.write_text(text)
    return path


def test_table_rows_name_line_column_and_value(tmp_path):
    path = _table(tmp_path)
    with pytest.raises(ValueError, match=r"t\.table: line 5: column material: value 'steel' is not a Python expression .*NameError"):
        params.table_rows(path, DEFAULTS)
    good = _table(tmp_path, "\n".join(BAD_TABLE.splitlines()[:3]) + "\n")
    rows = params.table_rows(good, DEFAULTS)
    assert rows["good"].material == "steel" and abs(rows["good"].velocity - 6.283185307179586) < 1e-15
    wrong_type = _table(tmp_path, "\n".join(BAD_TABLE.splitlines()[:2] + BAD_TABLE.splitlines()[5:]) + "\n")
    with pytest.raises(ValueError, match=r"line 3: parameter velocity='fast' must be a number"):
        params.table_rows(wrong_type, DEFAULTS)


@pytest.mark.parametrize("line,message", [
    (5, r"t\.table: line 5: column material: value 'steel' is not a Python expression"),
    (6, r"t\.table: line 6: parameter velocity='fast' must be a number"),
])
def test_read_params_in_a_batch_job_names_line_column_and_value(tmp_path, monkeypatch, line, message):
    """yade-batch runs each row with YADE_BATCH=table:line; read_params checks that row first."""
    monkeypatch.setenv("YADE_BATCH", f"{_table(tmp_path)}:{line}")
    with pytest.raises(ValueError, match=message):
        params.read_params(DEFAULTS, argv=[])


def test_read_params_in_a_batch_job_good_row_and_unknown_column(tmp_path, monkeypatch):
    monkeypatch.setenv("YADE_BATCH", f"{_table(tmp_path)}:3")
    p = params.read_params(DEFAULTS, argv=[])
    assert p.description == "good" and p.material == "steel" and p.nParticles == 20
    unknown = _table(tmp_path, "description nParticle\nx 3\n")
    monkeypatch.setenv("YADE_BATCH", f"{unknown}:2")
    with pytest.raises(ValueError, match=r"line 2: unknown parameter 'nParticle'"):
        params.read_params(DEFAULTS, argv=[])


def test_batch_script_with_unquoted_string_fails_with_the_cell_named(tmp_path):
    """Through the real launcher, as yade-batch runs a row: the error names line, column and value,
    and no result is written."""
    import os
    import subprocess
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    table = _table(tmp_path, "description nParticles stopCriterion\nshort 10 time\n")
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"), YADE_BATCH=f"{table}:2")
    r = subprocess.run([str(root / "bin" / "yade"), "-n", "-x", str(root / "scripts" / "chain_1d.py")], env=env,
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode != 0
    assert "line 2: column stopCriterion: value 'time' is not a Python expression" in r.stdout + r.stderr, r.stdout + r.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*"))
