"""The 3D die with the high-density option (issue 21, check 3 at a small size): 60 particles in a 3 R
cylinder pressed at 10 m/s to D = 0.78 with and without the bulk response (psi_b = 0.9, so that the
particles are confined at this density), unloading included (observed: 2.1 GPa against 0.29 GPa,
every particle confined, energy balance 9.7e-7 against 3.5e-7 without. A first version of the model,
whose new contacts removed a finite cap at once, gave 5.3e-5 here and 3.4e-2 on 300 particles pressed
to 0.95: the bound below catches it). The bulk run keeps its energy
balance (the bulk response's stored energy booked), confines particles, keeps them inside the die,
and presses harder at equal density than the pairwise law alone; the fill (elastic, before the
option acts) is the same."""
import types

import numpy as np

import pytest

from yade_ext.scenarios import die3d

CASE = dict(nParticles=60, dieRadius=3.0, targetDensity=0.78, punchSpeed=10.0, psiB=0.9, quiet=True, vtkSnapshots=False)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for hd in ("none", "bulk"):  # the bulk run last: its scene stays in O
        p = types.SimpleNamespace(**dict(die3d.DEFAULTS, highDensity=hd, **CASE))
        h, series, _, summary = die3d.run(p)
        out[hd] = summary
        if hd == "bulk":
            from yade import O
            out["bulk_positions"] = np.array([tuple(O.bodies[i].state.pos) for i in h["ids"]]), h["radii"], h["profile"]
    return out


@pytest.mark.slow
def test_bulk_run_confines_particles_and_keeps_its_energy_balance(runs):
    s = runs["bulk"]
    assert s["completed"]
    assert s["bulk_confined_fraction"] > 0.1
    assert s["bulk_capped"] == 0
    assert s["energy_balance_rel_error"] < 1e-5
    assert "bulkStored" in s["energies_final_J"]


@pytest.mark.slow
def test_same_fill_and_a_harder_press_with_the_bulk_response(runs):
    b, n = runs["bulk"], runs["none"]
    assert b["fill_relative_density"] == n["fill_relative_density"]
    assert b["max_upper_punch_pressure_Pa"] > 2 * n["max_upper_punch_pressure_Pa"]
    assert "bulk_confined_fraction" not in n


def test_particles_stay_in_the_die(runs):
    """Every particle of the bulk run inside the die's profile at the end up to an overlap with its
    facets of 0.1 R (the bound of the containment test without the option): the facets take the bulk
    forces too."""
    from yade_ext import dies
    R = die3d.DEFAULTS["radius"]
    pos, r, profile = runs["bulk_positions"]
    wall_overlap = -(dies.signed_distance(pos[:, :2], profile) - r).min()
    assert wall_overlap < 0.1 * R
    assert runs["bulk"]["largest_overlap_over_radius"] < 1.0


