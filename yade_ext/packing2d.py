"""Reproducible 2D packings of disks (spheres in the plane z = 0) for the 2D assemblies (thesis 3.4).

All generators are pure geometry (numpy only, no YADE), return arrays ``x, y, r`` of the centres
and radii, and put the container between x = -W/2 and x = +W/2 with its bottom at y = 0.

- :func:`lattice_columns` / :func:`column_deposition`: hexagonal lattice columns. Rows alternate
  ``n = W / 2R`` and ``n - 1`` sites (odd rows shifted by R); each particle is dropped vertically
  along its site's x until it touches a particle already placed or the floor (no rolling). With
  every radius equal to R this is exactly the closely packed hexagonal assembly (each particle
  touches its two lower neighbours at zero overlap, rows √3 R apart); with smaller radii at some
  sites it gives a non-homogeneous assembly without overlaps whose particles all rest on a support.
- :func:`random_sequential_addition`: loosely packed random assembly. Disks are placed one after
  the other at uniformly random positions inside a rectangle of width W and height
  H = N π R² / (φ W) (φ the target area fraction); a position overlapping a wall or an earlier disk
  is rejected and drawn again. The jamming limit of this process for equal disks is φ ≈ 0.547, so
  φ ≤ 0.5 is reachable; the disks do not touch each other (no gravity in the thesis's model, so
  every disk is at rest where it is put).
"""
import math

import numpy as np


def lattice_columns(width_radii, n_rows, radius):
    """Site x of each hexagonal-lattice row (list of arrays) and its row index, for a container of
    width ``width_radii`` radii: even rows hold width/2 sites touching both side walls, odd rows
    width/2 - 1 sites shifted by one radius."""
    if not (float(width_radii).is_integer() and int(width_radii) % 2 == 0 and width_radii >= 4):
        raise ValueError(f"widthRadii={width_radii} must be an even integer >= 4 (rows of widthRadii/2 touching particles)")
    if not (isinstance(n_rows, int) and n_rows >= 1):
        raise ValueError(f"nRows={n_rows} must be an integer >= 1")
    if not radius > 0:
        raise ValueError(f"radius={radius} must be > 0")
    n = int(width_radii) // 2
    W = width_radii * radius
    rows = []
    for j in range(n_rows):
        if j % 2 == 0:
            rows.append(-W / 2 + radius + 2 * radius * np.arange(n))
        else:
            rows.append(-W / 2 + 2 * radius + 2 * radius * np.arange(n - 1))
    return rows


def column_deposition(site_x, radii):
    """Drop disks of ``radii`` (flat array, row by row) along the x of their sites (list of
    per-row arrays from :func:`lattice_columns`), lowest row first; each stops at the first contact
    with the floor (y = r) or with a disk already placed. Returns x, y, r, row index."""
    xs = np.concatenate(site_x)
    rows = np.concatenate([np.full(len(a), j) for j, a in enumerate(site_x)])
    r = np.asarray(radii, dtype=float)
    if r.shape != xs.shape:
        raise ValueError(f"column_deposition: {len(r)} radii for {len(xs)} sites")
    if not np.all(r > 0):
        raise ValueError("column_deposition: radii must be > 0")
    y = np.zeros_like(xs)
    placed = 0
    for k in range(len(xs)):
        if k > 0 and rows[k] != rows[k - 1]:
            placed = k  # disks of earlier rows are supports; same-row sites are 2R apart and cannot touch
        yk = r[k]
        if placed:
            dx = np.abs(xs[:placed] - xs[k])
            reach = r[:placed] + r[k]
            near = dx < reach
            if np.any(near):
                yk = max(yk, float(np.max(y[:placed][near] + np.sqrt(reach[near] ** 2 - dx[near] ** 2))))
        y[k] = yk
    return xs, y, r, rows


def random_sequential_addition(n, width, radius, packing_fraction, seed, max_attempts=2_000_000):
    """``n`` equal disks of ``radius`` at random non-overlapping positions inside [-W/2, W/2] x [0, H],
    H = n π R² / (φ W). Reproducible from ``seed`` (numpy default_rng). Returns x, y, r."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"nParticles={n} must be an integer >= 1")
    if not width >= 2 * radius:
        raise ValueError(f"container width {width} must be at least one diameter")
    if not 0 < packing_fraction <= 0.5:
        raise ValueError(f"packingFraction={packing_fraction} must be in (0, 0.5] (random sequential addition jams near 0.547)")
    H = n * math.pi * radius ** 2 / (packing_fraction * width)
    if H < 2 * radius:
        raise ValueError(f"packingFraction={packing_fraction}: container height {H} is below one diameter")
    rng = np.random.default_rng(seed)
    pts = np.empty((n, 2))
    k = attempts = 0
    d2 = (2 * radius) ** 2
    while k < n:
        attempts += 1
        if attempts > max_attempts:
            raise ValueError(f"packingFraction={packing_fraction}: random sequential addition placed only {k} of {n} disks "
                             f"in {max_attempts} attempts (too dense)")
        p = (rng.uniform(-width / 2 + radius, width / 2 - radius), rng.uniform(radius, H - radius))
        if k and np.min((pts[:k, 0] - p[0]) ** 2 + (pts[:k, 1] - p[1]) ** 2) < d2:
            continue
        pts[k] = p
        k += 1
    return pts[:, 0].copy(), pts[:, 1].copy(), np.full(n, float(radius))


def area_fraction(r, width, height):
    """Area fraction of disks of radii ``r`` in a width x height rectangle."""
    return float(np.sum(math.pi * np.asarray(r) ** 2) / (width * height))
