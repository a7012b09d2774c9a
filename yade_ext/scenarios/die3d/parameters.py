"""The 3D die's parameters: their defaults (with units), their allowed values, and the runs declared
on them (the stored regression references, the 3D case of the time-step study). Every parameter is
checked by :func:`check` before anything is built or written."""
from ... import params

MODES = ("quasistatic", "impact")
DIES = ("cylinder", "square", "gear")
DENSITY_KEYS = ("0.65", "0.70", "0.75", "0.80", "0.85", "0.90", "0.95")
POWDERS = ("aluminium", "iron")
SHAPES = ("sphere", "clump")

DEFAULTS = params.Defaults(
    mode="quasistatic",        # 'quasistatic' or 'impact'
    die="cylinder",            # 'cylinder', 'square', 'gear' (ignored when dieStl is given)
    dieStl="",                 # path of a prismatic STL die (axis z, metres)
    dieMesh="prism",           # 'prism': one tall triangle per side face; 'stl': the STL's triangles as they are
    dieRadius=15.0,            # cylinder inner radius / square half side [R]
    dieSegments=48,            # faces of the cylinder
    gearTeeth=12,              # teeth of the gear die
    gearRootRadius=13.0,       # [R]
    gearTipRadius=16.5,        # [R]
    coreRadius=0.0,            # core rod (an inner prismatic wall on the die axis) radius [R]; 0 = no core rod
    coreSegments=24,           # faces of the cylindrical core rod
    coreStl="",                # path of a prismatic STL core rod (axis z, metres; its profile inside the die); overrides coreRadius
    coreMotion="fixed",        # 'fixed' (held by the press) or 'withLower' (moves with the lower punch: ejection)
    levelRadii="",             # multi-level part (die3d.levels): boundaries between concentric regions of the cross-section [R], e.g. '7.5'; '' = one lower punch
    levelHeights="",           # each region's lower punch face at the fill [R], inner to outer, the lowest 0 (the base punch), e.g. '0,6'
    levelMotions="",           # each region's punch while loading: 'fixed', 'rule' (fill height ratio = compacted height ratio), 'speed=V' (m/s, <= 0), 'to=Z' (R); '' = all fixed
    nParticles=3000,           # spheres in the die
    radius=50e-6,              # R [m]
    smallFraction=0.0,         # fraction of smaller particles (radius uniform in [smallRadiusMin R, R))
    smallRadiusMin=0.75,       # smallest radius of the smaller particles [R]
    steelFraction=0.0,         # fraction of steel particles
    particleShape="sphere",    # 'sphere' or 'clump': a rigid union of overlapping spheres (yade_ext.clumps) of the volume of the sphere it replaces
    clumpMembers=0,            # spheres of a generated clump: 0 = 2, 3 or 4 at random, else 1-4 (particleShape='clump')
    clumpTemplates="",         # file of clump templates (yade_ext.clumps: JSON or text, units of the bounding radius); '' = generated from seed
    powder="aluminium",        # material of the other particles: 'aluminium' or 'iron' (materials.IRON: water-atomised iron)
    highDensity="none",        # 'none' (the thesis's pairwise law) or 'bulk' (cpp/BulkResponse.hpp) for all particles
    psiB=0.5,                  # psi_b of the bulk response (highDensity='bulk')
    seed=1,                    # random sizes, kinds and lattice jitter of the fill
    friction=True,             # mu = 0.1 between particles
    adhesion=False,            # w = 0.5 J/m^2 between particles
    wallFriction=0.1,          # mu of die-particle and punch-particle contacts (wallFrictionLaw='constant')
    wallFrictionLaw="constant",  # 'constant' (wallFriction) or 'density': mu of the die, core and punch contacts from wallFrictionTable at the compact's mean density
    wallFrictionTable="4.0:0.14,7.5:0.07",  # density [g/cm^3]:mu points, linear between, clamped outside (default: Modnet round robin, Distaloy AE)
    wallFrictionUpdate=1,      # the density law's mu is set on the live wall contacts every this many state samples (stateInterval)
    fillGap=0.05,               # lattice gap of the initial loose lattice [fraction of the diameter]
    fillGravity=2e5,           # artificial gravity of the fill [m/s^2]; the fill depends on rho g R / E: scale it as 1/R (50 nm: 2e8)
    fillDamping=0.7,           # NewtonIntegrator damping while filling (only then)
    fillTolerance=0.05,        # unbalanced force ending the collapse
    fillQuenchChunks=20,       # static relaxation after the collapse: chunks of 500 steps with velocities zeroed
    fillTimestepFactor=0.2,    # f_t of eq. (3.3) while filling (elastic contacts)
    fillMaxSteps=400000,       # steps of the gravity collapse at most
    fillCache=True,            # reuse a settled fill of the same parameters and code (out/die_3d/.fill_cache)
    timestepFactor=0.01,       # f_t of eq. (3.3) for the compaction
    contactLoop="own",         # particle contacts of the compaction: 'generic' (YADE's InteractionLoop) or 'own' (cpp/SphereContactLoop.hpp)
    dt=0.0,                    # [s]; 0 = eq. (3.3) with timestepFactor
    punchSpeed=1.0,            # quasi-static loading/unloading speed [m/s]
    targetDensity=0.85,        # relative density ending the quasi-static loading
    targetPressure=0.0,        # [Pa]; > 0: load to this upper-punch pressure instead of targetDensity
    unload=True,               # lift the upper punch until its force is zero (springback)
    eject=False,               # then push the compact out with the lower punch (needs unload)
    ejectSpeed=1.0,            # [m/s] of the lower punch pushing the compact out
    ejectRampTime=10e-6,       # [s] over which the ejection speed rises from 0 (0: started at once)
    ejectDistance=2.0,         # [R]
    compactionEnergy=5.0,      # [J/g] of powder, upper hammer
    precompactDensity=0.0,     # impact mode: the upper punch first pressed at punchSpeed to this relative density (then held on the compact until the hammer strikes); 0 = none
    impactVelocity=10.0,       # [m/s]
    punchMassRatio=0.5,        # punch mass / hammer mass (impact mode)
    assists=0,                 # relaxation assists between hammer and upper punch
    assistMassFraction=0.25,   # each assist's mass / hammer mass
    contactRadiusRatio=18.0,   # curved struck faces of punches and assists [R]
    strokes=1,                 # hammer strokes (impact mode)
    doubleActing=False,        # a second hammer strikes the lower punch from below (impact mode)
    lowerEnergyFraction=1.0,   # lower hammer energy / upper hammer energy
    lowerDelay=0.0,            # [s] the lower hammer arrives this much later
    restTime=10e-6,            # [s] with punches held after a stroke
    strokeMaxTime=400e-6,      # [s] per stroke
    restEnergyFraction=1e-3,   # a stroke's compact and punches are at rest below this fraction of its input energy
    maxTime=3e-3,              # [s] simulated time limit of the whole run
    nSlices=10,                # axial slices (density profile, stress map)
    nRings=5,                  # radial rings (density profile)
    sampleInterval=0.2e-6,     # punch/hammer/die force recording [s] (C++ recorder)
    stateInterval=0.0,         # [s] density, overlaps, slice stresses (Python); 0 = 1 µs quasi-static, 0.1 µs impact
    vtkSnapshots=True,         # ParaView files at the phase ends (needs a directory in run())
    progressInterval=30.0,     # [s of wall clock] between progress lines
    checkpointInterval=1800.0, # [s of wall clock] between checkpoints (yade_ext.checkpoint; scripts/die_3d.py); 0 = none
    resume=True,               # continue from a checkpoint of the same parameters if there is one
    quiet=False,               # no progress lines
)


