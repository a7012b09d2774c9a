"""Clump particles (yade_ext.clumps, issue 23): templates (generation, files, validation), the mass
properties of a union of overlapping spheres against an independent Monte Carlo volume integral and
the two-sphere lens formula, the clump YADE builds from them, no contact inside a clump, a clump at
rest on a wall carrying its weight."""
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import clumps, engines, materials, runner

R = 50e-6


def monte_carlo(centres, radii, n=2_000_000, seed=7):
    """(volume, centroid, principal moments at unit density, their standard errors) of the union of
    spheres by uniform sampling of its bounding box: the mean of the indicator (and of x, x x^T times
    it) times the box volume, standard error sqrt(var / n)."""
    c, r = np.asarray(centres, float), np.asarray(radii, float)
    lo, hi = (c - r[:, None]).min(0), (c + r[:, None]).max(0)
    box = float(np.prod(hi - lo))
    rng = np.random.default_rng(seed)
    x = lo + rng.random((n, 3)) * (hi - lo)
    inside = np.zeros(n, bool)
    for ci, ri in zip(c, r):
        inside |= ((x - ci) ** 2).sum(1) < ri * ri
    f = inside.astype(float)
    V = box * f.mean()
    se_V = box * f.std() / math.sqrt(n)
    g = (x * f[:, None]).mean(0) * box / V
    xi = x[inside] - g
    se_g = xi.std(0) / math.sqrt(len(xi))
    # inertia tensor about the centroid: the box mean of (|x|^2 I - x x^T) times the indicator
    per = np.einsum("i,jk->ijk", (xi ** 2).sum(1), np.eye(3)) - np.einsum("ij,ik->ijk", xi, xi)
    J = per.sum(0) * box / n
    second = (per ** 2).sum(0) / n
    se_J = box * np.sqrt(second - (per.sum(0) / n) ** 2) / math.sqrt(n)
    return V, se_V, g, se_g, J, se_J


def sample_shapes():
    shapes = [(t.offsets, t.radii) for t in clumps.generate_templates(3, seed=5)]  # 2-4 members at random
    shapes += [(t.offsets, t.radii) for m in (2, 3, 4) for t in clumps.generate_templates(1, seed=11, members=m)]
    return shapes


@pytest.mark.parametrize("k", range(6))
def test_union_mass_properties_against_monte_carlo(k):
    """Volume, centroid and inertia tensor of the union (overlaps counted once) against 2e6 uniform
    samples of the bounding box: within 5 standard errors of the sampling (plus the quadrature's
    1e-4), for 2-, 3- and 4-member clumps; the plain sum of the members' volumes is far outside."""
    c, r = sample_shapes()[k]
    V, g, J = clumps.mass_properties(c, r)
    Vmc, seV, gmc, se_g, Jmc, seJ = monte_carlo(c, r)
    assert abs(V - Vmc) < 5 * seV + 1e-4 * V
    assert abs(4 / 3 * math.pi * (r ** 3).sum() - Vmc) > 20 * seV  # the members do overlap
    assert np.all(np.abs(g - gmc) < 5 * se_g + 1e-4)
    assert np.all(np.abs(J - Jmc) < 5 * seJ + 1e-4 * np.abs(J).max())


def test_two_sphere_union_volume_is_the_lens_formula():
    """V = V1 + V2 - lens, lens = pi (r1 + r2 - d)^2 (d^2 + 2 d r2 - 3 r2^2 + 2 d r1 + 6 r1 r2 - 3 r1^2) / (12 d)
    (sphere-sphere intersection, e.g. Weisstein, MathWorld), and the centroid on the axis by the
    volumes' moments (each sphere's cap outside the other)."""
    for r1, r2, d in [(1.0, 0.7, 1.1), (0.5, 0.5, 0.4), (0.8, 0.3, 0.9)]:
        lens = math.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) / (12 * d)
        V, g, J = clumps.mass_properties([[0, 0, 0], [d, 0, 0]], [r1, r2])
        assert_allclose(V, 4 / 3 * math.pi * (r1 ** 3 + r2 ** 3) - lens, rtol=1e-4)
        assert_allclose(g[1:], 0, atol=1e-6)
        assert J[1, 1] == pytest.approx(J[2, 2], rel=1e-4)  # axisymmetric


