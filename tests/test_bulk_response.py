"""The high-density bulk response (cpp/BulkResponse.hpp, ElastoPlasticAdhesiveMat.highDensity='bulk')
against an independent implementation (tests/reference_bulk.py: other formulas, brentq, forces by
finite differences of the energy), on forces on bodies; its energy balance in an impact; O.save /
O.load; the option off being the thesis's law bit for bit; bad input."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_bulk
import scenes
from yade_ext import energy, engines, materials, runner, timestep

R = 50e-6


def _bulk_engine():
    from yade import O
    return next(e for e in O.engines if e.label == engines.BULK_LABEL)


# a centre sphere with six neighbours of other sizes (two materials) and a wall under the lowest one
CLUSTER_OFFSETS = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
CLUSTER_RADII = np.array([1.0, 0.8, 1.2, 0.9, 1.1, 0.85, 1.0]) * R


PSI_AL, PSI_STEEL = 0.9, 0.6  # psi_b of the two materials: the aluminium centre is confined, some steel spheres not


def _cluster(psi_al=PSI_AL, psi_steel=PSI_STEEL, contact_loop="generic"):
    """The cluster touching (every neighbour at the sum of radii), all spheres held; returns the
    materials, sphere ids, wall id and the initial positions. With contact_loop='own' the sphere pairs
    are SphereContactLoop's (the wall then needs a groupMask of its own)."""
    from yade import O, utils
    O.reset()
    al = materials.aluminium(adhesion=False, friction=False, label="al")
    st = materials.steel(adhesion=False, friction=False, label="st")
    for m, psi in ((al, psi_al), (st, psi_steel)):
        m.highDensity = "bulk"
        m.psiB = psi
        O.materials.append(m)
    wall_mat = materials.loading_steel()
    O.materials.append(wall_mat)
    x0 = np.array([o * (CLUSTER_RADII[0] + r) if i else o for i, (o, r) in enumerate(zip(CLUSTER_OFFSETS, CLUSTER_RADII))])
    ids = []
    for i, (x, r) in enumerate(zip(x0, CLUSTER_RADII)):
        b = utils.sphere(tuple(x), float(r), material=al if i % 2 == 0 else st)
        b.state.blockedDOFs = "xyzXYZ"
        ids.append(O.bodies.append(b))
    z_wall = x0[6, 2] - CLUSTER_RADII[6]
    wid = O.bodies.append(utils.wall((0, 0, z_wall), axis=2, sense=1, material=wall_mat))
    O.bodies[wid].groupMask = 3
    O.engines = engines.standard_engines(contact_loop=contact_loop)
    O.dt = 1e-9
    return (al, st), ids, wid, x0, z_wall


def _place(ids, wid, x, z_wall):
    from yade import O
    for i, p in zip(ids, x):
        O.bodies[i].state.pos = tuple(p)
    O.bodies[wid].state.pos = (0, 0, z_wall)


def _reference():
    mats = [materials.ALUMINIUM if i % 2 == 0 else materials.STEEL for i in range(len(CLUSTER_RADII))]
    return reference_bulk.Scene(CLUSTER_RADII, [m["young"] for m in mats], [m["poisson"] for m in mats],
                                [PSI_AL if i % 2 == 0 else PSI_STEEL for i in range(len(CLUSTER_RADII))],
                                [m["yieldStress"] for m in mats], walls=[((0, 0, 0), (0, 0, 1))],
                                wall_material=(materials.STEEL["young"], materials.STEEL["poisson"], materials.LOADING_ELEMENT_YIELD_STRESS))


def test_reference_cap_volume_is_the_integral_of_its_discs():
    """The reference's closed form against quadrature (so that the comparison below rests on it)."""
    from scipy.integrate import quad
    for rho, t in ((1.0, 0.7), (1.2, -0.3), (1.0, 0.999)):
        integral = quad(lambda z: math.pi * (rho * rho - z * z), t, rho, epsabs=0, epsrel=1e-13)[0]
        assert_allclose(reference_bulk.cap_volume(rho, t), integral, rtol=1e-12)


