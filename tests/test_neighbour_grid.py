"""The neighbour list of SphereContactLoop (cpp/NeighbourGrid.hpp, through yade_ext._contact_law):
every pair closer than r_a + r_b + skin, against a brute-force numpy search, and its order along a
Morton curve of the pairs' midpoints computed here bit by bit (not with the C++'s bit spreading)."""
import numpy as np
import pytest

from scenes import morton_bit_loop as morton
from yade_ext import _contact_law as law


def brute_force(pos, radii, skin):
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
    reach = radii[:, None] + radii[None, :] + skin
    a, b = np.nonzero(np.triu(d < reach, k=1))
    return set(zip(a.tolist(), b.tolist()))


@pytest.mark.parametrize("n, spread, skin", [(300, 12.0, 0.3), (500, 6.0, 0.1), (50, 200.0, 1.0), (2, 1.0, 0.0)])
def test_pairs_are_the_brute_force_pairs_in_morton_order(n, spread, skin):
    rng = np.random.default_rng(n)
    pos = rng.uniform(0, spread, (n, 3))
    radii = rng.uniform(0.5, 1.0, n)
    pairs = law.pairsWithin([tuple(p) for p in pos], radii.tolist(), skin, 1.0)
    assert len(pairs) == len(set(pairs))
    assert set(pairs) == brute_force(pos, radii, skin)
    lo = pos.min(axis=0)
    keys = [(morton(np.floor((0.5 * (pos[a] + pos[b]) - lo) / 1.0)), a, b) for a, b in pairs]
    assert keys == sorted(keys)


def test_morton_key_interleaves_x_y_z():
    for cell in [(0, 0, 1), (1, 0, 0), (5, 9, 3), (2 ** 21 - 1, 0, 7)]:
        assert law.mortonKey(*cell) == morton(cell)
