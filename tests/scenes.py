"""Small dynamic scenes shared by the tests."""

from yade_ext import engines, materials

R = 50e-6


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
