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
import re
import shutil
import subprocess
import tempfile
import time
import types
from pathlib import Path

import numpy as np

from yade import O
from yade_ext import engines, params, runner
from yade_ext.scenarios import die3d

b = params.read_params(dict(nParticles=3000, steps=5000, repeats=2))
p = types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=b.nParticles, quiet=True, vtkSnapshots=False, contactLoop="generic"))
fr = die3d.fill(p)
R = p.radius


def liggghts_input(work, centres, radii, dt, steps, r_die, z_top):
    lo, hi = -1.05 * r_die, 1.05 * r_die
    lines = ["LIGGGHTS data file from yade_ext bench_liggghts", "", f"{len(radii)} atoms", "1 atom types",
             f"{lo:.9e} {hi:.9e} xlo xhi", f"{lo:.9e} {hi:.9e} ylo yhi", f"{-0.05 * z_top:.9e} {1.05 * z_top:.9e} zlo zhi", "",
             "Atoms", ""]
    for i, (c, r) in enumerate(zip(centres, radii)):
        lines.append(f"{i + 1} 1 {2 * r:.12e} 2700 {c[0]:.12e} {c[1]:.12e} {c[2]:.12e}")
    (work / "fill.data").write_text("\n".join(lines) + "\n")
    (work / "bench.in").write_text(f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data fill.data
neighbor {0.5 * R:.6e} bin
neigh_modify delay 0
hard_particles yes
fix m1 all property/global youngsModulus peratomtype 70e9
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.1
pair_style gran model hertz tangential history
pair_coeff * *
fix wbot all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix wtop all wall/gran model hertz tangential history primitive type 1 zplane {z_top:.9e}
fix wcyl all wall/gran model hertz tangential history primitive type 1 zcylinder {r_die:.9e} 0.0 0.0
fix integr all nve/sphere
timestep {dt:.9e}
thermo {steps}
run 200
run {steps}
""")


def run_liggghts(work, steps):
    r = subprocess.run(["liggghts", "-in", "bench.in", "-echo", "none", "-log", "none"], cwd=work, capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"})
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", r.stdout)
    if r.returncode != 0 or len(loops) < 2 or int(loops[-1][1]) != steps:
        raise SystemExit(f"bench_liggghts: LIGGGHTS failed:\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
    t, n_steps, atoms = loops[-1]
    if int(atoms) != len(fr["radii"]):
        raise SystemExit(f"bench_liggghts: LIGGGHTS lost atoms ({atoms} of {len(fr['radii'])})")
    neigh = re.findall(r"Total # of neighbors = (\d+)", r.stdout)
    return float(t) / steps, int(neigh[-1]) if neigh else None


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
    contacts = sum(1 for i in O.interactions if i.isReal) + (own[0].contactCount if own else 0)
    return (time.perf_counter() - t0) / b.steps, contacts, len(O.interactions) + (own[0].pairCount if own else 0), O.dt


if shutil.which("liggghts") is None:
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
        liggghts_input(work, fr["centres"], fr["radii"], dt, b.steps, p.dieRadius * R, fr["top"] + 0.02 * R)
        lig.append(run_liggghts(work, b.steps))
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
