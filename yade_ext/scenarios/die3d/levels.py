"""Multi-level parts (issue 23): several lower punches, each under a concentric region of the
cross-section, so that a stepped part fills and presses each of its levels.

``levelRadii`` (R, increasing) splits the compact's cross-section into concentric regions: the first
inside the first radius (from the axis, or from a core rod), the last from the last radius to the die
wall. ``levelHeights`` (R, one per region, inner to outer) is where each region's lower punch face
stands at the fill; the regions at height 0 are the base lower punch (the Box of a single-level die),
every other region gets a punch of its own: a flat face over the region (a ``FlatAnnulus``,
cpp/FlatAnnulus.hpp: one surface, exact circles) at its height and, at each boundary it shares with
another region, a wall (tall triangles as the die's, :func:`yade_ext.dies.wall_triangles`) down from
its face, the side of the step that the neighbouring, lower level's powder presses against. The
punches are moved kinematically; their work is counted with the punches' (KinematicWork).

``levelMotions`` (one per region) while the upper punch loads the compact (quasi-static mode):

- ``fixed``: the punch stays where it was filled;
- ``rule``: the powder-metallurgy rule (fill height ratio = compacted height ratio): the punch moves
  at v = -punchSpeed z0 / H0 (z0 its fill height, H0 the gap between the upper punch and the base at
  the start), so that every level's height shrinks in the same ratio at every instant, and a fill of
  uniform density is pressed to the same density in every level;
- ``speed=V``: at V m/s (V <= 0: down) until its face reaches the base's;
- ``to=Z``: at punchSpeed to Z R, then held.

After loading the punches are held; in an ejection they move with the base. The relative density of
the compact is the solid volume over the sum of each region's area x its height (upper punch face
minus that region's lower face); ``level_punches.level_densities`` gives each level's, and
``level_punches.step_shear`` the axial force the powder of two neighbouring levels exchanges across their
boundary (the shear at the step, which the rule keeps small)."""
import math

import numpy as np

from ... import dies
from .tooling import CORE_CLEARANCE

#: faces of the step walls' polygons at the level boundaries (as the cylinder die's default)
LEVEL_SEGMENTS = 48


def _floats(text, name):
    try:
        return [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"parameter {name}={text!r}: not a comma-separated list of numbers") from None


def parse_motion(text, name="levelMotions"):
    """('fixed' | 'rule' | 'speed' | 'to', value or None) of one motion of ``levelMotions``."""
    t = text.strip()
    if t in ("fixed", "rule"):
        return t, None
    for kind in ("speed", "to"):
        if t.startswith(kind + "="):
            try:
                return kind, float(t[len(kind) + 1:])
            except ValueError:
                pass
    raise ValueError(f"parameter {name}: motion {t!r} is not 'fixed', 'rule', 'speed=V' (m/s) or 'to=Z' (R)")


