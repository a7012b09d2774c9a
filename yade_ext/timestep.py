"""Critical time step of the thesis, eq. (3.3): dt = f_t sqrt(m / k).

m is the mass of the lightest particle and k = 6 pi c^2 sigma_y R0 (eq. 2.7) the plastic contact
stiffness of the stiffest particle pair; f_t = 0.01.
"""
import itertools
import math

DEFAULT_FT = 0.01


def plastic_stiffness(sigma_y, R0, c2=1.43):
    """k = 6 pi c^2 sigma_y R0 (eq. 2.7) [N/m]."""
    return 6.0 * math.pi * c2 * sigma_y * R0


def critical_time_step_from(masses, pairs, ft=DEFAULT_FT):
    """dt from explicit data: ``masses`` of the particles, ``pairs`` an iterable of
    (sigma_y, R0, c2) for the particle pairs that can touch."""
    masses = list(masses)
    if not masses:
        raise ValueError("critical_time_step: no particles")
    if not ft > 0:
        raise ValueError(f"critical_time_step: ft={ft} must be > 0")
    k = max(plastic_stiffness(s, r, c) for s, r, c in pairs)
    return ft * math.sqrt(min(masses) / k)


def _particle_mass(b, bodies, clump_ids):
    """The mass that moves with sphere ``b`` if it is a particle: its own (a standalone sphere), its
    clump's (a member of a clump in ``clump_ids``: a clump particle, yade_ext.clumps), else None (a
    member of another clump, e.g. the curved face of a loading element)."""
    if not b.isClumpMember:
        return b.state.mass
    if clump_ids and b.clumpId in clump_ids:
        return bodies[b.clumpId].state.mass
    return None


def critical_time_step(bodies=None, ft=DEFAULT_FT, clump_ids=None):
    """dt of eq. (3.3) for the particles among ``bodies`` (default ``O.bodies``): standalone
    spheres made of ElastoPlasticAdhesiveMat and the members of the clumps ``clump_ids`` (clump
    particles: m is the clump's mass, R0 from the members' radii); other clump members, e.g. the
    curved faces of loading elements, are not particles. Every pair of distinct (radius, material)
    kinds counts as a possible particle pair, so the result does not depend on the current contacts."""
    from yade.wrapper import ElastoPlasticAdhesiveMat, Sphere
    if bodies is None:
        from yade import O
        bodies = O.bodies
    clump_ids = frozenset(clump_ids or ())
    kinds, masses, clump_kinds = set(), [], {}
    for b in bodies:
        if b is None or not isinstance(b.shape, Sphere) or not isinstance(b.material, ElastoPlasticAdhesiveMat):
            continue
        m = _particle_mass(b, bodies, clump_ids)
        if m is None:
            continue
        masses.append(m)
        kind = (b.material.yieldStress, b.material.c2)
        if b.isClumpMember:  # members' radii are all different: only the largest of a material sets the stiffest pair
            clump_kinds[kind] = max(b.shape.radius, clump_kinds.get(kind, 0.0))
        else:
            kinds.add((b.shape.radius,) + kind)
    kinds.update((r,) + kind for kind, r in clump_kinds.items())
    if not kinds:
        raise ValueError("critical_time_step: no sphere made of ElastoPlasticAdhesiveMat")
    pairs = []
    for (r1, s1, c1), (r2, s2, c2) in itertools.combinations_with_replacement(sorted(kinds), 2):
        pairs.append((min(s1, s2), r1 * r2 / (r1 + r2), c1 if s1 <= s2 else c2))
    return critical_time_step_from(masses, pairs, ft)


def plastic_wave_transit_time(radius, density, yield_stress, c2=1.43):
    """Time for a wave at the plastic-chain speed 2R sqrt(k/m) to cross one particle [s]
    (equal spheres of ``radius``: R0 = R/2, k of eq. 2.7, m = 4/3 pi R^3 density)."""
    k = plastic_stiffness(yield_stress, radius / 2, c2)
    m = 4.0 / 3.0 * math.pi * radius ** 3 * density
    return 1.0 / math.sqrt(k / m)


#: Largest overlap / radius assumed for the stiffest contact of a scene (stability_limit): the
#: pairwise law is stretched well before it (contacts interact), so 0.2 bounds what our runs reach.
DEFAULT_MAX_OVERLAP_RATIO = 0.2
#: Contacts per particle assumed by the stability bound (12: densest packing of equal spheres).
DEFAULT_COORDINATION = 12


def _effective_modulus(E1, nu1, E2, nu2):
    return 1.0 / ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)


def contact_stiffness_bound(Estar, R0, sigma_y, c2, h0):
    """Stiffest tangent normal stiffness of a contact of effective radius R0 that reached the overlap
    h0 [N/m]: max of the plastic stiffness 6 pi c2 sigma_y R0 (eq. 2.7) and the elastic one 2 E* a,
    with a0 = sqrt(2 c2 R0 h0) (2.6, unloading/reloading, 2.8-2.11) if it yielded, sqrt(R0 h0) (Hertz)
    if it cannot (h0 <= h_y)."""
    hy = R0 * (9 * math.pi * c2 * sigma_y / (2 * Estar)) ** 2
    a = math.sqrt(2 * c2 * R0 * h0) if h0 > hy else math.sqrt(R0 * h0)
    return max(plastic_stiffness(sigma_y, R0, c2) if h0 > hy else 0.0, 2 * Estar * a)


