"""StateArrays (C++): the kinetic energy at the force step and body positions used by the
scenarios' sampling, against the body-by-body Python sums and a closed form."""
import math
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import energy, runner
from yade_ext.scenarios import die3d


def _impact_scene_in_motion(contact_loop="generic"):
    """A 60-particle 3D impact scene (clumped punches, blocked DOFs, facets, boxes) with random
    particle velocities and spins, some steps on: contact forces on everything. On the generic path
    (every contact in O.interactions) unless contact_loop='own'."""
    from yade import O
    p = types.SimpleNamespace(**dict(die3d.DEFAULTS, mode="impact", nParticles=60, dieRadius=3.0, quiet=True, vtkSnapshots=False,
                                     contactLoop=contact_loop))
    h = die3d.build(p, die3d.fill(p))
    rng = np.random.default_rng(3)
    for i in h["ids"]:
        O.bodies[i].state.vel = tuple(rng.normal(0, 1.0, 3))
        O.bodies[i].state.angVel = tuple(rng.normal(0, 1e4, 3))
    O.bodies[h["upper"]["id"]].state.vel = (0, 0, -3.0)
    runner.run_steps(400)
    return h


def test_kinetic_on_step_equals_the_python_sum_with_clumps_and_blocked_dofs():
    from yade import O
    h = _impact_scene_in_motion()
    assert O.bodies[h["upper"]["id"]].isClump and O.bodies[h["upper"]["id"]].state.blockedDOFs
    assert max(O.forces.f(i).norm() for i in h["ids"]) > 0
    assert_allclose(energy.kinetic_on_step(), energy.kinetic_on_step_python(O), rtol=1e-13)


def test_kinetic_on_step_of_free_bodies_is_the_closed_form():
    """No contact, no force: 1/2 m v^2 + 1/2 I w^2 exactly (I = 2/5 m r^2 of a sphere); a
    non-dynamic body does not count."""
    from yade import O, utils
    from yade_ext import materials
    m = materials.aluminium()
    O.materials.append(m)
    a = utils.sphere((0, 0, 0), 1e-4, material=m)
    b = utils.sphere((1, 0, 0), 2e-4, material=m)
    c = utils.sphere((2, 0, 0), 1e-4, material=m, fixed=True)
    O.bodies.append([a, b, c])
    a.state.vel, a.state.angVel = (1.0, -2.0, 0.5), (100.0, 0.0, -30.0)
    b.state.vel, b.state.angVel = (0.0, 3.0, 0.0), (0.0, 50.0, 0.0)
    c.state.vel = (5.0, 0, 0)
    O.dt = 1e-9
    O.engines = O.engines[:1]  # ForceResetter only: no motion, zero forces
    runner.run_steps(1)
    expect = 0.0
    for body in (a, b):
        r, mass = body.shape.radius, 4 / 3 * np.pi * body.shape.radius ** 3 * 2700
        expect += 0.5 * mass * body.state.vel.squaredNorm() + 0.5 * 0.4 * mass * r ** 2 * body.state.angVel.squaredNorm()
    assert_allclose(energy.kinetic_on_step(), expect, rtol=1e-12)


def test_positions_are_the_bodies_positions_and_bad_ids_are_named():
    from yade import O
    from yade.wrapper import StateArrays
    h = _impact_scene_in_motion()
    ids = list(h["ids"])[::-1]
    pos = np.frombuffer(StateArrays.positions(ids), dtype=np.float64).reshape(-1, 3)
    assert_allclose(pos, [tuple(O.bodies[i].state.pos) for i in ids], rtol=0, atol=0)
    with pytest.raises(ValueError, match=r"ids\[1\]=999999 is not a body"):
        StateArrays.positions([ids[0], 999999])


