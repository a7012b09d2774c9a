"""Tooling inside the die (issue 23): the core rod, an inner prismatic wall on the die axis that
makes the compact a bushing (an annulus), and the checks of the tooling's geometry.

The core rod is a wall of facets like the die's (:func:`~yade_ext.scenarios.die3d.geometry.add_die`:
one tall triangle per side face, normals pointing away from the axis, i.e. into the powder), with
the die's collision mask, so that the punches (Boxes wider than the die) pass through it: a punch
covering the core is an annular punch as far as the powder can tell. It is a cylinder
(``coreRadius`` R, ``coreSegments`` faces) or any prismatic STL (``coreStl``, metres, its profile
inside the die's). ``coreMotion='fixed'``: held by the press; ``'withLower'``: it moves with the
lower punch (its facets take the lower punch's velocity while that is moved kinematically, i.e. in
the ejection, and their work is counted with the punches'). The cross-section of the compact is
the die's minus the core's, and the relative density uses it.

Checks, before a fill starts (errors name the parameter): a core rod that leaves less than
``CORE_CLEARANCE`` R to the die wall (or lies outside it), an STL that is not closed (an edge not
shared by exactly two triangles) or not prismatic along z, and an STL whose cross-section is more
than ``MAX_EXTENT_RADII`` particle radii across (an STL in millimetres read as metres: a die of
15 mm becomes 15 m)."""
import numpy as np

from ... import dies

#: the core rod must leave at least this gap to the die wall [R]: a particle diameter
CORE_CLEARANCE = 2.0
#: a die or core profile reaching farther than this from the axis [R] is taken for an STL in the
#: wrong unit (R = 50 µm: 0.5 m; the dies modelled here are a few mm)
MAX_EXTENT_RADII = 1e4
#: points per edge of the core profile at which the clearance to the die wall is checked (a die
#: vertex inside the core is checked separately)
EDGE_POINTS = 16


def check_core_radius(p):
    """A cylinder core rod in a cylinder or square die: ``coreRadius`` + CORE_CLEARANCE <= the die's
    inscribed radius (ValueError naming coreRadius); other dies are checked by :func:`check_core_in_die`
    when their profile is known."""
    if not p.coreRadius > 0 or p.coreStl or p.dieStl or p.die == "gear":
        return
    inner = p.dieRadius * (np.cos(np.pi / p.dieSegments) if p.die == "cylinder" else 1.0)
    if p.coreRadius + CORE_CLEARANCE > inner:
        raise ValueError(f"parameter coreRadius={p.coreRadius!r} is outside its allowed range: 0 or a number <= "
                         f"{inner - CORE_CLEARANCE:.4g} (the die's inscribed radius {inner:.4g} R minus a particle diameter) "
                         + ("(the core rod reaches outside the die)" if p.coreRadius >= inner else
                            f"(the core rod leaves {inner - p.coreRadius:.3g} R to the die wall, less than {CORE_CLEARANCE} R)"))


def check_closed(triangles, name):
    """ValueError naming ``name`` unless every edge of the mesh is shared by exactly two triangles."""
    t = np.asarray(triangles, dtype=float)
    tol = 1e-6 * max(float(np.abs(t).max()), 1e-300)
    keys = np.round(t / tol).astype(np.int64)
    count = {}
    for tri in keys:
        for i in range(3):
            a, b = tuple(tri[i]), tuple(tri[(i + 1) % 3])
            e = (a, b) if a <= b else (b, a)
            count[e] = count.get(e, 0) + 1
    open_edges = sum(1 for c in count.values() if c != 2)
    if open_edges:
        raise ValueError(f"{name}: the mesh is not closed ({open_edges} of its {len(count)} edges are not shared by exactly "
                         "two triangles): a prism needs its side faces and both caps")


