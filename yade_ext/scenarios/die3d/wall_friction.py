"""Die-wall friction that depends on the compact's density (issue 23): lubricated dies rub less as
the compact densifies. ``wallFrictionLaw='density'`` takes the die, core rod and punch contacts'
Coulomb coefficient from a table μ(ρ) of the compact's mean density ρ (``wallFrictionTable``,
linear between its points, clamped outside them); ``'constant'`` (default) keeps ``wallFriction``.

Default table: the Modnet round robin on Distaloy AE in a lubricated die, μ falling from about 0.14
at 4.0 g/cm³ to 0.07 at 7.5 g/cm³ (the die-wall friction measured by the participating labs, as
summarised in the issue; linear between the two ends). The densities are absolute (g/cm³): with the
default aluminium powder (2.7 g/cm³ solid) the compact never reaches 4 g/cm³ and μ stays 0.14; give
``powder='iron'`` or a table of your powder.

How μ is applied: ρ = powder mass / (A x gap between the punch faces) at every ``wallFrictionUpdate``-th
state sample; μ(ρ) is set as ``phys.tangensOfFrictionAngle`` on every live contact of the die's and
the core's facets and of the punch faces (the law's cached pair constants follow it:
cpp/ElastoPlasticAdhesive.cpp, ElastoPlasticAdhesivePhys::constants), and as the wall material's
friction angle for the contacts made later. A contact made between two updates takes the pair's
mixed μ = min(μ_wall, μ_particle) (epa::mixedFriction) until the next update: with particles of μ =
0.1 that is below the table's values above 0.1, for at most one state interval."""
import math

import numpy as np

#: (density [g/cm^3], mu) of a lubricated die, Modnet round robin on Distaloy AE (default table)
MODNET_DISTALOY_AE = ((4.0, 0.14), (7.5, 0.07))


def parse_table(text):
    """(densities [g/cm^3], mu) arrays of a table 'rho:mu,rho:mu,...': at least one point, densities
    strictly increasing and positive, 0 <= mu < 1; ValueError naming the bad point."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("not a string of density:mu points")
    rho, mu = [], []
    for item in text.split(","):
        try:
            a, b = item.split(":")
            r, m = float(a), float(b)
        except ValueError:
            raise ValueError(f"{item.strip()!r} is not density:mu") from None
        if not (r > 0 and math.isfinite(r)) or not 0 <= m < 1:
            raise ValueError(f"{item.strip()!r}: needs density > 0 and 0 <= mu < 1")
        if rho and r <= rho[-1]:
            raise ValueError(f"{item.strip()!r}: the densities must increase")
        rho.append(r)
        mu.append(m)
    return np.array(rho), np.array(mu)


def mu_of_density(rho, table):
    """μ at density ``rho`` [g/cm^3]: linear between the table's points, clamped outside."""
    return float(np.interp(rho, *table))


def setup_wall_friction(p, wall_material, density_kg_m3):
    """At build, before the first contacts: with the density law, the wall material's friction angle
    from the table at the fill's density ``density_kg_m3``; returns the law's state (the table, the
    current μ) or None for the constant law."""
    if p.wallFrictionLaw != "density":
        return None
    table = parse_table(p.wallFrictionTable)
    mu = mu_of_density(density_kg_m3 * 1e-3, table)
    wall_material.frictionAngle = math.atan(mu)
    return dict(table=table, mu=mu, updates=0)


def wall_bodies(h):
    """The bodies whose contacts with particles are die-wall contacts: the die's and the core's
    facets and the punches' flat faces."""
    return (list(h["facets"]) + list(h.get("core_facets", [])) + list(h.get("level_facets", []))
            + [h["upper"]["flat"], h["lower"]["flat"]])


def apply_mu(mu, bodies, material=None):
    """Set μ on every live contact of ``bodies`` (and on ``material`` for later contacts); returns
    the number of contacts changed."""
    from yade import O
    n = 0
    for b in bodies:
        for interaction in O.interactions.withBody(b):
            if interaction.isReal:
                interaction.phys.tangensOfFrictionAngle = mu
                n += 1
    if material is not None:
        material.frictionAngle = math.atan(mu)
    return n


def update(c):
    """Every ``wallFrictionUpdate``-th call (one per state sample, sampling.Compaction.advance) but in
    the ejection: μ from the compact's mean density on the wall contacts (module doc)."""
    from yade import O
    law = c.h.get("wall_friction")
    # in the ejection the upper punch is lifted away and the gap no longer bounds the compact: mu
    # stays that of the compact's last density (output takes the final density there too)
    if law is None or c.phase == "ejection":
        return
    law["updates"] += 1
    if (law["updates"] - 1) % c.p.wallFrictionUpdate:
        return
    zu, zl = c.gap()
    rho = c.h["powder_mass"] / (c.h["area"] * (zu - zl)) * 1e-3  # g/cm^3
    law["mu"] = mu_of_density(rho, law["table"])
    law["mu_min"] = min(law.get("mu_min", law["mu"]), law["mu"])
    wall = next(m for m in O.materials if m.label == "die")
    apply_mu(law["mu"], wall_bodies(c.h), wall)