def test_translational_kinetic_is_the_body_by_body_sum_and_bad_ids_are_named():
    """The stroke-end test's sum (die3d._elements_released): 1/2 m v.v over the ids given, in
    numpy from the bodies' masses and velocities; rotation does not count."""
    from yade import O
    from yade.wrapper import StateArrays
    h = _impact_scene_in_motion()
    ids = list(h["ids"])
    mass = np.array([O.bodies[i].state.mass for i in ids])
    vel = np.array([tuple(O.bodies[i].state.vel) for i in ids])
    assert np.abs(vel).max() > 0
    assert_allclose(StateArrays.translationalKinetic(ids), 0.5 * np.sum(mass * np.sum(vel ** 2, axis=1)), rtol=1e-13)
    assert StateArrays.translationalKinetic([]) == 0.0
    with pytest.raises(ValueError, match=r"ids\[2\]=-1 is not a body"):
        StateArrays.translationalKinetic(ids[:2] + [-1])


def test_rotational_kinetic_is_half_w_I_w_in_the_principal_frame():
    """The stroke-end test's rotational sum: for spinning spheres 1/2 I |w|^2, and for a body with an
    anisotropic inertia turned by a quaternion, 1/2 w'.diag(I) w' with w' = R^T w computed here
    from the rotation matrix (numpy), not from the quaternion arithmetic of the C++."""
    from yade import O, utils
    from yade.wrapper import StateArrays
    from yade import Quaternion, Vector3
    ids = [O.bodies.append(utils.sphere((3 * i * 1e-4, 0, 0), 1e-4)) for i in range(3)]
    rng = np.random.default_rng(5)
    for i in ids:
        O.bodies[i].state.angVel = tuple(rng.standard_normal(3) * 1e3)
    expected = sum(0.5 * O.bodies[i].state.inertia[0] * O.bodies[i].state.angVel.squaredNorm() for i in ids)
    assert_allclose(StateArrays.rotationalKinetic(ids), expected, rtol=1e-13)
    b = O.bodies[ids[0]]
    b.state.inertia = (1.0, 2.0, 5.0)
    b.state.ori = Quaternion(Vector3(1, 2, 3).normalized(), 0.7)
    b.state.angVel = (0.3, -1.1, 2.0)
    axis, angle = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0), 0.7
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rm = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K  # Rodrigues
    w_local = Rm.T @ np.array([0.3, -1.1, 2.0])
    one = 0.5 * np.dot(w_local ** 2, [1.0, 2.0, 5.0])
    assert_allclose(StateArrays.rotationalKinetic([ids[0]]), one, rtol=1e-12)
    with pytest.raises(ValueError, match=r"ids\[1\]=-1 is not a body"):
        StateArrays.rotationalKinetic([ids[0], -1])


def test_reported_kinetic_energy_leaves_out_a_kinematic_body():
    """A box moved at an imposed 1 m/s (non-dynamic, 1 kg, like the quasi-static punch) beside a
    free sphere: YADE's tracker counts the box's 1/2 m v^2 = 0.5 J, which no contact ever
    received; the energies the summaries report (energy.energies) hold the sphere's alone, the
    closed form 1/2 m v^2."""
    from yade import O, utils
    from yade.wrapper import ForceResetter, NewtonIntegrator
    from yade_ext import materials
    m = materials.aluminium()
    O.materials.append(m)
    sphere = utils.sphere((0, 0, 0), 1e-4, material=m)
    box = utils.box((1, 0, 0), (0.1, 0.1, 0.1), material=m, fixed=True)
    O.bodies.append([sphere, box])
    box.state.mass, box.state.vel = 1.0, (0, 0, -1.0)
    sphere.state.vel = (2.0, 0, 0)
    O.engines = [ForceResetter(), NewtonIntegrator(damping=0)]
    O.trackEnergy, O.dt = True, 1e-9
    runner.run_steps(3)
    sphere_ke = 0.5 * (4 / 3 * np.pi * 1e-12 * m.density) * 4.0
    assert_allclose(energy.tracker_energies()["kinetic"], 0.5 + sphere_ke, rtol=1e-12)
    assert_allclose(energy.energies()["kinetic"], sphere_ke, rtol=1e-12)
    assert_allclose(energy.total(), sphere_ke, rtol=1e-12)


