"""LAMMPS data files (atom_style sphere) and our two packings, written as such."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .parameters import TABLETING200, TRIAXIAL12

# LAMMPS data files (atom_style sphere: id type diameter density x y z)

def write_data(path, diameters, densities, positions, box, comment="yade_ext packing"):
    """Write a LAMMPS data file for ``atom_style sphere`` (one atom type).

    ``box`` is ((xlo, xhi), (ylo, yhi), (zlo, zhi)). Ids are 1..N in the order given."""
    diameters = np.asarray(diameters, float)
    densities = np.broadcast_to(np.asarray(densities, float), diameters.shape)
    positions = np.asarray(positions, float)
    lines = [f"# {comment}", f"{len(diameters)} atoms", "", "1 atom types", ""]
    for (lo, hi), ax in zip(box, "xyz"):
        lines.append(f"{lo:.10g} {hi:.10g} {ax}lo {ax}hi")
    lines += ["", "Atoms # sphere", ""]
    for i, (d, rho, x) in enumerate(zip(diameters, densities, positions), start=1):
        lines.append(f"{i} 1 {d:.10g} {rho:.10g} {x[0]:.10g} {x[1]:.10g} {x[2]:.10g}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_data(path):
    """Read a LAMMPS data file of ``atom_style sphere`` into numpy arrays.

    Returns a dict with ``id``, ``type`` (int arrays), ``diameter``, ``density`` (N), ``x`` (N, 3),
    ``box`` (3, 2), sorted by id."""
    box = np.zeros((3, 2))
    rows = []
    section = None
    for raw in Path(path).read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if len(words) == 4 and words[2].endswith("lo") and words[3].endswith("hi"):
            box["xyz".index(words[2][0])] = float(words[0]), float(words[1])
            continue
        if words[0] in ("Atoms", "Velocities", "Masses"):
            section = words[0]
            continue
        if section == "Atoms":
            rows.append([float(w) for w in words[:7]])
    a = np.array(rows)
    a = a[np.argsort(a[:, 0])]
    return {"id": a[:, 0].astype(int), "type": a[:, 1].astype(int), "diameter": a[:, 2],
            "density": a[:, 3], "x": a[:, 4:7], "box": box}


# ------------------------------------------------------------------------------------------------
# Our packings

def _pair_overlaps(x, r):
    diff = x[:, None, :] - x[None, :, :]
    dist = np.sqrt((diff ** 2).sum(-1))
    np.fill_diagonal(dist, np.inf)
    return diff, dist, r[:, None] + r[None, :] - dist


def triaxial12_packing(seed=12):
    """A compact cluster of the example's 12 spheres without overlaps, inside the 3 m box.

    The diameters are the example's (six 0.8, two 1.0, four 1.2 m, in a random order); the cluster is
    made by pulling random positions towards the centre while pushing overlapping spheres apart, then
    relaxing the overlaps and widening every distance by 1e-4 so that no two spheres overlap at the
    start (the mdr model warns about initial overlaps: it handles plasticity incrementally), all
    inside a cube of half-width 1.42 m (the example's cluster reaches 1.43 m). The
    pair given ids 1 and 12 is a touching 0.8 / 1.2 pair, as in the example (whose contact area the
    input prints). Returns (diameters, positions)."""
    rng = np.random.default_rng(seed)
    d = rng.permutation(np.array(TRIAXIAL12["diameters"]))
    r = d / 2
    x = rng.uniform(-1.0, 1.0, (len(d), 3))
    half = 1.42          # soft cube the cluster is pressed into (the walls start at 1.5)
    for it in range(8000):
        attract = 0.02 if it < 5000 else 0.0
        diff, dist, ov = _pair_overlaps(x, r)
        push = np.where(ov > 0, ov, 0.0)[:, :, None] * diff / dist[:, :, None]
        out = np.maximum(np.abs(x) + r[:, None] - half, 0.0) * np.sign(x)
        x += 0.5 * push.sum(1) - attract * x - out
    _, dist, ov = _pair_overlaps(x, r)
    assert ov.max() < 1e-9, ov.max()
    x -= x.mean(0)
    x *= 1.0 + 1e-4
    # ids 1 and 12: the closest 0.8 / 1.2 pair
    _, dist, ov = _pair_overlaps(x, r)
    small, large = np.flatnonzero(d == 0.8), np.flatnonzero(d == 1.2)
    sub = ov[np.ix_(small, large)]
    i, j = np.unravel_index(np.argmax(sub), sub.shape)
    i, j = small[i], large[j]
    order = [i] + [k for k in range(len(d)) if k not in (i, j)] + [j]
    d, x = d[order], x[order]
    reach = (np.abs(x) + d[:, None] / 2).max()
    assert reach < TRIAXIAL12["box_half_width"] - 0.02, reach
    return d, x


def tableting200_packing(seed=200):
    """200 spheres of diameters uniform in [0.88, 1.32] mm placed at random without overlaps (gap at
    least 1 um) in the example's die: radius 4 mm, from the lower punch (z = 0) to the upper punch
    (z = 10 mm), largest first. Returns (diameters, positions) in metres."""
    p = TABLETING200
    rng = np.random.default_rng(seed)
    d = np.sort(rng.uniform(p["d_min"], p["d_max"], p["n"]))[::-1]
    gap = 1e-6
    R, H = p["die_radius"], p["die_height"]
    x = np.zeros((len(d), 3))
    for k, dk in enumerate(d):
        rk = dk / 2
        for _ in range(200000):
            rho = math.sqrt(rng.uniform()) * (R - rk - gap)
            th = rng.uniform(0, 2 * math.pi)
            c = np.array([rho * math.cos(th), rho * math.sin(th), rng.uniform(rk + gap, H - rk - gap)])
            if k == 0 or (np.sqrt(((x[:k] - c) ** 2).sum(1)) - d[:k] / 2 - rk).min() >= gap:
                x[k] = c
                break
        else:
            raise RuntimeError(f"no place found for sphere {k}")
    return d, x


def make_data(directory):
    """Write spheres12.data and spheres200.data (our packings) into ``directory``."""
    directory = Path(directory)
    d, x = triaxial12_packing()
    write_data(directory / "spheres12.data", d, TRIAXIAL12["density"], x,
               ((-10, 10), (-10, 10), (-10, 10)),
               "yade_ext: 12 spheres for in.triaxial12 (yade_ext.peers.lammps_mdr.triaxial12_packing)")
    d, x = tableting200_packing()
    write_data(directory / "spheres200.data", d, TABLETING200["density"], x,
               ((-0.005, 0.005), (-0.005, 0.005), (-0.001, 0.020)),
               "yade_ext: 200 spheres for in.tableting200 (yade_ext.peers.lammps_mdr.tableting200_packing)")
