"""Single-contact loading curves of the two laws, in pure numpy (no YADE, no LAMMPS): what the
scene comparison's differences come from (docs/peers/lammps_mdr.md, "YADE with our law against
LAMMPS mdr").

- Ours (cpp/ElastoPlasticAdhesiveFormulas.hpp, the thesis's eqs. 2.4-2.7): Hertz
  F = 4/3 E* sqrt(R0) h^1.5 while h <= h_y = R0 (9 pi c^2 sigma_y / (2 E*))^2, then Storakers
  F = 6 pi c^2 sigma_y R0 h (= pi 3 sigma_y a^2, a^2 = 2 c^2 R0 h). The switch is where the two forces
  are equal; for E*/sigma_y of order 10 (both LAMMPS examples) h_y is larger than R0: the contact
  never yields.
- MDR (LAMMPS GRANULAR ``mdr``, Zunker and Kamrin 2024, plastic loading on the yield surface): each
  side of a contact is a sphere of radius R pressed by delta against a rigid flat, E_eff = E/(1-nu^2):
  Hertz F = 4/3 E_eff sqrt(R) delta^1.5 until the Hertz mean pressure 4 E_eff sqrt(delta) /
  (3 pi sqrt(R)) exceeds p_Y = Y (1.75 exp(-4.4 delta/R) + 1) at delta_Y, then F = pi p_Y a^2 with
  a^2 = 2 R delta - delta^2 + delta_Y^2 - R delta_Y (continuous with Hertz at delta_Y). A pair of
  equal spheres splits its overlap in two equal sides (h = 2 delta); the pair force is each side's.

Both without the apparent-radius growth and the bulk terms (they act on a particle's whole set of
contacts, not on one contact)."""
import math

import numpy as np


def ours_force(h, R0, Estar, sigma_y, c2=1.43):
    """Our law's virgin loading force [N] at overlap(s) h [m] (Hertz, then Storakers)."""
    h = np.asarray(h, float)
    hy = yield_overlap_ours(R0, Estar, sigma_y, c2)
    hertz = 4.0 / 3.0 * Estar * math.sqrt(R0) * np.clip(h, 0, None) ** 1.5
    plastic = 6 * math.pi * c2 * sigma_y * R0 * np.clip(h, 0, None)
    return np.where(h <= hy, hertz, plastic)


def yield_overlap_ours(R0, Estar, sigma_y, c2=1.43):
    """h_y = R0 (9 pi c^2 sigma_y / (2 E*))^2 [m]: where Hertz and the plastic force are equal."""
    return R0 * (9 * math.pi * c2 * sigma_y / (2 * Estar)) ** 2


def mdr_yield_pressure(delta, R, Y):
    """p_Y = Y (1.75 exp(-4.4 delta/R) + 1) [Pa]."""
    return Y * (1.75 * np.exp(-4.4 * np.asarray(delta, float) / R) + 1.0)


def mdr_yield_overlap(R, E, nu, Y):
    """delta_Y [m] of one side (sphere R on a rigid flat): the Hertz mean pressure reaches p_Y(delta)."""
    Eeff = E / (1 - nu ** 2)
    f = lambda d: 4 * Eeff * math.sqrt(d) / (3 * math.pi * math.sqrt(R)) - float(mdr_yield_pressure(d, R, Y))  # noqa: E731
    lo, hi = 1e-12 * R, R
    if f(hi) < 0:
        return math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def mdr_side_force(delta, R, E, nu, Y):
    """MDR's virgin loading force [N] of one side at overlap(s) delta [m] (Hertz, then on the yield
    surface)."""
    d = np.clip(np.asarray(delta, float), 0, None)
    Eeff = E / (1 - nu ** 2)
    dY = mdr_yield_overlap(R, E, nu, Y)
    hertz = 4.0 / 3.0 * Eeff * math.sqrt(R) * d ** 1.5
    if not math.isfinite(dY):
        return hertz
    a2 = 2 * R * d - d ** 2 + dY ** 2 - R * dY
    plastic = math.pi * mdr_yield_pressure(d, R, Y) * np.clip(a2, 0, None)
    return np.where(d <= dY, hertz, plastic)


def equal_pair(R, E, nu, Y, overlaps_over_R, c2=1.43):
    """Both laws for two equal spheres of radius R [m] of one material, at the pair overlaps
    h = overlaps_over_R x R: dict of arrays h_over_R, ours_N, mdr_N, ratio (ours / mdr), and the
    yield overlaps (h/R) of each law."""
    h = np.asarray(overlaps_over_R, float) * R
    Estar = E / (2 * (1 - nu ** 2))
    ours = ours_force(h, R / 2, Estar, Y, c2)
    mdr = mdr_side_force(h / 2, R, E, nu, Y)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(mdr > 0, ours / mdr, np.nan)
    return dict(h_over_R=np.asarray(overlaps_over_R, float), ours_N=ours, mdr_N=mdr, ratio=ratio,
                ours_yield_h_over_R=yield_overlap_ours(R / 2, Estar, Y, c2) / R,
                mdr_yield_h_over_R=2 * mdr_yield_overlap(R, E, nu, Y) / R)


def rigid_wall(R, E, nu, Y, overlaps_over_R, c2=1.43, wall_factor=math.inf):
    """Both laws for a sphere of radius R against a rigid flat (our wall: E x ``wall_factor``, same
    nu; inf = perfectly rigid), at h = overlaps_over_R x R."""
    h = np.asarray(overlaps_over_R, float) * R
    Ew = E * wall_factor
    Estar = 1.0 / ((1 - nu ** 2) / E + ((1 - nu ** 2) / Ew if math.isfinite(Ew) else 0.0))
    ours = ours_force(h, R, Estar, Y, c2)
    mdr = mdr_side_force(h, R, E, nu, Y)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(mdr > 0, ours / mdr, np.nan)
    return dict(h_over_R=np.asarray(overlaps_over_R, float), ours_N=ours, mdr_N=mdr, ratio=ratio,
                ours_yield_h_over_R=yield_overlap_ours(R, Estar, Y, c2) / R,
                mdr_yield_h_over_R=mdr_yield_overlap(R, E, nu, Y) / R)