def check_extent(profile, name, radius):
    """ValueError naming ``name`` if the profile reaches farther than MAX_EXTENT_RADII particle radii
    from the axis (an STL in millimetres where metres are expected)."""
    extent = float(np.hypot(profile[:, 0], profile[:, 1]).max())
    if extent > MAX_EXTENT_RADII * radius:
        raise ValueError(f"{name}: its cross-section reaches {extent:.4g} m from the axis = {extent / radius:.3g} particle radii "
                         f"(more than {MAX_EXTENT_RADII:g}): is the STL in millimetres? It must be in metres")


def stl_profile(path, name, radius):
    """(profile, cross-section area, triangles) of a prismatic STL ``path`` read by YADE, checked
    closed, prismatic along z and in metres (errors name ``name``)."""
    tris = dies.load_stl_triangles(path)
    check_closed(tris, f"{name}={str(path)!r}")
    try:
        profile = dies.profile_from_triangles(tris)
        area = dies.mesh_cross_section_area(tris)
    except ValueError as e:
        raise ValueError(f"{name}={str(path)!r}: {e}") from None
    if abs(area - dies.polygon_area(profile)) > 1e-6 * area:
        raise ValueError(f"{name}={str(path)!r}: mesh area {area} differs from its profile's {dies.polygon_area(profile)}: "
                         "not a prism along z")
    check_extent(profile, f"{name}={str(path)!r}", radius)
    return profile, area, tris


def core_geometry(p):
    """(profile [m] counter-clockwise, cross-section area [m^2]) of the core rod of ``p``, or None."""
    if p.coreStl:
        profile, area, _ = stl_profile(p.coreStl, "coreStl", p.radius)
        return profile, area
    if p.coreRadius > 0:
        profile = dies.regular_polygon(p.coreRadius * p.radius, p.coreSegments)
        return profile, dies.polygon_area(profile)
    return None


def check_core_in_die(die_profile, core_profile, radius, name="coreRadius"):
    """ValueError naming ``name`` unless the core profile lies inside the die profile with at least
    CORE_CLEARANCE particle radii between them: every core vertex and EDGE_POINTS points along each
    core edge that far inside the die, and no die vertex inside the core (a die tooth reaching into
    the core between those points)."""
    a = np.asarray(core_profile, dtype=float)
    b = np.roll(a, -1, axis=0)
    s = np.linspace(0.0, 1.0, EDGE_POINTS, endpoint=False)
    pts = (a[:, None, :] + s[None, :, None] * (b - a)[:, None, :]).reshape(-1, 2)
    gap = float(dies.signed_distance(pts, die_profile).min())
    if gap < CORE_CLEARANCE * radius:
        where = "lies (partly) outside the die" if gap <= 0 else f"leaves only {gap / radius:.3g} R to the die wall"
        raise ValueError(f"{name}: the core rod {where}; it needs at least {CORE_CLEARANCE} R (one particle diameter)")
    if (dies.signed_distance(np.asarray(die_profile, dtype=float), a) > 0).any():
        raise ValueError(f"{name}: the die wall reaches into the core rod")


def check_tooling(p, die_profile):
    """Before a fill (also a cached one): the die's extent, the core rod's geometry and its place in
    the die; returns the core's (profile, area) or None."""
    check_extent(np.asarray(die_profile, dtype=float), f"dieStl={p.dieStl!r}" if p.dieStl else "dieRadius", p.radius)
    core = core_geometry(p)
    if core is not None:
        check_core_in_die(die_profile, core[0], p.radius, "coreStl" if p.coreStl else "coreRadius")
    return core


def core_force(h):
    """Axial force of the core rod on the particles [N] (> 0 upwards: friction holding the compact
    up), minus the z force on its facets, as the die's (sampling.Compaction.forces)."""
    from yade import O
    return -sum(O.forces.f(i)[2] for i in h["core_facets"])


def follow_lower(c):
    """``coreMotion='withLower'``: the core rod's facets take the lower punch's velocity (called
    whenever the lower punch's kinematic velocity is set)."""
    from yade import O
    h = c.h
    if not h.get("core_facets") or c.p.coreMotion != "withLower":
        return
    v = O.bodies[h["lower"]["id"]].state.vel
    for i in h["core_facets"]:
        O.bodies[i].state.vel = v