@pytest.mark.parametrize("contact_loop", ["generic", "own"])
def test_cluster_state_and_forces_on_bodies_match_the_independent_model(contact_loop):
    """The cluster pressed step by step (every centre moved towards the centre sphere, the wall up):
    the apparent radii, confinement, free-surface ratios and strains equal the reference's history
    (1e-9), and the bulk forces on every body (the difference of O.forces with the option on and off
    at the same positions) equal -dU/dx of the reference's energy (finite differences, 1e-6 of the
    largest); they sum to zero (action and reaction) and leave the spheres without torque."""
    from yade import O
    (al, st), ids, wid, x0, z0 = _cluster(contact_loop=contact_loop)
    ref = _reference()
    steps = 60
    O.step()  # the loop sets up: with 'own' it holds the wall too (its contacts and their bulk forces)
    if contact_loop == "own":
        assert next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop").toolCount == 1
    for n in range(1, steps + 1):
        s = 1 - 0.0035 * n
        x, zw = x0 * s, z0 * s
        _place(ids, wid, x, zw)
        O.step()
        ref_state = ref.advance(x, wall_pos=[np.array([0, 0, zw])])
    eng = _bulk_engine()
    rho = np.array([eng.apparentRadius[i] for i in ids])
    act = np.array([eng.activated[i] for i in ids], bool)
    assert act[0] and not act.all(), "the test must see confined and free particles"
    assert_allclose(rho, ref.rho, rtol=1e-9)
    assert (act == ref.active).all()
    assert_allclose([eng.freeSurfaceRatio[i] for i in ids], ref_state[:, 0], rtol=1e-9, atol=1e-12)
    assert_allclose([eng.geometricVolume[i] for i in ids], ref_state[:, 1], rtol=1e-9)
    assert_allclose([eng.volumetricStrain[i] for i in ids], ref_state[:, 2], rtol=1e-9, atol=1e-15)
    assert (rho >= CLUSTER_RADII).all() and (rho > CLUSTER_RADII * (1 + 1e-4)).any(), "the apparent radii must have grown"
    f_on = np.array([O.forces.f(i) for i in ids + [wid]])
    t_on = np.array([O.forces.t(i) for i in ids])
    # the same positions with the option off: the pairwise law's forces alone
    al.highDensity = st.highDensity = "none"
    O.step()
    f_off = np.array([O.forces.f(i) for i in ids + [wid]])
    t_off = np.array([O.forces.t(i) for i in ids])
    f_bulk = f_on - f_off
    fx, fw = ref.forces(x, wall_pos=[np.array([0, 0, zw])])
    expected = np.vstack([fx, fw])
    scale = np.abs(expected).max()
    assert scale > 1e-3, "the bulk forces must be large enough to be compared"
    assert_allclose(f_bulk, expected, atol=1e-6 * scale)
    assert_allclose(f_bulk.sum(axis=0), 0, atol=1e-9 * scale)
    assert_allclose(t_on - t_off, 0, atol=1e-12 * scale * R)


def _assert_same(got, expected, atol):
    """To the last bit with 1 thread. In the 2-thread process the generic path is not bit-reproducible
    from run to run (InteractionLoop's guided chunks decide in which thread's buffer each of a body's
    contact forces lands, hence the order of its sum): within atol there."""
    if not scenes.TWO_THREAD_RUN:
        assert got == expected
    else:
        assert_allclose(np.array(got, dtype=float), np.array(expected, dtype=float), rtol=0, atol=atol)


def _assert_same_forces(got, expected):
    """_assert_same for forces: within 1e-12 of the largest with 2 threads."""
    _assert_same(got, expected, 1e-12 * np.abs(np.array(expected, dtype=float)).max())