def parse(p):
    """None (one lower punch) or dict(radii [R], heights [R], motions [(kind, value)]) of ``p``,
    checked: errors name the parameter."""
    if not p.levelRadii and not p.levelHeights and not p.levelMotions:
        return None
    radii, heights = _floats(p.levelRadii, "levelRadii"), _floats(p.levelHeights, "levelHeights")
    if not radii:
        raise ValueError(f"parameter levelRadii={p.levelRadii!r}: levelHeights/levelMotions need at least one boundary radius")
    if any(b <= a for a, b in zip(radii, radii[1:])) or radii[0] <= 0:
        raise ValueError(f"parameter levelRadii={p.levelRadii!r}: the boundary radii must be positive and increasing")
    if len(heights) != len(radii) + 1:
        raise ValueError(f"parameter levelHeights={p.levelHeights!r}: one height per region ({len(radii) + 1} for "
                         f"{len(radii)} boundary radii), got {len(heights)}")
    if min(heights) != 0 or any(not (math.isfinite(z) and z >= 0) for z in heights):
        raise ValueError(f"parameter levelHeights={p.levelHeights!r}: heights >= 0 R with the lowest at 0 (the base punch)")
    words = [w for w in str(p.levelMotions).split(",") if w.strip()] or ["fixed"] * len(heights)
    if len(words) != len(heights):
        raise ValueError(f"parameter levelMotions={p.levelMotions!r}: one motion per region ({len(heights)}), got {len(words)}")
    motions = [parse_motion(w) for w in words]
    for z, (kind, value) in zip(heights, motions):
        if z == 0 and kind in ("speed", "to"):
            raise ValueError(f"parameter levelMotions={p.levelMotions!r}: a region at height 0 is the base punch, which is fixed "
                             "while loading")
        if kind == "speed" and not value <= 0:
            raise ValueError(f"parameter levelMotions={p.levelMotions!r}: 'speed=V' needs V <= 0 m/s (down, towards the base "
                             "punch, where it stops); a punch raised while loading: 'to=Z'")
        if kind == "to" and not value >= 0:
            raise ValueError(f"parameter levelMotions={p.levelMotions!r}: 'to=Z' needs Z >= 0 R (not below the base punch)")
    if p.mode != "quasistatic" and any(k != "fixed" for k, _ in motions):
        raise ValueError(f"parameter levelMotions={p.levelMotions!r}: moving level punches need mode='quasistatic' "
                         "(in impact mode they are fixed)")
    if p.doubleActing:
        raise ValueError("parameter levelRadii: several lower punches with doubleActing=True (a free lower punch) are not modelled")
    if p.particleShape != "sphere":
        raise ValueError("parameter levelRadii: multi-level punches with particleShape='clump' are not supported yet")
    inner = p.coreRadius if p.coreRadius > 0 else 0.0
    if radii[0] - inner < CORE_CLEARANCE or any(b - a < CORE_CLEARANCE for a, b in zip(radii, radii[1:])):
        raise ValueError(f"parameter levelRadii={p.levelRadii!r}: every region must be at least {CORE_CLEARANCE} R wide "
                         "(a particle diameter; the first from the axis or the core rod)")
    if not (p.dieStl or p.die == "gear"):
        wall = p.dieRadius * (math.cos(math.pi / p.dieSegments) if p.die == "cylinder" else 1.0)
        if radii[-1] + CORE_CLEARANCE > wall:
            raise ValueError(f"parameter levelRadii={p.levelRadii!r}: the outer region must be at least {CORE_CLEARANCE} R "
                             f"wide (the die's inscribed radius is {wall:.4g} R)")
    return dict(radii=radii, heights=heights, motions=motions)


def check_in_die(p, die_profile):
    """ValueError naming levelRadii unless the outermost boundary leaves CORE_CLEARANCE to the wall
    of any die (an STL or gear die, known once its profile is read)."""
    lv = parse(p)
    if lv is None:
        return
    boundary = dies.regular_polygon(lv["radii"][-1] * p.radius, LEVEL_SEGMENTS)
    gap = float(dies.signed_distance(boundary, die_profile).min())
    if gap < CORE_CLEARANCE * p.radius:
        raise ValueError(f"parameter levelRadii={p.levelRadii!r}: the outer region is narrower than {CORE_CLEARANCE} R "
                         f"somewhere ({gap / p.radius:.3g} R to the die wall)")


# --- geometry (pure numpy) -----------------------------------------------------------------------

def region_areas(die_profile, core_profile, radii_m, n=LEVEL_SEGMENTS):
    """The compact's cross-section in each region [m^2]: inside the first boundary polygon (minus a
    core rod), between two boundaries, outside the last (the die's area minus its polygon)."""
    inner = [0.0 if core_profile is None else dies.polygon_area(core_profile)]
    inner += [dies.polygon_area(dies.regular_polygon(r, n)) for r in radii_m]
    inner.append(dies.polygon_area(die_profile))
    return np.diff(inner)


def rule_speed(punch_speed, z0, gap0):
    """The powder-metallurgy rule's punch speed [m/s]: every level's height H_k = H0_k (1 - S t / H0)."""
    return -punch_speed * z0 / gap0


def exchange_force(pos1, pos2, force_on_1, boundary):
    """Axial force [N] the powder outside ``boundary`` (distance from the axis) exerts on the powder
    inside it through the contacts that cross it (centre of one sphere inside, the other outside):
    > 0 upwards. ``force_on_1``: the contact force on the first sphere of each pair."""
    d1 = np.hypot(pos1[:, 0], pos1[:, 1])
    d2 = np.hypot(pos2[:, 0], pos2[:, 1])
    f = np.asarray(force_on_1)[:, 2]
    return float(f[(d1 < boundary) & (d2 >= boundary)].sum() - f[(d2 < boundary) & (d1 >= boundary)].sum())
