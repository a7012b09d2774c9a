"""Regression of the 3D die compaction against reference_data/die_3d.

Fast subset (default run): ``qs_small`` (60 particles in a die of radius 3 R, pressed at 5 m/s to
relative density 0.62, then unloading: fill, P(D), springback); with ``--full-regression``
``impact_small`` (the same fill, one 0.5 J/g hammer stroke at 10 m/s to rest, unloading at 5 m/s).
References: ``bash tools/make_reference.sh die_3d qs_small impact_small``. The fill is part of the
run (its cache under out/die_3d/.fill_cache is keyed by every parameter it depends on, and a fill
is deterministic on one thread, so a cached fill is the fill that would be recomputed).

The eight rows of scripts/tables/die_3d.table (about 3000 particles each, from half an hour to
hours on this machine) are stored from finished runs of the rows (``bin/yade-batch`` or
``bin/yade-sweep``, one thread per row) by ``bash tools/make_reference.sh die_3d --from-out ROW``
and re-run and compared by ``bash tools/test.sh --table-regression -k table_row``, each from the
fill it started from (``fill.npz`` beside its summary, seeded into the fill cache: the cylinder rows'
fill was settled by the contact law before its tangential fix, which no code of today reproduces;
see die3d.FILL_VERSION and LAW_SOURCES). A row without a stored reference is reported as skipped with the command
that stores it.

Tolerances as for the other scenarios: the runs are deterministic on one thread (OMP_NUM_THREADS=1
in tests); scalars within rtol 1e-6, downsampled series within 1e-6 of their range. Random packings
are chaotic, so another compiler may need new references: regenerate them with the commands above
and explain why in the commit."""
import pytest

from yade_ext import regression
from yade_ext.scenarios import die3d

NAME = "die_3d"
FAST = ("qs_small",)
FULL = ("impact_small",)  # 15 s: with --full-regression (the default run checks the impact's energy balance)
TABLE = tuple(sorted(set(regression.reference_runs(NAME)) - set(FAST + FULL)))


@pytest.mark.parametrize("desc", FAST)
def test_fast_subset(desc):
    regression.run_and_compare(NAME, desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", FULL)
def test_full_set(desc):
    regression.run_and_compare(NAME, desc)


@pytest.mark.table_regression
@pytest.mark.parametrize("desc", TABLE)
def test_table_row(desc):
    if not (regression.REFERENCE_DIR / NAME / desc / "summary.json").exists():
        pytest.skip(f"no stored reference for {desc}: run the row, then bash tools/make_reference.sh {NAME} --from-out {desc}")
    stored_fill = regression.REFERENCE_DIR / NAME / desc / "fill.npz"
    if stored_fill.exists():  # the packing the row started from (see die3d.FILL_VERSION)
        die3d.seed_fill(regression.reference_runs(NAME)[desc], stored_fill)
    regression.run_and_compare(NAME, desc, quiet=True, vtkSnapshots=False)


def test_a_seeded_fill_is_the_fill_the_row_gets(tmp_path, monkeypatch):
    """seed_fill puts the stored packing where die3d.fill finds it for the row's parameters."""
    import numpy as np
    monkeypatch.setenv("YADE_EXT_OUT", str(tmp_path))
    p = regression.reference_runs(NAME)["qs_cylinder"]
    stored = regression.REFERENCE_DIR / NAME / "qs_cylinder" / "fill.npz"
    die3d.seed_fill(p, stored)
    fr = die3d.fill(p)
    with np.load(stored) as z:
        assert fr["cached"] and np.array_equal(fr["centres"], z["centres"]) and fr["top"] == float(z["top"])


def test_stored_fills_are_the_rows_fills():
    """Each stored table row keeps the fill it started from: its fill relative density (solid volume
    over the die's cross-section times the fill height, recomputed here) is the row's, and it is
    accepted for the row's parameters (seed_fill checks the fill parameters it records)."""
    import json
    import math
    import types
    import numpy as np
    from numpy.testing import assert_allclose
    runs = regression.reference_runs(NAME)
    stored = [d for d in TABLE if (regression.REFERENCE_DIR / NAME / d / "fill.npz").exists()]
    assert stored, "no stored fills"
    for desc in stored:
        d = regression.REFERENCE_DIR / NAME / desc
        with np.load(d / "fill.npz") as z:
            solid = (4 / 3 * math.pi * z["radii"] ** 3).sum()
            top = float(z["top"])
        p = runs[desc]
        area = die3d.die_geometry(p)[1]
        ref = json.loads((d / "summary.json").read_text())
        assert_allclose(solid / (area * top), ref["fill_relative_density"], rtol=1e-9, err_msg=desc)
        wrong = types.SimpleNamespace(**dict(vars(p), seed=p.seed + 1))
        with pytest.raises(ValueError, match="other fill parameters"):
            die3d.seed_fill(wrong, d / "fill.npz")


def test_every_reference_is_covered():
    """Every stored reference directory is a reference run, and the table rows are the table's."""
    assert sorted(FAST + FULL + TABLE) == sorted(regression.reference_runs(NAME))
    stored = sorted(d.name for d in (regression.REFERENCE_DIR / NAME).iterdir() if d.is_dir())
    assert set(stored) <= set(FAST + FULL + TABLE), stored
    assert len(TABLE) == 8 and die3d.FULL_TABLE in die3d.REFERENCES["tables"]