def _impact(track=True, steps=None, save_at=None, path=None, contact_loop="generic"):
    """Two bulk spheres (Al, steel) fired at each other and at a wall fast enough to confine them;
    returns the energy series."""
    from yade import O, utils
    O.reset()
    al = materials.aluminium(adhesion=True, friction=True, label="al")
    st = materials.steel(adhesion=True, friction=True, label="st")
    for m in (al, st):
        m.highDensity = "bulk"
        m.psiB = 0.9
        O.materials.append(m)
    wall_mat = materials.loading_steel(friction=True)
    O.materials.append(wall_mat)
    a = O.bodies.append(utils.sphere((0, 0, 1.001 * R), R, material=al))
    b = O.bodies.append(utils.sphere((0.3 * R, 0, 3.2 * R), R, material=st))
    O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=1, material=wall_mat))
    O.bodies[-1].groupMask = 3  # apart from the spheres' mask (SphereContactLoop)
    O.bodies[a].state.vel = (0, 0, -150.0)
    O.bodies[b].state.vel = (0, 0, -450.0)
    O.engines = engines.standard_engines(contact_loop=contact_loop)
    O.dt = 0.05 * timestep.critical_time_step()
    O.trackEnergy = True
    e0 = energy.total()
    return e0, (a, b)


@pytest.mark.parametrize("contact_loop", ["generic", "own"])
def test_impact_confines_particles_and_closes_the_energy_balance(contact_loop):
    """Al and steel spheres with adhesion and friction, driven into a wall and into each other at
    150-450 m/s: both get confined (bulk energy stored), and kinetic + elastic + bulk + dissipated
    energy stays the initial kinetic energy within 1e-4 at every sample."""
    from yade import O
    e0, (a, b) = _impact(contact_loop=contact_loop)
    eng = _bulk_engine()
    worst, largest_bulk = 0.0, 0.0
    for _ in range(60):
        runner.run_steps(100)
        worst = max(worst, abs(energy.total() - e0) / e0)
        largest_bulk = max(largest_bulk, dict(O.energy.items()).get("bulkStored", 0.0))
    assert eng.activated[a] and eng.activated[b]
    assert largest_bulk > 1e-3 * e0, "the bulk response must take part in the balance"
    assert worst < 1e-4


def test_save_and_load_continue_identically(tmp_path):
    """O.save mid-impact, run on; O.load and run the same steps: the same positions to the last bit
    (the apparent radii and confinement flags are saved with the engine); within 1e-9 R with 2 threads
    (_assert_same: 7e-16 relative seen there on a coordinate that is ~0)."""
    from yade import O
    e0, (a, b) = _impact()
    runner.run_steps(1500)
    path = str(tmp_path / "mid.yade.gz")
    O.save(path)
    runner.run_steps(800)
    after = [tuple(O.bodies[i].state.pos) for i in (a, b)]
    rho = list(_bulk_engine().apparentRadius)
    O.load(path)
    runner.run_steps(800)
    _assert_same([tuple(O.bodies[i].state.pos) for i in (a, b)], after, 1e-9 * R)
    _assert_same(list(_bulk_engine().apparentRadius), rho, 1e-9 * R)


def test_without_the_option_the_engine_changes_nothing():
    """The same impact with highDensity='none', with and without BulkResponse in O.engines: the same
    positions to the last bit (every stored reference stays the thesis's law)."""
    from yade import O
    runs = []
    for keep in (True, False):
        _impact()
        for m in O.materials:
            if hasattr(m, "highDensity"):
                m.highDensity = "none"
        if not keep:
            O.engines = [e for e in O.engines if e.label != engines.BULK_LABEL]
        runner.run_steps(1500)
        runs.append([tuple(b.state.pos) for b in O.bodies])
    assert runs[0] == runs[1]


@pytest.mark.parametrize("attr, value, name", [("psiB", 0.0, "psiB"), ("psiB", 1.0, "psiB"), ("psiB", -0.2, "psiB"),
                                               ("psiB", float("nan"), "psiB"), ("highDensity", "volume", "highDensity")])
def test_bad_parameters_are_refused_naming_them(attr, value, name):
    m = materials.aluminium()
    with pytest.raises(ValueError, match=name):
        setattr(m, attr, value)


def test_bulk_needs_a_finite_bulk_modulus():
    with pytest.raises(ValueError, match="poisson"):
        materials.aluminium(poisson=0.5).highDensity = "bulk"


