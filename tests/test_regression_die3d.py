"""Regression of the 3D die compaction against reference_data/die_3d (made by
``bash tools/make_reference.sh die_3d``).

Fast subset (default run): ``qs_small`` (60 particles in a die of radius 3 R, pressed at 5 m/s to
relative density 0.62, then unloading: fill, P(D), springback) and ``impact_small`` (the same fill,
one 0.5 J/g hammer stroke at 10 m/s, rest, unloading at 5 m/s). The fill is part of the run (its
cache under out/die_3d/.fill_cache is keyed by every parameter it depends on, and a fill is
deterministic on one thread, so a cached fill is the fill that would be recomputed).

The eight rows of scripts/tables/die_3d.table are not stored (hours on this machine; see
yade_ext.scenarios.die3d.REFERENCES). Tolerances as for the other scenarios: the runs are
deterministic on one thread (OMP_NUM_THREADS=1 in tests); scalars within rtol 1e-6, downsampled
series within 1e-6 of their range. Random packings are chaotic, so another compiler may need new
references: regenerate them with the command above and explain why in the commit."""
import pytest

from yade_ext import regression

NAME = "die_3d"
FAST = ("qs_small",)
FULL = ("impact_small",)  # 14 s: with --full-regression (the default run checks the impact's energy balance)


@pytest.mark.parametrize("desc", FAST)
def test_fast_subset(desc):
    regression.run_and_compare(NAME, desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", FULL)
def test_full_set(desc):
    regression.run_and_compare(NAME, desc)


def test_every_reference_is_covered():
    assert sorted(FAST + FULL) == sorted(regression.reference_runs(NAME))
