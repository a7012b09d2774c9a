"""The contact history's lifecycle: it belongs to a pair of bodies and dies with either of them;
it survives separation, O.interactions.erase/clear, O.save/O.load and (through
engines.replace_engines) a new engine list. contact-law.md, 'History across separation'."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import engines, loading_path, materials

AL = materials.ALUMINIUM
R = 50e-6
PAIR = ref.pair_from_materials(R, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"], AL["yieldStress"])


def _two_spheres(mat=None, ids=None):
    """Two fixed spheres on the x axis, far apart; optionally at given ids (insertAtId)."""
    from yade import O, utils
    if mat is None:
        mat = materials.aluminium(adhesion=False, friction=False)
        O.materials.append(mat)
    b1 = utils.sphere((0, 0, 0), R, material=mat, fixed=True)
    b2 = utils.sphere((10 * R, 0, 0), R, material=mat, fixed=True)
    if ids is None:
        return O.bodies.append([b1, b2]), mat
    return [O.bodies.insertAtId(b, i) for b, i in zip((b1, b2), ids)], mat


def _set_overlap(id1, id2, h):
    from yade import O
    O.bodies[id2].state.pos = O.bodies[id1].state.pos + (2 * R - h, 0, 0)
    O.step()
    return O.interactions[id1, id2].phys if O.interactions.has(id1, id2) and O.interactions[id1, id2].isReal else None


def _load_and_separate(id1, id2, h_max, n=50):
    for h in np.linspace(0, h_max, n):
        _set_overlap(id1, id2, h)
    _set_overlap(id1, id2, -0.5 * R)   # opened: interaction deleted, history kept
    _set_overlap(id1, id2, -8 * R)     # far beyond the bounding boxes


def _setup():
    from yade import O
    (id1, id2), mat = _two_spheres()
    O.engines = engines.standard_engines(integrator=False)
    O.dt = 1e-9
    return id1, id2, mat


def test_history_dies_with_the_bodies_when_ids_are_reused():
    """After O.bodies.clear() a new pair with the old ids is virgin: at 3 h_y it loads plastically
    (F = Fp(3 h_y)), not on the unloading curve of the old h0 = 9 h_y (which gives 0 there)."""
    from yade import O
    id1, id2, mat = _setup()
    _load_and_separate(id1, id2, 9 * PAIR.hy)
    law = engines.contact_law()
    assert law.countSeparated() == 1
    O.bodies.clear()
    (n1, n2), _ = _two_spheres(mat)
    assert (n1, n2) == (id1, id2)
    for h in np.linspace(0, 3 * PAIR.hy, 30):
        phys = _set_overlap(n1, n2, h)
    assert_allclose(phys.normalForce.norm(), ref.plastic(PAIR, 3 * PAIR.hy), rtol=1e-9)
    assert phys.maxOverlap == pytest.approx(3 * PAIR.hy, rel=1e-12)


def test_history_dies_with_an_erased_body_replaced_at_its_id():
    """Erase sphere 2 and insert a new sphere at its id (O.bodies.insertAtId): virgin contact;
    the old history was purged."""
    from yade import O, utils
    id1, id2, mat = _setup()
    _load_and_separate(id1, id2, 9 * PAIR.hy)
    O.bodies.erase(id2)
    law = engines.contact_law()
    assert law.countSeparated() == 0 and law.countHistory() == 0
    assert O.bodies.insertAtId(utils.sphere((10 * R, 0, 0), R, material=mat, fixed=True), id2) == id2
    for h in np.linspace(0, 3 * PAIR.hy, 30):
        phys = _set_overlap(id1, id2, h)
    assert_allclose(phys.normalForce.norm(), ref.plastic(PAIR, 3 * PAIR.hy), rtol=1e-9)


def test_recorder_ignores_the_history_of_an_erased_partner():
    """ParticleRecorder counts a separated contact's permanent deformation h_res for both bodies;
    once the partner is erased the survivor's deformation is 0 (before: h_res counted as a
    contact with a flat body)."""
    from yade import O
    from yade.wrapper import ParticleRecorder
    (id1, id2), mat = _two_spheres()
    rec = ParticleRecorder(ids=[id1], iterPeriod=1)
    O.engines = engines.standard_engines(extra=[rec], integrator=False)
    O.dt = 1e-9
    _load_and_separate(id1, id2, 9 * PAIR.hy)
    hres = ref.residual(PAIR, 9 * PAIR.hy)
    def last_deformation():
        return np.frombuffer(rec.rawBytes(), dtype=np.float64).reshape(-1, 1, 10)[-1, 0, 9]
    assert_allclose(last_deformation(), 0.5 * hres, rtol=1e-9)     # half of a sphere-sphere contact
    O.bodies.erase(id2)
    O.step()
    assert last_deformation() == 0.0


@pytest.mark.parametrize("how", ["erase", "clear"])
def test_history_survives_interaction_erase_and_clear(how):
    """O.interactions.erase(i, j) / clear() mid-contact (plastic, h0 = 5 h_y): the next contact
    resumes h0, so at 4 h_y the force is on the unloading curve Fu(h0, 4 h_y), not Fp(4 h_y)."""
    from yade import O
    id1, id2, _ = _setup()
    for h in np.linspace(0, 5 * PAIR.hy, 50):
        _set_overlap(id1, id2, h)
    if how == "erase":
        O.interactions.erase(id1, id2)
    else:
        O.interactions.clear()
    phys = _set_overlap(id1, id2, 4 * PAIR.hy)
    Fu, a = ref.unloading(PAIR, 5 * PAIR.hy, 4 * PAIR.hy)
    assert phys.maxOverlap == pytest.approx(5 * PAIR.hy, rel=1e-12)
    assert_allclose(phys.normalForce.norm(), Fu, rtol=1e-9)
    assert Fu < 0.9 * ref.plastic(PAIR, 4 * PAIR.hy)


def test_replace_engines_keeps_the_separated_history():
    """engines.replace_engines: the new Law2 adopts the old one's history (a bare O.engines = ...
    with a new law does not, and says so in the log)."""
    from yade import O
    id1, id2, _ = _setup()
    _load_and_separate(id1, id2, 5 * PAIR.hy)
    engines.replace_engines(engines.standard_engines(integrator=False))
    assert engines.contact_law().countSeparated() == 1
    phys = _set_overlap(id1, id2, 4 * PAIR.hy)
    assert_allclose(phys.normalForce.norm(), ref.unloading(PAIR, 5 * PAIR.hy, 4 * PAIR.hy)[0], rtol=1e-9)
    O.engines = engines.standard_engines(integrator=False)
    assert engines.contact_law().countSeparated() == 0


@pytest.mark.parametrize("h_max_over_hy", [0.5, 4.0])
def test_adhesion_work_across_separation_and_recontact(h_max_over_hy):
    """Adhesive pair: load (elastic, or plastic), unload, separate beyond the bounding boxes,
    reload, separate. The work done on the contact (trapezoid of the force on the moving sphere)
    equals stored + plastic + adhesion work at every step (1e-6 of the largest work): the first step
    of a re-contact starts at h = 0 with Fad = 0, not from the gap at which the pair separated."""
    from yade import O
    pair = ref.pair_from_materials(R, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], 0.5, 0.5)
    h_max = h_max_over_hy * pair.hy
    n = 2000
    # fine steps while in contact; jumps only while apart (through h = 0 exactly, where F = 0)
    legs = [np.linspace(0, h_max, n), np.linspace(h_max, 0, n)[1:], [-0.3 * R], np.full(5, -4 * R), [-0.3 * R],
            np.linspace(0, 1.5 * h_max, n), np.linspace(1.5 * h_max, 0, n)[1:], [-0.3 * R]]
    h = np.concatenate(legs)
    mat = materials.aluminium(adhesion=True, friction=False)
    rec = loading_path.drive_pair(h, "sphere", mat, mat, R, R)
    dx = -np.diff(h)
    work = np.concatenate([[0.0], np.cumsum(-0.5 * (rec["Fx2"][1:] + rec["Fx2"][:-1]) * dx)])
    accounted = rec["elastic"] + rec["plastic"] + rec["adhesion"]
    live = rec["exists"] > 0
    scale = np.max(np.abs(work))
    assert np.count_nonzero(np.diff(live.astype(int)) == 1) == 2          # two separate contacts
    assert_allclose(accounted[live], work[live], rtol=0, atol=1e-6 * scale)
    e = dict(O.energy.items())
    assert_allclose(e["adhesionWork"] + e.get("plasticDissipation", 0.0), work[-1], rtol=0, atol=1e-6 * scale)
