"""Clump particles in the 3D die (particleShape='clump', issue 23): the kinetic energy of the balance
counts clumps and not their members, a small clump compaction's energy balance closes, its solid
volume is the spheres' it replaces, and the fill key separates clump and sphere fills while a
stored fill that predates the shape parameters still seeds as the default (spheres)."""
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from yade_ext import clumps, energy, engines, materials, runner
from yade_ext.scenarios import die3d
import scenes

R = 50e-6


params = scenes.die_params


def test_kinetic_energy_of_the_balance_counts_clumps_not_members():
    """Three clumps in free flight (no contact, no gravity), translating and spinning: the balance's
    kinetic energy (C++ StateArrays.kineticOnStep and its Python twin, both with the frame-free
    rotational term of aspherical bodies) is sum 1/2 m v^2 + 1/2 w.I w of the clumps, computed here
    from their states in the principal frame; counting the members too would add their
    (placeholder) masses' energy, and the principal moments paired with the world components of w
    (the per-axis term of spheres) are off for these rotated clumps by more than 1e-3."""
    from yade import O
    mat = materials.aluminium(adhesion=False, friction=False)
    O.materials.append(mat)
    rng = np.random.default_rng(1)
    cids = []
    for k, t in enumerate(clumps.generate_templates(3, seed=3)):
        cid, _ = clumps.add_clump(R * t.offsets + [6 * R * k, 0, 0], R * t.radii, mat)
        O.bodies[cid].state.vel = tuple(rng.normal(size=3))
        O.bodies[cid].state.angVel = tuple(1e4 * rng.normal(size=3))
        cids.append(cid)
    O.engines = engines.standard_engines()
    O.dt = 1e-9
    runner.run_steps(10)
    expected = 0.0
    for cid in cids:
        s = O.bodies[cid].state
        w = np.array(s.ori.conjugate() * s.angVel)  # principal frame
        expected += 0.5 * s.mass * s.vel.squaredNorm() + 0.5 * float(np.dot(np.array(s.inertia), w * w))
    assert len(O.interactions) == 0
    assert_allclose(energy.kinetic_on_step(), expected, rtol=1e-12)
    assert_allclose(energy.kinetic_on_step(O), expected, rtol=1e-12)
    per_axis = 0.0
    for cid in cids:
        s = O.bodies[cid].state
        t = O.forces.t(cid)
        per_axis += 0.5 * s.mass * s.vel.squaredNorm() + sum(0.5 * s.inertia[k] * s.angVel[k] * (s.angVel[k] - t[k] * O.dt / s.inertia[k])
                                                            for k in range(3))
    assert abs(per_axis - expected) > 1e-3 * expected


CLUMPS = dict(particleShape="clump", nParticles=80, dieRadius=5.0, targetDensity=0.66, punchSpeed=5.0)


@pytest.mark.slow
def test_clump_compaction_energy_balance_and_summary():
    """80 clumps (2-4 members) in a 5 R die, quasi-static to 0.66 with friction, unloading: the energy
    balance closes within 1e-4 of the input at every sample; the solid volume is that of 80 spheres of
    radius R (each clump's union has its sphere's volume, to the quadrature's 1e-4); every particle is a clump of 2-4 members;
    the summary reports coordination per clump (member contacts, more than the distinct neighbours)
    and a springback."""
    p = params(**CLUMPS)
    h, s, e, summary = die3d.run(p)
    assert summary["completed"]
    assert summary["n_particles"] == 80 and 2 <= summary["members_per_clump"] <= 4
    assert summary["n_spheres"] == len(h["ids"]) > 160
    # each clump is scaled to its sphere's volume with the template's quadrature, and built from its
    # rotated members' (the quadrature is not rotation invariant: 1e-4, yade_ext.clumps)
    assert_allclose(summary["solid_volume_m3"], 80 * 4 / 3 * math.pi * R ** 3, rtol=1e-4)
    from yade import O
    mass = sum(O.bodies[i].state.mass for i in h["bodies"])
    assert_allclose(summary["powder_mass_kg"], mass, rtol=1e-12)
    assert_allclose(mass, materials.ALUMINIUM["density"] * summary["solid_volume_m3"], rtol=1e-12)
    assert summary["energy_balance_rel_error"] < 1e-4
    assert summary["springback"] > 0
    # member contacts per clump, and distinct clump neighbours (a pair touching twice counts once)
    assert 2 < summary["clump_neighbours_at_density"]["0.65"] < summary["coordination_at_density"]["0.65"]


