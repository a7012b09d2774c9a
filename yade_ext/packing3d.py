"""3D packings in prismatic dies (pure geometry, numpy only) and density measures.

- :func:`particle_sizes_and_kinds`: radii and materials as in the 2D non-homogeneous case: a
  fraction of the particles smaller (radius uniform in [rmin R, R)), a fraction steel (random, seed).
- :func:`loose_lattice`: the start of a fill: a simple cubic lattice of spacing 2 R_max (1 + gap)
  inside the die's profile (every site at least R_max + gap R_max from the wall), layer after layer
  from the floor, the last layer a random subset, each site jittered by up to gap R_max / 2 in x, y,
  z (so no two spheres touch and the columns topple into a random packing when gravity acts).
- :func:`cubic_block`: spheres of radius R touching on a cubic lattice (relative density pi/6
  exactly in a box of the block's size: the test of the density measure).
- :func:`slice_solid_volumes`: the exact solid volume of each sphere between two planes z = a, b
  (sphere caps), summed per slice; :func:`ring_solid_fractions`: per ring by centre (binned).
"""
import math

import numpy as np

from . import dies


def particle_sizes_and_kinds(n, radius, small_fraction=0.0, small_radius_min=0.75, steel_fraction=0.0, seed=1):
    """(radii array, list of 'aluminium'/'steel') for ``n`` particles (reproducible from ``seed``)."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"nParticles={n} must be an integer >= 1")
    if not radius > 0:
        raise ValueError(f"radius={radius} must be > 0")
    for name, v in (("smallFraction", small_fraction), ("steelFraction", steel_fraction)):
        if not 0 <= v <= 1:
            raise ValueError(f"{name}={v} must be in [0, 1]")
    if not 0 < small_radius_min <= 1:
        raise ValueError(f"smallRadiusMin={small_radius_min} must be in (0, 1]")
    rng = np.random.default_rng(seed)
    r = np.full(n, float(radius))
    small = rng.choice(n, size=int(round(small_fraction * n)), replace=False)
    r[small] = radius * rng.uniform(small_radius_min, 1.0, size=len(small))
    kind = ["aluminium"] * n
    for i in rng.choice(n, size=int(round(steel_fraction * n)), replace=False):
        kind[int(i)] = "steel"
    return r, kind


def loose_lattice(radii, profile, z_floor, gap=0.1, seed=1, holes=()):
    """Centres (n x 3) for spheres of ``radii`` on a jittered simple cubic lattice inside ``profile``
    above ``z_floor`` (module doc), and outside every profile of ``holes`` (a core rod) by the same
    clearance as from the wall. Larger spheres are not favoured: radii are assigned to the sites in
    the given order (already random). Returns (centres, height of the top of the lattice)."""
    r = np.asarray(radii, dtype=float)
    if not 0 < gap < 1:
        raise ValueError(f"fillGap={gap} must be in (0, 1)")
    rmax = float(r.max())
    s = 2 * rmax * (1 + gap)
    p = np.asarray(profile, dtype=float)
    lo, hi = p.min(axis=0), p.max(axis=0)
    xs = np.arange(lo[0] + rmax, hi[0], s)
    ys = np.arange(lo[1] + rmax, hi[1], s)
    # centre the lattice on the profile's bounding box (symmetric layouts)
    xs += 0.5 * ((hi[0] - rmax) - xs[-1] - (xs[0] - (lo[0] + rmax))) if len(xs) else 0
    ys += 0.5 * ((hi[1] - rmax) - ys[-1] - (ys[0] - (lo[1] + rmax))) if len(ys) else 0
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    sites = np.column_stack([X.ravel(), Y.ravel()])
    clearance = rmax * (1 + gap)
    sites = sites[dies.signed_distance(sites, p) >= clearance] if len(sites) else sites
    for hole in holes:
        sites = sites[dies.signed_distance(sites, hole) <= -clearance] if len(sites) else sites
    if len(sites) == 0:
        raise ValueError(f"die too small: no lattice site of spacing {s:.3e} m fits in its cross-section")
    n = len(r)
    rng = np.random.default_rng(seed)
    layers = int(math.ceil(n / len(sites)))
    out = []
    for k in range(layers):
        z = z_floor + rmax * (1 + gap) + k * s
        take = sites if (k + 1) * len(sites) <= n else sites[np.sort(rng.choice(len(sites), n - k * len(sites), replace=False))]
        out.append(np.column_stack([take, np.full(len(take), z)]))
    c = np.vstack(out)[:n]
    c = c + rng.uniform(-0.5, 0.5, size=c.shape) * gap * rmax
    return c, float(c[:, 2].max() + rmax)


def cubic_block(nx, ny, nz, radius, origin=(0.0, 0.0, 0.0)):
    """Centres of nx x ny x nz touching spheres on a cubic lattice; the block fills the box
    [origin, origin + 2R (nx, ny, nz)] at relative density pi/6."""
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    c = radius * (1 + 2 * np.column_stack([i.ravel(), j.ravel(), k.ravel()]).astype(float))
    return c + np.asarray(origin, dtype=float)


def cap_volume_below(z_plane, zc, r):
    """Volume of each sphere (centre z ``zc``, radius ``r``) below the plane z = z_plane."""
    h = np.clip(np.asarray(z_plane, dtype=float) - (zc - r), 0.0, 2 * r)  # height of the part below
    return math.pi * h * h * (3 * r - h) / 3.0


def slice_solid_volumes(zc, r, edges, weights=None):
    """Solid volume of the spheres in each slice [edges[k], edges[k+1]] (exact caps) [m^3];
    ``weights``: each sphere's caps times this (a clump member's share of the union volume)."""
    zc, r = np.asarray(zc, dtype=float), np.asarray(r, dtype=float)
    if weights is None:
        below = np.array([cap_volume_below(e, zc, r).sum() for e in edges])
    else:
        below = np.array([(cap_volume_below(e, zc, r) * weights).sum() for e in edges])
    return np.diff(below)


def ring_solid_fractions(xy, r, outer_radius, n_rings, profile=None, weights=None):
    """Solid fraction per ring of equal width (0..outer_radius) from the spheres' volumes binned by
    centre distance to the axis (a sphere counts entirely in the ring of its centre), per unit height:
    returns (ring edges, solid volume per ring / ring area) [m]; divide by the height for a fraction.
    The ring area is that of the die's cross-section ``profile`` within the ring
    (:func:`dies.area_within_radius`; the teeth and steel between them in a gear die's outer ring,
    the corners of a polygonal "cylinder" are not pores); without a profile the full annulus.
    ``weights``: each sphere's volume times this (a clump member's share of the union volume)."""
    d = np.hypot(xy[:, 0], xy[:, 1])
    edges = np.linspace(0, outer_radius, n_rings + 1)
    vol = 4.0 / 3.0 * math.pi * np.asarray(r) ** 3
    if weights is not None:
        vol = vol * weights
    per = np.histogram(np.minimum(d, outer_radius * (1 - 1e-12)), bins=edges, weights=vol)[0]
    if profile is None:
        area = math.pi * np.diff(edges ** 2)
    else:
        area = np.diff([dies.area_within_radius(profile, e) for e in edges])
    return edges, per / area
