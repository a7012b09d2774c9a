"""The standard engine list of yade_ext scenes (contact-law.md, 'Integration')::

    ThreadBudget               at most bodies / min_bodies_per_thread of the requested threads, and
                               InteractionLoop at most interactions / 256 of them
    ForceResetter
    InsertionSortCollider      spheres, walls, boxes, facets
    InteractionOrder           the interactions in space order (multi-threaded steps of large scenes)
    [SphereContactLoop]        with contact_loop='own' (or 'auto', if the scene allows it): the
                               particle-particle contacts in flat arrays with a neighbour list of their
                               own (cpp/SphereContactLoop.hpp); O.interactions still lists them
                               (yade_ext/interactions_view.py)
    InteractionLoop            Ig2 (ScGeom for sphere-sphere/wall/box/facet),
                               Ip2 (ours-ours and FrictMat-ours), our Law2
    BulkResponse               the high-density bulk response of materials with highDensity='bulk'
                               (cpp/BulkResponse.hpp; does nothing without such a material)
    ElastoPlasticAdhesiveFaultCheck   turns a fault found inside the loop into an exception
    [extra engines: recorders, loading-element controllers...]
    NewtonIntegrator           damping 0 (YADE's default 0.2 would damp the shock), no gravity; it reads
                               each body's memory ahead (tools/yade-patches/0004)

A StabilityCheck (the time step against the contacts that exist) can be placed between the
interaction loop and the fault check (``stability_check``).
"""
LAW_LABEL = "contactLaw"
INTEGRATOR_LABEL = "newton"
BULK_LABEL = "bulkResponse"


def geometry_functors():
    """The Ig2 list of every scene: ScGeom for sphere-sphere, -wall, -box, -facet and -FlatAnnulus
    contacts (cpp/FlatAnnulus.hpp: the punch faces of a multi-level part)."""
    from yade.wrapper import (Ig2_Box_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom, Ig2_FlatAnnulus_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom)
    return [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(),
            Ig2_FlatAnnulus_Sphere_ScGeom()]


def hertz_mindlin_functors():
    """(Ig2, Ip2, Law2) lists of YADE's Hertz-Mindlin law on the same geometry, the benchmarks'
    baseline (a scene of FrictMats, or of our materials, which are FrictMats)."""
    from yade.wrapper import Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin
    return geometry_functors(), [Ip2_FrictMat_FrictMat_MindlinPhys()], [Law2_ScGeom_MindlinPhys_Mindlin()]


def contact_law_functors():
    """(Ig2 list, Ip2 list, Law2 list) for InteractionLoop."""
    from yade.wrapper import (Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys,
                              Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys,
                              Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive)
    geoms = geometry_functors()
    physs = [Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys(),
             Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys()]
    laws = [Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive(label=LAW_LABEL)]
    return geoms, physs, laws


import os

#: Bodies per OpenMP thread below which a thread does not pay: None = ThreadBudget's own default
#: (``minBodiesPerThread`` in cpp/ThreadBudget.hpp, where the measurements behind it are given).
#: YADE_EXT_MIN_BODIES_PER_THREAD overrides it (0: every requested thread, as the 2-thread tests do; then
#: InteractionLoop too keeps every thread, whatever its interactions: ThreadBudget.minInteractionsPerThread = 0).
_env_min_bodies = os.environ.get("YADE_EXT_MIN_BODIES_PER_THREAD")
MIN_BODIES_PER_THREAD = int(_env_min_bodies) if _env_min_bodies is not None else None


CONTACT_LOOPS = ("generic", "own", "auto")
CONTACT_LOOP_LABEL = "sphereContactLoop"
#: groupMask of the bodies that are not particles (tools, walls) in a scene whose particles keep YADE's
#: default mask 1: SphereContactLoop takes the pairs of mask-1 spheres and needs every other body to
#: differ from 1 while sharing its bit (so that the collider still gives their contacts with particles).
NON_PARTICLE_MASK = 3


def mark_non_particles(ids, mask=NON_PARTICLE_MASK):
    """Give the bodies ``ids`` (tools, walls) ``mask``, as contact_loop='own' needs (a mask other than the
    particles', sharing their bit); with the generic path this changes no contact as long as ``mask`` adds
    no bit another body has (every pair that met before still shares a bit, and no new pair does)."""
    from yade import O
    for i in ids:
        O.bodies[i].groupMask = mask


