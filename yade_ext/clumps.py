"""Non-spherical particles as YADE clumps: rigid unions of overlapping spheres (issue 23).

A **template** is a clump shape in units of its bounding radius: member centres (offsets from the
centre of the bounding sphere) and member radii, every member inside the unit sphere
(``|offset| + r <= 1``). Templates are

- generated reproducibly from a seed (:func:`generate_templates`): n members (2, 3, 4 with equal
  probability, or a fixed count); member k's radius, relative to the first one's, uniform in
  [0.6, 1]; member k (k >= 1) is attached to a uniformly chosen earlier member a at the centre
  distance u (r_a + r_k), u uniform in [0.4, 0.8] (overlapping, never touching only), in a uniformly
  random direction, redrawn if it would lie inside another member; the shape is then centred on the
  mean of the member centres and scaled so that the largest ``|offset| + r`` is 1;
- or read from a file (:func:`read_templates`): JSON ``{"templates": [[[x, y, z, r], ...], ...]}``
  (a list of templates, each a list of members ``[x, y, z, r]``) or text: one member ``x y z r`` a
  line, templates separated by blank lines, ``#`` starts a comment. Units: the bounding radius.

:func:`validate` rejects (ValueError naming the template and member) a template with no member, a
non-finite value, a non-positive radius or a member outside the bounding radius.

Mass properties (:func:`mass_properties`): volume, centroid and inertia tensor of the union of the
members (overlaps counted once), uniform density. The union is split into the parts of member i
outside the members j < i; each part is integrated in spherical coordinates about the centre of
member i: along a ray the covered stretches are the chords of the members j < i (a quadratic each),
so the radial integrals of t^2, t^3, t^4 are exact (inclusion-exclusion of the chords); the
directions are a Gauss-Legendre (cos theta) x uniform (phi) product rule. The integrand is continuous
with kinks where a ray grazes an intersection circle; at the default 64 x 128 directions the
volume is within 1e-4 relative of the two-sphere lens formula (tests/test_clumps.py).

YADE (:func:`add_clump`): ``Clump::updateProperties`` integrates overlapping sphere members on a
grid (``discretization``), accurate to ~1/discretization; a non-spherical member's mass, inertia
and orientation are taken from its State. The members are therefore appended as placeholder Boxes
whose States carry the exact mass properties (member masses = barycentric weights putting the
centre of mass at the union's centroid; the first member carries the rest of the inertia tensor), and
are given their Sphere shapes after ``appendClumped``: the clump's centre, principal axes, mass and
principal inertia are those of the union. Members of one clump never interact (YADE's collider skips
pairs of one clump).
"""
import functools
import json
import math
from pathlib import Path

import numpy as np

MEMBER_COUNTS = (2, 3, 4)
TOLERANCE = 1e-9  # a member may reach the bounding sphere up to this (rounding of a file's numbers)
DIRECTIONS = 64   # Gauss-Legendre nodes in cos(theta) of the mass-property quadrature (2x as many in phi)


class Template:
    """A clump shape: ``offsets`` (n x 3) and ``radii`` (n) in units of the bounding radius."""

    def __init__(self, offsets, radii, name=""):
        self.offsets = np.asarray(offsets, dtype=float).reshape(-1, 3)
        self.radii = np.asarray(radii, dtype=float).reshape(-1)
        self.name = name

    def __len__(self):
        return len(self.radii)

    def unit_volume(self):
        """Union volume of the template at bounding radius 1."""
        return mass_properties(self.offsets, self.radii)[0]


def validate(template, what="clump template"):
    """ValueError naming ``what`` and the member if ``template`` is malformed (module doc)."""
    off, r = template.offsets, template.radii
    if len(r) < 1:
        raise ValueError(f"{what}: no member (a clump needs at least 1)")
    if off.shape != (len(r), 3):
        raise ValueError(f"{what}: {off.shape[0]} offsets for {len(r)} radii")
    for k in range(len(r)):
        m = f"{what}, member {k + 1}"
        if not (np.all(np.isfinite(off[k])) and np.isfinite(r[k])):
            raise ValueError(f"{m}: non-finite value (x, y, z, r) = {tuple(off[k]) + (r[k],)}")
        if not r[k] > 0:
            raise ValueError(f"{m}: radius {r[k]} must be > 0")
        reach = float(np.linalg.norm(off[k]) + r[k])
        if reach > 1 + TOLERANCE:
            raise ValueError(f"{m}: outside its bounding radius (|offset| + r = {reach:.6g} > 1)")
    return template


