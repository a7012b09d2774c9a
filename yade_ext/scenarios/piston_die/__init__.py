"""Piston-die assembly with relaxation assists (thesis 3.3, 4.2; Paper C): build, run, analyse.

Along the x axis, upstream to downstream (Fig 3.4):

    case A:  hammer | particles | die wall
    case B:  hammer | piston | particles | die wall
    case C:  hammer | piston | particles | RA2 | die wall
    case D:  hammer | piston | RA1 | particles | die wall
    case E:  hammer | piston | RA1 | particles | RA2 | die wall

Thesis values (defaults): 100 aluminium particles of diameter 100 µm; hammer mass 1300 x particle
mass, piston 1/2 and each relaxation assist 1/4 of the hammer mass; loading elements of steel that
deform only elastically (high yield stress, contact-law.md); hammer at 3 m/s; adhesion on or off.

Choices the thesis leaves open (all parameters):

- The piston's side struck by the hammer has radius ``contactRadiusRatio`` x R (thesis: 18). We give
  every contact between two loading elements, and RA2's contact with the die wall, that same curved
  face (``assistContactRadiusRatio``, default 18): each element is struck on a curved face and
  strikes with a flat one. Faces touching particles are flat (R0 = R of the particle).
- Sequential start (default): the thesis narrates each case as a sequence of impacts ("the hammer
  strikes the piston which hits the RA1 ...", P0 = the hammer-piston impact). The loading elements
  start ``hammerGap`` = ``elementGap`` = 10 µm apart and 10 µm from particle 1, so each impact is over
  before the next begins: an element-element impact lasts about 1.1 µs (Hertz, steel on the 18 R face
  at 3-5 m/s), during which the struck element moves at most 5 m/s x 1.1 µs = 5.7 µm < 10 µm (tested:
  the contact forces of successive interfaces never overlap). The gaps change neither the compaction
  energy (no gravity, no friction, elastic elements: tested) nor anything but the start times.
  ``hammerGap=0 elementGap=0`` gives the touching start (every element in contact at t = 0, the
  hammer moving), rows ``D_touching``, ``E_touching``. The particles sit against the die
  (``rearGap`` = 0).
- Each element is a rigid YADE clump of a large sphere member (the curved face) and a box member
  (the flat face), with the element's mass; collision masks make each member interact only across
  its own interface, so the members' volumes never touch anything else.

Definitions (thesis 3.3, Fig 3.5):

- front/rear compaction end: the flat face touching particle 1 / the last particle (the rear end
  is the die wall in cases A, B, D, RA2 in C, E); displacements positive towards the particles.
- SED = front-end displacement + rear-end displacement (both towards the particles), each measured
  from where that end first touches the particles (the initial gaps subtracted).
- SPD = sum of particle deformations, each particle's deformation being its share of its contacts'
  deformation (half of a particle-particle contact, all of a contact with a flat face; the overlap
  while closed, the permanent deformation h_res once open). SPD is then the sum of all contact
  deformations, equal to SED during loading while no gap is open; a separated contact keeps its
  permanent deformation. Room for separation = SPD - SED (>= 0 when gaps open).
- Particle separation: the surface gap between a particle and its predecessor (the front face for
  particle 1), taking permanent flattening into account: h_res - h when the contact is open.
- First impact velocities: each element's velocity when the first impact sequence between loading
  elements has ended, i.e. when their mutual contact forces first return to zero.
- Compaction rounds: the number of times the front element is stopped by the particles (P1, P4...);
  the evenness of the compaction over the rounds (Fig 4.6a) is reported as the SPD reached at the end
  of each round and the fraction of the final SPD reached in the first (``first_round_SPD_fraction``);
  ``particle_deformation_cv`` (std/mean of the final particle deformations) measures evenness along
  the chain.
- Final SED, SPD, room for separation and particle separations: at the end of the final expansion,
  when the particles' deformation has settled (SPD within 0.1 % of its final value for the rest of
  the run); afterwards the elements and separated particles only fly apart at constant velocities.
  The values at the end of the run are reported too (``*_end_of_run_m``). By construction
  room for separation = total particle separation + the gap at the rear face (tested).

Stop criterion: the run ends ``afterReleaseTransits`` chain transit times after no further impact
between the front elements is possible (all of hammer, piston, RA1 moving back, each upstream one
at least as fast as the next, their mutual contacts and the front face contact open), or at maxTime.

The package, one role a module (each ``yade_ext.scenarios.piston_die.<name>``): ``parameters``
(the cases, DEFAULTS, ranges, references), ``scene`` (bodies, masks, recorder, engines), ``run``
(the run and its stop criterion) and ``analysis`` (the definitions above, computed from the
recorded series: the summary and the series). The names below are the public API.
"""
from .analysis import MIN_OPEN_TIME, SEPARATION_THRESHOLD, SETTLE_TOLERANCE, particle_separations  # noqa: F401
from .parameters import CASES, DEFAULTS, PARAMETER_RANGES, REAR, REFERENCES, check  # noqa: F401
from .run import run  # noqa: F401
from .scene import build  # noqa: F401
