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
and re-run and compared by ``bash tools/test.sh --table-regression -k table_row``. A row without
a stored reference is reported as skipped with the command that stores it.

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
    regression.run_and_compare(NAME, desc, quiet=True, vtkSnapshots=False)


def test_every_reference_is_covered():
    """Every stored reference directory is a reference run, and the table rows are the table's."""
    assert sorted(FAST + FULL + TABLE) == sorted(regression.reference_runs(NAME))
    stored = sorted(d.name for d in (regression.REFERENCE_DIR / NAME).iterdir() if d.is_dir())
    assert set(stored) <= set(FAST + FULL + TABLE), stored
    assert len(TABLE) == 8 and die3d.FULL_TABLE in die3d.REFERENCES["tables"]
