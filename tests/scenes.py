"""Small dynamic scenes shared by the tests."""
import os

from yade_ext import engines, materials

R = 50e-6

#: This process is the 2-thread re-run of tests/test_threads.py (its YADE_EXT_TEST_THREADS). There the walls'
#: contacts on InteractionLoop's guided chunks decide in which thread's buffer a body's forces and the energy
#: terms land, so the generic path's sums do not repeat from run to run: comparisons to the last bit become bands.
TWO_THREAD_RUN = os.environ.get("YADE_EXT_TEST_THREADS", "1") != "1"


def two_sphere_collision(v, adhesion=False, friction=False, dt_factor=0.2, gap=1e-7, material=None, track_energy=True):
    """Two equal aluminium spheres on the x axis approaching at relative velocity v (each +-v/2),
    starting `gap` apart; rotations free. Returns (id1, id2, initial kinetic energy)."""
    from yade import O, utils
    from yade_ext import timestep
    mat = material if material is not None else materials.aluminium(adhesion=adhesion, friction=friction)
    O.materials.append(mat)
    b1 = utils.sphere((0, 0, 0), R, material=mat)
    b2 = utils.sphere((2 * R + gap, 0, 0), R, material=mat)
    b1.state.vel = (v / 2, 0, 0)
    b2.state.vel = (-v / 2, 0, 0)
    ids = O.bodies.append([b1, b2])
    O.engines = engines.standard_engines()
    O.dt = dt_factor * timestep.critical_time_step()
    O.trackEnergy = track_energy
    ke0 = sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in ids)
    return ids[0], ids[1], ke0


def relative_velocity(id1, id2):
    from yade import O
    return (O.bodies[id2].state.vel - O.bodies[id1].state.vel)[0]


def morton_bit_loop(cell):
    """3D Morton code of integer cell coordinates, bit by bit (x in bit 0, y in bit 1, z in bit 2): an
    independent check of the C++'s bit spreading (InteractionOrder, SphereContactLoop's neighbour list)."""
    code = 0
    for bit in range(21):
        for axis in range(3):
            code |= ((int(cell[axis]) >> bit) & 1) << (3 * bit + axis)
    return code


def die_params(**kw):
    """The 3D die's parameters (yade_ext.scenarios.die3d.DEFAULTS) quiet and without VTK files, with ``kw``."""
    import types
    from yade_ext.scenarios import die3d
    return types.SimpleNamespace(**dict(die3d.DEFAULTS, **dict(dict(quiet=True, vtkSnapshots=False), **kw)))


def die_held_at_rest(p, density, max_speed=1e-7):
    """The 3D die of ``p`` pressed to ``density`` (a multi-level part's punches moving as they load),
    the upper punch (and the raised lower punches) then held and the particles relaxed to rest (test
    only: damping 0.8 and velocities zeroed every 1000 steps, 40 times; asserted: no particle faster
    than ``max_speed`` [m/s], None: not asserted); returns (handles, Compaction)."""
    from yade import O
    from yade_ext import runner
    from yade_ext.scenarios import die3d
    from yade_ext.scenarios.die3d import level_punches
    h = die3d.build(p)
    comp = die3d.Compaction(p, h)
    zu, zl = comp.gap()
    level_punches.start_loading(p, h.get("levels"), zu - zl)
    while comp.density() < density:
        runner.run_steps(500)
    O.bodies[h["upper"]["id"]].state.vel = (0, 0, 0)
    level_punches.hold(h.get("levels"))
    newton = [e for e in O.engines if e.label == engines.INTEGRATOR_LABEL][0]
    newton.damping = 0.8
    for _ in range(40):
        for i in h["ids"]:
            O.bodies[i].state.vel = (0, 0, 0)
            O.bodies[i].state.angVel = (0, 0, 0)
        runner.run_steps(1000)
    vmax = max(O.bodies[i].state.vel.norm() for i in h["ids"])
    assert max_speed is None or vmax < max_speed, f"not at rest: {vmax} m/s"
    return h, comp
