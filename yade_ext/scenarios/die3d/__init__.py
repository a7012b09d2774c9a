"""3D die compaction (issue 11): fill a prismatic die with spheres, press them quasi-statically or
by hammer impacts between an upper and a lower punch.

Scene (axis z, lower punch face at z = 0):

- Die: a prismatic wall of facets (yade_ext.dies): ``die='cylinder'`` (``dieSegments`` faces, vertices
  on the circle of radius ``dieRadius`` R), ``'square'`` (half side ``dieRadius`` R), ``'gear'`` (a
  ``gearTeeth``-tooth gear cavity between ``gearRootRadius`` and ``gearTipRadius`` R, written as an
  ASCII STL by the package and read back with YADE's ``ymport.stl``), or any prismatic STL
  (``dieStl``, in metres, axis z). The cross-section area A is the shoelace area of the profile; for
  an STL die it is the mesh's volume / height (checked equal to the profile's). With ``dieMesh='prism'``
  (default) the wall is one tall triangle per side face (dies module doc: YADE's facet contact
  counts a sphere twice near the shared diagonal of two coplanar triangles); ``'stl'`` uses the STL's
  triangles as they are. The die is fixed, elastic steel (``loading_steel``), μ = ``wallFriction``.
- Punches: Boxes wider than the die (a punch covers any cross-section; YADE has no Box-Facet
  contact, and collision masks keep punches, die and hammers apart), moving along z only, steel,
  μ = ``wallFriction``. Quasi-static mode: the upper punch is driven at ``punchSpeed`` (kinematic),
  the lower one fixed. Impact mode: the upper punch is a rigid body of mass ``punchMassRatio`` x the
  hammer mass, with a curved top face (a clump member of radius ``contactRadiusRatio`` R, as Paper
  C's piston) struck by the flat hammer, optionally through ``assists`` relaxation assists (each
  ``assistMassFraction`` of the hammer mass, curved top, flat bottom, stacked as in Paper C).
- Core rod (``coreRadius`` > 0 or ``coreStl``; :mod:`~yade_ext.scenarios.die3d.tooling`): an inner
  prismatic wall of facets on the axis, built like the die's and with its collision mask, so the
  punches pass through it (annular punches); ``coreMotion`` 'fixed' or 'withLower' (moves with the
  lower punch in the ejection). The fill places no particle in it; the cross-section A is the die's
  minus the core's; the summary has the ejection friction of each wall and radial rings from the
  core to the die wall.
- Multi-level parts (``levelRadii``, ``levelHeights``, ``levelMotions``; :mod:`~yade_ext.scenarios.die3d.levels`):
  concentric regions of the cross-section, each over a lower punch of its own filled at its own
  height (the regions at 0 on the base Box, the raised ones on flat ring or disc faces,
  cpp/FlatAnnulus.hpp, with step walls of facets down from them), fixed or moved while loading (``rule``: the powder-metallurgy rule, fill
  height ratio = compacted height ratio; ``speed=V``; ``to=Z``); the relative density is over the
  sum of the columns, and the summary reports each level's density and the shear at the step.
- Particles: ``nParticles`` spheres of radius ``radius`` (a fraction ``smallFraction`` smaller,
  uniform in [smallRadiusMin R, R); a fraction ``steelFraction`` steel; ``seed``), aluminium,
  ``friction`` (μ = 0.1) and ``adhesion`` (w = 0.5 J/m²) between particles. With
  ``particleShape='clump'`` each of them is a YADE clump of overlapping spheres (yade_ext.clumps:
  ``clumpMembers`` 2-4 generated from the seed, or ``clumpTemplates`` from a file) with the volume of
  the sphere it replaces (the union of its members) and the exact mass properties of that union;
  the law acts between members of different clumps, never inside a clump (clumpfill).

Filling (:func:`fill`): a jittered loose cubic lattice (yade_ext.packing3d) collapses under a strong
artificial gravity ``fillGravity`` with NewtonIntegrator damping ``fillDamping`` (damping only here)
until the unbalanced force is below ``fillTolerance`` and the mean particle speed below 1 % of
sqrt(fillGravity R) (particles still falling carry no contact force); then ``fillQuenchChunks``
chunks of 500 steps of static relaxation (velocities zeroed after each) under gravity and as many
with gravity off, so that the packing ends at rest with unloaded contacts. The fill runs with an elastic copy of the
materials (yield stress 1e12 Pa), and the compaction scene is then built new from the settled
positions with the real materials: every compaction contact starts virgin, at the elastic
overlap of the fill, so "contacts at fill speeds stay elastic" holds by construction. Time step of
the fill: ``fillTimestepFactor`` (0.2) instead of 0.01 in eq. (3.3): contacts are elastic and soft
at these overlaps. The settled geometry is cached (``fillCache``) in out/die_3d/.fill_cache/ under a
hash of every parameter the fill depends on. The fill (apparent) relative density is the solid
volume over A x the height of the highest particle top.

Relative density D = solid volume of the particles / (A x gap between the punch faces) (clumps: the
union volume of each clump). The coordination is the particle-particle contacts per particle (clumps:
member-member contacts between clumps, per clump).

Quasi-static mode: upper punch down at ``punchSpeed`` to ``targetDensity`` (or ``targetPressure`` if
> 0), then up at the same speed until its force is zero (``unload``; springback = relative height
recovery, the unloaded height where the recorder's force crosses zero, interpolated between its
0.2 µs samples; ``unloading_stiffness_N_per_m`` = -dF/dH fitted over the upper half of the
unloading curve), then optionally (``eject``) the lower punch pushes the compact up by
``ejectDistance`` R at ``ejectSpeed`` (the ejection force against die-wall friction is its peak force,
from the recorder). Quasi-static
criterion: the inertia number I = (punchSpeed / gap) 2R sqrt(ρ / P) (strain rate x particle size x
sqrt(density / pressure)) stays below 1e-3 where P is reported; summary ``inertia_number_at_density``.
Rate independence is tested (half the speed changes P(D) by < 2 %).

Impact mode: the hammer (mass M from 1/2 M v^2 = ``compactionEnergy`` [J/g] x powder mass, speed
``impactVelocity``) strikes the upper punch stack; the lower punch is fixed, or (``doubleActing``) a
rigid body of mass ``punchMassRatio`` x M struck from below by a second hammer of energy
``lowerEnergyFraction`` x the upper one's, ``lowerDelay`` s later. A stroke ends when every hammer
and assist moves away from the compact with no contact among the loading elements and each punch
moves away from the compact, or the compact and punches are at rest (kinetic energy below
``restEnergyFraction`` of the stroke's input; ``strokeMaxTime`` bounds a stroke); the punches are then held (their velocity zeroed, the
removed kinetic energy is booked) and the compact rests ``restTime`` s with the punches held.
``strokes`` > 1 strikes again (hammer and assists put back at rest on the punch stack, the hammer at
``impactVelocity``). A stroke also goes on while two neighbours of a stack close on each other (a
punch rebounding faster than the hammer above it strikes it again); the rest test counts the
particles' rotational energy too. After the last stroke, ``unload`` and ``eject`` as in the
quasi-static mode; before the punches move kinematically, the hammers and assists are held and moved
out of their way (farther than the punches can travel).

Precompaction (``precompactDensity`` > 0, impact mode; :mod:`~yade_ext.scenarios.die3d.precompaction`):
the industrial cycle, the upper punch pressed at ``punchSpeed`` to that density and held on the
compact (not unloaded) until the first stroke. Die-wall friction (``wallFrictionLaw='density'``;
:mod:`~yade_ext.scenarios.die3d.wall_friction`): μ of the die, core and punch contacts from a table
of the compact's mean density (default: the Modnet round robin on Distaloy AE), set on the live
contacts every ``wallFrictionUpdate`` state samples.

Phases that did not finish: every phase records whether its end test was met before its time limit
(``phases`` in the summary; ``completed``, ``unfinished_phases``). A quantity of a phase that did not
finish (or did not run: ``maxTime`` ran out before it) is None with a ``*_reason`` beside it (a cut-off
unloading would report the gap at that moment as the unloaded height, a cut-off ejection a partial
push), the progress output says it, and scripts/die_3d.py exits with status 3.

Time step: eq. (3.3) checked at the start against the stiffest contact the scene can have at an
overlap of 0.2 R (yade_ext.timestep), and during the run every 100 steps against the contacts that
exist (the C++ StabilityCheck: 2 E* a0 of each contact's largest contact radius): a run whose contacts
outgrow the start's assumption is stopped with an error naming the pair, its overlap and the largest
safe ``timestepFactor``.

Energy: kinetic (at the force step) + contact energies = initial + hammers' input + the work of the
kinematic punches (every face of a punch, trapezoidal in time: cpp/KinematicWork.hpp) - the kinetic
energy removed when holding elements and the elastic energy of contacts opened by moving an element
by hand;
``energy_balance_rel_error`` is the largest deviation over the run / the total input.

The package, one role a module (each ``yade_ext.scenarios.die3d.<name>``): ``parameters`` (DEFAULTS,
ranges, declared runs), ``geometry`` (the die), ``fill`` (packing, settling, cache key, seeding), ``clumpfill`` (clump
particles: shapes, lattice placement, building them from member spheres),
``scene`` (bodies, engines, punches, hammers), ``sampling`` (the run's state and samples), ``phases``
(loading, strokes, rests, unloading, ejection and their end tests), ``analysis`` (pure numpy: P(D),
springback, unloading stiffness, ejection force, inertia number, radial rings of a bushing),
``output`` (summary, ParaView files), ``run`` (run, checkpoint, resume), ``tooling`` (the core rod and
the checks of the tooling's geometry), ``precompaction`` (the press phase before the strokes),
``wall_friction`` (the density-dependent die-wall friction), ``equal_density`` (an impact compact
against press compacts of the same final density: Jonsén et al. 2007's finding), ``levels`` (a multi-level part's regions:
parameters and geometry, pure numpy) and ``level_punches`` (their punches in the scene). The names below are the public API.
"""
from .analysis import at_density, loading_curve, unloading_crossing  # noqa: F401
from .fill import (FILL_CODE, FILL_KEYS, fill, fill_cache_path, fill_from_positions, fill_key,  # noqa: F401
                   reference_files, seed_fill)
from .geometry import DIE_MASK, FIRST_ELEMENT_BIT, LOWER_MASK, PARTICLE_MASK, UPPER_MASK, add_die, die_geometry  # noqa: F401
from .output import VTKSnapshots, summarise  # noqa: F401
from .parameters import (DEFAULTS, DENSITY_KEYS, DIES, FULL_TABLE, MODES, NOT_RESULTS, PARAMETER_RANGES,  # noqa: F401
                         REFERENCES, TIMESTEP_STUDY, TIMESTEP_STUDY_HIGH_DENSITY, check, state_interval)
from .phases import _elements_released  # noqa: F401  (tests)
from .run import PERTURBATION, band_floors, checkpoint, perturbed_run, pressed, run, seed_reference  # noqa: F401
from .sampling import Compaction, Progress  # noqa: F401
from .scene import build, punch_work  # noqa: F401
