"""Regression of the 2D assemblies against reference_data/assembly_2d (made by
``bash tools/make_reference.sh assembly_2d``).

Fast subset (default run): ``hex_small`` (a 8-radii wide, 8-row hexagonal assembly: the lattice,
wall forces and shock cycles of the hex case) and ``random_small`` (16 random particles with
friction and adhesion: rearrangement, sliding, adhesive contacts and their history); together ~2 s.
The six rows of scripts/tables/assembly_paper_d.table (hex, random, random_friction,
random_adhesion, random_friction_adhesion, nonhomog; ~4 min on one thread) run with
``bash tools/test.sh --full-regression``.

Tolerances (yade_ext.regression.compare_run): the runs are deterministic on one thread (the tests
run with OMP_NUM_THREADS=1), so differences can only come from floating-point differences between
builds: scalars within rtol 1e-6, downsampled series within 1e-6 of their range. The random
assemblies are chaotic (collisions amplify round-off), so a different compiler or library may need
new references: regenerate them with the command above and explain why in the commit."""
import pytest

from yade_ext import regression

NAME = "assembly_2d"
FAST = ("hex_small", "random_small")
FULL = ("hex", "random", "random_friction", "random_adhesion", "random_friction_adhesion", "random_friction_spring",
        "random_friction_adhesion_spring", "nonhomog")


def run_and_compare(desc):
    # no ParaView files in tests (run() only writes them when given a directory anyway)
    regression.run_and_compare(NAME, desc, vtkInterval=0.0)


@pytest.mark.parametrize("desc", FAST)
def test_fast_subset(desc):
    run_and_compare(desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", FULL)
def test_full_set(desc):
    run_and_compare(desc)


def test_every_reference_is_covered():
    assert sorted(FAST + FULL) == sorted(regression.reference_runs(NAME))