def _contact_stats_python(ids, radii):
    """(largest overlap / radius, particle contacts) by a Python loop over the interactions (what
    the 3D sample computed before StateArrays.contactStats): r is the smaller radius of the pair,
    infinite for a non-particle."""
    from yade import O
    nb = len(O.bodies)
    rad = np.full(nb, np.inf)
    rad[ids] = radii
    is_particle = np.zeros(nb, dtype=bool)
    is_particle[ids] = True
    max_ov, n_pp = 0.0, 0
    for I in O.interactions:
        if not I.isReal:
            continue
        d = I.geom.penetrationDepth
        r = min(rad[I.id1], rad[I.id2])
        if d / r > max_ov:
            max_ov = d / r
        if is_particle[I.id1] and is_particle[I.id2] and d > 0:
            n_pp += 1
    return max_ov, n_pp


def test_contact_stats_equal_the_python_loop_on_a_3d_scene_in_motion():
    """The 3D sample's largest overlap / radius and particle-contact count (C++ contactStats) are
    exactly those of the Python loop over the interactions (sphere-sphere, sphere-facet, sphere-box)."""
    from yade.wrapper import StateArrays
    h = _impact_scene_in_motion()
    max_ov, n_pp = StateArrays.contactStats(h["ids"], h["radii"].tolist())
    assert n_pp > 0 and max_ov > 0
    assert (max_ov, n_pp) == _contact_stats_python(h["ids"], h["radii"])


def _own_contacts():
    from yade import O
    return next(e for e in O.engines if e.__class__.__name__ == "SphereContactLoop").contacts()


def test_contact_stats_and_stress_traces_count_the_contacts_of_our_loop():
    """With SphereContactLoop the particle pairs are not in the interaction container: contactStats and
    stressTraces read them from the loop. Checked against Python sums over O.interactions, which lists
    them too (put in when Python reads it: yade_ext/interactions_view.py) and where the C++ must then skip
    them (Love-Weber, sigma = -(3 / 4 pi r^3) sum f (x_c - x) on body 1, + on body 2); the overlaps
    against the loop's contacts()."""
    from yade import O
    from yade.wrapper import StateArrays
    h = _impact_scene_in_motion("own")
    ids, radii = h["ids"], h["radii"]
    c = _own_contacts()
    assert len(c["id1"]) > 20
    rad = dict(zip(ids, radii))
    # its contacts with the punches and walls too (a tool first: not a particle, an infinite radius here)
    expect_ov = max(list(c["overlap"] / np.minimum([rad.get(a, np.inf) for a in c["id1"]], [rad[b] for b in c["id2"]]))
                    + [I.geom.penetrationDepth / min(rad.get(I.id1, np.inf), rad.get(I.id2, np.inf)) for I in O.interactions if I.isReal])
    n_pp = sum(1 for a, ov in zip(c["id1"], c["overlap"]) if ov > 0 and a in rad)
    assert n_pp == sum(1 for I in O.interactions if I.isReal and I.id1 in rad and I.id2 in rad and I.geom.penetrationDepth > 0)
    max_ov, n = StateArrays.contactStats(ids, radii.tolist())
    assert n == n_pp
    assert_allclose(max_ov, expect_ov, rtol=1e-14)  # the same division of the same numbers
    trace = {i: 0.0 for i in ids}
    terms = [(I.id1, I.id2, np.array(I.phys.normalForce) + np.array(I.phys.shearForce), np.array(I.geom.contactPoint))
              for I in O.interactions if I.isReal]
    for a, b, f, cp in terms:
        for body, sign in ((a, -1.0), (b, 1.0)):
            if body in trace:
                x = np.array(O.bodies[body].state.pos)
                trace[body] += sign * 3 / (4 * math.pi * rad[body] ** 3) * np.dot(f, cp - x)
    got = np.frombuffer(StateArrays.stressTraces(ids), dtype=np.float64)
    expect = np.array([trace[i] for i in ids])
    assert np.count_nonzero(expect) > len(ids) // 2
    assert_allclose(got, expect, rtol=1e-10, atol=1e-10 * np.abs(expect).max())


