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


def test_the_default_contact_loop_meets_the_hex_reference():
    """The references were made on the generic path (REFERENCES' made_with); on the default,
    contactLoop='auto' (SphereContactLoop for the particle contacts), the hex assembly meets its reference
    at the same 1e-6: only the order of each particle's six force terms differs (4e-12 measured,
    tests/test_sphere_contact_loop.py). random_small is chaotic: there a reordered sum grows to 9e-6 of
    the compact deformation by the end (measured), so it is compared on the path it was made on."""
    from yade import O
    from yade.wrapper import SphereContactLoop
    regression.run_and_compare(NAME, "hex_small", vtkInterval=0.0, contactLoop="auto")
    loop = next(e for e in O.engines if isinstance(e, SphereContactLoop))
    assert not loop.dead and loop.contactCount > 0


def test_every_reference_is_covered():
    assert sorted(FAST + FULL) == sorted(regression.reference_runs(NAME))
