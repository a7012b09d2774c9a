"""Piston-die parameters: the loading elements of each case (CASES, REAR), DEFAULTS, their allowed
values (PARAMETER_RANGES, :func:`check`) and the stored regression references (REFERENCES)."""
from ... import engines, params

CASES = {
    "A": ("hammer",),
    "B": ("hammer", "piston"),
    "C": ("hammer", "piston"),
    "D": ("hammer", "piston", "RA1"),
    "E": ("hammer", "piston", "RA1"),
}
REAR = {"A": False, "B": False, "C": True, "D": False, "E": True}  # RA2 behind the particles?

DEFAULTS = params.Defaults(
    case="B",                     # A..E (Fig 3.4)
    nParticles=100,
    radius=50e-6,                 # particle radius [m]
    adhesion=False,               # w = 0.5 J/m^2 between particles
    hammerMassRatio=1300.0,       # hammer mass / particle mass
    pistonMassFraction=0.5,       # piston mass / hammer mass
    assistMassFraction=0.25,      # each relaxation assist's mass / hammer mass
    hammerVelocity=3.0,           # [m/s]
    contactRadiusRatio=18.0,      # radius of the piston's face struck by the hammer / particle radius
    assistContactRadiusRatio=18.0,  # same for RA1's face struck by the piston and RA2's face on the die
    hammerGap=10e-6,              # initial gap hammer - next element [m] (sequential impacts, see below)
    elementGap=10e-6,             # initial gaps between the other loading elements and to particle 1 [m]
    rearGap=0.0,                  # initial gaps last particle - die wall / RA2, RA2 - die wall [m]
    dt=0.0,                       # [s]; 0 = eq. (3.3)
    timestepFactor=0.01,     # f_t of eq. (3.3) when dt = 0 (0.01: the thesis's; see the time-step study)
    sampleInterval=50e-9,         # [s]
    afterReleaseTransits=2.0,
    maxTime=3e-3,                 # [s]
    contactLoop="auto",           # particle contacts: 'auto' (ours, cpp/SphereContactLoop.hpp, if the scene allows it), 'own' or 'generic' (YADE's InteractionLoop)
)

REFERENCES = dict(
    name="piston_die", tables=["piston_die_paper_c.table"], extra={},
    # what the references were made with where today's default differs (yade_ext.regression.reference_runs)
    made_with={"contactLoop": "generic"},
    summary_keys=["first_impact_velocities_m_s", "SED_m", "SPD_m", "room_for_separation_m", "total_particle_separation_m",
                  "final_hammer_velocity_m_s", "steps", "compaction_rounds", "separated_particles", "first_round_SPD_fraction",
                  "energy_balance_rel_error"],
    series_keys=["element_v", "SED", "SPD"])


#: Allowed values of every parameter (yade_ext.params.check_ranges), checked in this order before
#: anything is built (maxTime before the intervals bounded by it).
PARAMETER_RANGES = dict(
    case=params.OneOf(*sorted(CASES)),
    nParticles=params.at_least(2),
    radius=params.positive(),
    adhesion=params.flag(),
    hammerMassRatio=params.positive(),
    pistonMassFraction=params.positive(),
    assistMassFraction=params.positive(),
    hammerVelocity=params.positive(),  # towards the particles
    contactRadiusRatio=params.positive(),
    assistContactRadiusRatio=params.positive(),
    hammerGap=params.non_negative(),
    elementGap=params.non_negative(),
    rearGap=params.non_negative(),
    maxTime=params.positive(),
    dt=params.interval(0, "maxTime"),  # 0 = eq. (3.3)
    timestepFactor=params.interval(0, 1, low_open=True),
    sampleInterval=params.interval(0, "maxTime", low_open=True),
    afterReleaseTransits=params.non_negative(),
    contactLoop=params.OneOf(*engines.CONTACT_LOOPS),
)


DEFAULTS.ranges = PARAMETER_RANGES  # read_params checks them too


def check(p):
    """ValueError naming the first parameter of ``p`` outside PARAMETER_RANGES."""
    return params.check_ranges(p, PARAMETER_RANGES)
