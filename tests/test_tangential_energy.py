"""The tangential spring's energy audit (issue: exact friction energy).

The work done on a contact along a prescribed path, by quadrature of the forces YADE applies to
the bodies, must equal what the law reports as stored + dissipated, at every step: the
incremental spring ks = 8 G* a is rescaled by a_new/a_old when the contact shrinks, and what the
spring releases (shrinking, a stiffness jump at first yield, opening) is booked as dissipation."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import reference_law as ref
from yade_ext import loading_path, materials

AL = materials.ALUMINIUM
R = 50e-6


def _pair(adhesion):
    w = 0.5 if adhesion else 0.0
    return ref.pair_from_materials(math.inf, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], w, w, 0.1, 0.1)


def _segment(a, b, n):
    return np.linspace(a, b, n + 1)[1:]


def _shear_path(pair, n=1500):
    """load -> shear below the cap -> partial unload to a = 0.8 a0 -> shear back past zero into slip
    -> reload past h0 -> shear -> open. Returns (h, u) per step and the indices of the phases."""
    h0 = 4 * pair.hy
    a0 = ref.a_plastic(pair, h0)
    ks0 = 8 * pair.Gstar * a0
    Fcrit0 = ref.plastic(pair, h0)
    u1 = 0.25 * pair.mu * Fcrit0 / ks0   # a quarter of the cap: still below it at a = 0.8 a0 (F_u = 0.285 F0)
    s = 0.6                                               # a/a0 = sqrt(1 - s^2) = 0.8
    h_unload = h0 - s * 2 * pair.p0 * a0 / pair.Estar
    hs, us, marks = [np.array([0.0])], [np.array([0.0])], {}
    def add(name, h_to, u_to, n_steps=n):
        hs.append(_segment(hs[-1][-1], h_to, n_steps))
        us.append(_segment(us[-1][-1], u_to, n_steps))
        marks[name] = sum(len(x) for x in hs) - 1
    add("loaded", h0, 0.0)
    add("sheared", h0, u1)
    add("unloaded", h_unload, u1)
    add("back_to_zero", h_unload, 0.0)
    add("slipping", h_unload, -3 * u1)
    add("reloaded", 5 * pair.hy, -3 * u1)
    add("sheared_again", 5 * pair.hy, -2 * u1)
    add("opened", -0.2 * pair.hy, -2 * u1)
    return np.concatenate(hs), np.concatenate(us), marks, dict(h0=h0, a0=a0, u1=u1, h_unload=h_unload)


@pytest.mark.parametrize("adhesion", [False, True])
def test_work_on_the_contact_equals_stored_plus_dissipated(adhesion):
    """Quadrature (trapezoid, the leapfrog pairing) of the forces applied to the moving sphere along
    a wall, against elasticStored + plastic + adhesion + friction at every step (1e-6 of the largest
    work). Before the fix, the release at yield, the missing rescale and the opening left ~1e-2."""
    pair = _pair(adhesion)
    h, u, marks, g = _shear_path(pair)
    mat = materials.aluminium(adhesion=adhesion, friction=True)
    rec = loading_path.drive_pair(h, "wall", mat, mat, R, R, tangential=u)
    # sphere 2 moves by dx = -dh (normal), dy = du; the contact does work -F2 . dx on it
    F2x, F2y = rec["Fx2"], rec["Fy2"]
    dx, dy = -np.diff(h), np.diff(rec["y2"])
    work = np.concatenate([[0.0], np.cumsum(-0.5 * ((F2x[1:] + F2x[:-1]) * dx + (F2y[1:] + F2y[:-1]) * dy))])
    # the first step starts from rest at h = 0: nothing before it
    accounted = rec["elastic"] + rec["plastic"] + rec["adhesion"] + rec["friction"]
    # after the opening the interaction is gone; the law's totals are in O.energy
    from yade import O
    e = dict(O.energy.items())
    final_accounted = e.get("elasticStored", 0.0) + e["plasticDissipation"] + e.get("adhesionWork", 0.0) + e["frictionDissipation"]
    scale = np.max(np.abs(work))
    live = rec["exists"] > 0
    assert_allclose(accounted[live], work[live], rtol=0, atol=1e-6 * scale)
    assert_allclose(final_accounted, work[-1], rtol=0, atol=1e-6 * scale)
    # friction dissipated something (slip) and the stored tangential energy is back to 0 once open
    assert e["frictionDissipation"] > 1e-4 * scale
    assert e.get("elasticStored", 0.0) == 0.0


def test_shear_force_is_rescaled_when_the_contact_shrinks():
    """Shear to u1 at a0, unload normally to a = 0.8 a0: |Ft| = 0.8 ks0 u1 (rescaled with a), and
    shearing back to u = 0 leaves no residual force (an elastic spring returns to zero where it
    started). Without the rescale 0.2 ks0 u1 remained."""
    pair = _pair(False)
    h, u, marks, g = _shear_path(pair)
    mat = materials.aluminium(adhesion=False, friction=True)
    rec = loading_path.drive_pair(h, "wall", mat, mat, R, R, tangential=u)
    ks0 = 8 * pair.Gstar * g["a0"]
    assert_allclose(rec["a"][marks["unloaded"]], 0.8 * g["a0"], rtol=1e-9)
    assert_allclose(rec["Ft"][marks["sheared"]], ks0 * g["u1"], rtol=1e-6)
    assert_allclose(rec["Ft"][marks["unloaded"]], 0.8 * ks0 * g["u1"], rtol=1e-6)
    assert abs(rec["Ft"][marks["back_to_zero"]]) < 1e-9 * ks0 * g["u1"]
    # while slipping |Ft| = mu Fcrit of the unloading branch
    assert_allclose(rec["Ft"][marks["slipping"]], pair.mu * rec["FnNoAdhesion"][marks["slipping"]], rtol=1e-9)


def test_tangential_force_on_both_bodies_opposes_the_displacement():
    """Sphere 2 shears along +y on sphere 1 (stick): the force on sphere 2 is -ks du along y, the
    force on sphere 1 its opposite, and both torques are those of that force at the contact point
    (lever R - h/2 for equal spheres)."""
    pair = ref.pair_from_materials(R, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"], AL["yieldStress"],
                                   0, 0, 0.1, 0.1)
    hh = 3 * pair.hy
    n = 200
    h = np.concatenate([np.linspace(0, hh, n), np.full(20, hh)])
    u = np.concatenate([np.zeros(n), np.linspace(0, 2e-9, 20)])
    mat = materials.aluminium(adhesion=False, friction=True)
    rec = loading_path.drive_pair(h, "sphere", mat, mat, R, R, tangential=u)
    i = len(h) - 1
    assert rec["Ft"][i] < pair.mu * rec["FnNoAdhesion"][i]      # still sticking
    assert rec["Fy2"][i] < 0 < rec["Fy1"][i]
    assert_allclose(rec["Fy1"][i], -rec["Fy2"][i], rtol=1e-12)
    # F_y on sphere 2 = its normal force's y component (the normal tilts by y2/d) - |Ft|
    d = 2 * R - hh
    assert_allclose(rec["Fy2"][i] - rec["Fn"][i] * rec["y2"][i] / d, -rec["Ft"][i], rtol=1e-6)
    lever = R - hh / 2
    # torques of that force at the contact point: (c - x2) x F2 = (-lever e_x) x (-Ft e_y) = +lever Ft e_z,
    # and (c - x1) x F1 = (lever e_x) x (Ft e_y): the same
    assert_allclose(rec["Tz2"][i], lever * rec["Ft"][i], rtol=1e-6)
    assert_allclose(rec["Tz1"][i], lever * rec["Ft"][i], rtol=1e-6)
