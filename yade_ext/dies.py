"""Prismatic dies along z: cross-section profiles, ASCII STL files, the facets of the die wall,
cross-section area and containment from the geometry.

A die is a closed profile (polygon, vertices counter-clockwise in the xy plane) extruded along z.
Profiles: :func:`regular_polygon` (the "cylinder": ``n`` vertices on the circle of radius r),
:func:`square`, :func:`gear_profile` (a prismatic gear cavity with straight-flanked teeth), or any
prismatic mesh in an STL file (:func:`profile_from_triangles` recovers the profile from the side
triangles, :func:`mesh_cross_section_area` the area from the mesh's volume / height).

Why the die wall is not simply the STL's triangles (:func:`wall_triangles`): each flat side face of
a prism is a rectangle, i.e. two coplanar triangles sharing a diagonal; YADE's
Ig2_Facet_Sphere_ScGeom gives a sphere pressed on the face near that diagonal a face contact with
one triangle AND an edge contact with the other, i.e. nearly twice the force, in a band of the
contact radius's width along every diagonal (about 10 % of the wall contacts here). We build
every side face instead as ONE tall isosceles triangle in the face's plane: its base is the face's
top edge (the full face width w at z_top), its apex far below (at depth (z_top - z_bottom)(1/taper - 1)
under z_bottom), so between z_bottom and z_top the triangle covers the face except slivers of at
most taper*w/2 at its two ends (0.5 % of w by default, about 0.01 R: no sphere gets through) and no
two coplanar triangles share an edge. The apex region is far below anything that moves.
"""
import math
from pathlib import Path

import numpy as np


# --- profiles (pure geometry) --------------------------------------------------------------------

def _check_profile(profile, what="profile"):
    p = np.asarray(profile, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise ValueError(f"{what}: needs >= 3 vertices (x, y), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{what}: non-finite vertex")
    if polygon_area(p) <= 0:
        raise ValueError(f"{what}: vertices must be counter-clockwise with a positive area")
    return p


def polygon_area(profile):
    """Signed area of a polygon (shoelace; > 0 counter-clockwise) [m^2]."""
    p = np.asarray(profile, dtype=float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def regular_polygon(radius, n):
    """``n`` vertices on the circle of ``radius`` (the facets of a "cylinder"; area n/2 r^2 sin(2 pi/n))."""
    if not radius > 0:
        raise ValueError(f"dieRadius: die radius {radius} must be > 0")
    if not (isinstance(n, int) and n >= 3):
        raise ValueError(f"dieSegments={n} must be an integer >= 3")
    # math.cos/sin (the C library's), not numpy's: on CPUs with AVX-512 numpy computes float64 sin/cos
    # with its own SIMD code (SVML), whose last bits can differ from the C library's, and a die moved
    # by one bit settles another (chaotic) fill. (glibc picks its variant by CPU too, FMA or not: the
    # stored 3D references therefore keep their fills; tests/test_regression_die3d.py)
    a = [2 * math.pi * k / n for k in range(n)]
    return np.array([(radius * math.cos(x), radius * math.sin(x)) for x in a])


def square(half_side):
    if not half_side > 0:
        raise ValueError(f"dieRadius: half side {half_side} must be > 0")
    h = half_side
    return np.array([[-h, -h], [h, -h], [h, h], [-h, h]], dtype=float)


def gear_profile(root_radius, tip_radius, teeth, root_width=0.5, tip_width=0.33, root_points=3):
    """A gear-shaped cavity: ``teeth`` straight-flanked teeth between the root circle and the tip
    circle. ``root_width``/``tip_width``: angular width of a tooth at its root/tip as a fraction of
    the pitch angle 2 pi/teeth; the root land between teeth is a polygon with ``root_points``
    segments on the root circle, the tip land a straight segment. Counter-clockwise."""
    if not (isinstance(teeth, int) and teeth >= 3):
        raise ValueError(f"gearTeeth={teeth} must be an integer >= 3")
    if not 0 < root_radius < tip_radius:
        raise ValueError(f"gear radii: need 0 < gearRootRadius ({root_radius}) < gearTipRadius ({tip_radius})")
    if not 0 < tip_width <= root_width < 1:
        raise ValueError(f"gear tooth widths: need 0 < tip_width ({tip_width}) <= root_width ({root_width}) < 1")
    pitch = 2 * math.pi / teeth
    pts = []
    for k in range(teeth):
        c = k * pitch
        a_r, a_t = 0.5 * root_width * pitch, 0.5 * tip_width * pitch
        pts.append((root_radius * math.cos(c - a_r), root_radius * math.sin(c - a_r)))
        pts.append((tip_radius * math.cos(c - a_t), tip_radius * math.sin(c - a_t)))
        pts.append((tip_radius * math.cos(c + a_t), tip_radius * math.sin(c + a_t)))
        pts.append((root_radius * math.cos(c + a_r), root_radius * math.sin(c + a_r)))
        # root land up to the next tooth (intermediate points on the root circle)
        a0, a1 = c + a_r, c + pitch - a_r
        for j in range(1, root_points):
            a = a0 + (a1 - a0) * j / root_points
            pts.append((root_radius * math.cos(a), root_radius * math.sin(a)))
    return np.array(pts)


def signed_distance(points, profile):
    """Distance of points (k x 2) to the polygon boundary, positive inside, negative outside [m]."""
    p = _check_profile(profile)
    q = np.asarray(points, dtype=float).reshape(-1, 2)
    a, b = p, np.roll(p, -1, axis=0)
    ab = b - a
    # distance to every edge (k x n)
    t = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0, 1)
    closest = a[None] + t[..., None] * ab[None]
    d = np.sqrt(((q[:, None, :] - closest) ** 2).sum(-1)).min(axis=1)
    # inside test by ray casting along +x
    x, y = q[:, 0][:, None], q[:, 1][:, None]
    crosses = ((a[None, :, 1] > y) != (b[None, :, 1] > y)) & \
        (x < a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / np.where(ab[None, :, 1] == 0, 1, ab[None, :, 1]))
    inside = crosses.sum(axis=1) % 2 == 1
    return np.where(inside, d, -d)


def area_within_radius(profile, radius):
    """Area of the die's cross-section within ``radius`` of the die axis (the polygon intersected
    with the disc of that radius about the origin) [m^2], exact: the sum over the edges (p, q) of the
    signed area of the triangle (0, p, q) intersected with the disc; a piece of an edge inside the
    disc adds its triangle, a piece outside adds the circular sector r^2 dtheta / 2. The radial
    density profile divides by this: in a gear die the outer rings hold teeth and die steel, and a
    ring's full annulus would count the steel as pores."""
    p = _check_profile(profile)
    r = float(radius)
    if not r >= 0:
        raise ValueError(f"radius={radius} must be >= 0")
    if r == 0:
        return 0.0
    total = 0.0
    for a, b in zip(p, np.roll(p, -1, axis=0)):
        # points where the segment a + t (b - a), 0 <= t <= 1, crosses the circle: |a + t d|^2 = r^2
        d = b - a
        A, B, C = d @ d, 2 * (a @ d), a @ a - r * r
        cuts = [0.0]
        disc = B * B - 4 * A * C
        if disc > 0:
            s = math.sqrt(disc)
            cuts += sorted(t for t in ((-B - s) / (2 * A), (-B + s) / (2 * A)) if 0 < t < 1)
        cuts.append(1.0)
        for t0, t1 in zip(cuts[:-1], cuts[1:]):
            u, v = a + t0 * d, a + t1 * d
            mid = a + 0.5 * (t0 + t1) * d
            if mid @ mid < r * r:  # inside the disc (a tangent point is not): the triangle (0, u, v)
                total += 0.5 * (u[0] * v[1] - u[1] * v[0])
            else:  # outside: the sector between the directions of u and v
                total += 0.5 * r * r * math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)
    return total