def stability_limit(bodies=None, max_overlap_ratio=DEFAULT_MAX_OVERLAP_RATIO, coordination=DEFAULT_COORDINATION, clump_ids=None):
    """(dt_limit [s], description of the stiffest pair) of the central-difference scheme for the
    scene's stiffest possible contact.

    Every pair of particle kinds (radius, material) and every particle kind against every flat or
    non-particle body's material counts, with R0 = R against flat bodies. A contact's stiffness is
    bounded by :func:`contact_stiffness_bound` at an overlap ``max_overlap_ratio`` x the smaller
    radius. A particle with ``coordination`` such contacts to neighbours moving in opposition has the
    highest frequency omega^2 <= coordination k (1/m1 + 1/m2) (Gershgorin), and leapfrog is stable for
    omega dt < 2; so dt_limit = 2 / sqrt(coordination k (1/m1 + 1/m2)) (exact for a chain with
    coordination 2). A time step above it is unstable for some state the scene can reach. The
    members of the clumps ``clump_ids`` are particles of their clump's mass (the lightest clump of
    a member kind)."""
    from yade.wrapper import ElastoPlasticAdhesiveMat, FrictMat, Sphere
    if bodies is None:
        from yade import O
        bodies = O.bodies
    if not max_overlap_ratio > 0:
        raise ValueError(f"max_overlap_ratio={max_overlap_ratio} must be > 0")
    if not coordination >= 1:
        raise ValueError(f"coordination={coordination} must be >= 1")
    particles, flats = {}, {}
    clump_ids = frozenset(clump_ids or ())
    for b in bodies:
        if b is None or not isinstance(b.material, FrictMat):
            continue
        m = b.material
        own = isinstance(m, ElastoPlasticAdhesiveMat)
        sigma = m.yieldStress if own else math.inf
        c2 = m.c2 if own else 1.43
        props = (m.young, m.poisson, sigma, c2, m.label or type(m).__name__)
        mass = _particle_mass(b, bodies, clump_ids) if isinstance(b.shape, Sphere) and own else None
        if mass is not None:
            # clump members (all radii different): one kind per material, its largest radius and
            # lightest clump (a bound: the stiffest contact with the smallest mass)
            key = (b.shape.radius, props) if not b.isClumpMember else ("clump", props)
            r, m0 = (b.shape.radius, mass) if key not in particles else particles[key]
            particles[key] = (max(r, b.shape.radius), min(m0, mass))
        else:
            # walls, boxes, facets and clump members (loading elements' faces): flat or very large
            flats[props] = None
    if not particles:
        raise ValueError("stability_limit: no sphere made of ElastoPlasticAdhesiveMat")
    best = (math.inf, "")
    kinds = sorted((((r, props), m) for (_, props), (r, m) in particles.items()), key=lambda kv: (kv[0][0], kv[0][1][4]))
    for i, ((r1, p1), m1) in enumerate(kinds):
        partners = [((r2, p2), m2) for (r2, p2), m2 in kinds[i:]] + [((math.inf, pf), math.inf) for pf in flats]
        for (r2, p2), m2 in partners:
            R0 = r1 if math.isinf(r2) else r1 * r2 / (r1 + r2)
            Estar = _effective_modulus(p1[0], p1[1], p2[0], p2[1])
            sigma, c2 = (p1[2], p1[3]) if p1[2] <= p2[2] else (p2[2], p2[3])
            k = contact_stiffness_bound(Estar, R0, sigma, c2, max_overlap_ratio * min(r1, r2))
            inv_mass = 1 / m1 + (0 if math.isinf(m2) else 1 / m2)
            dt = 2 / math.sqrt(coordination * k * inv_mass)
            if dt < best[0]:
                other = f"{p2[4]} sphere R={r2:g} m" if not math.isinf(r2) else f"a flat {p2[4]} body"
                best = (dt, f"{p1[4]} sphere R={r1:g} m against {other} (k={k:.4g} N/m)")
    return best


def check_time_step(dt, bodies=None, **kw):
    """Raise ValueError naming the stiffest pair if ``dt`` exceeds :func:`stability_limit`."""
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt={dt} must be > 0 and finite")
    limit, pair = stability_limit(bodies, **kw)
    if dt > limit:
        raise ValueError(f"dt={dt:.4g} s exceeds the stability limit {limit:.4g} s of the stiffest possible contact: {pair}")
    return limit


def scene_time_step(p, coordination, clump_ids=None):
    """The time step of a scenario run: ``p.dt`` if > 0, else eq. (3.3) with the factor
    ``p.timestepFactor``; refused (ValueError naming the stiffest pair) above the stability limit
    for particles with ``coordination`` contacts (chains 2, 2D lattices 6, 3D 12); ``clump_ids``:
    the clumps that are particles."""
    dt = p.dt if p.dt > 0 else critical_time_step(ft=p.timestepFactor, clump_ids=clump_ids)
    check_time_step(dt, coordination=coordination, clump_ids=clump_ids)
    return dt
