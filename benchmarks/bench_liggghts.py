"""A peer's timing: LIGGGHTS 3.8 (Debian package ``liggghts``) against YADE on the same 3D scene,
the settled fill of the 3D die (yade_ext.scenarios.die3d defaults: 3000 Al spheres, R = 50 µm, in a
cylinder of radius 15 R between two punch planes), µs per particle-step in one process each, same
machine, same run.

    bin/yade -n -j1 -x benchmarks/bench_liggghts.py [nParticles=3000] [steps=5000] [repeats=2]

The scene is the fill at rest (every contact elastic, as at the start of a compaction), so both
codes do the same work per step: contact detection with a 0.5 R skin (YADE's default verletDist,
LIGGGHTS ``neighbor 0.5R bin``), the pair forces with a tangential history (LIGGGHTS ``gran model
hertz tangential history``; YADE our law, and YADE's Hertz-Mindlin), walls (LIGGGHTS: analytic
zplane/zcylinder primitives; YADE: two Box punches and the 48 facets of the die), and velocity
Verlet / leapfrog integration with rotations. Same dt (eq. 3.3, f_t = 0.01). Energy tracking and
the scenario's recorders are off in YADE for this comparison (LIGGGHTS tracks no energy).
LIGGGHTS's "Loop time" is taken; YADE's wall clock of StepRunner.run(steps) after 200 warm-up steps.
Best of ``repeats``. Prints the per-particle-step costs and their ratios; not a test.
"""
import tempfile
import time
import types
from pathlib import Path


from yade import O
from yade_ext import engines, interactions_view, params, runner
from yade_ext.peers import liggghts
from yade_ext.scenarios import die3d

b = params.read_params(dict(nParticles=3000, steps=5000, repeats=2))
p = types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, quiet=True, vtkSnapshots=False, contactLoop="generic"))
fr = die3d.fill(p)
R = p.radius


def run_yade(functors=None, contact_loop="generic"):
    h = die3d.build(p, fr)
    O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
    O.trackEnergy = False
    # the scenario's recorders left out; contact_loop='own': SphereContactLoop for the particle contacts
    engines.replace_engines(engines.standard_engines(functors=functors, contact_loop=contact_loop))
    runner.run_steps(200)
    t0 = time.perf_counter()
    runner.run_steps(b.steps)
    own = [e for e in O.engines if e.__class__.__name__ == "SphereContactLoop"]
    contacts = sum(1 for i in O.interactions if i.isReal)  # the loop's too (yade_ext/interactions_view.py)
    pairs = len(interactions_view.unsynced_interactions()) + (own[0].pairCount if own else 0)
    return (time.perf_counter() - t0) / b.steps, contacts, pairs, O.dt


if not liggghts.available():
    raise SystemExit("bench_liggghts: LIGGGHTS is not installed (Debian package liggghts)")
mindlin = engines.hertz_mindlin_functors()
n = len(fr["radii"])
ours, own, hm, lig = [], [], [], []
with tempfile.TemporaryDirectory() as tmp:
    work = Path(tmp)
    for _ in range(b.repeats):
        ours.append(run_yade())
        own.append(run_yade(contact_loop="own"))
        hm.append(run_yade(mindlin))
        dt = ours[-1][3]
        z_top = fr["top"] + 0.02 * R
        liggghts.write_input(work, fr["centres"], fr["radii"], dt, b.steps, p.dieRadius * R, 0.0, z_top, 0.5 * R,
                             (1.05 * p.dieRadius * R, -0.05 * z_top, 1.05 * z_top), title="bench_liggghts")
        lig.append(liggghts.loop_time(work, b.steps, len(fr["radii"]), "bench_liggghts"))
t_ours, contacts, potential, dt = min(ours)
t_hm = min(hm)[0]
t_own, _, own_pairs, _ = min(own)
t_lig, lig_neigh = min(lig)
print(f"bench_liggghts: {n} particles (settled fill of the 3D die), {b.steps} steps of dt {dt:.3e} s, 1 thread, best of {b.repeats}")
print(f"  YADE, our law      : {t_ours / n * 1e6:7.3f} µs per particle-step ({t_ours * 1e6:8.1f} µs/step; {contacts} contacts, {potential} interactions incl. potential)")
print(f"  YADE, our law, SphereContactLoop: {t_own / n * 1e6:7.3f} µs per particle-step ({t_own * 1e6:8.1f} µs/step; {own_pairs} pairs listed)")
print(f"  YADE, Hertz-Mindlin: {t_hm / n * 1e6:7.3f} µs per particle-step ({t_hm * 1e6:8.1f} µs/step)")
print(f"  LIGGGHTS 3.8 hertz : {t_lig / n * 1e6:7.3f} µs per particle-step ({t_lig * 1e6:8.1f} µs/step; {lig_neigh} neighbour pairs)")
print(f"  ratios: YADE ours / LIGGGHTS {t_ours / t_lig:.2f}, SphereContactLoop / LIGGGHTS {t_own / t_lig:.2f} (goal <= 1.5), "
      f"YADE Hertz-Mindlin / LIGGGHTS {t_hm / t_lig:.2f}, ours / Hertz-Mindlin {t_ours / t_hm:.3f}, generic / SphereContactLoop {t_ours / t_own:.2f}")
