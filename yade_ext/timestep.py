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


def critical_time_step(bodies=None, ft=DEFAULT_FT):
    """dt of eq. (3.3) for the particles among ``bodies`` (default ``O.bodies``): standalone
    spheres made of ElastoPlasticAdhesiveMat (clump members, e.g. the curved faces of loading
    elements, are not particles). Every pair of distinct (radius, material) kinds counts as a
    possible particle pair, so the result does not depend on the current contacts."""
    from yade.wrapper import ElastoPlasticAdhesiveMat, Sphere
    if bodies is None:
        from yade import O
        bodies = O.bodies
    kinds, masses = set(), []
    for b in bodies:
        if b is None or b.isClumpMember or not isinstance(b.shape, Sphere) or not isinstance(b.material, ElastoPlasticAdhesiveMat):
            continue
        masses.append(b.state.mass)
        kinds.add((b.shape.radius, b.material.yieldStress, b.material.c2))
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
