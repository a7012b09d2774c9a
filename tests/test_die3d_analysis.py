"""The 3D die's analysis (yade_ext.scenarios.die3d.analysis) on synthetic series with known answers:
no simulation. The springback and the unloading stiffness from a press curve sampled like the
recorder (0.2 µs), the loading curve and P(D), the inertia number, the ejection force."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext.scenarios.die3d import analysis

V = 1.0          # punch speed [m/s]
DT_REC = 0.2e-6  # recorder interval [s]
H_MIN = 1.5e-3   # gap at the start of the unloading [m]


def press_curve(force_of_gap, t0=3.0e-6, t_end=60e-6, phase=0.37):
    """A recorder series: loading at rest until t0, then the punch rises at V; the sampling grid is
    offset by ``phase`` of an interval so that no sample falls on the crossing."""
    t = (np.arange(int(t_end / DT_REC)) + phase) * DT_REC
    gap = H_MIN + V * np.clip(t - t0, 0, None)
    return t, gap, force_of_gap(gap), t0


def test_a_linear_unloading_gives_its_crossing_and_stiffness_exactly():
    """F = k (H0 - H), continued below zero (adhesion pulls): the interpolated crossing is H0 and
    the fitted stiffness k, to round-off; the springback (H0 - H_min) / H_min."""
    k, H0 = 2.0e7, H_MIN + 23.3e-6
    t, gap, F, t0 = press_curve(lambda H: k * (H0 - H))
    H_cross, stiffness = analysis.unloading_crossing(t, gap, F, t0)
    assert_allclose(H_cross, H0, rtol=1e-12)
    assert_allclose(stiffness, k, rtol=1e-9)
    assert_allclose(analysis.springback(H_MIN, H_cross), 23.3e-6 / H_MIN, rtol=1e-9)


def test_the_crossing_is_interpolated_not_taken_from_the_next_sample():
    """A sample-based estimate (the first sample with F <= 0) overshoots by up to one interval of
    punch travel; the interpolation of a straight crossing does not: the error is below 1e-9 of an
    interval whatever the grid's offset."""
    k, H0 = 5.0e6, H_MIN + 10.05e-6
    for phase in (0.01, 0.3, 0.77, 0.99):
        t, gap, F, t0 = press_curve(lambda H: k * (H0 - H), phase=phase)
        H_cross, _ = analysis.unloading_crossing(t, gap, F, t0)
        first = gap[np.nonzero((t >= t0) & (F <= 0))[0][0]]
        assert abs(H_cross - H0) < 1e-9 * V * DT_REC
        assert first - H0 > 0  # the old estimate overshoots


def test_a_curved_unloading_is_bracketed_by_its_samples_and_the_top_gives_its_slope():
    """F = c (H0 - H)^1.5 (Hertzian release of the last contacts), zero beyond H0: the crossing lies
    within one interval of punch travel above H0; the stiffness fitted over the upper half of the
    unloading is the chord slope of that part of the curve (computed here independently)."""
    c, H0 = 1.0e12, H_MIN + 8e-6
    f = lambda H: c * np.clip(H0 - H, 0, None) ** 1.5  # noqa: E731
    t, gap, F, t0 = press_curve(f)
    H_cross, stiffness = analysis.unloading_crossing(t, gap, F, t0)
    assert H0 <= H_cross <= H0 + V * DT_REC
    top = (t >= t0) & (F >= 0.5 * F[t >= t0][0]) & (gap < H0)
    slope = np.polyfit(gap[top], F[top], 1)[0]
    assert_allclose(stiffness, -slope, rtol=1e-12)
    # and that chord lies between the tangent slopes at the ends of the fitted part
    x_top, x_half = H0 - H_MIN, (0.5 ** (2 / 3)) * (H0 - H_MIN)
    assert 1.5 * c * x_half ** 0.5 < stiffness < 1.5 * c * x_top ** 0.5


