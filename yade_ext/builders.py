"""Scene builders shared by the scenarios: particle rows, loading elements, dead ends.

Coordinates: the loading direction is +x. Loading elements are flat-faced rigid bodies (YADE Box)
whose contact with a sphere has R0 = R of the sphere (contact-law.md: flat bodies); their mass is
set explicitly, they move along x only.
"""
import math

from . import materials as _materials

ONLY_X = "yzXYZ"  # blocked DOFs of 1D scenes: motion along x only, no rotation (thesis 3.2)


def sphere_mass(radius, density):
    return density * 4.0 / 3.0 * math.pi * radius ** 3


def parse_index_set(spec, n):
    """1-based particle indices from '51-100', '3,7,9', '1-10,20' or '' (none); returns a sorted
    list of 0-based indices. Errors name the bad part."""
    out = set()
    spec = (spec or "").strip()
    if not spec:
        return []
    for part in spec.split(","):
        part = part.strip()
        try:
            if "-" in part:
                a, b = (int(x) for x in part.split("-"))
            else:
                a = b = int(part)
        except ValueError:
            raise ValueError(f"bad particle index set {spec!r}: {part!r} is not an index or a range a-b") from None
        if not (1 <= a <= b <= n):
            raise ValueError(f"bad particle index set {spec!r}: {part!r} is outside 1..{n}")
        out.update(range(a - 1, b))
    return sorted(out)


def parse_values_at(spec, n, what):
    """'75e-6@51-100; 30e-6@3,4' -> {0-based index: value}. Later entries win."""
    out = {}
    for item in (spec or "").split(";"):
        item = item.strip()
        if not item:
            continue
        if "@" not in item:
            raise ValueError(f"bad {what} {spec!r}: {item!r} is not of the form value@indices")
        value, idx = item.split("@", 1)
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"bad {what} {spec!r}: {value!r} is not a number") from None
        if not (v >= 0 and math.isfinite(v)):
            raise ValueError(f"bad {what} {spec!r}: {value!r} must be finite and >= 0")
        for i in parse_index_set(idx, n):
            out[i] = v
    return out


def chain_centres(radii, gaps, x_first=0.0):
    """x of the centres of spheres with radii[i] on the x axis, touching (zero overlap), with
    gaps[i] >= 0 of empty space before particle i."""
    xs, x = [], x_first
    for i, r in enumerate(radii):
        if i > 0:
            x += radii[i - 1] + gaps[i] + r
        xs.append(x)
    return xs


def add_chain(radii, mats, gaps=None, x_first=None):
    """Spheres on the x axis (1D: only x motion, no rotation). Returns their ids in chain order.
    ``mats`` is one material per particle; particle 1 touches the plane x = 0 if ``x_first`` is None."""
    from yade import O, utils
    n = len(radii)
    gaps = list(gaps) if gaps is not None else [0.0] * n
    if len(mats) != n or len(gaps) != n:
        raise ValueError("add_chain: radii, mats and gaps must have the same length")
    xs = chain_centres(radii, gaps, radii[0] if x_first is None else x_first)
    bodies = []
    for x, r, m in zip(xs, radii, mats):
        b = utils.sphere((x, 0, 0), r, material=m)
        b.state.blockedDOFs = ONLY_X
        bodies.append(b)
    return list(O.bodies.append(bodies))


def add_loading_element(face, mass, velocity, material, half_size, label="", direction=+1, axis=0, half_extents=None):
    """A rigid flat-faced loading element (Box) with its leading face in the plane
    coordinate[axis] = ``face``, moving along that axis at ``velocity`` [m/s] (signed);
    ``direction`` +1 means the face points to +axis (the element is behind it). Its mass is ``mass``
    [kg] whatever its size; it moves along ``axis`` only, without rotation. ``half_extents``
    (3 values) overrides the cube of half-size ``half_size`` (e.g. a hammer spanning a container)."""
    from yade import O, utils
    if not mass > 0:
        raise ValueError(f"loading element {label!r}: mass={mass} must be > 0")
    if axis not in (0, 1, 2):
        raise ValueError(f"loading element {label!r}: axis={axis} must be 0, 1 or 2")
    ext = list(half_extents) if half_extents is not None else [half_size] * 3
    centre = [0.0, 0.0, 0.0]
    centre[axis] = face - direction * ext[axis]
    b = utils.box(tuple(centre), tuple(ext), material=material, fixed=False)
    b.state.mass = mass
    b.state.inertia = (1, 1, 1)  # rotations are blocked; a positive value keeps NewtonIntegrator happy
    b.state.blockedDOFs = "".join(c for c in "xyz" if c != "xyz"[axis]) + "XYZ"
    vel = [0.0, 0.0, 0.0]
    vel[axis] = velocity
    b.state.vel = tuple(vel)
    b.dynamic = True
    return O.bodies.append(b)


