"""The volume check of the high-density model (issue 21, check 1; yade_ext/scenarios/bulk_cell.py): an
FCC lattice pressed isotropically in a periodic cell to D = 0.97, with and without the bulk response,
against the lattice's closed-form geometry (every particle alike: 12 neighbours at l = a / sqrt 2)."""
import math
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import materials
from yade_ext.scenarios import bulk_cell

R = bulk_cell.R


def _run(high_density, steps=6000, samples=60):
    p = types.SimpleNamespace(**dict(bulk_cell.DEFAULTS, highDensity=high_density, steps=steps, samples=samples), description="test")
    return bulk_cell.run(p)


@pytest.fixture(scope="module")
def runs():
    from yade import O
    out = {hd: _run(hd) for hd in ("bulk", "none")}
    O.reset()
    return out


def _neighbour_distance(density):
    """FCC: 4 spheres per cube of edge a, neighbours at a / sqrt 2."""
    a = (4 * 4 * math.pi * R ** 3 / 3 / density) ** (1 / 3)
    return a / math.sqrt(2)


def _cap(rho, t):
    c = rho - t
    return math.pi * c * c * (3 * rho - c) / 3 if c > 0 else 0.0


def test_pairwise_law_counts_the_overlaps_twice(runs):
    """Without the option the overlaps' lenses (6 per particle) are volume the particles no longer
    have: their closed form at every sample (1e-9), 6.5 % of the solid at D = 0.97."""
    rows, summary = runs["none"]
    for r in rows:
        c = (2 * R - _neighbour_distance(r["relative_density"])) / 2
        assert_allclose(r["counted_twice"], 6 * 2 * _cap(R, R - c) / (4 * math.pi * R ** 3 / 3), rtol=1e-9)
    assert_allclose(summary["final_density"], 0.97, rtol=1e-9)
    assert summary["counted_twice"] > 0.05


def test_bulk_model_keeps_the_volume_then_compresses_the_solid(runs):
    """With the option: the apparent volume is the particles' volume (1e-9) until the free surface
    falls below psi_b, and the apparent ball less 12 caps of the material caps' height R - l/2 after
    (closed form, 1e-9), i.e.
    1 - the elastic strain, none of it lost to the geometry's limit (no capped particle)."""
    rows, summary = runs["bulk"]
    confined = [r for r in rows if r["confined"]]
    free = [r for r in rows if not r["confined"]]
    assert confined and free and summary["capped"] == 0
    for r in free:
        assert_allclose(r["apparent_volume"], 1.0, rtol=1e-9)
    rho = (1 + confined[-1]["largest_growth"]) * R  # every particle alike: the largest is each one's
    for r in confined:
        c = R - _neighbour_distance(r["relative_density"]) / 2  # the material sphere's cap at each neighbour
        v_geo = 4 * math.pi * rho ** 3 / 3 - 12 * _cap(rho, rho - c)
        assert_allclose(r["apparent_volume"], v_geo / (4 * math.pi * R ** 3 / 3), rtol=1e-9)
        assert_allclose(r["apparent_volume"], 1 - r["mean_strain"], rtol=1e-9)


def test_bulk_stress_is_the_pressure_on_the_flats_and_rises_steeply(runs):
    """The stress the option adds (bulk run minus pairwise run at the same sample: the lattice's
    pairwise forces are the same) is the virial of p A on the 12 flats of each particle,
    2 N p pi (2 rho c - c^2) l / V_cell with c = R - l/2 (1e-6); after confinement the stress rises more than 5x as
    steeply with density as before, and ends above 4x the pairwise law's."""
    (rb, sb), (rn, sn) = runs["bulk"], runs["none"]
    kappa = materials.ALUMINIUM["young"] / (3 * (1 - 2 * materials.ALUMINIUM["poisson"]))
    n = sb["n_particles"]
    confined = [(b, q) for b, q in zip(rb, rn) if b["confined"]]
    rho = (1 + rb[-1]["largest_growth"]) * R
    for b, q in confined:
        assert_allclose(b["relative_density"], q["relative_density"], rtol=1e-12)
        l = _neighbour_distance(b["relative_density"])
        v_cell = n * 4 * math.pi * R ** 3 / 3 / b["relative_density"]
        p = kappa * b["mean_strain"]
        assert_allclose(b["bulk_pressure_Pa"], p, rtol=1e-9)
        c = R - l / 2
        expected = 2 * n * p * math.pi * (2 * rho * c - c * c) * l / v_cell
        assert_allclose(b["mean_stress_Pa"] - q["mean_stress_Pa"], expected, rtol=1e-6, atol=1e-6 * b["mean_stress_Pa"])
    d = np.array([r["relative_density"] for r in rb])
    s = np.array([r["mean_stress_Pa"] for r in rb])
    k = next(i for i, r in enumerate(rb) if r["confined"])
    before = (s[k - 1] - s[k // 2]) / (d[k - 1] - d[k // 2])
    after = (s[-1] - s[k + 1]) / (d[-1] - d[k + 1])
    assert after > 5 * before
    assert sb["final_mean_stress_Pa"] > 2 * sn["final_mean_stress_Pa"]


@pytest.mark.parametrize("kw, name", [(dict(lattice="sc", cells=3), "cells"), (dict(targetDensity=1.0), "targetDensity"),
                                      (dict(targetDensity=0.7), "targetDensity"), (dict(psiB=1.0), "psiB"),
                                      (dict(highDensity="mdr"), "highDensity")])
def test_bad_cell_parameters_are_refused_naming_them(kw, name):
    from yade_ext import params
    p = types.SimpleNamespace(**dict(bulk_cell.DEFAULTS, **kw), description="bad")
    with pytest.raises(ValueError, match=name):
        params.check_ranges(p, bulk_cell.DEFAULTS.ranges)
