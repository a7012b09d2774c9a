"""1D chains (thesis 3.2, 4.1; Papers A and B): build, run and analyse one chain.

A chain of spheres on the x axis (only x motion, no rotation), touching at zero overlap, between a
loading element at the open end and a rigid dead end. The hammer and the compaction tool act as one
loading mass (thesis 3.2) with a flat steel face: its contact with particle 1 has R0 = R of the
particle, and it deforms only elastically (contact-law.md). Its mass is set from the compaction
energy per gram of powder: 1/2 M v^2 = E_c m_powder.

Stop criterion (``stopCriterion``):

  'release' (default): run until the loading element has left particle 1 while moving back
      (its velocity < 0 and no closed contact with particle 1), then for ``afterReleaseTransits``
      more transit times of the chain (N / sqrt(k/m), k of eq. 2.7), so that the final expansion
      and separation reach the dead end; or until ``maxTime``.

  'time': run until ``maxTime``.
"""
import math

import numpy as np

from .. import analysis, builders, energy, engines, materials, params, recorders, runner, timestep

DEFAULTS = params.Defaults(
    nParticles=100,          # number of particles (Paper A: 100)
    radius=50e-6,            # particle radius [m] (Paper A: diameter 100 µm)
    steel="",                # 1-based indices of steel particles, e.g. '51-100' or '3,7,9'
    steelFraction=0.0,       # or a random fraction of steel particles (with seed)
    seed=1,                  # random seed for steelFraction
    sizes="",                # other radii: 'R@indices; R@indices', e.g. '75e-6@51-100'
    voids="",                # gaps before particles: 'gap@indices', e.g. '25e-6@56,57'
    adhesion=False,          # w = 0.5 J/m^2 between particles (thesis 2.11)
    compactionEnergy=1.0,    # E_c [J/g of powder] (thesis range 1-6.5 J/g)
    impactVelocity=10.0,     # [m/s] (thesis 4.1)
    dt=0.0,                  # time step [s]; 0 = eq. (3.3)
    timestepFactor=0.01,     # f_t of eq. (3.3) when dt = 0 (0.01: the thesis's; see the time-step study)
    sampleInterval=50e-9,    # recording interval [s]
    stopCriterion="release",  # 'release' or 'time' (see module doc)
    afterReleaseTransits=2.0,
    maxTime=2e-3,            # [s] hard limit
    contactLoop="auto",   # particle contacts: 'auto' (ours, cpp/SphereContactLoop.hpp, if the scene allows it), 'own' or 'generic' (YADE's InteractionLoop)
)

STOP_CRITERIA = ("release", "time")


def _index_set(v, p):
    builders.parse_index_set(v, p.nParticles)


def _sizes(v, p):
    for i, r in builders.parse_values_at(v, p.nParticles, "sizes").items():
        if not r > 0:
            raise ValueError(f"radius {r} of particle {i + 1} must be > 0")


def _voids(v, p):
    if 0 in builders.parse_values_at(v, p.nParticles, "voids"):
        raise ValueError("a gap before particle 1 would separate it from the loading element")


#: Allowed values of every parameter (yade_ext.params.check_ranges), checked in this order before
#: anything is built: bounds and index sets that refer to other parameters come after those.
PARAMETER_RANGES = dict(
    nParticles=params.at_least(2),
    radius=params.positive(),
    steel=params.Validated(_index_set, "a set of particle indices in 1..nParticles such as '51-100' or '3,7,9'"),
    steelFraction=params.fraction(),
    seed=params.non_negative(integer=True),
    sizes=params.Validated(_sizes, "'R@indices; ...' with radii R > 0 and indices in 1..nParticles"),
    voids=params.Validated(_voids, "'gap@indices; ...' with gaps >= 0 and indices in 2..nParticles"),
    adhesion=params.flag(),
    compactionEnergy=params.positive(),
    impactVelocity=params.positive(),  # towards the particles
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    timestepFactor=params.interval(0, 1, low_open=True),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    stopCriterion=params.OneOf(*STOP_CRITERIA),
    afterReleaseTransits=params.non_negative(),
    contactLoop=params.OneOf(*engines.CONTACT_LOOPS),
)


DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES."""
    return params.check_ranges(p, PARAMETER_RANGES)

#: Stored regression references (yade_ext.regression; made by tools/make_reference.sh chain_1d).
REFERENCES = dict(
    name="chain_1d", tables=["chain_paper_b.table"], extra={"paperA_default": {}},
    # what the references were made with where today's default differs (yade_ext.regression.reference_runs)
    made_with={"contactLoop": "generic"},
    summary_keys=["shock_speed_first_pass_m_s", "shock_speed_first_cycle_m_s", "final_particle_deformation_m",
                  "final_loading_element_velocity_m_s", "energy_balance_rel_error", "steps", "dt_s", "release_time_s"],
    series_keys=["velocity", "deformation", "net_force", "tool_v", "tool_x"])


def particle_layout(p):
    """radii, per-particle material names, gaps from the parameters (checked first)."""
    check(p)
    n = int(p.nParticles)
    radii = [p.radius] * n
    for i, r in builders.parse_values_at(p.sizes, n, "sizes").items():
        radii[i] = r
    kind = ["aluminium"] * n
    for i in builders.parse_index_set(p.steel, n):
        kind[i] = "steel"
    if p.steelFraction > 0:
        rng = np.random.default_rng(p.seed)
        for i in rng.choice(n, size=int(round(p.steelFraction * n)), replace=False):
            kind[int(i)] = "steel"
    gaps = [0.0] * n
    for i, g in builders.parse_values_at(p.voids, n, "voids").items():
        gaps[i] = g
    return radii, kind, gaps


def build(p):
    """Build the scene in O; returns a dict of handles."""
    from yade import O
    radii, kind, gaps = particle_layout(p)  # checks every parameter first
    O.reset()
    mats = {"aluminium": materials.aluminium(adhesion=p.adhesion, friction=False),
            "steel": materials.steel(adhesion=p.adhesion, friction=False)}
    tool_mat = materials.loading_steel(label="tool")
    for m in list(mats.values()) + [tool_mat]:
        O.materials.append(m)
    ids = builders.add_chain(radii, [mats[k] for k in kind], gaps)
    x0 = np.array([O.bodies[i].state.pos[0] for i in ids])
    powder_mass = sum(O.bodies[i].state.mass for i in ids)
    mass = builders.mass_from_compaction_energy(p.compactionEnergy, powder_mass, p.impactVelocity)
    tool = builders.add_loading_element(0.0, mass, p.impactVelocity, tool_mat, radii[0], label="tool")
    dead_end = builders.add_dead_end(x0[-1] + radii[-1])
    series = recorders.ParticleSeries(ids + [tool, dead_end], p.sampleInterval, every_step=getattr(p, "sampleEveryStep", False))
    if p.contactLoop != "generic":
        engines.mark_non_particles([tool, dead_end])
    O.engines = engines.standard_engines(extra=[series.engine], contact_loop=p.contactLoop)
    O.dt = timestep.scene_time_step(p, coordination=2)
    O.trackEnergy = True
    return dict(ids=ids, tool=tool, dead_end=dead_end, x0=x0, radii=np.array(radii), kind=kind, gaps=np.array(gaps),
                powder_mass=powder_mass, mass=mass, series=series,
                e0=0.5 * mass * p.impactVelocity ** 2)


def _tool_released(tool, first):
    from yade import O
    if O.bodies[tool].state.vel[0] >= 0:
        return False
    if O.interactions.has(tool, first):
        I = O.interactions[tool, first]
        if I.isReal and I.phys.branch != 0:
            return False
    return True


def run(p, chunk=2000):
    """Build and run; returns (scene handles, series dict, energies dict, summary dict)."""
    from yade import O
    h = build(p)
    ids, tool = h["ids"], h["tool"]
    al = materials.ALUMINIUM
    t_transit = len(ids) * timestep.plastic_wave_transit_time(min(h["radii"]), al["density"], al["yieldStress"])
    energies = recorders.EnergySeries()
    released = (lambda: _tool_released(tool, ids[0])) if p.stopCriterion == "release" else (lambda: False)
    t_release, wall = runner.run_until_event(p.maxTime, released, p.afterReleaseTransits * t_transit, chunk, energies)
    s = h["series"].arrays()
    n = len(ids)
    F, v, d = s["fx"][:, :n], s["vx"][:, :n], s["deformation"][:, :n]
    front = analysis.shock_front(F)
    v_pass, v_cycle, events = analysis.shock_speeds(s["t"], front, h["x0"])
    # why a speed is None (not completed in the run, or the front could not be followed)
    reasons = {k: events.pop(f"{k}_reason") for k in ("first_pass", "first_cycle")}
    balance = abs(energy.total_on_step() - h["e0"]) / h["e0"]
    final_def = [float(x) for x in d[-1]]
    summary = dict(
        n_particles=n, dt_s=O.dt, steps=O.iter, wall_clock_s=wall, steps_per_second=O.iter / wall if wall > 0 else None,
        simulated_time_s=O.time, compaction_energy_J_per_g=p.compactionEnergy, impact_velocity_m_s=p.impactVelocity,
        loading_mass_kg=h["mass"], loading_mass_over_particle_mass=h["mass"] / O.bodies[ids[0]].state.mass,
        powder_mass_kg=h["powder_mass"], shock_speed_first_pass_m_s=v_pass, shock_speed_first_cycle_m_s=v_cycle,
        shock_speed_first_pass_reason=reasons["first_pass"], shock_speed_first_cycle_reason=reasons["first_cycle"],
        shock_events_s=events, release_time_s=t_release, stop_criterion=p.stopCriterion,
        final_loading_element_velocity_m_s=float(O.bodies[tool].state.vel[0]),
        energy_initial_J=h["e0"], energy_balance_rel_error=balance, energies_final_J=energy.energies(),
        final_particle_deformation_m=final_def, particle_material=h["kind"], particle_radius_m=[float(r) for r in h["radii"]],
        gaps_before_m=[float(g) for g in h["gaps"]], adhesion=p.adhesion,
        parameters={k: getattr(p, k) for k in DEFAULTS},
    )
    series = dict(t=s["t"], net_force=F, velocity=v, deformation=d, x=s["x"][:, :n], front=front,
                  tool_x=s["x"][:, n], tool_v=s["vx"][:, n], tool_force=s["fx"][:, n], dead_end_force=s["fx"][:, n + 1],
                  x0=h["x0"])
    return h, series, energies.arrays(), summary