def test_contact_stats_of_a_hand_made_packing():
    """Spheres of radius R, R and R/2 on a line, overlapping by 0.1 R and by 0.1 R (= 0.2 of the
    small one), the first also against a wall by 0.05 R: largest overlap / radius 0.2, two particle
    contacts (the wall's does not count); bad input is named."""
    from yade import O, utils
    from yade.wrapper import StateArrays
    from yade_ext import engines, materials
    R = 1e-4
    m = materials.aluminium()
    O.materials.append(m)
    a = utils.sphere((0, 0, 0), R, material=m)
    b = utils.sphere((1.9 * R, 0, 0), R, material=m)
    c = utils.sphere((1.9 * R + 1.4 * R, 0, 0), 0.5 * R, material=m)
    wall = utils.wall(-0.95 * R, axis=0, material=m)
    ids = O.bodies.append([a, b, c])
    O.bodies.append(wall)
    O.engines = engines.standard_engines()
    O.dt = 1e-15
    runner.run_steps(1)
    max_ov, n_pp = StateArrays.contactStats(ids, [R, R, 0.5 * R])
    assert_allclose(max_ov, 0.2, rtol=1e-9)
    assert n_pp == 2
    with pytest.raises(ValueError, match="radii has 2 entries, ids 3"):
        StateArrays.contactStats(ids, [R, R])
    with pytest.raises(ValueError, match=r"radii\[1\]=0.* must be > 0"):
        StateArrays.contactStats(ids, [R, 0.0, R])
    with pytest.raises(ValueError, match=r"ids\[0\]=12345 is not a body"):
        StateArrays.contactStats([12345], [R])


def test_stress_traces_are_those_of_body_stress_tensors_on_a_3d_scene_in_motion():
    """The 3D sample's per-particle stress traces (C++ stressTraces) are YADE's
    utils.bodyStressTensors' traces, bit for bit (same terms, same interaction order), on a scene
    with sphere, facet and box contacts."""
    from yade import utils
    from yade.wrapper import StateArrays
    h = _impact_scene_in_motion()
    stress = utils.bodyStressTensors()
    expect = np.array([stress[i][0, 0] + stress[i][1, 1] + stress[i][2, 2] for i in h["ids"]])
    got = np.frombuffer(StateArrays.stressTraces(h["ids"]), dtype=np.float64)
    assert np.count_nonzero(expect) > len(h["ids"]) // 2
    np.testing.assert_array_equal(got, expect)


def test_stress_trace_of_a_sphere_pressed_by_two_neighbours_is_the_closed_form():
    """A sphere of radius R between two equal spheres on the z axis, both overlapping it by 0.01 R
    (held in place, one step): each pushes it with the contact's normal force F at the contact point,
    midway between the centres (lever arm l = 0.995 R), so its mean stress is -tr(sigma)/3 =
    2 F l / (3 V), V = 4/3 pi R^3 (Love-Weber, YADE's sign: tension > 0); the outer spheres carry
    one contact each, F l / (3 V); bad input is named."""
    from yade import O, utils
    from yade.wrapper import StateArrays
    from yade_ext import engines, materials
    R = 1e-4
    m = materials.aluminium()
    O.materials.append(m)
    d = 1.99 * R
    spheres = [utils.sphere((0, 0, z), R, material=m, fixed=True) for z in (-d, 0.0, d)]
    ids = O.bodies.append(spheres)
    O.engines = engines.standard_engines()
    O.dt = 1e-15
    runner.run_steps(1)
    forces = [O.interactions[ids[1], j].phys.normalForce.norm() for j in (ids[0], ids[2])]
    assert_allclose(forces[0], forces[1], rtol=1e-12) and forces[0] > 0
    F = forces[0]
    mean_stress = -np.frombuffer(StateArrays.stressTraces(ids), dtype=np.float64) / 3.0
    one = F * (d / 2) / (3 * 4 / 3 * np.pi * R ** 3)
    assert_allclose(mean_stress, [one, 2 * one, one], rtol=1e-12)
    with pytest.raises(ValueError, match=r"ids\[1\]=999 is not a body"):
        StateArrays.stressTraces([ids[0], 999])