def test_two_spheres_with_different_options_stop_the_run():
    """A bulk sphere touching a sphere without the option: the run stops naming highDensity and both
    materials (a wall of any material is a rigid flat and is fine: the impact test has one)."""
    from yade import O, utils
    O.reset()
    al = materials.aluminium(label="al_bulk")
    al.highDensity = "bulk"
    other = materials.aluminium(label="al_plain")
    O.materials.append(al)
    O.materials.append(other)
    O.bodies.append(utils.sphere((0, 0, 0), R, material=al))
    O.bodies.append(utils.sphere((1.99 * R, 0, 0), R, material=other))
    O.engines = engines.standard_engines()
    O.dt = 0.1 * timestep.critical_time_step()
    with pytest.raises(RuntimeError, match="highDensity.*al_"):
        runner.run_steps(2)


def _two_touching_bulk_spheres():
    from yade import O, utils
    O.reset()
    al = materials.aluminium(label="al_bulk")
    al.highDensity = "bulk"
    O.materials.append(al)
    O.bodies.append(utils.sphere((0, 0, 0), R, material=al))
    O.bodies.append(utils.sphere((1.99 * R, 0, 0), R, material=al))


def test_bulk_option_without_its_engine_stops_the_run():
    """highDensity='bulk' in a scene whose engines lack BulkResponse would silently be the pairwise
    law: the run stops saying what to add."""
    from yade import O
    _two_touching_bulk_spheres()
    O.engines = [e for e in engines.standard_engines() if e.label != engines.BULK_LABEL]
    O.dt = 0.1 * timestep.critical_time_step()
    with pytest.raises(RuntimeError, match="BulkResponse"):
        runner.run_steps(2)


def test_bulk_engine_before_the_interaction_loop_is_refused():
    from yade import O
    from yade.wrapper import InteractionLoop
    _two_touching_bulk_spheres()
    eng = engines.standard_engines()
    bulk = next(e for e in eng if e.label == engines.BULK_LABEL)
    eng.remove(bulk)
    eng.insert(next(i for i, e in enumerate(eng) if isinstance(e, InteractionLoop)), bulk)
    O.engines = eng
    O.dt = 0.1 * timestep.critical_time_step()
    with pytest.raises(ValueError, match="after InteractionLoop"):
        runner.run_steps(2)


def _pressed_cell(scan, steps=2500):
    """64 bulk Al spheres (a jittered simple cubic lattice in a periodic cell, friction on) pressed
    isotropically from D 0.39 past confinement; BulkResponse finds its contacts by walking the
    interaction container (scan) or takes those the law recorded. Returns positions and the engine."""
    import random
    from yade import Matrix3, O, utils
    O.reset()
    O.periodic = True
    n, a = 4, 2.2 * R
    O.cell.hSize = Matrix3(n * a, 0, 0, 0, n * a, 0, 0, 0, n * a)
    mat = materials.aluminium(adhesion=False, friction=True)
    mat.highDensity = "bulk"
    mat.psiB = 0.9
    O.materials.append(mat)
    rng = random.Random(3)
    for i in range(n):
        for j in range(n):
            for k in range(n):
                O.bodies.append(utils.sphere([(x + 0.5) * a + rng.uniform(-0.1, 0.1) * R for x in (i, j, k)], R, material=mat))
    O.engines = engines.standard_engines(damping=0.3)
    _bulk_engine().scanContainer = scan
    O.dt = 0.2 * timestep.critical_time_step()
    rate = math.log(0.88 / 0.39) / 3 / (steps * O.dt)
    O.cell.velGrad = Matrix3(-rate, 0, 0, 0, -rate, 0, 0, 0, -rate)
    runner.run_steps(steps)
    return [tuple(b.state.pos) for b in O.bodies], _bulk_engine()


def test_contacts_recorded_by_the_law_give_the_walk_through_the_container():
    """BulkResponse takes the contacts the law recorded while it processed them (in the container's
    order, put back after the threads' chunks); walking the container instead must give the same
    particles to the last bit, through confinement. This file also runs in the 2-thread process, where
    the generic path itself is not bit-reproducible (InteractionLoop's guided chunks decide each
    body's force sum order; two walks differ by ~1e-15 R there): within 1e-9 R then."""
    walked, eng_walk = _pressed_cell(scan=True)
    assert not eng_walk.lawRecorded
    recorded, eng = _pressed_cell(scan=False)
    assert eng.lawRecorded, "the default path must take the law's record"
    assert eng.nActivated > 0 and eng.stored > 0, "the bulk response must act"
    _assert_same(recorded, walked, 1e-9 * R)


