"""Scenario parameters from the command line (name=value) and their checks."""
import pytest

from yade_ext import params

DEFAULTS = dict(nParticles=100, adhesion=False, velocity=10.0, material="aluminium")


def test_parse_and_types():
    v = params.parse_assignments(["nParticles=50", "adhesion=True", "velocity=2*pi", "material=steel"], DEFAULTS)
    v = params.check_types(dict(DEFAULTS, **v), DEFAULTS)
    assert v["nParticles"] == 50 and v["adhesion"] is True and abs(v["velocity"] - 6.283185307179586) < 1e-15
    assert v["material"] == "steel"


@pytest.mark.parametrize("arg,message", [("nParticle=3", "unknown parameter 'nParticle'"), ("nParticles", "name=value")])
def test_bad_arguments_named(arg, message):
    with pytest.raises(ValueError, match=message):
        params.parse_assignments([arg], DEFAULTS)


@pytest.mark.parametrize("name,value", [("nParticles", 2.5), ("adhesion", 1), ("velocity", "fast"), ("velocity", float("inf"))])
def test_bad_types_named(name, value):
    with pytest.raises(ValueError, match=name):
        params.check_types(dict(DEFAULTS, **{name: value}), DEFAULTS)


def test_read_params_default_description():
    p = params.read_params(DEFAULTS, argv=["nParticles=7"])
    assert p.nParticles == 7 and p.description == "default_nParticles=7"
