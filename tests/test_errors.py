"""Bad input: a clear error naming the parameter, never a segfault or a silent NaN."""
import math

import pytest

import scenes
from yade_ext import engines, materials, runner

BAD = [
    ("young", 0.0), ("young", -70e9), ("poisson", 0.5), ("poisson", -1.0), ("poisson", 0.7), ("density", 0.0),
    ("density", -1.0), ("yieldStress", 0.0), ("yieldStress", -1e6), ("workOfAdhesion", -0.1), ("frictionAngle", -0.1),
    ("c2", 0.0), ("c2", -1.43), ("young", float("nan")), ("yieldStress", float("nan")),
]


def valid_kwargs():
    return dict(density=2700, young=70e9, poisson=0.3, yieldStress=146e6, workOfAdhesion=0.5, frictionAngle=math.atan(0.1), c2=1.43)


@pytest.mark.parametrize("name,value", BAD)
def test_bad_parameter_in_constructor(name, value):
    from yade.wrapper import ElastoPlasticAdhesiveMat
    kw = valid_kwargs()
    kw[name] = value
    with pytest.raises(ValueError, match=rf"\b{name}="):
        ElastoPlasticAdhesiveMat(**kw)


@pytest.mark.parametrize("name,value", [("yieldStress", -1.0), ("workOfAdhesion", -1.0), ("c2", 0.0)])
def test_bad_parameter_assigned_later(name, value):
    """Our own attributes are checked when assigned."""
    m = materials.aluminium()
    with pytest.raises(ValueError, match=rf"\b{name}="):
        setattr(m, name, value)


def test_negative_mu_in_preset():
    with pytest.raises(ValueError, match="mu"):
        materials.aluminium(mu=-0.1)


@pytest.mark.parametrize("name,value", [("young", -1.0), ("poisson", 0.6), ("density", 0.0)])
def test_base_parameter_changed_after_construction_stops_the_run(name, value):
    """FrictMat's attributes have no setter hook: the Ip2 checks them at the first contact, and
    the run stops with an exception naming the parameter and the material, before any force."""
    from yade import O
    id1, id2, _ = scenes.two_sphere_collision(1.0, gap=-1e-8)  # in contact from the start
    setattr(O.bodies[id1].material, name, value)
    with pytest.raises(RuntimeError, match=rf"bodies {id1} and {id2}: {name}="):
        runner.run_steps(10)
    assert O.iter <= 1
    assert O.forces.f(id1).norm() == 0


def test_nan_overlap_stops_with_body_ids():
    from yade import O
    id1, id2, _ = scenes.two_sphere_collision(1.0, gap=-1e-8)
    runner.run_steps(5)
    O.bodies[id2].state.pos = (float("nan"), 0, 0)
    with pytest.raises(RuntimeError, match=rf"non-finite overlap .* bodies {id1} and {id2}"):
        runner.run_steps(10)
    # the run can be inspected afterwards; nothing crashed
    assert O.iter >= 5


@pytest.mark.parametrize("loop", ["generic", "own"])
def test_a_faulted_contact_reads_with_no_force_on_either_path(loop):
    """After a non-finite overlap stops the run, the contact read through O.interactions carries no force
    (zero vectors, not NaN: its normal is not finite) and its bodies got none in that step, on the
    generic path and on SphereContactLoop (whose records keep no force: a faulted pair is marked)."""
    from yade import O
    id1, id2, _ = scenes.two_sphere_collision(1.0, gap=-1e-8)
    engines.replace_engines(engines.standard_engines(contact_loop=loop))
    runner.run_steps(5)
    assert O.interactions[id1, id2].phys.normalForce.norm() > 0
    O.bodies[id2].state.pos = (float("nan"), 0, 0)
    with pytest.raises(RuntimeError, match="non-finite overlap"):
        runner.run_steps(10)
    I = O.interactions[id1, id2]
    assert I.isReal
    assert tuple(I.phys.normalForce) == (0, 0, 0) and tuple(I.phys.shearForce) == (0, 0, 0)
    assert tuple(O.forces.f(id1)) == (0, 0, 0)


def test_timestep_needs_particles():
    from yade_ext import timestep
    with pytest.raises(ValueError, match="no sphere"):
        timestep.critical_time_step([])


def test_recorder_reports_erased_body():
    """Erasing a recorded body is an error naming it, not a crash."""
    from yade import O
    from yade_ext import recorders
    id1, id2, _ = scenes.two_sphere_collision(1.0)
    rec = recorders.ParticleSeries([id1, id2], 1e-9)
    O.engines = O.engines[:-1] + [rec.engine] + O.engines[-1:]
    runner.run_steps(3)
    O.bodies.erase(id2)
    with pytest.raises(RuntimeError, match=f"recorded body {id2} was erased"):
        runner.run_steps(3)


def test_recorder_rejects_unknown_ids():
    from yade import O
    from yade_ext import recorders
    id1, id2, _ = scenes.two_sphere_collision(1.0)
    rec = recorders.ParticleSeries([id1, 99], 1e-9)
    O.engines = O.engines[:-1] + [rec.engine] + O.engines[-1:]
    with pytest.raises(ValueError, match=r"ids\[1\]=99 is not a body"):  # the C++ std::invalid_argument
        runner.run_steps(2)


def test_material_factories_set_or_refuse_every_override():
    """A preset's keyword that is an attribute of the material reaches it (highDensity='bulk' was
    silently dropped before session 11); a keyword that is neither a preset property nor an
    attribute is refused by name; preset properties replace the preset's values."""
    from yade_ext import materials
    m = materials.aluminium(highDensity="bulk", psiB=0.4, young=60e9)
    assert (m.highDensity, m.psiB, m.young) == ("bulk", 0.4, 60e9)
    with pytest.raises(ValueError, match="youngs"):
        materials.iron(youngs=1e9)
