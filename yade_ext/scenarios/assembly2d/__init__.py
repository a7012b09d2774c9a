"""2D assemblies (thesis 3.4 and 4.3; Paper D): build, run and analyse one assembly.

Spheres in the plane z = 0 (out-of-plane motion and rotations blocked: ``blockedDOFs = 'zXYZ'``,
the thesis neglects rotation) in a rigid container: fixed walls at the bottom (y = 0) and at the
sides (x = ±W/2), and a hammer (a flat steel Box spanning the container width, moving along y only)
whose face touches the highest particle and which starts downwards at ``impactVelocity``. Its mass
is set from the compaction energy per gram of powder, 1/2 M v^2 = E_c m_powder (thesis 4.3:
5 m/s, 0.1-0.6 J/g). Cases (``case``):

- ``hex``: closely packed hexagonal, rows alternating W/2R and W/2R - 1 touching particles; the
  thesis's 992 aluminium particles of radius 50 µm in a container of width 32 radii are 64 rows.
- ``random``: ``nParticles`` (100) equal aluminium particles placed by random sequential addition
  (yade_ext.packing2d) at area fraction ``packingFraction`` in a container of width ``widthRadii``
  (default 20 radii for this case), reproducible from ``seed``.
- ``nonhomog``: the lattice of ``hex`` (992 sites, width 32 radii) where a fraction
  ``smallFraction`` of the sites (random, ``seed``) holds a smaller particle (radius uniform in
  [smallRadiusMin R, R)) and a fraction ``steelFraction`` of the particles is steel; every particle
  is dropped along its site's column onto the particles below (no overlaps, every particle supported).

Contacts: our law everywhere (new contacts virgin, history kept across separation). ``friction``
switches μ = 0.1 and ``adhesion`` w = 0.5 J/m² on for particle-particle and particle-wall contacts
(the container walls are steel with a yield stress so high that they stay elastic). The hammer is a
loading element (contact-law.md: steel, elastic, w = 0): it takes the friction switch, never adhesion.

Stop criterion (``stopCriterion``): 'release' (default) runs until the hammer moves up with no
closed contact left, then ``afterRelease`` seconds more, or until ``maxTime``; 'time' runs to
``maxTime``.

Sign convention (thesis 4.3): forces, velocities and displacements are positive along +x and +y;
the hammer moves in -y. "Hammer velocity" in figures and in the P-point analysis is its downward
speed -v_y; ``final_hammer_velocity_m_s`` is v_y (positive: rebound).

Hex (and nonhomog) rows: row-averaged y net force, y velocity and deformation (rows counted from the
hammer) give space-time maps; the shock front is the row with the largest ``|mean net force|`` at each
sample (yade_ext.analysis.shock_front), its mean speeds over the first pass and the first cycle come
from analysis.shock_speeds, and the compaction cycles (front hammer -> bottom -> hammer) are
detected on it up to P3 (:func:`~yade_ext.scenarios.assembly2d.analysis.compaction_cycles`).

Points P0..P3 (Figs 4.8, 4.9) are detected on the hammer's downward speed u(t): P0 the start,
P3 the end of loading (the first sample with u <= 0, else the last sample), P2 the knee of u on
[P0, P3] (largest distance of u above the chord from P0 to P3: the start of the sharp deceleration
once the assembly is dense), P1 the first time u falls halfway from u(P0) to u(P2). Stages: S1 =
[P0, P2] (filling and rearrangement), S2 = [P2, P3] (dense compaction).

The package, one role a module (each ``yade_ext.scenarios.assembly2d.<name>``): ``parameters``
(cases, DEFAULTS, ranges, references), ``scene`` (the particles' layout and the scene in O),
``snapshots`` (ParaView files), ``analysis`` (pure numpy: points P0..P3, compaction cycles, row
averages) and ``run`` (the run, its stop criterion, the summary and series). The names below are
the public API.
"""
from .analysis import compaction_cycles, detect_points, row_averages  # noqa: F401
from .parameters import (CASES, DEFAULTS, PARAMETER_RANGES, REFERENCES, STOP_CRITERIA, WALLS, check,  # noqa: F401
                         width_radii)
from .run import run  # noqa: F401
from .scene import build, layout  # noqa: F401
from .snapshots import VTKSnapshots  # noqa: F401
