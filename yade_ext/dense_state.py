"""The dense 3D die the speed benchmarks share (issue 22): benchmarks/bench_contact_loop.py,
bench_integrator.py and bench_instructions.py.

The 3D die's settled fill (yade_ext.scenarios.die3d defaults, ``n_particles`` Al spheres) pressed by
the generic path at 10 m/s to relative density ``density`` and saved, once, in
out/bench_contact_loop/ (not timed: the fill and the pressing of the 3000-particle die took 13 min in
session 22, most of an hour on slower days of this host). It is made on the generic path so that every contact is in O.interactions, which both paths
take over on loading. The file is keyed by size and density only: any dense packing of the die serves,
so a change of the fill's code need not remake it.
"""
import json
import subprocess
import sys
import types
from pathlib import Path

from . import engines, output

#: What a benchmark runs from the state: the rows' dense step (the upper punch at 1 m/s, energy
#: tracking on); every particle blocked and the punch stopped (the contact forces of a packing that
#: does not move); the punch stopped and the particles free (the packing relaxes from its load).
KINDS = ("moving", "frozen", "relaxing")

ROOT = Path(__file__).resolve().parent.parent


def paths(n_particles, density):
    """(the saved scene, its JSON description) for ``n_particles`` at ``density``."""
    state = output.out_root() / "bench_contact_loop" / f"dense_N{n_particles}_{density}.yade.bz2"
    return state, state.with_suffix(".json")


def die_params(n_particles):
    """The die's parameters for making the state: the scenario's defaults, pressed at 10 m/s on the generic path."""
    from .scenarios import die3d
    return types.SimpleNamespace(**dict(die3d.DEFAULTS, nParticles=n_particles, quiet=True, vtkSnapshots=False, punchSpeed=10.0,
                                        unload=False, contactLoop="generic"))


def make(n_particles, density):
    """Fill and press the die in this process (O), and save the state and its description."""
    from yade import O
    from .scenarios import die3d
    p = die_params(n_particles)
    h, c = die3d.pressed(p, density)
    state, meta = paths(n_particles, density)
    state.parent.mkdir(parents=True, exist_ok=True)
    O.save(str(state))
    meta.write_text(json.dumps(dict(density=c.density(), upper=h["upper"]["flat"], lower=h["lower"]["flat"], ids=[int(i) for i in h["ids"]],
                                    fill_top=h["fill_top"], radius=p.radius, die_radius=p.dieRadius * p.radius)))


def ensure(n_particles, density, who):
    """The state's description (dict), making the state first in a YADE process of its own if it is
    missing; stops ``who`` (the calling benchmark) with that process's output if making it failed."""
    state, meta = paths(n_particles, density)
    if not meta.is_file():
        print(f"{who}: making the dense state ({n_particles} particles to D = {density}, generic path, not timed: 13 min to most of an hour) ...",
              flush=True)
        # bench_contact_loop.py worker=-1 calls make() in a fresh YADE
        r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-j1", "-x", str(ROOT / "benchmarks" / "bench_contact_loop.py"), "worker=-1",
                            f"nParticles={n_particles}", f"density={density}"], capture_output=True, text=True)
        if r.returncode != 0 or not meta.is_file():
            sys.exit(f"{who}: making the dense state failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return json.loads(meta.read_text())


def write_liggghts_input(work, meta, steps, integrate, warmup, title, model):
    """The packing in O (the state loaded, described by ``meta``) as LIGGGHTS's input in ``work``
    (yade_ext.peers.liggghts.write_input): the particles, the punches' inner faces as planes, the die as a
    cylinder, a 0.5 R skin, O.dt; returns the number of particles."""
    from yade import O
    from .peers import liggghts
    pos = [O.bodies[i].state.pos for i in meta["ids"]]
    rad = [O.bodies[i].shape.radius for i in meta["ids"]]
    z_low = O.bodies[meta["lower"]].state.pos[2] + O.bodies[meta["lower"]].shape.extents[2]
    z_up = O.bodies[meta["upper"]].state.pos[2] - O.bodies[meta["upper"]].shape.extents[2]
    R, r_die = meta["radius"], meta["die_radius"]
    liggghts.write_input(work, pos, rad, O.dt, steps, r_die, z_low, z_up, 0.5 * R, (1.1 * r_die, z_low - R, z_up + R), integrate=integrate,
                         warmup=warmup, title=title, model=model)
    return len(rad)


def load(n_particles, density, kind, contact_loop="own"):
    """Load the state into O on the standard engines (``contact_loop``) and set it up as ``kind``
    (one of KINDS); returns its description."""
    from yade import O
    if kind not in KINDS:
        raise ValueError(f"kind={kind!r}: one of {KINDS}")
    state, meta_path = paths(n_particles, density)
    meta = json.loads(meta_path.read_text())
    O.load(str(state))
    engines.replace_engines(engines.standard_engines(contact_loop=contact_loop))
    moving = kind == "moving"
    O.bodies[meta["upper"]].state.vel = (0, 0, -1.0 if moving else 0.0)
    O.trackEnergy = moving
    if kind == "frozen":
        for i in meta["ids"]:
            s = O.bodies[i].state
            s.blockedDOFs, s.vel, s.angVel = "xyzXYZ", (0, 0, 0), (0, 0, 0)
    return meta
