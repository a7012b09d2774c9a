"""LIGGGHTS 3.8 (Debian package ``liggghts``) as a timing peer on the 3D die, for
benchmarks/bench_liggghts.py (the settled fill, integrated) and benchmarks/bench_contact_loop.py (a
dense packing, frozen): the same packing of Al spheres (E 70 GPa, nu 0.3, density 2700 kg/m^3,
friction 0.1) between two planes in a cylinder, LIGGGHTS's ``gran model hertz tangential history``
or ``thornton_ning`` (MODELS) for the pairs and the walls (neither is our law: both codes compute every
contact of the same packing every step), one process, one thread. LIGGGHTS's "Loop time" of the last
run is taken.
"""
import math
import re
import shutil
import subprocess
from pathlib import Path

from ..materials import ALUMINIUM as AL, THESIS_FRICTION

EXECUTABLE = "liggghts"


def available():
    """True if the LIGGGHTS executable is on PATH."""
    return shutil.which(EXECUTABLE) is not None


#: LIGGGHTS's normal models the peer offers: Hertz (elastic), and Thornton and Ning's elastic-plastic model
#: with its history (yield, unloading from a flattened contact: closer to our law's work per contact).
MODELS = ("hertz", "thornton_ning")


def thornton_ning_yield_ratio(young, poisson, yield_stress):
    """LIGGGHTS's ``yieldRatio`` a_y / r for equal spheres of one material: Thornton and Ning's yield
    starts where Hertz's largest pressure 2 E* a / (pi R*) reaches our law's contact yield pressure
    p0 = 3 sigma_y (2.3, 2.5), with R* = r/2 and E* = E / (2 (1 - nu^2)): a_y / r = 3 pi sigma_y / (4 E*)."""
    e_star = young / (2.0 * (1.0 - poisson * poisson))
    return 3.0 * math.pi * yield_stress / (4.0 * e_star)


def write_input(work, centres, radii, dt, steps, r_die, z_low, z_up, skin, box, integrate=True, warmup=200, title="yade_ext", model="hertz"):
    """Write ``work``/packing.data (one atom per sphere: diameter, density 2700, position) and
    ``work``/bench.in: the planes z = z_low and z_up, the cylinder of radius r_die, a neighbour list
    of skin ``skin`` [m] (``bin``), ``warmup`` steps then ``steps`` steps of ``dt`` [s]; with
    ``integrate`` the particles move (``fix nve/sphere``), without it nothing moves and the neighbour
    list is built once (the cost of the contact forces alone). ``box``: (xy half-width, z_min, z_max)
    of the simulation box [m]. ``model``: one of MODELS, for the pairs and the walls (thornton_ning
    without adhesion, its yield ratio from the Al yield stress: thornton_ning_yield_ratio)."""
    if model not in MODELS:
        raise ValueError(f"model={model!r}: one of {MODELS}")
    work = Path(work)
    half, z_min, z_max = box
    lines = [f"LIGGGHTS data file from {title}", "", f"{len(radii)} atoms", "1 atom types",
             f"{-half:.9e} {half:.9e} xlo xhi", f"{-half:.9e} {half:.9e} ylo yhi", f"{z_min:.9e} {z_max:.9e} zlo zhi", "",
             "Atoms", ""]
    lines += [f"{i + 1} 1 {2 * r:.12e} {AL['density']:g} {c[0]:.12e} {c[1]:.12e} {c[2]:.12e}" for i, (c, r) in enumerate(zip(centres, radii))]
    (work / "packing.data").write_text("\n".join(lines) + "\n")
    integration = "fix integr all nve/sphere\n" if integrate else ""
    extra = ""
    if model == "thornton_ning":
        ratio = thornton_ning_yield_ratio(AL["young"], AL["poisson"], AL["yieldStress"])
        extra = (f"fix m5 all property/global coefficientYieldRatio peratomtype {ratio:.9e}\n"
                 "fix m6 all property/global surfaceEnergy peratomtypepair 1 0.0\n")
    gran = f"model {model} tangential history"
    (work / "bench.in").write_text(f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data packing.data
neighbor {skin:.6e} bin
neigh_modify delay 0
hard_particles yes
fix m1 all property/global youngsModulus peratomtype {AL['young']:g}
fix m2 all property/global poissonsRatio peratomtype {AL['poisson']:g}
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 {THESIS_FRICTION:g}
{extra}pair_style gran {gran}
pair_coeff * *
fix wbot all wall/gran {gran} primitive type 1 zplane {z_low:.9e}
fix wtop all wall/gran {gran} primitive type 1 zplane {z_up:.9e}
fix wcyl all wall/gran {gran} primitive type 1 zcylinder {r_die:.9e} 0.0 0.0
{integration}timestep {dt:.9e}
thermo {steps}
run {warmup}
run {steps}
""")


def loop_time(work, steps, atoms, who):
    """Run ``work``/bench.in; returns (seconds per step of the last run, neighbour pairs or None).
    Stops ``who`` (the calling benchmark's name) with LIGGGHTS's output if it failed, ran another
    number of steps or lost atoms (a particle that left the box)."""
    r = subprocess.run([EXECUTABLE, "-in", "bench.in", "-echo", "none", "-log", "none"], cwd=work, capture_output=True, text=True, errors="replace",
                       env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"})
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", r.stdout)
    if r.returncode != 0 or len(loops) < 2 or int(loops[-1][1]) != steps:
        raise SystemExit(f"{who}: LIGGGHTS failed:\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
    t, _, n = loops[-1]
    if int(n) != atoms:
        raise SystemExit(f"{who}: LIGGGHTS lost atoms ({n} of {atoms})")
    neigh = re.findall(r"Total # of neighbors = (\d+)", r.stdout)
    return float(t) / steps, (int(neigh[-1]) if neigh else None)