def _pressed_cluster_with_own_loop(scan, aluminium_off=()):
    """The cluster on SphereContactLoop pressed step by step as above; BulkResponse walks the loop's
    pairs and the container (scan) or takes what the loop and the law recorded in their passes.
    aluminium_off: the steps before which the aluminium's option is off (else on).
    Returns the forces and torques on every body after every step, the bulk forces of the loop's contacts
    and the engine."""
    from yade import O
    (aluminium, _), ids, wid, x0, z0 = _cluster(contact_loop="own")
    _bulk_engine().scanContainer = scan
    every_step = []
    for n in range(1, 61):
        s = 1 - 0.0035 * n
        _place(ids, wid, x0 * s, z0 * s)
        aluminium.highDensity = "none" if n in aluminium_off else "bulk"
        O.step()
        every_step.append([tuple(O.forces.f(i)) + tuple(O.forces.t(i)) for i in ids + [wid]])
    loop = next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop")
    return every_step, loop.contacts()["bulkForce"], _bulk_engine()


def test_contacts_recorded_by_the_contact_loop_give_the_walk_through_its_pairs():
    """In the die the particle pairs are SphereContactLoop's: it records, in its pass, what BulkResponse
    needs of each contact (and zeroes the contact's bulk force once its friction has used it), as the
    law does for the container's. The forces on every body and each contact's bulk force must equal, to
    the last bit, those of the walk through the loop's pairs, with confined and free particles (1 thread;
    see _assert_same_forces for 2)."""
    walked, bulk_walked, eng_walk = _pressed_cluster_with_own_loop(scan=True)
    assert not eng_walk.lawRecorded
    recorded, bulk_recorded, eng = _pressed_cluster_with_own_loop(scan=False)
    assert eng.lawRecorded, "the default path must take the loop's and the law's records"
    assert 0 < eng.nActivated < eng.nParticles, "the test must see confined and free particles"
    assert max(bulk_recorded) > 0, "the bulk response must act on the loop's contacts"
    _assert_same_forces(recorded, walked)
    _assert_same_forces(bulk_recorded, bulk_walked)


def test_a_material_switched_between_steps_keeps_the_loop_record_right():
    """The loop records every touching pair in its pass and BulkResponse applies the step's materials to
    that record; when a material's option is switched between steps (aluminium, whose particles are
    confined by then, off for some steps and on again; steel on throughout: BulkResponse keeps running
    and re-arms the loop) the forces must equal the walk's at every step, to the last bit with 1 thread.
    A record that carried the materials of the step it was armed in would give the confined aluminium no
    bulk force at the step it is switched on again."""
    off = set(range(25, 31))
    walked, bulk_walked, _ = _pressed_cluster_with_own_loop(scan=True, aluminium_off=off)
    recorded, bulk_recorded, eng = _pressed_cluster_with_own_loop(scan=False, aluminium_off=off)
    assert eng.lawRecorded, "after the switches the records are taken again"
    assert max(bulk_recorded) > 0
    _assert_same_forces(recorded, walked)
    _assert_same_forces(bulk_recorded, bulk_walked)


@pytest.mark.parametrize("contact_loop", ["generic", "own"])
def test_a_new_body_under_a_confined_body_id_starts_afresh(contact_loop):
    """A confined particle erased and a new sphere inserted under its id (O.bodies.insertAtId): the new
    body gets a fresh state (its own radius as apparent radius, not confined), while the other confined
    particle keeps its state."""
    from yade import O, utils
    _, (a, b) = _impact(contact_loop=contact_loop)
    eng = _bulk_engine()
    runner.run_steps(6000)
    assert eng.activated[a] and eng.activated[b]
    rho_b = eng.apparentRadius[b]
    O.bodies.erase(a)
    new = utils.sphere((0, 0, 40 * R), 0.8 * R, material=next(m for m in O.materials if m.label == "al"))
    assert O.bodies.insertAtId(new, a) == a
    O.step()
    assert eng.apparentRadius[a] == pytest.approx(0.8 * R, rel=1e-12) and not eng.activated[a]
    assert eng.activated[b] and eng.apparentRadius[b] == rho_b