#: Allowed values of every parameter (yade_ext.params.check_ranges), in the order checked: a bound
#: naming another parameter comes after it (maxTime before the intervals it bounds).
PARAMETER_RANGES = dict(
    mode=params.OneOf(*MODES),
    die=params.OneOf(*DIES),
    dieStl=params.Validated(lambda v, p: _stl_path(v), "'' or the path of an existing STL file"),
    dieMesh=params.OneOf("prism", "stl"),
    dieRadius=params.positive(),
    dieSegments=params.at_least(3),
    gearTeeth=params.at_least(3),
    gearRootRadius=params.positive(),
    gearTipRadius=params.Range("gearRootRadius", None, low_open=True),  # a tooth has a height
    coreRadius=params.non_negative(),
    coreSegments=params.at_least(3),
    coreStl=params.Validated(lambda v, p: _stl_path(v), "'' or the path of an existing STL file"),
    coreMotion=params.Validated(lambda v, p: _core_motion(v, p), "'fixed' or 'withLower' (not with doubleActing=True)"),
    levelRadii=params.Validated(lambda v, p: _string(v), "'' or comma-separated radii [R]"),
    levelHeights=params.Validated(lambda v, p: _string(v), "'' or comma-separated heights [R]"),
    levelMotions=params.Validated(lambda v, p: _string(v), "'' or comma-separated motions ('fixed', 'rule', 'speed=V', 'to=Z')"),
    nParticles=params.at_least(1),
    radius=params.positive(),
    smallFraction=params.fraction(),
    smallRadiusMin=params.interval(0, 1, low_open=True, high_open=True),
    steelFraction=params.fraction(),
    particleShape=params.OneOf(*SHAPES),
    clumpMembers=params.interval(0, 4, integer=True),
    clumpTemplates=params.Validated(lambda v, p: _templates_file(v), "'' or a file of valid clump templates (yade_ext.clumps)"),
    powder=params.OneOf(*POWDERS),
    highDensity=params.OneOf("none", "bulk"),
    psiB=params.interval(0, 1, low_open=True, high_open=True),
    seed=params.non_negative(integer=True),
    friction=params.flag(),
    adhesion=params.flag(),
    wallFriction=params.non_negative(),
    wallFrictionLaw=params.OneOf("constant", "density"),
    wallFrictionTable=params.Validated(lambda v, p: _friction_table(v), "density:mu pairs, e.g. '4.0:0.14,7.5:0.07', "
                                       "densities increasing [g/cm^3], 0 <= mu < 1"),
    wallFrictionUpdate=params.at_least(1),
    fillGap=params.non_negative(),
    fillGravity=params.positive(),
    fillDamping=params.interval(0, 1, high_open=True),
    fillTolerance=params.positive(),
    fillQuenchChunks=params.at_least(1),
    fillTimestepFactor=params.interval(0, 1, low_open=True),
    fillMaxSteps=params.at_least(1),
    fillCache=params.flag(),
    timestepFactor=params.interval(0, 1, low_open=True),
    contactLoop=params.OneOf("generic", "own"),
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    punchSpeed=params.positive(),
    targetDensity=params.interval(0, 1, low_open=True, high_open=True),
    targetPressure=params.non_negative(),
    unload=params.flag(),
    eject=params.Validated(lambda v, p: _flag_needing(v, p, "eject", p.unload, "unload=True: the compact is pushed out "
                                                      "only after the upper punch has left it"), "True (with unload=True) or False"),
    ejectSpeed=params.positive(),
    ejectRampTime=params.non_negative(),
    ejectDistance=params.non_negative(),
    compactionEnergy=params.positive(),
    precompactDensity=params.Validated(lambda v, p: _precompact(v, p), "0 or a relative density in (0, 1) (mode='impact')"),
    impactVelocity=params.positive(),
    punchMassRatio=params.positive(),
    assists=params.interval(0, 6, integer=True),
    assistMassFraction=params.positive(),
    contactRadiusRatio=params.positive(),
    strokes=params.at_least(1),
    doubleActing=params.Validated(lambda v, p: _flag_needing(v, p, "doubleActing", p.mode == "impact",
                                                             "mode='impact': a quasi-static lower punch is fixed"),
                                  "True (with mode='impact') or False"),
    lowerEnergyFraction=params.positive(),
    lowerDelay=params.non_negative(),
    restTime=params.non_negative(),
    strokeMaxTime=params.positive(),
    restEnergyFraction=params.interval(0, 1, low_open=True, high_open=True),
    nSlices=params.at_least(1),
    nRings=params.at_least(1),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    stateInterval=params.interval(0, "maxTime"),  # 0 = 1 µs quasi-static, 0.1 µs impact
    vtkSnapshots=params.flag(),
    progressInterval=params.non_negative(),
    checkpointInterval=params.non_negative(),
    resume=params.flag(),
    quiet=params.flag(),
)
DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too