def add_dead_end(x, material=None, normal_axis=0):
    """A fixed rigid wall (the blocked end of the container) in the plane x = const."""
    from yade import O, utils
    material = material if material is not None else _materials.loading_steel(label="dead_end")
    return O.bodies.append(utils.wall((x, 0, 0), axis=normal_axis, material=material))


def mass_from_compaction_energy(energy_J_per_g, powder_mass_kg, velocity):
    """Loading mass M such that 1/2 M v^2 = E_c * powder mass [g] (thesis 4.1)."""
    if not energy_J_per_g > 0:
        raise ValueError(f"compactionEnergy={energy_J_per_g} J/g must be > 0")
    if not velocity != 0:
        raise ValueError("impactVelocity must be non-zero")
    return 2.0 * energy_J_per_g * powder_mass_kg * 1e3 / velocity ** 2


def add_faced_element(face, direction, mass, material, half_extents, axis=0, curved_radius=None, mask_flat=1, mask_curved=1,
                      velocity=0.0):
    """A rigid loading element moving along ``axis`` only (no rotation), of mass ``mass`` [kg]: a Box
    of ``half_extents`` whose flat face lies in the plane coordinate[axis] = ``face`` and points to
    ``direction`` (+1: to +axis, the element behind it), and, if ``curved_radius`` is given, a sphere
    member of that radius whose pole is the box's opposite face: the element's struck face is then
    curved (R0 = curved_radius against a flat striker), as the loading elements of Paper C. The two
    members form a clump; ``mask_flat``/``mask_curved`` (groupMask) let each face meet only its own
    neighbours. Returns dict(id=the body that moves (clump or box), flat=box id, curved=sphere id
    or None, back=coordinate[axis] of the struck face's pole)."""
    from yade import O, utils
    if not mass > 0:
        raise ValueError(f"loading element: mass={mass} must be > 0")
    if axis not in (0, 1, 2):
        raise ValueError(f"loading element: axis={axis} must be 0, 1 or 2")
    if direction not in (-1, 1):
        raise ValueError(f"loading element: direction={direction} must be +1 or -1")
    ext = [float(e) for e in half_extents]
    centre = [0.0, 0.0, 0.0]
    centre[axis] = face - direction * ext[axis]
    back = face - direction * 2 * ext[axis]
    if curved_radius is None:  # a flat-faced element: the plain loading element
        bid = add_loading_element(face, mass, velocity, material, None, direction=direction, axis=axis, half_extents=ext)
        O.bodies[bid].groupMask = mask_flat
        return dict(id=bid, flat=bid, curved=None, back=back)
    box = utils.box(tuple(centre), tuple(ext), material=material, fixed=False)
    box.groupMask = mask_flat
    blocked = "".join(c for c in "xyz" if c != "xyz"[axis]) + "XYZ"
    vel = [0.0, 0.0, 0.0]
    vel[axis] = velocity
    if not curved_radius > 0:
        raise ValueError(f"loading element: curved_radius={curved_radius} must be > 0")
    sc = [0.0, 0.0, 0.0]
    sc[axis] = back + direction * curved_radius  # its surface reaches the back face at the pole, the rest is inside/ahead
    sph = utils.sphere(tuple(sc), curved_radius, material=material)
    sph.groupMask = mask_curved
    clump_id, (box_id, sph_id) = O.bodies.appendClumped([box, sph])
    c = O.bodies[clump_id]
    c.state.mass = mass
    c.state.inertia = (1, 1, 1)
    c.state.blockedDOFs = blocked
    c.state.vel = tuple(vel)
    return dict(id=clump_id, flat=box_id, curved=sph_id, back=back)
