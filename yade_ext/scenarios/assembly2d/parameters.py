"""2D assembly parameters: the cases and stop criteria, DEFAULTS, their allowed values
(PARAMETER_RANGES, :func:`check`), the container's width and walls, the stored regression references."""
from ... import engines, materials, params

CASES = ("hex", "random", "nonhomog")
STOP_CRITERIA = ("release", "time")

DEFAULTS = params.Defaults(
    case="hex",               # 'hex', 'random' or 'nonhomog'
    radius=50e-6,             # normal particle radius R [m] (thesis 4.3: 50 µm)
    widthRadii=0.0,           # container width in radii; 0 = case default (hex/nonhomog 32, random 20)
    nRows=64,                 # lattice rows (hex, nonhomog): 64 rows of 16/15 = 992 particles
    nParticles=100,           # random case
    packingFraction=0.45,     # random case: area fraction of the random sequential addition
    seed=1,                   # random case positions; nonhomog sizes and materials
    smallFraction=0.3,        # nonhomog: fraction of sites with a smaller particle
    smallRadiusMin=0.75,      # nonhomog: smaller radii uniform in [smallRadiusMin R, R)
    steelFraction=0.3,        # nonhomog: fraction of steel particles
    friction=False,           # mu = 0.1 between particles and with walls and hammer
    frictionModel="sliding",  # 'sliding' (thesis eq. 2.12 as written) or 'spring' (Mindlin spring + Coulomb cap)
    adhesion=False,           # w = 0.5 J/m^2 between particles and with walls
    compactionEnergy=0.3,     # E_c [J/g of powder] (thesis range 0.1-0.6 J/g)
    impactVelocity=5.0,       # hammer speed at impact [m/s] (thesis 4.3)
    dt=0.0,                   # time step [s]; 0 = eq. (3.3)
    timestepFactor=0.01,     # f_t of eq. (3.3) when dt = 0 (0.01: the thesis's; see the time-step study)
    sampleInterval=0.1e-6,    # recording interval [s]
    vtkInterval=10e-6,        # ParaView snapshots every ... [s] (0 = none; needs a directory in run())
    stopCriterion="release",
    afterRelease=5e-6,        # [s] recorded after the hammer left the assembly
    maxTime=1e-3,             # [s] hard limit
    contactLoop="auto",    # particle contacts: 'auto' (ours, cpp/SphereContactLoop.hpp, if the scene allows it), 'own' or 'generic' (YADE's InteractionLoop)
)

#: Stored regression references (yade_ext.regression; tools/make_reference.sh assembly_2d).
REFERENCES = dict(
    name="assembly_2d", tables=["assembly_paper_d.table"],
    # what the references were made with where today's default differs (yade_ext.regression.reference_runs)
    made_with={"contactLoop": "generic"},
    extra={"hex_small": dict(widthRadii=8.0, nRows=8),
           "random_small": dict(case="random", nParticles=16, widthRadii=8.0, friction=True, adhesion=True)},
    summary_keys=["final_compact_deformation_m", "max_wall_force_left_N", "max_wall_force_right_N", "max_wall_force_bottom_N",
                  "final_hammer_velocity_m_s", "steps", "dt_s", "n_particles", "t_P2_s", "t_P3_s"],
    series_keys=["hammer_v", "hammer_y", "compact_deformation", "wall_force_bottom", "wall_force_left", "deformation"])

WALLS = ("left", "right", "bottom")


def _width(v, p):
    """widthRadii: 0 (the case's default), at least one diameter for the random case, an even
    integer >= 4 for the lattices (rows of widthRadii/2 touching particles)."""
    if v == 0:
        return
    if p.case == "random":
        if not v >= 2:
            raise ValueError("the random case needs at least one diameter")
    elif not (v >= 4 and float(v).is_integer() and int(v) % 2 == 0):
        raise ValueError(f"case {p.case!r} needs an even integer >= 4")


#: Allowed values of every parameter (yade_ext.params.check_ranges), checked in this order before
#: anything is built (case and maxTime before the parameters whose range depends on them).
PARAMETER_RANGES = dict(
    case=params.OneOf(*CASES),
    radius=params.positive(),
    widthRadii=params.Validated(_width, "0 (case default), >= 2 for case 'random', an even integer >= 4 for 'hex'/'nonhomog'"),
    nRows=params.at_least(1),
    nParticles=params.at_least(1),
    # random sequential addition jams near 0.547 (yade_ext.packing2d)
    packingFraction=params.interval(0, 0.5, low_open=True),
    seed=params.non_negative(integer=True),
    smallFraction=params.fraction(),
    smallRadiusMin=params.interval(0, 1, low_open=True),
    steelFraction=params.fraction(),
    friction=params.flag(),
    frictionModel=params.OneOf(*materials.FRICTION_MODELS),
    adhesion=params.flag(),
    compactionEnergy=params.positive(),
    impactVelocity=params.positive(),  # hammer speed towards the particles
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    timestepFactor=params.interval(0, 1, low_open=True),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    vtkInterval=params.non_negative(),  # 0 = no snapshots
    stopCriterion=params.OneOf(*STOP_CRITERIA),
    afterRelease=params.non_negative(),
    contactLoop=params.OneOf(*engines.CONTACT_LOOPS),
)


DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES."""
    return params.check_ranges(p, PARAMETER_RANGES)


def width_radii(p):
    return p.widthRadii if p.widthRadii > 0 else (20.0 if p.case == "random" else 32.0)
