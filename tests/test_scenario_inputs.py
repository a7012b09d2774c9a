"""Bad scenario parameters: a ValueError naming the parameter, its value and the allowed range,
raised before anything is built (the scene is left as it was) or written (no result directory).

Every parameter of every scenario has a declared range (PARAMETER_RANGES next to DEFAULTS); BAD
lists, for each, values just outside it (hand-written here, independent of the declarations), and
a test checks that BAD covers every declared parameter."""
import os
import re
import subprocess
import types
from pathlib import Path

import pytest

from yade_ext.scenarios import assembly2d, chain, die3d, piston_die

ROOT = Path(__file__).resolve().parent.parent
MODULES = {"chain": chain, "piston_die": piston_die, "assembly2d": assembly2d, "die3d": die3d}

BAD = {
    "chain": [
        ("nParticles", 1), ("nParticles", 2.5), ("radius", 0.0), ("radius", -50e-6),
        ("steel", "0-3"), ("steel", "1-101"), ("steel", "a"), ("steelFraction", 1.5), ("steelFraction", -0.1),
        ("seed", -1), ("seed", 1.5), ("sizes", "-1@3"), ("sizes", "0@3"), ("sizes", "75e-6@101"), ("sizes", "75e-6"),
        ("voids", "1e-6@1"), ("voids", "-1e-6@5"), ("voids", "1e-6@0"), ("adhesion", 1),
        ("compactionEnergy", 0.0), ("compactionEnergy", -1.0), ("impactVelocity", -5.0), ("impactVelocity", 0.0),
        ("impactVelocity", float("nan")), ("maxTime", 0.0), ("maxTime", -1e-3), ("dt", -1e-9), ("dt", 1.0), ("timestepFactor", 0.0),
        ("sampleInterval", 0.0), ("sampleInterval", 1.0), ("stopCriterion", "never"), ("afterReleaseTransits", -1.0),
        ("contactLoop", "fast"),
    ],
    "piston_die": [
        ("case", "F"), ("nParticles", 1), ("nParticles", 3.5), ("radius", 0.0), ("adhesion", "yes"),
        ("hammerMassRatio", 0.0), ("hammerMassRatio", -1300.0), ("pistonMassFraction", 0.0), ("assistMassFraction", -0.25),
        ("hammerVelocity", -3.0), ("hammerVelocity", 0.0), ("contactRadiusRatio", 0.0), ("assistContactRadiusRatio", -18.0),
        ("hammerGap", -1e-6), ("elementGap", -1e-6), ("rearGap", -1e-6), ("maxTime", 0.0), ("dt", -1e-9), ("dt", 1.0), ("timestepFactor", 0.0),
        ("sampleInterval", 0.0), ("sampleInterval", 1.0), ("afterReleaseTransits", -2.0), ("contactLoop", "fast"),
    ],
    "assembly2d": [
        ("case", "square"), ("radius", 0.0), ("widthRadii", -4.0), ("widthRadii", 5.0), ("widthRadii", 2.0),
        ("nRows", 0), ("nRows", 1.5), ("nParticles", 0), ("packingFraction", 0.0), ("packingFraction", 0.6),
        ("seed", -1), ("smallFraction", 1.1), ("smallRadiusMin", 0.0), ("smallRadiusMin", 1.2), ("steelFraction", -0.3),
        ("friction", 0), ("frictionModel", "viscous"), ("adhesion", None), ("compactionEnergy", 0.0), ("impactVelocity", -5.0), ("maxTime", 0.0),
        ("dt", -1e-9), ("timestepFactor", 0.0), ("sampleInterval", 0.0), ("sampleInterval", 2e-3), ("vtkInterval", -1e-6),
        ("stopCriterion", "never"), ("afterRelease", -1e-6), ("contactLoop", "fast"),
    ],
    "die3d": [
        ("mode", "fast"), ("die", "hexagon"), ("dieStl", "/nonexistent.stl"), ("dieStl", 3), ("dieMesh", "x"),
        ("dieRadius", 0.0), ("dieSegments", 2), ("dieSegments", 4.5), ("gearTeeth", 2), ("gearRootRadius", 0.0),
        ("gearTipRadius", 13.0), ("gearTipRadius", 12.0), ("nParticles", 0), ("radius", -50e-6), ("smallFraction", 1.5),
        ("smallRadiusMin", 0.0), ("smallRadiusMin", 1.0), ("steelFraction", -0.1), ("particleShape", "ellipsoid"),
        ("clumpMembers", -1), ("clumpMembers", 5), ("clumpMembers", 2.5), ("clumpTemplates", "/nonexistent.json"), ("clumpTemplates", 3),
        ("powder", "copper"), ("highDensity", "mdr"),
        ("psiB", 0.0), ("psiB", 1.0), ("contactLoop", "fast"), ("seed", -1), ("seed", 1.5),
        ("friction", 1), ("adhesion", "no"), ("wallFriction", -0.1), ("fillGap", -0.01), ("fillGravity", 0.0),
        ("fillDamping", 1.0), ("fillTolerance", 0.0), ("fillQuenchChunks", 0), ("fillTimestepFactor", 0.0),
        ("fillTimestepFactor", 1.5), ("fillMaxSteps", 0), ("fillCache", None), ("timestepFactor", 0.0), ("maxTime", 0.0),
        ("dt", -1e-9), ("dt", 1.0), ("punchSpeed", 0.0), ("targetDensity", 1.0), ("targetDensity", 0.0),
        ("targetPressure", -1.0), ("unload", 0), ("eject", "yes"), ("ejectSpeed", 0.0), ("ejectRampTime", -1e-6), ("ejectRampTime", float("inf")), ("ejectDistance", -1.0),
        ("compactionEnergy", 0.0), ("impactVelocity", -10.0), ("punchMassRatio", 0.0), ("assists", -1), ("assists", 7),
        ("assistMassFraction", 0.0), ("contactRadiusRatio", 0.0), ("strokes", 0), ("doubleActing", 1),
        ("lowerEnergyFraction", 0.0), ("lowerDelay", -1e-6), ("restTime", -1e-6), ("strokeMaxTime", 0.0),
        ("restEnergyFraction", 1.0), ("restEnergyFraction", 0.0), ("nSlices", 0), ("nRings", 0), ("sampleInterval", 0.0),
        ("sampleInterval", 1.0), ("stateInterval", -1e-6), ("stateInterval", 1.0), ("vtkSnapshots", "True"),
        ("progressInterval", -1.0), ("checkpointInterval", -1.0), ("resume", 2), ("quiet", None),
        ("coreRadius", -1.0), ("coreRadius", 14.0), ("coreRadius", 16.0), ("coreSegments", 2), ("coreStl", "/nonexistent.stl"),
        ("coreMotion", "up"), ("levelRadii", 7.5), ("levelHeights", 0), ("levelMotions", None), ("wallFrictionLaw", "linear"), ("wallFrictionTable", "7.5:0.07,4.0:0.14"),
        ("wallFrictionTable", "4.0:1.2"), ("wallFrictionTable", "4.0"), ("wallFrictionUpdate", 0), ("precompactDensity", 1.0),
        ("precompactDensity", -0.1),
    ],
}
# parameters whose range depends on another parameter's value
BAD_COMBINED = [
    ("chain", dict(nParticles=10, steel="5-11"), "steel"),
    ("chain", dict(nParticles=10, voids="1e-6@11"), "voids"),
    ("chain", dict(maxTime=1e-6, sampleInterval=2e-6), "sampleInterval"),
    ("assembly2d", dict(case="random", widthRadii=1.0), "widthRadii"),
    ("piston_die", dict(maxTime=1e-6, sampleInterval=2e-6), "sampleInterval"),
    ("die3d", dict(precompactDensity=0.6), "precompactDensity"),  # a precompaction precedes impacts (quasi-static mode)
    ("die3d", dict(mode="impact", doubleActing=True, coreMotion="withLower"), "coreMotion"),  # a core with a free punch
    ("die3d", dict(die="square", dieRadius=6.0, coreRadius=4.5), "coreRadius"),  # 1.5 R to the square's sides
    ("die3d", dict(gearRootRadius=13.0, gearTipRadius=12.5), "gearTipRadius"),  # a gear's root above its tip
    ("die3d", dict(eject=True, unload=False), "eject"),  # the compact is pushed out only after unloading
    ("die3d", dict(doubleActing=True, mode="quasistatic"), "doubleActing"),  # a quasi-static lower punch is fixed
    ("die3d", dict(maxTime=1e-6, sampleInterval=2e-6), "sampleInterval"),
]