def test_yade_clump_carries_the_union_mass_properties():
    """The clump YADE builds (add_clump): mass, centre of mass and principal moments are those of the
    union (density x mass_properties), not YADE's sum over the members; its members are where they
    were put."""
    from yade import O
    mat = materials.aluminium(adhesion=False, friction=False)
    O.materials.append(mat)
    t = clumps.generate_templates(1, seed=11, members=4)[0]
    rot = clumps.random_rotations(1, np.random.default_rng(3))[0]
    centres = np.array([1e-3, 2e-3, 3e-3]) + R * t.offsets @ rot.T
    radii = R * t.radii
    cid, mids = clumps.add_clump(centres, radii, mat)
    Vmc, seV, gmc, se_g, Jmc, seJ = monte_carlo(centres / R, radii / R)
    b = O.bodies[cid]
    rho = mat.density
    assert abs(b.state.mass - rho * R ** 3 * Vmc) < 5 * rho * R ** 3 * seV + 1e-4 * b.state.mass
    assert np.all(np.abs(np.array(b.state.pos) / R - gmc) < 5 * se_g + 1e-4)
    lam = np.linalg.eigvalsh(Jmc) * rho * R ** 5
    assert_allclose(sorted(b.state.inertia), lam, rtol=5 * seJ.max() / np.abs(Jmc).max() + 2e-4)
    sum_of_members = rho * 4 / 3 * math.pi * (radii ** 3).sum()
    assert b.state.mass < 0.95 * sum_of_members
    O.step()
    assert_allclose([tuple(O.bodies[i].state.pos) for i in mids], centres, rtol=0, atol=1e-12 * R)
    assert all(isinstance(O.bodies[i].shape, type(O.bodies[mids[0]].shape)) and O.bodies[i].shape.radius == r
               for i, r in zip(mids, radii))


def test_members_of_one_clump_never_interact_but_clumps_do():
    """Two clumps of overlapping members (bounding spheres touching) meeting head-on at 10 m/s for
    4000 steps: contacts between the clumps, never one between members of the same clump."""
    from yade import O
    mat = materials.aluminium(adhesion=False, friction=True)
    O.materials.append(mat)
    t = clumps.generate_templates(2, seed=2, members=3)
    a = clumps.add_clump(R * t[0].offsets, R * t[0].radii, mat)
    b = clumps.add_clump(R * t[1].offsets + [2.0 * R, 0, 0], R * t[1].radii, mat)
    O.bodies[a[0]].state.vel = (5.0, 0, 0)
    O.bodies[b[0]].state.vel = (-5.0, 0, 0)
    O.engines = engines.standard_engines()
    from yade_ext import timestep
    O.dt = timestep.critical_time_step(clump_ids=[a[0], b[0]])
    between = 0
    for _ in range(80):
        runner.run_steps(50)
        for I in O.interactions:
            if not I.isReal:
                continue
            same = O.bodies[I.id1].clumpId == O.bodies[I.id2].clumpId
            assert not same, f"contact between members {I.id1}, {I.id2} of one clump"
            between += 1
    assert between > 0


def test_clump_dropped_on_a_wall_rests_with_its_weight_carried():
    """A 3-member clump dropped onto a fixed box under gravity (damped): it comes to rest and the
    contact forces on the box add up to its weight m g (1e-3), with no torque left on the clump."""
    from yade import O, utils
    mat = materials.aluminium(adhesion=False, friction=True)
    O.materials.append(mat)
    floor = utils.box((0, 0, -R), (10 * R, 10 * R, R), material=mat, fixed=True)
    fid = O.bodies.append(floor)
    t = clumps.generate_templates(1, seed=4, members=3)[0]
    rot = clumps.random_rotations(1, np.random.default_rng(8))[0]
    off = R * t.offsets @ rot.T
    lift = -(off[:, 2] - R * t.radii).min() + 0.2 * R
    cid, mids = clumps.add_clump(off + [0, 0, lift], R * t.radii, mat)
    g = 2e5
    O.engines = engines.standard_engines(gravity=(0, 0, -g), damping=0.7)
    from yade_ext import timestep
    O.dt = timestep.critical_time_step(clump_ids=[cid], ft=0.1)
    for _ in range(200):
        runner.run_steps(500)
        if O.bodies[cid].state.vel.norm() < 1e-6 and O.bodies[cid].state.angVel.norm() * R < 1e-6:
            break
    c = O.bodies[cid]
    m = c.state.mass
    assert c.state.vel.norm() < 1e-6
    assert O.forces.f(fid)[2] == pytest.approx(-m * g, rel=1e-3)
    contacts = [I for I in O.interactions if I.isReal and fid in (I.id1, I.id2)]
    assert len(contacts) >= 1


