"""Scenario families, one module each, or a package of modules of one role each once it outgrows one
file (parameters in ``DEFAULTS``, ``build(p)``, ``run(p)``, ``REFERENCES``): :mod:`.chain` (1D
chains, Papers A and B), :mod:`.piston_die` (piston-die with relaxation assists, Paper C),
:mod:`.assembly2d` (2D assemblies, Paper D),
:mod:`.die3d` (3D die compaction, quasi-static and impacts; issue 11).

A scenario uses only the infrastructure modules of :mod:`yade_ext` (materials, builders, engines,
recorders, params, output, plots, analysis...), never another scenario: what two scenarios share
belongs in a shared module.
"""
