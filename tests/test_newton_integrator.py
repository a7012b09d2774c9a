"""YADE's NewtonIntegrator as yade_ext builds it: patch 0004 (tools/yade-patches/) makes it read each body's
memory ahead and add its energy terms by index, and claims to change no result.

- Against a stored reference made before the patch (reference_data/integrator/, by
  tools/make_integrator_reference.sh): the same states and energy terms over a range of settings
  (damping, gravity damped or not, split kinetic energy, a mask; blocked DOFs, undamped bodies, a
  moving kinematic tool, contacts with friction and adhesion) and on clumps, a periodic cell and an
  aspherical body, which it now serves too.
- Within one build: every prefetchDistance (none, 1, 8, beyond the scene) gives the same bits, with
  erased bodies leaving empty slots in the container.
- Apart from YADE: the leapfrog's closed form for a free body, and the kinetic energy term against the
  sum over the bodies computed here."""
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import integrator_scenes as sc
import scenes
from yade_ext import engines, materials

R = sc.R
REFERENCE = Path(__file__).resolve().parent.parent / "reference_data" / "integrator"


def _reference(name):
    with np.load(REFERENCE / "newton_integrator.npz") as z:
        states = z[name]
    return states, json.loads((REFERENCE / "newton_integrator.json").read_text())["energies"][name]


def _start():
    """The box's stored radii, velocities and spins (not drawn again: another numpy may draw others)."""
    with np.load(REFERENCE / "newton_integrator.npz") as z:
        return z["box:start"]


def _assert_same(states, energies, ref_states, ref_energies):
    """Within 1e-9 of each quantity's scale: on one thread and this machine the bits are the same, but
    another processor's libm, or two threads' sums of the contact forces, round differently. Measured:
    every seventh sphere's position moved by one ulp gives at most 4e-14 of the scale after the 300
    steps, so the box is not chaotic enough over them to carry a last bit to 1e-9 (session 21)."""
    assert energies.keys() == ref_energies.keys()
    assert states.shape == ref_states.shape
    for col in range(0, 12, 3):  # pos, vel, angVel, then the quaternion's first three (its fourth below)
        block = ref_states[:, col:col + 3]
        assert_allclose(states[:, col:col + 3], block, rtol=1e-9, atol=1e-9 * max(np.abs(block).max(), 1e-300))
    assert_allclose(states[:, 12], ref_states[:, 12], rtol=1e-9, atol=1e-9)
    for name, value in ref_energies.items():
        assert_allclose(energies[name], value, rtol=1e-9, atol=1e-9 * max(abs(v) for v in ref_energies.values()), err_msg=name)


@pytest.mark.parametrize("name", list(sc.BOX_SETTINGS))
def test_box_of_spheres_as_before_the_patch(name):
    from yade.wrapper import NewtonIntegrator
    states, energies, contacts = sc.run_box(NewtonIntegrator, sc.BOX_SETTINGS[name], _start())
    ref_states, ref_energies = _reference(f"box:{name}")
    assert np.abs(ref_states[:, 3:6]).max() > 0.1 and contacts > 10  # the bodies move and touch
    _assert_same(states, energies, ref_states, ref_energies)


@pytest.mark.parametrize("name", list(sc.OTHER_SCENES))
def test_clumps_periodic_aspherical_as_before_the_patch(name):
    from yade.wrapper import NewtonIntegrator
    states, energies = sc.run_other(name, NewtonIntegrator)
    _assert_same(states, energies, *_reference(name))


@pytest.mark.parametrize("distance", [0, 1, 1000])
def test_prefetch_distance_changes_no_bit(distance):
    """The requests ahead change when memory is read, never what is computed: the same bits for every
    distance as for the default (8), with erased spheres leaving empty slots (a request must skip them)."""
    from yade.wrapper import NewtonIntegrator
    settings = sc.BOX_SETTINGS["damped-gravity"]
    base, base_energy, _ = sc.run_box(NewtonIntegrator, settings, _start(), steps=100, erased=(7, 8, 30))
    other, other_energy, _ = sc.run_box(NewtonIntegrator, settings, _start(), steps=100, erased=(7, 8, 30), prefetchDistance=distance)
    if scenes.TWO_THREAD_RUN:  # the contact forces' sums differ from run to run with two threads
        assert_allclose(other, base, rtol=1e-9, atol=1e-12 * np.abs(base).max())
        return
    assert_array_equal(other, base)
    assert other_energy == base_energy


def test_kinetic_energy_term_is_the_sum_over_the_bodies():
    """NewtonIntegrator adds each body's 1/2 m v^2 + 1/2 I w^2 (velocities at the start of the step) to
    'kinetic', which starts from zero every step: after one more step it is the sum computed here from
    the velocities before it (the patch adds the terms by their index: a wrong one would show)."""
    from yade import O
    from yade.wrapper import NewtonIntegrator
    sc.run_box(NewtonIntegrator, dict(damping=0.0), _start(), steps=50)
    mask = O.engines[-1].mask
    e = sum(0.5 * b.state.mass * b.state.vel.squaredNorm()
            + 0.5 * sum(i * w * w for i, w in zip(b.state.inertia, b.state.angVel))
            for b in O.bodies if b and (mask <= 0 or b.groupMask & mask))
    O.run(1, True)
    assert e > 0
    assert_allclose(O.energy["kinetic"], e, rtol=1e-12)


def test_free_bodies_follow_the_leapfrog_closed_form():
    """Apart from YADE's code: a free sphere under gravity g, undamped, from v0 at x0:
    v_n = v0 + n g dt, x_n = x0 + dt sum_{k=1..n} v_k = x0 + n dt v0 + n(n+1)/2 g dt^2 (the velocity at the
    half step moves the position); a torque-free spin w turns the orientation by n |w| dt about w."""
    from yade import O, utils
    from yade.wrapper import ForceResetter, NewtonIntegrator
    O.reset()
    g = np.array([0.3, -2.0, -9.81])
    v0, w = np.array([1.0, 2.0, -0.5]), np.array([3.0, -4.0, 12.0])
    b = utils.sphere((0, 0, 0), R, material=materials.aluminium())
    b.state.vel, b.state.angVel = tuple(v0), tuple(w)
    i = O.bodies.append(b)
    O.engines = [ForceResetter(), NewtonIntegrator(damping=0.0, gravity=tuple(g))]
    O.dt, n = 1e-4, 500
    O.run(n, True)
    s = O.bodies[i].state
    assert_allclose(np.array(s.vel), v0 + n * g * O.dt, rtol=1e-12)
    assert_allclose(np.array(s.pos), n * O.dt * v0 + n * (n + 1) / 2 * g * O.dt**2, rtol=1e-10)
    axis, angle = s.ori.toAxisAngle()
    assert_allclose(angle, n * np.linalg.norm(w) * O.dt, rtol=1e-10)
    assert_allclose(np.array(axis), w / np.linalg.norm(w), atol=1e-10)


def test_standard_engines_integrate_with_the_patched_newton_integrator():
    """The build has patch 0004 (its attribute), and the standard engines end with that integrator."""
    from yade.wrapper import NewtonIntegrator
    integrator = engines.standard_engines(damping=0.2)[-1]
    assert type(integrator) is NewtonIntegrator
    assert integrator.label == engines.INTEGRATOR_LABEL and integrator.damping == 0.2
    assert integrator.prefetchDistance == 8