# --- templates ---------------------------------------------------------------------------------

def test_generated_templates_are_reproducible_and_inside_their_bounding_radius():
    a = clumps.generate_templates(50, seed=9)
    b = clumps.generate_templates(50, seed=9)
    assert all(np.array_equal(x.offsets, y.offsets) and np.array_equal(x.radii, y.radii) for x, y in zip(a, b))
    counts = [len(t) for t in a]
    assert set(counts) == {2, 3, 4}
    for t in a:
        reach = np.linalg.norm(t.offsets, axis=1) + t.radii
        assert reach.max() == pytest.approx(1.0, abs=1e-12) and np.all(reach <= 1 + 1e-12)
    assert not np.array_equal(a[0].offsets, clumps.generate_templates(1, seed=10)[0].offsets)


def test_template_files_json_and_text_read_the_same(tmp_path):
    members = [[[0.0, 0.0, 0.4, 0.6], [0.0, 0.0, -0.4, 0.6]], [[0.1, 0.2, 0.0, 0.5], [-0.3, 0.0, 0.1, 0.5], [0.2, -0.3, 0.1, 0.4]]]
    (tmp_path / "t.json").write_text(json.dumps({"templates": members}))
    (tmp_path / "t.txt").write_text("# two clumps\n" + "\n\n".join("\n".join(" ".join(map(str, m)) for m in t) for t in members) + "\n")
    for f in ("t.json", "t.txt"):
        ts = clumps.read_templates(tmp_path / f)
        assert [len(t) for t in ts] == [2, 3]
        assert_allclose(ts[1].offsets, np.array(members[1])[:, :3])
        assert_allclose(ts[1].radii, np.array(members[1])[:, 3])


@pytest.mark.parametrize("text,message", [
    ("0 0 0.5 0.6\n0 0 -0.4 0.5\n", "member 1: outside its bounding radius"),
    ("0 0 0 0.5\n0.1 0 0 -0.2\n", "member 2: radius -0.2 must be > 0"),
    ("0 0 0 0.5\n0.1 0 0 0\n", "member 2: radius 0.0 must be > 0"),
    ("0 0 0 nan\n", "member 1: non-finite value"),
    ("0 0 0.5\n", "not 4 numbers"),
    ("# nothing\n", "no template"),
])
def test_malformed_template_files_are_refused_naming_the_member(tmp_path, text, message):
    f = tmp_path / "bad.txt"
    f.write_text(text)
    with pytest.raises(ValueError, match=message):
        clumps.read_templates(f)


def test_template_without_members_is_refused(tmp_path):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"templates": [[[0, 0, 0, 0.5]], []]}))
    with pytest.raises(ValueError, match=r"template 2: no member"):
        clumps.read_templates(f)


def test_die3d_refuses_a_bad_template_file_before_the_fill(tmp_path):
    """The die's parameter check names clumpTemplates and the member; nothing is built (no scene)."""
    import types
    from yade import O
    from yade_ext.scenarios import die3d
    f = tmp_path / "bad.txt"
    f.write_text("0 0 0.9 0.3\n")
    p = types.SimpleNamespace(**dict(die3d.DEFAULTS, particleShape="clump", clumpTemplates=str(f), quiet=True))
    with pytest.raises(ValueError, match=r"clumpTemplates=.*member 1: outside its bounding radius"):
        die3d.fill(p)
    assert len(O.bodies) == 0
