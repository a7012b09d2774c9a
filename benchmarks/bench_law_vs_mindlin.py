"""Benchmark: time per step of our contact law vs YADE's Hertz-Mindlin, same scene, same process.

Scene (2D like Paper D): a hexagonal packing of ~1000 aluminium spheres (R = 50 µm) in a box of
walls, out-of-plane motion and rotations blocked, compacted by the top wall moving down at 5 m/s.
Run A uses ElastoPlasticAdhesive (our Ip2 + Law2), run B YADE's Ip2_FrictMat_FrictMat_MindlinPhys +
Law2_ScGeom_MindlinPhys_Mindlin, with the same dt, geometry, collider and integrator. Each is
timed ``repeats`` times, alternating, after a warm-up; the best time per step of each is compared.

    bin/yade -n -x benchmarks/bench_law_vs_mindlin.py [steps=3000] [repeats=3] [threads=1]

Prints the measurements and the ratio ours / YADE's (goal <= 1.05). Not a test: numbers only.
"""
import math

from yade import O, utils
from yade.wrapper import FrictMat
from yade_ext import engines, materials, params, runner, timestep

p = params.read_params(dict(steps=3000, repeats=3, nx=31, ny=32, radius=50e-6, hammerVelocity=5.0))
R = p.radius


def build(law):
    O.reset()
    if law == "ours":
        mat = materials.aluminium(adhesion=True, friction=True)
        wall_mat = materials.loading_steel(friction=True)
        functors = None
    else:
        mat = FrictMat(density=2700, young=70e9, poisson=0.3, frictionAngle=math.atan(0.1))
        wall_mat = FrictMat(density=7800, young=210e9, poisson=0.35, frictionAngle=math.atan(0.1))
        functors = engines.hertz_mindlin_functors()
    O.materials.append([mat, wall_mat])
    # hexagonal rows, touching: row spacing sqrt(3) R; odd rows shifted by R
    bodies = []
    for j in range(p.ny):
        shift = R if j % 2 else 0.0
        n = p.nx if j % 2 == 0 else p.nx - 1
        for i in range(n):
            b = utils.sphere((R + shift + 2 * R * i, R + math.sqrt(3) * R * j, 0), R, material=mat)
            b.state.blockedDOFs = "zXYZ"
            bodies.append(b)
    O.bodies.append(bodies)
    width = 2 * R * p.nx
    height = R * (2 + math.sqrt(3) * (p.ny - 1))
    O.bodies.append([utils.wall((0, 0, 0), axis=0, material=wall_mat), utils.wall((width, 0, 0), axis=0, material=wall_mat),
                     utils.wall((0, 0, 0), axis=1, material=wall_mat)])
    top = utils.wall((0, height, 0), axis=1, material=wall_mat)
    top.state.vel = (0, -p.hammerVelocity, 0)  # non-dynamic wall moving at constant velocity
    O.bodies.append(top)
    O.engines = engines.standard_engines(functors=functors)
    return len(bodies)


n = build("ours")
dt = timestep.critical_time_step()
results = {"ours": [], "mindlin": []}
loop_time = {"ours": [], "mindlin": []}  # InteractionLoop (geometry + physics + law) alone
for law in ("ours", "mindlin"):  # warm-up (plugin caches, first contacts)
    build(law)
    O.dt = dt
    runner.run_steps(200)
for r in range(p.repeats):
    for law in ("ours", "mindlin"):
        build(law)
        O.dt = dt
        runner.run_steps(200)
        loop = [e for e in O.engines if e.__class__.__name__ == "InteractionLoop"][0]
        wall, (t,) = runner.timed_steps(p.steps, [loop])
        results[law].append(wall)
        loop_time[law].append(t)
        contacts = sum(1 for i in O.interactions if i.isReal)
        print(f"  repeat {r} {law:8s}: {results[law][-1] * 1e6:8.2f} µs/step, {contacts} contacts at the end")
best = {k: min(v) for k, v in results.items()}
print(f"bench_law_vs_mindlin: {n} spheres, {p.steps} steps x {p.repeats}, dt = {dt:.3e} s, threads = {O.numThreads}")
print(f"  ours    : {best['ours'] * 1e6:8.2f} µs/step (best)")
print(f"  Mindlin : {best['mindlin'] * 1e6:8.2f} µs/step (best)")
best_loop = {k: min(v) for k, v in loop_time.items()}
print(f"  InteractionLoop alone: ours {best_loop['ours'] * 1e6:.2f} µs/step, Mindlin {best_loop['mindlin'] * 1e6:.2f} µs/step, "
      f"ratio {best_loop['ours'] / best_loop['mindlin']:.3f}")
print(f"  ratio ours/Mindlin = {best['ours'] / best['mindlin']:.3f} (whole step; goal <= 1.05)")