def test_no_crossing_and_a_crossing_at_the_first_sample():
    t, gap, F, t0 = press_curve(lambda H: 1e6 * np.ones_like(H))
    H_cross, stiffness = analysis.unloading_crossing(t, gap, F, t0)
    assert H_cross is None and stiffness == pytest.approx(0.0, abs=1e-3)
    t, gap, F, t0 = press_curve(lambda H: -1.0 * np.ones_like(H))
    H_cross, stiffness = analysis.unloading_crossing(t, gap, F, t0)
    assert H_cross == gap[t >= t0][0] and stiffness is None
    assert analysis.unloading_crossing(t, gap, F, t[-1] + 1.0) == (None, None)
    assert analysis.springback(H_MIN, None) is None


def test_the_loading_curve_keeps_new_maxima_while_loading():
    D = np.array([0.5, 0.52, 0.51, 0.55, 0.55, 0.60, 0.58, 0.62, 0.61])
    loading = np.array([True, True, True, True, True, True, True, False, False])
    assert analysis.loading_curve(D, loading).tolist() == [0, 1, 3, 5]


def test_values_at_a_density_interpolate_on_the_loading_curve():
    D = np.array([0.60, 0.64, 0.68])
    P = np.array([10e6, 30e6, 70e6])
    assert_allclose(analysis.at_density(D, P, "0.65"), 40e6, rtol=1e-12)
    assert analysis.at_density(D, P, "0.70") is None and analysis.at_density(D, P, "0.55") is None
    assert analysis.at_density(D[:1], P[:1], "0.60") is None


def test_inertia_number_is_strain_rate_times_size_times_sqrt_density_over_pressure():
    """I = (v / H) d sqrt(rho / P) (GDR MiDi 2004): 1 m/s over 1.5 mm, d = 100 µm, Al, 100 MPa."""
    I = analysis.inertia_number(1.0, np.array([1.5e-3]), 100e-6, 2700.0, np.array([100e6]))
    assert_allclose(I, (1.0 / 1.5e-3) * 100e-6 * (2700.0 / 100e6) ** 0.5, rtol=1e-12)
    assert I[0] < 1e-3


def test_ejection_force_is_the_peak_push():
    assert analysis.ejection_force([0.0, 3.0, 7.5, 2.0]) == 7.5
    assert analysis.ejection_force([]) is None


def test_the_energy_balance_series_is_the_error_over_the_scale():
    assert_allclose(analysis.relative_error_series([-2e-9, 0.0, 1e-9], 1e-4), [2e-5, 0.0, 1e-5], rtol=1e-15)
    assert analysis.relative_error_series([0.0], 0.0)[0] == 0.0  # an empty scene's scale divides by 1e-300


def test_containment_counts_centres_past_the_die_or_core_and_the_deepest_penetration():
    """A square die of half-width 1 and a square core of half-width 0.2: particles of radius 0.1 at
    known distances from the walls; the count of centres outside the powder's section and (R - d) / R."""
    die = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    core = 0.2 * die
    xy = np.array([[0.5, 0.0],    # 0.5 from both: free
                   [0.95, 0.0],   # 0.05 from the die wall: penetration (0.1 - 0.05) / 0.1 = 0.5
                   [0.0, 1.02],   # 0.02 past the die wall: outside, (0.1 + 0.02) / 0.1
                   [0.1, 0.0]])   # inside the core: outside, 0.1 past its face
    radii = np.full(4, 0.1)
    n, worst = analysis.containment(xy, radii, die)
    assert n == 1 and worst == pytest.approx(1.2, rel=1e-12)
    n, worst = analysis.containment(xy, radii, die, core)
    assert n == 2 and worst == pytest.approx(2.0, rel=1e-12)
    n, worst = analysis.containment(xy[:2], radii[:2], die, core)
    assert n == 0 and worst == pytest.approx(0.5, rel=1e-12)