# --- meshes --------------------------------------------------------------------------------------

def prism_triangles(profile, z0, z1):
    """Closed triangle mesh of the prism (sides: two triangles per edge; caps: a fan from the
    profile's vertex mean, valid for profiles star-shaped about it, as ours are). Outward normals."""
    p = _check_profile(profile)
    c = p.mean(axis=0)
    tris = []
    n = len(p)
    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        A0, B0, A1, B1 = (*a, z0), (*b, z0), (*a, z1), (*b, z1)
        tris += [(A0, B0, B1), (A0, B1, A1)]
        tris += [((*c, z0), B0, A0), ((*c, z1), A1, B1)]
    return np.array(tris, dtype=float)


def write_ascii_stl(path, triangles, name="die"):
    """ASCII STL of triangles (k x 3 x 3) with their right-hand normals."""
    t = np.asarray(triangles, dtype=float)
    lines = [f"solid {name}"]
    for v0, v1, v2 in t:
        nrm = np.cross(v1 - v0, v2 - v0)
        nrm = nrm / (np.linalg.norm(nrm) or 1.0)
        lines.append(f"  facet normal {nrm[0]:.9e} {nrm[1]:.9e} {nrm[2]:.9e}")
        lines.append("    outer loop")
        for v in (v0, v1, v2):
            lines.append(f"      vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_gear_stl(path, root_radius, tip_radius, teeth, z0, z1, **kw):
    """The package's gear die (generated, not hand-made): :func:`gear_profile` extruded from z0 to z1."""
    return write_ascii_stl(path, prism_triangles(gear_profile(root_radius, tip_radius, teeth, **kw), z0, z1), name=f"gear{teeth}")


def load_stl_triangles(path):
    """Triangles (k x 3 x 3, global coordinates) of an STL file read by YADE's ``ymport.stl``."""
    from yade import ymport
    if not Path(path).is_file():
        raise ValueError(f"dieStl={str(path)!r}: no such file")
    bodies = ymport.stl(str(path))
    if not bodies:
        raise ValueError(f"dieStl={str(path)!r}: no triangles read")
    tris = []
    for b in bodies:
        pos, ori = b.state.pos, b.state.ori
        tris.append([list(pos + ori * v) for v in b.shape.vertices])
    return np.array(tris, dtype=float)


def mesh_volume(triangles):
    """Volume enclosed by a closed, consistently oriented mesh (divergence theorem) [m^3]."""
    t = np.asarray(triangles, dtype=float)
    return abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()) / 6.0)