def namespace(module, **kw):
    return types.SimpleNamespace(**dict(module.DEFAULTS, **kw))


def test_every_parameter_has_a_range_and_a_bad_value():
    for name, module in MODULES.items():
        assert set(module.PARAMETER_RANGES) == set(module.DEFAULTS), name
        assert {k for k, _ in BAD[name]} == set(module.PARAMETER_RANGES), name
        module.check(namespace(module))  # the defaults are allowed


def _assert_fails_before_building(module, p, name, value, tmp_path):
    """run() raises naming ``name`` (and its value); the scene (one marker body) is untouched."""
    from yade import O, utils
    marker = O.bodies.append(utils.sphere((0, 0, 0), 1e-3))
    kwargs = dict(vtk_dir=tmp_path / "vtk") if module is assembly2d else {}
    pattern = rf"\bparameter {name}={re.escape(repr(value))} is outside its allowed range: "
    with pytest.raises(ValueError, match=pattern):
        module.run(p, **kwargs)
    assert len(O.bodies) == 1 and O.bodies[marker] is not None and O.iter == 0
    assert not any(tmp_path.iterdir()), "nothing may be written"


@pytest.mark.parametrize("scenario,name,value", [(s, k, v) for s, bad in BAD.items() for k, v in bad], ids=str)
def test_bad_value_is_named_before_anything_is_built(scenario, name, value, tmp_path):
    module = MODULES[scenario]
    _assert_fails_before_building(module, namespace(module, **{name: value}), name, value, tmp_path)


