"""Contact history across separation (deleted interactions) and across O.save/O.load."""
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import scenes
from yade_ext import engines


def trajectory(n_steps, ids):
    from yade import O
    out = []
    for _ in range(n_steps):
        O.step()
        out.append([O.bodies[i].state.pos[0] for i in ids] + [O.bodies[i].state.vel[0] for i in ids])
    return np.array(out)


def test_history_kept_when_interaction_deleted_and_resumed():
    """Spheres collide plastically, fly apart beyond their bounding boxes (interaction deleted),
    are sent back and touch again: the new interaction resumes h0 and the permanent deformation."""
    from yade import O
    id1, id2, _ = scenes.two_sphere_collision(10.0, adhesion=False)
    while not (O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal):
        O.step()
    while O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal:
        O.step()
    law = engines.contact_law()
    assert law.countSeparated() == 1
    kept = law.separatedHistory()[0]
    assert kept.yielded and kept.maxOverlap > 0 and (kept.id1, kept.id2) == (id1, id2)
    h0, hres = kept.maxOverlap, kept.residualOverlap
    # move sphere 2 far away (beyond the bounding boxes and the Verlet distance), let the collider see it
    O.bodies[id2].state.pos = O.bodies[id1].state.pos + (3 * scenes.R, 0, 0)
    O.bodies[id1].state.vel = O.bodies[id2].state.vel = (0, 0, 0)
    for _ in range(10):
        O.step()
    assert not O.interactions.has(id1, id2)
    assert law.countSeparated() == 1
    # bring it back just short of contact with the permanent deformation
    O.bodies[id2].state.pos = O.bodies[id1].state.pos + (2 * scenes.R - hres + 1e-9, 0, 0)
    # send them back slowly: the re-contact must be on the unloading curve of the old h0
    O.bodies[id1].state.vel = (0.05, 0, 0)
    O.bodies[id2].state.vel = (-0.05, 0, 0)
    while not (O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal):
        O.step()
    O.step()
    phys = O.interactions[id1, id2].phys
    assert law.countSeparated() == 0
    assert phys.yielded and phys.maxOverlap == h0 and phys.residualOverlap == hres
    assert phys.branch in (0, 3)  # open below h_res or on the elastic unloading/reloading curve


@pytest.mark.parametrize("when", ["in_contact", "separated"])
def test_save_load_gives_same_trajectory(when, tmp_path):
    """O.save in mid-contact (or while the history sits in the law after separation), O.load, then
    continuing gives exactly the trajectory of an uninterrupted run."""
    from yade import O
    id1, id2, _ = scenes.two_sphere_collision(10.0, adhesion=True)
    O.trackEnergy = True
    while not (O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal):
        O.step()
    if when == "in_contact":
        while not O.interactions[id1, id2].phys.yielded:
            O.step()
        for _ in range(20):
            O.step()
    else:
        while O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal:
            O.step()
        O.bodies[id1].state.vel = (0.3, 0, 0)
        O.bodies[id2].state.vel = (-0.3, 0, 0)
        assert engines.contact_law().countSeparated() == 1
    path = str(tmp_path / "mid.yade.gz")
    O.save(path)
    reference = trajectory(600, (id1, id2))
    energies_ref = dict(O.energy.items())
    O.load(path)
    assert O.dt > 0
    resumed = trajectory(600, (id1, id2))
    assert_array_equal(resumed, reference)
    for k, v in dict(O.energy.items()).items():
        assert_allclose(v, energies_ref[k], rtol=1e-12, atol=1e-30)