def generate_templates(n, seed, members=0):
    """``n`` templates (module doc), reproducible from ``seed``; ``members`` 0: 2-4 at random, else fixed."""
    if not (members == 0 or 1 <= members <= 4):
        raise ValueError(f"clumpMembers={members} must be 0 (2-4 at random) or 1-4")
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        k = int(rng.choice(MEMBER_COUNTS)) if members == 0 else members
        radii = np.concatenate([[1.0], rng.uniform(0.6, 1.0, k - 1)])
        centres = [np.zeros(3)]
        while len(centres) < k:
            r = radii[len(centres)]
            a = int(rng.integers(len(centres)))
            u = rng.normal(size=3)
            c = centres[a] + rng.uniform(0.4, 0.8) * (radii[a] + r) * u / np.linalg.norm(u)
            if all(np.linalg.norm(c - cj) > abs(r - radii[j]) for j, cj in enumerate(centres)):
                centres.append(c)
        c = np.array(centres)
        c -= c.mean(axis=0)
        s = float((np.linalg.norm(c, axis=1) + radii).max())
        out.append(validate(Template(c / s, radii / s, f"generated {i + 1}"), f"generated clump template {i + 1}"))
    return out


def read_templates(path):
    """Templates from a JSON or text file (module doc); ValueError naming the file and template."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"clumpTemplates={str(path)!r}: no such file")
    text = path.read_text()
    if path.suffix.lower() == ".json":
        try:
            raw = json.loads(text)["templates"]
        except (ValueError, KeyError, TypeError) as e:
            raise ValueError(f"clumpTemplates={str(path)!r}: not a JSON object with a 'templates' list ({e})") from None
    else:
        raw, cur = [], []
        for line in text.splitlines() + [""]:
            line = line.split("#", 1)[0].strip()
            if line:
                cur.append(line.split())
            elif cur:
                raw.append(cur)
                cur = []
    if not raw:
        raise ValueError(f"clumpTemplates={str(path)!r}: no template")
    out = []
    for i, t in enumerate(raw):
        what = f"clumpTemplates={str(path)!r}, template {i + 1}"
        try:
            a = np.array([[float(v) for v in m] for m in t], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: a member is not 4 numbers x y z r") from None
        if a.size and (a.ndim != 2 or a.shape[1] != 4):
            raise ValueError(f"{what}: a member is not 4 numbers x y z r")
        a = a.reshape(-1, 4)
        out.append(validate(Template(a[:, :3], a[:, 3], f"{path.name} {i + 1}"), what))
    return out


@functools.lru_cache(maxsize=4)
def _directions(n):
    mu, w_mu = np.polynomial.legendre.leggauss(n)
    phi = (np.arange(2 * n) + 0.5) * math.pi / n
    MU, PHI = np.meshgrid(mu, phi, indexing="ij")
    s = np.sqrt(1 - MU ** 2)
    u = np.column_stack([(s * np.cos(PHI)).ravel(), (s * np.sin(PHI)).ravel(), MU.ravel()])
    w = np.repeat(w_mu, 2 * n) * (math.pi / n)  # sums to 4 pi
    return u, w


def mass_properties(centres, radii, n=DIRECTIONS):
    """(volume, centroid (3), inertia tensor about the centroid (3 x 3)) of the union of spheres
    (``centres`` n x 3, ``radii``) at unit density (module doc)."""
    c = np.asarray(centres, dtype=float).reshape(-1, 3)
    r = np.asarray(radii, dtype=float).reshape(-1)
    u, w = _directions(n)
    V, S, M2 = 0.0, np.zeros(3), np.zeros((3, 3))
    for i in range(len(r)):
        lo, hi = [], []
        for j in range(i):
            d = c[j] - c[i]
            b = u @ d
            disc = b * b - (d @ d - r[j] ** 2)
            root = np.sqrt(np.maximum(disc, 0.0))
            a1, a2 = np.clip(b - root, 0, r[i]), np.clip(b + root, 0, r[i])
            a2 = np.where(disc > 0, a2, a1)  # a ray missing member j: an empty chord
            lo.append(a1)
            hi.append(a2)
        # integrals of t^2, t^3, t^4 over the part of each ray in member i and outside the members j < i
        T = np.array([np.full(len(w), r[i] ** (k + 1) / (k + 1)) for k in (2, 3, 4)])
        # the union of the chords by inclusion-exclusion: an intersection of intervals is an interval
        for mask in range(1, 2 ** i):
            sub = [j for j in range(i) if mask >> j & 1]
            a = np.max([lo[j] for j in sub], axis=0)
            e = np.min([hi[j] for j in sub], axis=0)
            e = np.maximum(e, a)
            sign = -1.0 if len(sub) % 2 else 1.0
            e3, a3 = e * e * e, a * a * a
            T[0] += sign * (e3 - a3) / 3
            T[1] += sign * (e3 * e - a3 * a) / 4
            T[2] += sign * (e3 * e * e - a3 * a * a) / 5
        wT2, wT3, wT4 = T[0] * w, T[1] * w, T[2] * w
        V += wT2.sum()
        first = u.T @ wT3
        S += c[i] * wT2.sum() + first
        M2 += np.outer(c[i], c[i]) * wT2.sum() + np.outer(c[i], first) + np.outer(first, c[i]) + (u.T * wT4) @ u
    g = S / V
    C = M2 - V * np.outer(g, g)  # second moments about the centroid
    return V, g, np.trace(C) * np.eye(3) - C


def random_rotations(n, rng):
    """``n`` rotation matrices uniform on SO(3) (unit quaternions with normal components)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)