@pytest.mark.parametrize("scenario,kw,name", BAD_COMBINED, ids=str)
def test_range_depending_on_another_parameter(scenario, kw, name, tmp_path):
    module = MODULES[scenario]
    _assert_fails_before_building(module, namespace(module, **kw), name, kw[name], tmp_path)


def test_message_gives_the_allowed_range():
    with pytest.raises(ValueError) as e:
        chain.check(namespace(chain, impactVelocity=-5.0))
    assert str(e.value) == "parameter impactVelocity=-5.0 is outside its allowed range: a number > 0"
    with pytest.raises(ValueError) as e:
        chain.check(namespace(chain, sampleInterval=1.0))
    assert str(e.value) == "parameter sampleInterval=1.0 is outside its allowed range: a number in (0, maxTime=0.002]"


@pytest.mark.parametrize("script,argument", [("chain_1d.py", "impactVelocity=-5"), ("piston_die.py", "hammerVelocity=-3"),
                                             ("assembly_2d.py", "packingFraction=0.7")])
def test_script_writes_nothing_on_bad_input(script, argument, tmp_path):
    """Through the real launcher: the run fails with the parameter named, no output directory."""
    env = dict(os.environ, YADE_EXT_OUT=str(tmp_path / "out"))
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-x", str(ROOT / "scripts" / script), argument], env=env,
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    name, value = argument.split("=")
    assert r.returncode != 0
    assert re.search(rf"ValueError: parameter {name}={value}\S* is outside its allowed range", r.stdout + r.stderr), r.stdout + r.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*"))


@pytest.mark.parametrize("scenario,argument", [("chain", "impactVelocity=-5"), ("piston_die", "case='F'"),
                                               ("assembly2d", "packingFraction=0.7")])
def test_read_params_checks_the_ranges(scenario, argument):
    """Scripts read their parameters first: the error comes before any result directory is opened."""
    from yade_ext import params
    name = argument.split("=")[0]
    with pytest.raises(ValueError, match=rf"parameter {name}=.* is outside its allowed range"):
        params.read_params(MODULES[scenario].DEFAULTS, argv=[argument])


def test_every_row_of_the_die_tables_passes_the_parameter_check():
    """A table row with a bad value would fail only when its (hours-long) job starts: every row of every
    3D die table is checked here, as scripts/die_3d.py checks it before building anything."""
    from yade_ext import sweep
    tables = sorted((ROOT / "scripts" / "tables").glob("die_3d*.table"))
    assert len(tables) >= 5
    for table in tables:
        rows = sweep.read_rows(table)
        assert rows, table
        for row in rows:
            values = {k: eval(v) for k, v in row.values.items()}  # the table's cells are Python expressions
            die3d.check(types.SimpleNamespace(**dict(die3d.DEFAULTS, **values)))
