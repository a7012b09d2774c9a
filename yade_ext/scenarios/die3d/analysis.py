"""What a 3D die run's series mean, in pure numpy (tested on synthetic series without YADE): the
loading curve and P(D), the springback and unloading stiffness from the press curve, the ejection
force, the inertia number."""
import numpy as np

#: fraction of the force at the top of the unloading over which the unloading stiffness is fitted:
#: the upper half of the unloading curve, as an indentation test reads its contact stiffness from
#: the top of its unloading curve (Oliver & Pharr, J. Mater. Res. 7, 1992)
UNLOADING_FIT_FRACTION = 0.5


def at_density(D, values, key):
    """``values`` interpolated at relative density ``float(key)`` on the (increasing) loading curve
    ``D``, None outside it."""
    d = float(key)
    if len(D) < 2 or D.max() < d or D.min() > d:
        return None
    return float(np.interp(d, D, values))


def loading_curve(D, loading):
    """Indices of the samples where the density reaches a new maximum while ``loading`` (bool per
    sample): the loading curve P(D) is read on them (increasing D)."""
    run_max, sel = -np.inf, []
    for i in range(len(D)):
        if loading[i] and D[i] > run_max:
            sel.append(i)
            run_max = D[i]
    return np.array(sel, dtype=int)


def inertia_number(punch_speed, gap, diameter, density, pressure):
    """I = (punch speed / gap) d sqrt(rho / P): strain rate x particle size x sqrt(density /
    pressure) (GDR MiDi 2004); quasi-static below 1e-3."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return (punch_speed / gap) * diameter * np.sqrt(density / np.maximum(pressure, 1e-30))


def unloading_crossing(t, gap, force, t_start):
    """The press curve's unloading: (gap at which the upper punch force reaches zero, by linear
    interpolation between the recorder samples around the first sample with force <= 0 after
    ``t_start``; or None if the force never reaches zero) and the unloading stiffness -dF/dH [N/m]
    (least squares over the samples from the top of the unloading down to
    ``UNLOADING_FIT_FRACTION`` of its force; None with fewer than two such samples).

    ``t``, ``gap``, ``force``: the recorder's series (time, gap between the punch faces, force of the
    compact on the upper punch)."""
    t, gap, force = (np.asarray(a, dtype=float) for a in (t, gap, force))
    after = np.nonzero(t >= t_start)[0]
    if len(after) == 0:
        return None, None
    i0 = after[0]
    zero = np.nonzero(force[i0:] <= 0.0)[0]
    H0 = None
    if len(zero):
        j = i0 + zero[0]
        if j == i0:
            H0 = float(gap[j])
        else:
            f1, f2 = force[j - 1], force[j]
            H0 = float(gap[j - 1] + (gap[j] - gap[j - 1]) * f1 / (f1 - f2))
    end = i0 + zero[0] if len(zero) else len(t)
    F_top = force[i0]
    top = np.arange(i0, end)
    top = top[force[top] >= UNLOADING_FIT_FRACTION * F_top]
    stiffness = None
    if F_top > 0 and len(top) >= 2 and np.ptp(gap[top]) > 0:
        slope = np.polyfit(gap[top], force[top], 1)[0]
        stiffness = float(-slope)
    return H0, stiffness


def springback(H_min, H_unloaded):
    """Relative height recovery (H_unloaded - H_min) / H_min, None without an unloaded height."""
    if H_unloaded is None:
        return None
    return (H_unloaded - H_min) / H_min


def ejection_force(force):
    """The ejection force: the peak force on the pushing (lower) punch during the ejection [N]."""
    force = np.asarray(force, dtype=float)
    return float(force.max()) if len(force) else None


def relative_error_series(errors, scale):
    """``|balance error| / scale`` per sample (the scale: initial energy + input + largest ``|work|``;
    a scale of zero, nothing in the scene, divides by 1e-300)."""
    return np.abs(np.asarray(errors, dtype=float)) / max(scale, 1e-300)


def solid_volumes_between_radii(xy, radii, boundaries):
    """The spheres' solid volume between consecutive distances from the axis ``boundaries`` (what lies
    inside the first counts in the first, beyond the last in the last: len(boundaries) + 1 values):
    each sphere's volume shared at every boundary as if it were a plane at that distance
    (packing3d.cap_volume_below, exact caps; the boundary's curvature neglected, an error of order
    R / radius)."""
    from ... import packing3d
    xy, radii = np.asarray(xy, dtype=float), np.asarray(radii, dtype=float)
    d = np.hypot(xy[:, 0], xy[:, 1])
    below = [0.0] + [float(packing3d.cap_volume_below(b, d, radii).sum()) for b in boundaries]
    below.append(float(np.sum(4.0 / 3.0 * np.pi * radii ** 3)))
    return np.diff(below)


def annulus_rings(xy, radii, height, die_profile, core_profile, n_rings):
    """Radial density rings of a compact around a core rod: ``n_rings`` rings of equal width from the
    core's largest vertex radius to the die's, each the solid volume of the spheres in it over the
    ring's share of the compact's cross-section x ``height``. A sphere's volume is shared among the
    rings it spans as if each ring boundary were a plane at that distance from the axis (exact caps,
    packing3d.cap_volume_below; the boundary's curvature neglected, an error of order R / radius):
    rings narrower than a particle do not read the layering of the centres; what lies inside the
    first or beyond the last boundary counts in the first / last ring. The ring's area is the die's
    cross-section within its outer radius minus within its inner one, minus the same of the core
    (dies.area_within_radius, exact for polygons; the first ring from the core's wall). Returns
    (ring edges [m], relative densities)."""
    from ... import dies
    r_in = float(np.hypot(core_profile[:, 0], core_profile[:, 1]).max())
    r_out = float(np.hypot(die_profile[:, 0], die_profile[:, 1]).max())
    edges = np.linspace(r_in, r_out, n_rings + 1)
    solid = solid_volumes_between_radii(xy, radii, edges[1:-1])
    within = np.array([dies.area_within_radius(die_profile, e) - dies.area_within_radius(core_profile, e) for e in edges])
    # the compact's slivers inside r_in (between a polygonal core's faces and its vertex circle) belong
    # to the first ring, as the volume there is counted in it
    within[0] = 0.0
    return edges, solid / (np.diff(within) * height)


def containment(xy, radii, die_profile, core_profile=None):
    """Whether the particles stayed in the die (issue 21: at D 0.95 a particle squeezed between its
    neighbours and the wall's facets could pass through them): the number of particle centres outside
    the powder's cross-section (the die's profile less a core rod's) and the largest penetration of a
    particle into the die wall or the core, (R - d) / R with d its centre's distance to that boundary
    (dies.signed_distance: 1 or more means the centre is past it). Punches move axially: radial
    positions are those of the compact also after an ejection."""
    from ... import dies
    xy, radii = np.asarray(xy, dtype=float).reshape(-1, 2), np.asarray(radii, dtype=float)
    if not len(radii):
        return 0, 0.0
    d = dies.signed_distance(xy, die_profile)
    if core_profile is not None:
        d = np.minimum(d, -dies.signed_distance(xy, core_profile))
    return int(np.count_nonzero(d < 0)), float(np.max((radii - d) / radii))
