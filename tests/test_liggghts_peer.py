"""The LIGGGHTS timing peer's input (yade_ext.peers.liggghts, used by benchmarks/bench_liggghts.py and
bench_contact_loop.py): the packing it writes is the packing given (no LIGGGHTS needed), and switching
a scene to another contact law's engines (the benchmarks' Hertz-Mindlin baseline) keeps working."""
import re

import numpy as np
from numpy.testing import assert_allclose

from yade_ext import engines
from yade_ext.peers import liggghts


def test_the_data_file_holds_the_packing_and_the_input_its_walls(tmp_path):
    rng = np.random.default_rng(4)
    centres = rng.uniform(-1e-4, 1e-4, (25, 3))
    radii = rng.uniform(4e-5, 6e-5, 25)
    liggghts.write_input(tmp_path, centres, radii, 1.2e-9, 300, 7.5e-4, 1e-5, 1.3e-3, 2.5e-5, (8e-4, -1e-4, 1.5e-3), integrate=False,
                         warmup=50)
    data = (tmp_path / "packing.data").read_text().split("Atoms")[1].split()
    atoms = np.array(data, dtype=float).reshape(-1, 7)
    assert_allclose(atoms[:, 0], np.arange(1, 26))
    assert_allclose(atoms[:, 2], 2 * radii, rtol=1e-12)         # LIGGGHTS reads diameters
    assert_allclose(atoms[:, 4:], centres, rtol=1e-12, atol=1e-20)
    text = (tmp_path / "bench.in").read_text()
    planes = [float(z) for z in re.findall(r"zplane ([0-9.eE+-]+)", text)]
    assert_allclose(planes, [1e-5, 1.3e-3], rtol=1e-9)
    assert_allclose(float(re.search(r"zcylinder ([0-9.eE+-]+)", text).group(1)), 7.5e-4, rtol=1e-9)
    assert "nve/sphere" not in text and re.findall(r"^run (\d+)$", text, re.M) == ["50", "300"]
    liggghts.write_input(tmp_path, centres, radii, 1.2e-9, 300, 7.5e-4, 1e-5, 1.3e-3, 2.5e-5, (8e-4, -1e-4, 1.5e-3))
    assert "fix integr all nve/sphere" in (tmp_path / "bench.in").read_text()


def test_engines_of_another_law_replace_ours_and_compute_its_contacts():
    """replace_engines from our law to Hertz-Mindlin before the first step (bench_liggghts's baseline:
    the scene built with our engines, then switched): no error, the contact gets Mindlin's phys, and it
    pushes the two overlapping spheres apart along their line of centres."""
    from yade import O, utils
    from yade_ext import materials, runner
    O.reset()
    m = materials.aluminium()
    O.materials.append(m)
    a, b = O.bodies.append([utils.sphere((0, 0, 0), 5e-5, material=m), utils.sphere((0, 0, 9.9e-5), 5e-5, material=m)])
    O.engines = engines.standard_engines()
    engines.replace_engines(engines.standard_engines(functors=engines.hertz_mindlin_functors()))
    O.dt = 1e-9
    runner.run_steps(2)
    i = O.interactions[a, b]
    assert type(i.phys).__name__ == "MindlinPhys"
    f = O.forces.f(b)
    assert f[2] > 0 and abs(f[0]) < 1e-12 * f[2] and abs(f[1]) < 1e-12 * f[2]
    assert O.forces.f(a)[2] == -f[2]


def test_thornton_ning_input_and_its_yield_ratio(tmp_path):
    """The Thornton-Ning peer: its yield ratio is where Hertz's largest pressure 2 E* a / (pi R*) of two equal
    Al spheres (R* = r/2) reaches p0 = 3 sigma_y, and the input names the model for the pairs and the three
    walls with the two properties it needs; an unknown model is refused before anything is written."""
    import math
    import pytest
    ratio = liggghts.thornton_ning_yield_ratio(70e9, 0.3, 146e6)
    e_star = 70e9 / (2 * (1 - 0.3 ** 2))
    a_y = ratio * 5e-5
    assert_allclose(2 * e_star * a_y / (math.pi * 2.5e-5), 3 * 146e6, rtol=1e-12)
    args = (tmp_path, [(0, 0, 1e-4)], [5e-5], 1e-9, 10, 7.5e-4, 0.0, 2e-4, 2.5e-5, (8e-4, -1e-4, 3e-4))
    liggghts.write_input(*args, model="thornton_ning")
    text = (tmp_path / "bench.in").read_text()
    assert len(re.findall(r"gran model thornton_ning tangential history", text)) == 4
    assert_allclose(float(re.search(r"coefficientYieldRatio peratomtype ([0-9.eE+-]+)", text).group(1)), ratio, rtol=1e-8)
    assert "surfaceEnergy peratomtypepair 1 0.0" in text
    (tmp_path / "bench.in").unlink()
    with pytest.raises(ValueError, match="model='jkr'"):
        liggghts.write_input(*args, model="jkr")
    assert not (tmp_path / "bench.in").exists()