def mesh_cross_section_area(triangles):
    """Cross-section of a prismatic mesh along z: enclosed volume / height [m^2]."""
    t = np.asarray(triangles, dtype=float)
    h = t[..., 2].max() - t[..., 2].min()
    if not h > 0:
        raise ValueError("die mesh has no extent along z (the die axis)")
    return mesh_volume(t) / h


def profile_from_triangles(triangles, tol=None):
    """The cross-section polygon of a prismatic mesh along z: the side triangles (normal in the xy
    plane) cut at mid-height give segments, chained into one counter-clockwise loop; collinear
    consecutive points (a face cut in two by its diagonal) are merged."""
    t = np.asarray(triangles, dtype=float)
    zmin, zmax = t[..., 2].min(), t[..., 2].max()
    zm = 0.5 * (zmin + zmax)
    scale = np.abs(t[..., :2]).max()
    tol = 1e-6 * scale if tol is None else tol
    segs = []
    for tri in t:
        nrm = np.cross(tri[1] - tri[0], tri[2] - tri[0])
        if abs(nrm[2]) > 1e-6 * np.linalg.norm(nrm):
            continue  # a cap
        pts = []
        for i in range(3):
            a, b = tri[i], tri[(i + 1) % 3]
            if (a[2] - zm) * (b[2] - zm) < 0:
                s = (zm - a[2]) / (b[2] - a[2])
                pts.append(a[:2] + s * (b[:2] - a[:2]))
        if len(pts) == 2 and np.linalg.norm(pts[0] - pts[1]) > tol:
            segs.append(pts)
    if len(segs) < 3:
        raise ValueError("die mesh: not a prism along z (fewer than 3 side faces cut at mid-height)")
    # chain segments by shared end points
    key = lambda q: (round(q[0] / tol), round(q[1] / tol))  # noqa: E731
    nbrs = {}
    for a, b in segs:
        nbrs.setdefault(key(a), []).append(b)
        nbrs.setdefault(key(b), []).append(a)
        nbrs.setdefault(("pt", key(a)), a)
        nbrs.setdefault(("pt", key(b)), b)
    start = segs[0][0]
    loop, prev, cur = [start], None, start
    for _ in range(len(segs) + 1):
        options = [q for q in nbrs[key(cur)] if prev is None or key(q) != key(prev)]
        if not options:
            raise ValueError("die mesh: the side faces do not form a closed profile")
        nxt = options[0]
        if key(nxt) == key(start):
            break
        loop.append(nxt)
        prev, cur = cur, nxt
    else:
        raise ValueError("die mesh: the side faces do not form a single closed profile")
    p = np.array(loop)
    # merge collinear points
    keep = []
    n = len(p)
    for i in range(n):
        a, b, c = p[i - 1], p[i], p[(i + 1) % n]
        if abs(np.cross(b - a, c - b)) > 1e-5 * np.linalg.norm(b - a) * np.linalg.norm(c - b):  # float STL noise
            keep.append(b)
    p = np.array(keep)
    if polygon_area(p) < 0:
        p = p[::-1]
    return p


def wall_triangles(profile, z_bottom, z_top, taper=0.005):
    """The die wall as one tall triangle per side face (module doc): base = the face's top edge at
    ``z_top``, apex below ``z_bottom`` such that at z_bottom the triangle still covers the face but
    slivers of ``taper``/2 of its width at each end. Returns k x 3 x 3 vertices."""
    p = _check_profile(profile)
    if not z_top > z_bottom:
        raise ValueError(f"die wall: z_top {z_top} must be > z_bottom {z_bottom}")
    if not 0 < taper < 1:
        raise ValueError(f"die wall taper {taper} must be in (0, 1)")
    depth = (z_top - z_bottom) * (1.0 / taper - 1.0)
    tris = []
    n = len(p)
    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        m = 0.5 * (a + b)
        tris.append(((*a, z_top), (*m, z_bottom - depth), (*b, z_top)))
    return np.array(tris, dtype=float)
