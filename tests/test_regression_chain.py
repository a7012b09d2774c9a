"""Regression of the 1D chain against reference_data/chain_1d (made by tools/make_reference.sh).

Fast subset (default run): Paper A's default chain and the al_voids row — the homogeneous case
every other result builds on, and the row most sensitive to the contact history (gap closure,
resumed contacts); together ~10 s. The other rows run with ``tools/test.sh --full-regression``.

Tolerances (yade_ext.regression.compare_run): the runs are deterministic on one thread, so
differences can only come from floating-point differences between builds: scalars within rtol 1e-6,
downsampled series within 1e-6 of their range."""
import pytest

from yade_ext import regression

FAST = ("paperA_default", "al_voids")
SLOW = ("al_voids",)  # 12 s on the project's machine: with --slow


def _rows():
    return sorted(regression.reference_runs("chain_1d"))


def run_and_compare(desc):
    regression.run_and_compare("chain_1d", desc)


@pytest.mark.parametrize("desc", [pytest.param(d, marks=pytest.mark.slow) if d in SLOW else d for d in FAST])
def test_fast_subset(desc):
    run_and_compare(desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", ["al", "steel", "al_steel_half", "al_adhesion", "al_sizes", "al_random_steel", "combined"])
def test_full_set(desc):
    assert desc in _rows()
    run_and_compare(desc)


def test_the_default_contact_loop_meets_the_reference():
    """The references were made on the generic path (REFERENCES' made_with); the default, contactLoop='auto',
    runs the chain's particle contacts on SphereContactLoop. Each particle has two contacts, so its forces
    are the same sum in either order: Paper A's chain meets its reference at the same 1e-6."""
    from yade import O
    from yade.wrapper import SphereContactLoop
    summary, _ = regression.run_and_compare("chain_1d", "paperA_default", contactLoop="auto")
    loop = next(e for e in O.engines if isinstance(e, SphereContactLoop))
    assert not loop.dead and loop.genericBecause == "" and loop.particleCount == regression.reference_runs("chain_1d")["paperA_default"].nParticles


def test_every_reference_is_covered():
    full = ["al", "steel", "al_steel_half", "al_adhesion", "al_sizes", "al_random_steel", "combined"]
    assert sorted(FAST + tuple(full)) == _rows()
