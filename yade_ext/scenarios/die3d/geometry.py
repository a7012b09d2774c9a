"""The die: its cross-section (cylinder, square, gear or a prismatic STL) and its wall of facets."""
import numpy as np

from ... import dies, output

# collision masks (groupMask): particles meet everything below 16; loading elements meet only their neighbours
PARTICLE_MASK, UPPER_MASK, LOWER_MASK, DIE_MASK = 15, 2, 4, 8
FIRST_ELEMENT_BIT = 16


def die_geometry(p, work_dir=None):
    """(profile [m], cross-section area [m^2], triangles of an STL die or None, STL path or None)."""
    R = p.radius
    if p.dieStl or p.die == "gear":
        path = p.dieStl
        if not path:
            from pathlib import Path
            d = Path(work_dir) if work_dir is not None else output.out_root() / "die_3d" / ".fill_cache"
            d.mkdir(parents=True, exist_ok=True)
            path = d / f"gear{p.gearTeeth}_{p.gearRootRadius:g}_{p.gearTipRadius:g}_R{R:g}.stl"
            # a prism from z = 0 to 1 R: only the profile matters, the die's height is set by the scene
            dies.write_gear_stl(path, p.gearRootRadius * R, p.gearTipRadius * R, p.gearTeeth, 0.0, R)
        tris = dies.load_stl_triangles(path)
        from .tooling import check_closed
        check_closed(tris, f"dieStl={str(path)!r}")
        profile = dies.profile_from_triangles(tris)
        area = dies.mesh_cross_section_area(tris)
        if abs(area - dies.polygon_area(profile)) > 1e-6 * area:
            raise ValueError(f"dieStl={str(path)!r}: mesh area {area} differs from its profile's {dies.polygon_area(profile)}: "
                             "not a prism along z")
        return profile, area, tris, str(path)
    if p.die == "cylinder":
        profile = dies.regular_polygon(p.dieRadius * R, p.dieSegments)
    else:
        profile = dies.square(p.dieRadius * R)
    return profile, dies.polygon_area(profile), None, None


def add_die(profile, z_bottom, z_top, material, stl_triangles=None, mesh="prism"):
    """Die wall facets (fixed), mask DIE_MASK; returns their ids."""
    from yade import O, utils
    if mesh == "stl" and stl_triangles is not None:
        # stretch the STL prism over [z_bottom, z_top]
        t = np.array(stl_triangles, dtype=float)
        z0, z1 = t[..., 2].min(), t[..., 2].max()
        t[..., 2] = z_bottom + (t[..., 2] - z0) * (z_top - z_bottom) / (z1 - z0)
        # side faces only: the caps would close the die
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        t = t[np.abs(n[:, 2]) < 1e-6 * np.linalg.norm(n, axis=1)]
    else:
        t = dies.wall_triangles(profile, z_bottom, z_top)
    bodies = []
    for tri in t:
        b = utils.facet([tuple(v) for v in tri], material=material)
        b.groupMask = DIE_MASK
        bodies.append(b)
    return list(O.bodies.append(bodies))

