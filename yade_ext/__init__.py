"""yade_ext: high-velocity compaction of metal powders in YADE.

The C++ plugin (``libyade_ext.so``, loaded by YADE from its library directory) provides
``ElastoPlasticAdhesiveMat``, ``ElastoPlasticAdhesivePhys``, the two ``Ip2`` functors, the
``Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive`` law and the
``ElastoPlasticAdhesiveFaultCheck`` engine (model of M. Shoaib, KTH 2011, chapters 2-3), and the
engines and readers the scenarios use (``StabilityCheck``, ``KinematicWork``, ``ParticleRecorder``,
``StateArrays``, ``InteractionOrder``, ``ThreadBudget``, ``StepRunner``).

This package holds the shared Python builders used by the scenario scripts:

- :mod:`yade_ext.materials`   material presets (thesis ch. 4 values)
- :mod:`yade_ext.timestep`    the critical time step of eq. (3.3)
- :mod:`yade_ext.engines`     the standard engine list
- :mod:`yade_ext.interactions_view` O.interactions with SphereContactLoop's contacts in it
- :mod:`yade_ext.loading_path` drive two bodies through a prescribed overlap history
- :mod:`yade_ext.energy`      energy bookkeeping from YADE's energy tracker
- :mod:`yade_ext.params`      scenario parameters from yade-batch tables or name=value arguments
- :mod:`yade_ext.output`      run directories and atomic result files
- :mod:`yade_ext.plots`       figures
- :mod:`yade_ext.sweep`       yade-batch tables on a Dask cluster (bin/yade-sweep)
- :mod:`yade_ext.paraview`    ParaView files of a run
- :mod:`yade_ext.codehash`    fingerprints of code (what cached fills are keyed on)

Submodules import ``yade`` lazily, so ``import yade_ext`` is cheap and safe before YADE starts.
"""

__version__ = "0.1.0"

#: Names of the energies the contact law and the bulk response (``bulkStored``) report to ``O.energy`` (besides YADE's ``kinetic``).
ENERGY_NAMES = ("elasticStored", "plasticDissipation", "adhesionWork", "frictionDissipation", "bulkStored")

_SUBMODULES = ("analysis", "builders", "compare", "convergence", "studies", "energy", "engines", "loading_path", "materials", "output", "params",
               "plots", "recorders", "regression", "runner", "scenarios", "sweep", "timestep", "packing2d", "plots2d", "dies",
               "packing3d", "plots3d", "paraview", "codehash", "checkpoint", "interactions_view")


def __getattr__(name):
    """``yade_ext.materials`` etc. work after a bare ``import yade_ext`` (as in the YADE console),
    importing the submodule on first use."""
    if name in _SUBMODULES:
        import importlib
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'yade_ext' has no attribute {name!r}")