def placeholder_states(centres, radii, density):
    """Masses (n), inertia tensors (n x 3 x 3, about each member's centre) that sum to the union's
    mass, centre of mass and inertia tensor (module doc); also (mass, centroid, inertia tensor)."""
    c = np.asarray(centres, dtype=float).reshape(-1, 3)
    ref = c.mean(axis=0)  # integrate near the clump: world coordinates would lose digits
    V, g, J = mass_properties(c - ref, radii)
    M, g, J = density * V, g + ref, density * J
    n = len(c)
    A = np.vstack([np.ones(n), c.T])
    m = np.linalg.lstsq(A, M * np.concatenate([[1.0], g]), rcond=None)[0]
    # The centroid of 2 (3) members lies on their axis (plane) by symmetry, up to the quadrature's
    # error: the centre of mass is its projection there (and the tensor is moved to it).
    proj = (A @ m)[1:] / (A @ m)[0]
    d = g - proj
    size = float(np.ptp(c, axis=0).max() + 2 * np.max(radii))
    if np.linalg.norm(d) > 1e-3 * size:
        raise ValueError(f"clump: its centroid is {np.linalg.norm(d):.3g} m off the affine span of the member centres")
    g, J = proj, J + M * (d @ d * np.eye(3) - np.outer(d, d))
    x = c - g
    point = sum(m[k] * (x[k] @ x[k] * np.eye(3) - np.outer(x[k], x[k])) for k in range(n))
    tensors = np.zeros((n, 3, 3))
    tensors[0] = J - point  # about member 0's centre: point masses at the centres carry the rest
    return m, tensors, (M, g, J)


def add_clump(centres, radii, material, mask=1):
    """Append a clump of spheres (world ``centres`` n x 3 [m], ``radii`` [m]) of ``material`` (its
    density) with the exact mass properties of their union (module doc); returns (clump id, member ids)."""
    from yade import O, utils
    from yade import Matrix3, Quaternion
    from yade.wrapper import Sphere
    m, tensors, _ = placeholder_states(centres, radii, material.density)
    proxies = []
    for k, (c, r) in enumerate(zip(centres, radii)):
        b = utils.box(tuple(float(x) for x in c), (r, r, r), material=material)
        lam, Q = np.linalg.eigh(tensors[k])
        if np.linalg.det(Q) < 0:
            Q[:, 0] *= -1
        b.state.mass = float(m[k])
        b.state.inertia = tuple(float(x) for x in lam)
        # Clump::inertiaTensorRotate takes a member's world tensor as T^T diag(I) T, T its orientation's
        # rotation matrix: T = Q^T for the tensor Q diag(lam) Q^T
        b.state.ori = Quaternion(Matrix3(*Q.T.ravel().tolist()))
        b.groupMask = mask
        proxies.append(b)
    cid, mids = O.bodies.appendClumped(proxies, discretization=0)
    for k, i in enumerate(mids):
        b = O.bodies[i]
        b.shape = Sphere(radius=float(radii[k]), color=b.shape.color)
        b.state.mass = float(m[k])
    return cid, list(mids)