#: parameters that do not change a run's results (a checkpoint of a run differing only in them is resumed)
NOT_RESULTS = ("quiet", "progressInterval", "checkpointInterval", "resume")


def _stl_path(v):
    from pathlib import Path
    if not isinstance(v, str):
        raise ValueError("not a string")
    if v and not Path(v).is_file():
        raise ValueError("no such file")


def _string(v):
    if not isinstance(v, str):
        raise ValueError("not a string")


def _templates_file(v):
    if not isinstance(v, str):
        raise ValueError("not a string")
    if v:
        from ... import clumps
        clumps.read_templates(v)  # ValueError naming the template and member


def _flag_needing(v, p, name, condition, needs):
    if not isinstance(v, bool):
        raise ValueError("not True or False")
    if v and not condition:
        raise ValueError(f"{name}=True needs {needs}")


def _core_motion(v, p):
    if v not in ("fixed", "withLower"):
        raise ValueError("not 'fixed' or 'withLower'")
    if v == "withLower" and p.doubleActing:
        raise ValueError("a core rod moving with a free (double-acting) lower punch is not modelled")


def _friction_table(v):
    from .wall_friction import parse_table
    parse_table(v)


def _precompact(v, p):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1:
        raise ValueError("not 0 or a relative density in (0, 1)")
    if v > 0 and p.mode != "impact":
        raise ValueError("precompaction precedes impact strokes: needs mode='impact' (the quasi-static mode is a press already)")


