"""Clump particles in the die (``particleShape='clump'``, yade_ext.clumps): their shapes and
orientations, their place in the fill's lattice, and the clumps built in YADE from member spheres.

Each particle of radius R_i (the sphere it replaces: yade_ext.packing3d.particle_sizes_and_kinds)
becomes a clump of the same solid volume 4/3 pi R_i^3 (the union of its members): a template
(generated from ``seed`` with ``clumpMembers``, or drawn at random from ``clumpTemplates``) scaled to
that volume, in a uniformly random orientation. The clumps' bounding spheres take the lattice sites
of the spheres (the bounding radius is the lattice's radius), so no two clumps touch at the start.

A fill or a scene describes clumps by their member spheres: ``centres`` and ``radii`` of the
members, ``clump_of`` (member -> particle index) and ``kinds`` per member (one material a clump).
"""
import math

import numpy as np

from ... import clumps, packing3d


def shapes(p, radii):
    """[(member offsets n_k x 3 [m] in the clump's orientation, member radii [m])] of the clumps
    replacing spheres of ``radii``, and their bounding radii [m] (module doc; reproducible from ``seed``)."""
    n = len(radii)
    if p.clumpTemplates:
        templates = clumps.read_templates(p.clumpTemplates)
        pick = np.random.default_rng([p.seed, 23, 1]).integers(len(templates), size=n)
    else:
        templates = clumps.generate_templates(n, p.seed, p.clumpMembers)
        pick = np.arange(n)
    rotations = clumps.random_rotations(n, np.random.default_rng([p.seed, 23, 2]))
    unit = {}
    out, bounding = [], np.empty(n)
    for i in range(n):
        t = templates[pick[i]]
        if pick[i] not in unit:
            unit[pick[i]] = t.unit_volume()
        s = radii[i] * (4.0 / 3.0 * math.pi / unit[pick[i]]) ** (1.0 / 3.0)  # the union's volume is the sphere's
        out.append((s * t.offsets @ rotations[i].T, s * t.radii))
        bounding[i] = s
    return out, bounding


def place(p, radii, kinds, profile):
    """The clumps' members on the fill's loose lattice: (member centres, member radii, clump_of,
    member kinds, top of the lattice)."""
    sh, bounding = shapes(p, radii)
    sites, top = packing3d.loose_lattice(bounding, profile, 0.0, p.fillGap, p.seed)
    centres = np.vstack([sites[i] + off for i, (off, _) in enumerate(sh)])
    member_radii = np.concatenate([r for _, r in sh])
    clump_of = np.concatenate([np.full(len(r), i) for i, (_, r) in enumerate(sh)])
    member_kinds = [kinds[i] for i in clump_of]
    return centres, member_radii, clump_of, member_kinds, top


def add(centres, radii, kinds, clump_of, mats, mask):
    """The clumps in O (yade_ext.clumps.add_clump: exact mass properties of the union) of materials
    ``mats[kind]``, members in collision group ``mask``: (clump ids, member ids in the order given,
    union volume of each clump [m^3])."""
    from yade import O
    clump_ids, member_ids, volumes = [], np.empty(len(radii), dtype=int), []
    for k in range(int(clump_of.max()) + 1):
        sel = np.flatnonzero(clump_of == k)
        mat = mats[kinds[sel[0]]]
        cid, mids = clumps.add_clump(centres[sel], radii[sel], mat, mask)
        clump_ids.append(cid)
        member_ids[sel] = mids
        volumes.append(O.bodies[cid].state.mass / mat.density)
    return clump_ids, member_ids.tolist(), np.array(volumes)


def neighbour_pairs(member_clump):
    """Distinct pairs of clumps in contact now (a pair touching through several member pairs counts
    once); ``member_clump`` maps a body id to its clump's index (-1: not a clump member)."""
    from yade import O
    pairs = set()
    n = len(member_clump)
    for I in O.interactions:
        if not I.isReal or I.id1 >= n or I.id2 >= n:
            continue
        a, b = member_clump[I.id1], member_clump[I.id2]
        if a >= 0 and b >= 0:
            pairs.add((min(a, b), max(a, b)))
    return len(pairs)


def volume_weights(radii, clump_of, volumes):
    """Per member: the clump's union volume / the sum of its members' volumes (a member's share of
    the solid volume in the slice and ring densities; overlaps are not counted twice)."""
    v = 4.0 / 3.0 * math.pi * np.asarray(radii) ** 3
    total = np.bincount(clump_of, weights=v)
    return np.asarray(volumes)[clump_of] / total[clump_of]
