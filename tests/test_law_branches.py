"""Every branch of the normal law against the closed forms (eqs. 2.4-2.11), on a prescribed path
load -> yield -> unload -> separate -> reload past h0 -> separate beyond the bounding boxes ->
re-contact -> reload -> separate, for sphere-sphere, sphere-wall, sphere-box and sphere-facet,
with and without adhesion, through the real YADE engine loop.

Tolerance: relative 1e-9 of the force scale of the path (rtol=1e-9 and atol=1e-9*max|F|, the atol
covering points near the end of unloading where the force itself goes to 0)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import reference_law as ref
from yade_ext import loading_path, materials

AL = materials.ALUMINIUM
R = 50e-6
RTOL = 1e-9


def reference_pair(partner, adhesion, flat_frictmat=False):
    R1 = R if partner == "sphere" else math.inf
    w = materials.THESIS_WORK_OF_ADHESION if adhesion else 0.0
    if flat_frictmat:  # a FrictMat wall: elastic, never yields, not adhesive
        return ref.pair_from_materials(R1, R, 210e9, 0.3, AL["young"], AL["poisson"], math.inf, AL["yieldStress"], 0.0, w)
    return ref.pair_from_materials(R1, R, AL["young"], AL["poisson"], AL["young"], AL["poisson"], AL["yieldStress"],
                                   AL["yieldStress"], w, w)


def full_path(hy):
    legs = [
        np.linspace(0.0, 6 * hy, 300),       # Hertz, yield at hy, plastic
        np.linspace(6 * hy, -0.5 * hy, 300),  # elastic unloading, opening at h_res, separation (h < 0)
        np.linspace(-0.5 * hy, 9 * hy, 400),  # re-contact: resumed unloading curve, then plastic past h0
        np.linspace(9 * hy, 2 * hy, 100),     # unload part way
        np.array([-3 * R, -3 * R]),           # far beyond the bounding boxes: interaction deleted
        np.linspace(-0.5 * hy, 12 * hy, 400),  # re-contact with the kept history, reload past h0
        np.linspace(12 * hy, -0.5 * hy, 300),  # unload and separate
    ]
    return np.concatenate(legs)


def run_and_reference(partner, adhesion, flat_frictmat=False, hertzian=False):
    p = reference_pair(partner, adhesion, flat_frictmat)
    path = full_path(p.hy)
    mat = materials.aluminium(adhesion=adhesion, friction=False)
    if flat_frictmat:
        from yade.wrapper import FrictMat
        mat1 = FrictMat(young=210e9, poisson=0.3, density=7800, frictionAngle=0)
    else:
        mat1 = mat
    rec = loading_path.drive_pair(path, partner, mat1, mat, R, R, hertzian=hertzian)
    h = np.where(rec["exists"] > 0, rec["hGeom"], path)  # YADE's own overlap where it computed one
    c = ref.Contact(p)
    expected = [c.step(x) for x in h]
    return p, rec, {k: np.array([e[k] for e in expected]) for k in expected[0]}


CASES = [(partner, adhesion) for partner in ("sphere", "wall", "box", "facet") for adhesion in (False, True)]


@pytest.mark.parametrize("partner,adhesion", CASES)
def test_branches_follow_closed_forms(partner, adhesion):
    p, rec, exp = run_and_reference(partner, adhesion)
    scale = np.abs(exp["F"]).max()
    # the path visits every branch, and tension appears only with adhesion
    assert set(np.unique(exp["branch"])) == {0, 1, 2, 3}
    assert (exp["F"].min() < 0) == adhesion
    assert_array_equal(rec["branch"], exp["branch"])
    assert_allclose(rec["Fn"], exp["F"], rtol=RTOL, atol=RTOL * scale)
    assert_allclose(rec["FnNoAdhesion"], exp["Fcrit"], rtol=RTOL, atol=RTOL * scale)
    assert_allclose(rec["Fad"], exp["Fad"], rtol=RTOL, atol=RTOL * scale)
    assert_allclose(rec["a"], exp["a"], rtol=RTOL, atol=RTOL * math.sqrt(p.R0 * 12 * p.hy))
    # the force is applied to the bodies: +Fn on sphere 2 along +x, -Fn on body 1
    assert_allclose(rec["Fx2"], exp["F"], rtol=RTOL, atol=RTOL * scale)
    if partner == "sphere":
        assert_allclose(rec["Fx1"], -exp["F"], rtol=RTOL, atol=RTOL * scale)


@pytest.mark.parametrize("hertzian", [False, True])
@pytest.mark.parametrize("partner", ["sphere", "wall", "box", "facet"])
def test_effective_radius_sphere_and_flat(partner, hertzian):
    """R0 = R1 R2/(R1+R2) (2.1) for two spheres, R0 = R of the sphere against a flat body, whatever
    radius YADE's Ig2 reports for the flat body (its ``hertzian`` flag; contact-law.md)."""
    p, rec, _ = run_and_reference(partner, False, hertzian=hertzian)
    in_contact = rec["exists"] > 0
    expected = R / 2 if partner == "sphere" else R
    assert_allclose(rec["R0"][in_contact], expected, rtol=1e-15)


def test_history_resumed_and_permanent_deformation():
    """After separation the contact re-opens at h_res of its h0 (2.10 with a=0), with no force
    below it; plastic reloading starts exactly at the old h0."""
    p, rec, exp = run_and_reference("sphere", False)
    h = rec["h"]
    hy = p.hy
    # second leg: the last positive force before opening sits just above h_res(6 hy)
    leg2 = slice(300, 600)
    hres = ref.residual(p, 6 * hy)
    positive = rec["Fn"][leg2] > 0
    last_h = h[leg2][positive].min()
    assert hres < last_h < hres + (6 * hy + 0.5 * hy) / 299 * 1.0001
    assert_allclose(rec["hres"][299], hres, rtol=1e-12)
    # after re-contact beyond the bounding boxes the history is the kept one (h0 = 9 hy)
    leg6 = slice(1102, 1502)
    resumed = (h[leg6] < 9 * hy) & (rec["exists"][leg6] > 0)
    assert resumed.sum() > 250
    assert_allclose(rec["h0"][leg6][resumed], 9 * hy, rtol=1e-9)
    assert rec["exists"][1100] == 0 and rec["exists"][1101] == 0


@pytest.mark.parametrize("adhesion", [False, True])
def test_frictmat_wall(adhesion):
    """Our sphere against a plain FrictMat wall: elastic (infinite yield stress on its side, so the
    sphere's sigma_y), non-adhesive (w = sqrt(w1 * 0) = 0)."""
    p, rec, exp = run_and_reference("wall", adhesion, flat_frictmat=True)
    assert p.w == 0
    assert exp["F"].min() >= 0
    assert_allclose(rec["Fn"], exp["F"], rtol=RTOL, atol=RTOL * np.abs(exp["F"]).max())
    assert_array_equal(rec["branch"], exp["branch"])