def state_interval(p):
    """The interval of the state samples [s]: ``stateInterval``, or 1 µs quasi-static, 0.1 µs impact."""
    return p.stateInterval or (0.1e-6 if p.mode == "impact" else 1e-6)


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES, or a core rod that does
    not fit in a cylinder or square die (:func:`~yade_ext.scenarios.die3d.tooling.check_core_radius`;
    an STL die or core is checked when it is read, before the fill), or levels that do not make
    concentric regions of the die (:func:`~yade_ext.scenarios.die3d.levels.parse`) (nothing is built)."""
    params.check_ranges(p, PARAMETER_RANGES)
    from .levels import parse
    from .tooling import check_core_radius
    check_core_radius(p)
    parse(p)
    return p


FULL_TABLE = "die_3d.table"

#: Stored regression references (yade_ext.regression): the small cases (``tools/make_reference.sh die_3d
#: qs_small impact_small``, a minute) and the eight rows of scripts/tables/die_3d.table (each a long run at
#: the default size: they are stored from a finished yade-batch / yade-sweep run of the row with
#: ``tools/make_reference.sh die_3d --from-out ROW``, and re-run by ``tools/test.sh --table-regression -k table_row``).
REFERENCES = dict(
    name="die_3d", tables=[FULL_TABLE],
    extra={"qs_small": dict(nParticles=60, dieRadius=3.0, targetDensity=0.62, punchSpeed=5.0, quiet=True, vtkSnapshots=False),
           "impact_small": dict(mode="impact", nParticles=60, dieRadius=3.0, compactionEnergy=0.5, quiet=True, vtkSnapshots=False,
                                restTime=1e-6, punchSpeed=5.0)},
    summary_keys=["n_particles", "fill_relative_density", "final_relative_density", "max_upper_punch_pressure_Pa", "springback",
                  "steps", "dt_s", "pressure_at_density_Pa", "max_relative_density", "axial_density_std_over_mean",
                  "energy_balance_rel_error", "ejection_force_N", "inertia_number_at_density", "unloading_stiffness_N_per_m",
                  "completed"],
    # what does not depend on the (chaotic) trajectory: compared at 1e-9 on any machine (regression)
    deterministic_keys=["n_particles", "fill_relative_density", "dt_s"],
    series_keys=["density", "upper_force", "lower_force", "die_force"])


#: The 3D case of the time-step study (yade_ext.convergence, scripts/timestep_study.py): one impact
#: stroke of the default energy (5 J/g at 10 m/s) on 300 particles in a 5 R cylinder, rest and unloading;
#: the reported quantities are the compact's densities (largest, after the stroke, unloaded), the
#: peak upper-punch pressure and the springback.
TIMESTEP_STUDY = (
    dict(mode="impact", nParticles=300, dieRadius=5.0, restTime=2e-6, quiet=True, vtkSnapshots=False),
    lambda s: dict(max_relative_density=s["max_relative_density"],
                   stroke_relative_density=s["stroke_relative_densities"][-1],
                   final_relative_density=s["final_relative_density"],
                   max_upper_punch_pressure=s["max_upper_punch_pressure_Pa"], springback=s["springback"]))

#: The high-density case of the time-step study (issue 21): the row ``qs_hd_small`` of
#: die_3d_high_density.table (300 particles in a 5 R cylinder pressed quasi-statically at 1 m/s to
#: D = 0.95 with the bulk response, then unloaded), read from the table when the study runs (the row's
#: parameters in one place; the study sets the factor): the pressure at 0.85, 0.90 and 0.95, the
#: unloaded density, the springback, the largest overlap and the confined fraction. The bulk stiffness
#: enters the stability check, so a factor may be refused here that the pairwise law allows.
TIMESTEP_STUDY_HIGH_DENSITY = (
    ("die_3d_high_density.table", "qs_hd_small"), dict(quiet=True, vtkSnapshots=False),
    lambda s: dict({f"pressure_at_{d}": s["pressure_at_density_Pa"].get(d) for d in ("0.85", "0.90", "0.95")},
                   final_relative_density=s["final_relative_density"], springback=s["springback"],
                   largest_overlap_over_radius=s["largest_overlap_over_radius"],
                   bulk_confined_fraction=s["bulk_confined_fraction"]))