def test_fill_key_and_seeding_of_shapes(tmp_path, monkeypatch):
    """A clump fill has another key than the sphere fill of the same parameters; a stored fill whose
    recorded parameters predate particleShape/clumpMembers/clumpTemplates seeds as the default (spheres)
    and is refused for a clump fill."""
    monkeypatch.setenv("YADE_EXT_OUT", str(tmp_path))
    sphere, clump = params(nParticles=3), params(nParticles=3, particleShape="clump")
    assert die3d.fill_key(sphere) != die3d.fill_key(clump)
    old = {k: getattr(sphere, k) for k in die3d.FILL_KEYS if k not in ("particleShape", "clumpMembers", "clumpTemplates")}
    f = tmp_path / "old.npz"
    np.savez(f, centres=np.zeros((3, 3)), radii=np.full(3, R), kinds=np.array(["aluminium"] * 3), top=2 * R, steps=0,
             wall_clock_s=0.0, unbalanced=0.0, params=json.dumps(old))
    assert die3d.seed_fill(sphere, f).is_file()
    with pytest.raises(ValueError, match="particleShape"):
        die3d.seed_fill(clump, f)


def test_particle_table_rows_are_valid_and_qs_clumps_has_qs_cylinders_solid_volume():
    """Every row of scripts/tables/die_3d_particles.table passes the die's parameter check; qs_clumps
    and qs_cylinder (die_3d.table) differ only in the particle shape (same count and radius: each
    clump has its sphere's volume, so the solid volume is the same), qs_nano only in the size, the
    adhesion and the size-scaled gravity and intervals (x 1000 and 1 / 1000)."""
    from pathlib import Path
    from yade_ext import sweep
    tables = Path(__file__).resolve().parent.parent / "scripts" / "tables"
    rows = {r.description: {k: eval(v) for k, v in r.values.items()} for r in sweep.read_rows(tables / "die_3d_particles.table")}
    cyl = {r.description: {k: eval(v) for k, v in r.values.items()} for r in sweep.read_rows(tables / "die_3d.table")}["qs_cylinder"]
    full = {}
    for name, values in rows.items():
        p = params(**dict(cyl, **values))
        die3d.check(p)
        full[name] = vars(p)
    base = vars(params(**cyl))
    assert {k for k in base if full["qs_clumps"][k] != base[k]} == {"particleShape"}
    changed = {k for k in base if full["qs_nano"][k] != base[k]}
    assert changed == {"radius", "adhesion", "fillGravity", "sampleInterval", "stateInterval", "ejectRampTime", "maxTime"}
    for k in ("fillGravity",):
        assert full["qs_nano"][k] == pytest.approx(1000 * base[k])
    for k in ("radius", "sampleInterval", "ejectRampTime", "maxTime"):
        assert full["qs_nano"][k] == pytest.approx(base[k] / 1000)
    assert full["qs_nano"]["stateInterval"] == pytest.approx(die3d.state_interval(params(**cyl)) / 1000)


def test_a_fill_of_clumps_from_a_template_file_keeps_them_rigid(tmp_path, monkeypatch):
    """20 clumps drawn from a file of two templates (2 and 3 members), settled in a 4 R die: every
    clump has one template's member count, its members' pairwise distances are the template's scaled
    to the sphere's volume (to 1e-9: the clump stayed rigid through the fill), and no member is
    inside another clump's member deeper than the fill's elastic overlaps (1e-2 R)."""
    monkeypatch.setenv("YADE_EXT_OUT", str(tmp_path))
    members = [[[0.0, 0.0, 0.45, 0.55], [0.0, 0.0, -0.45, 0.55]],
               [[0.5, 0.0, 0.0, 0.5], [-0.25, 0.43, 0.0, 0.5], [-0.25, -0.43, 0.0, 0.5]]]
    f = tmp_path / "t.json"
    f.write_text(json.dumps({"templates": members}))
    p = params(particleShape="clump", clumpTemplates=str(f), nParticles=20, dieRadius=4.0)
    fr = die3d.fill(p)
    clump_of, c, r = fr["clump_of"], fr["centres"], fr["radii"]
    templates = [np.array(t) for t in members]
    volume = {len(t): clumps.mass_properties(t[:, :3], t[:, 3])[0] for t in templates}
    counts = set()
    for k in range(20):
        sel = np.flatnonzero(clump_of == k)
        t = templates[0] if len(sel) == 2 else templates[1]
        counts.add(len(sel))
        scale = R * (4 / 3 * math.pi / volume[len(sel)]) ** (1 / 3)
        assert_allclose(r[sel], scale * t[:, 3], rtol=1e-12)
        d = np.linalg.norm(c[sel][:, None] - c[sel][None], axis=-1)
        dt = np.linalg.norm(t[:, None, :3] - t[None, :, :3], axis=-1) * scale
        assert_allclose(d, dt, rtol=1e-9, atol=1e-9 * R)
    assert counts == {2, 3}
    gap = np.linalg.norm(c[:, None] - c[None], axis=-1) - (r[:, None] + r[None])
    other = clump_of[:, None] != clump_of[None]
    assert gap[other].min() > -1e-2 * R