def standard_engines(extra=(), gravity=(0.0, 0.0, 0.0), damping=0.0, integrator=True, functors=None,
                     min_bodies_per_thread=MIN_BODIES_PER_THREAD, stability_check=None, contact_loop="generic"):
    """Engine list for O.engines. ``extra`` engines run after the contact forces are known and
    before integration (recorders, controllers). ``functors`` overrides (Ig2, Ip2, Law2) lists,
    e.g. to compare with another law in a benchmark. ``stability_check``: a StabilityCheck engine
    (cpp/StabilityCheck.hpp) placed between the interaction loop and the fault check, which raises
    what it finds. ``contact_loop``: 'generic' (YADE's InteractionLoop for every contact), 'own'
    (SphereContactLoop for the contacts between particles, InteractionLoop for the rest), or 'auto'
    ('own' if the scene allows it at the first step, else 'generic': SphereContactLoop.automatic). With a
    SphereContactLoop, O.interactions still lists every contact (yade_ext/interactions_view.py)."""
    from yade.wrapper import (Bo1_Box_Aabb, Bo1_Facet_Aabb, Bo1_FlatAnnulus_Aabb, Bo1_Sphere_Aabb, Bo1_Wall_Aabb,
                              ElastoPlasticAdhesiveFaultCheck, ForceResetter, InsertionSortCollider, InteractionLoop,
                              NewtonIntegrator)
    if not damping >= 0:
        raise ValueError(f"damping={damping} must be >= 0")
    if contact_loop not in CONTACT_LOOPS:
        raise ValueError(f"contact_loop={contact_loop!r} must be one of {CONTACT_LOOPS}")
    if contact_loop == "own" and functors is not None:
        raise ValueError("contact_loop='own' computes our law itself: it cannot be combined with other functors")
    if contact_loop == "auto" and functors is not None:
        contact_loop = "generic"  # another law: only the generic path runs it
    geoms, physs, laws = functors if functors is not None else contact_law_functors()
    from yade.wrapper import BulkResponse, InteractionOrder, ThreadBudget
    budget = {} if min_bodies_per_thread is None else dict(minBodiesPerThread=min_bodies_per_thread)
    if min_bodies_per_thread == 0:  # every requested thread: for InteractionLoop too
        budget["minInteractionsPerThread"] = 0
    engines = [
        # fewer threads than requested when the scene is too small for them to pay (cpp/ThreadBudget.hpp)
        ThreadBudget(label="threadBudget", **budget),
        ForceResetter(),
        # Without an integrator (imposed kinematics) the collider cannot use Verlet distances.
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb(), Bo1_Box_Aabb(), Bo1_Facet_Aabb(), Bo1_FlatAnnulus_Aabb()],
                              **({} if integrator else dict(verletDist=0))),
        # with 2 threads at compaction density 1.4-2.4x (median 2.15) instead of 1.0-1.2x; one-thread runs untouched
        # (cpp/InteractionOrder.hpp)
        InteractionOrder(label="interactionOrder"),
    ]
    if contact_loop in ("own", "auto"):
        from yade.wrapper import SphereContactLoop

        from . import interactions_view
        interactions_view.install()
        engines.append(SphereContactLoop(label=CONTACT_LOOP_LABEL, automatic=contact_loop == "auto"))
    engines += [
        InteractionLoop(geoms, physs, laws),
        # per-particle bulk response (ElastoPlasticAdhesiveMat.highDensity='bulk'); a no-op without it
        BulkResponse(label=BULK_LABEL),
    ]
    if stability_check is not None:
        engines.append(stability_check)
    engines += [
        ElastoPlasticAdhesiveFaultCheck(),
    ]
    engines += list(extra)
    if integrator:
        engines.append(NewtonIntegrator(damping=damping, gravity=tuple(gravity), label=INTEGRATOR_LABEL))
    return engines


def contact_law(omega=None):
    """The Law2 functor of the scene's InteractionLoop (to read its separated-contact history)."""
    from yade.wrapper import InteractionLoop, Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive
    if omega is None:
        from yade import O as omega
    for e in omega.engines:
        if isinstance(e, InteractionLoop):
            for f in e.lawDispatcher.functors:
                if isinstance(f, Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive):
                    return f
    raise LookupError("no Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive in O.engines")


def separated_history(omega=None):
    """The kept histories of separated contacts (ElastoPlasticAdhesivePhys, id1 < id2): the Law2's, and
    SphereContactLoop's for the particle pairs it runs."""
    from yade.wrapper import SphereContactLoop
    if omega is None:
        from yade import O as omega
    out = list(contact_law(omega).separatedHistory())
    for e in omega.engines:
        if isinstance(e, SphereContactLoop) and not e.dead:
            out += e.separatedHistory()
    return out


def replace_engines(new_engines, omega=None):
    """Set ``O.engines = new_engines`` keeping the contact history: the new engines' Law2 adopts the
    histories (separated contacts included) kept by the current one, and a SphereContactLoop's contacts and
    kept histories are handed over too (to a new loop or to the generic path), and the tools it held
    (facets, boxes, walls out of the collider) go back to the collider. A bare ``O.engines = ...``
    with a new Law2 starts without the separated contacts' histories (the law warns). New engines
    without our Law2 (another contact law) take no history."""
    from yade.wrapper import SphereContactLoop
    if omega is None:
        from yade import O as omega
    try:
        old = contact_law(omega)
    except LookupError:
        old = None
    loops = [e for e in omega.engines if isinstance(e, SphereContactLoop) and not e.dead]
    # a SphereContactLoop's contacts into the container (the new engines take them over from there, as
    # the generic path's), and its kept histories of separated pairs for the new law
    loop_separated = [h for e in loops for h in e.separatedHistory()]
    if loops:
        SphereContactLoop.syncInteractions()
        for e in loops:  # its tools back to the collider, their contacts in the container with the rest
            e.releaseTools()
    omega.engines = list(new_engines)
    if old is not None:
        try:
            new = contact_law(omega)
        except LookupError:  # engines of another law (e.g. Hertz-Mindlin): no history of ours to carry
            new = None
        if new is not None and new is not old:
            new.adoptHistory(old)
            new.adoptSeparated(loop_separated)
    return omega.engines
