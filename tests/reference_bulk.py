"""An independent implementation of the high-density bulk response (cpp/BulkResponse.hpp), for the
tests: numpy/scipy, written from the model's definition (docs/model/high-density.rst), not from the
C++. Where the C++ uses closed forms it uses other routes:

- cap volumes as the cap of the ball cut at the plane rho - c from its centre, by Archimedes' formula
  pi c^2 (3 rho - c) / 3 (checked against a numerical integral of the disc areas in the tests);
- the contact plane from the intersection circle of the two material spheres (a^2 = R_i^2 - t^2 on
  both sides);
- the free-surface ratio from Archimedes' curved cap areas 2 pi rho c and the law's contact radii from
  tests/reference_law.py (monotonic loading: Hertz, then eq. 2.6);
- the apparent radius by scipy's brentq, below the peak of the disjoint-cap volume found by
  minimize_scalar;
- the forces as -dU/dx by central finite differences of the total bulk energy (the C++ applies the
  analytic p A s).
"""
import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar

import reference_law


def cap_volume(rho, t):
    c = rho - t
    return math.pi * c * c * (3 * rho - c) / 3 if c > 0 else 0.0


def plane_distance(Ri, Rj, d):
    """t_i of the circle where the two material spheres meet: t_i + t_j = d and
    Ri^2 - t_i^2 = Rj^2 - t_j^2 (its radius seen from either centre)."""
    return (Ri * Ri - Rj * Rj + d * d) / (2 * d)


class Scene:
    """Spheres (centres x, radii R, E, nu, psi_b per sphere) and flat walls (a point and a unit normal
    each, the particles on the side the normal points to)."""

    def __init__(self, R, E, nu, psi_b, sigma_y, walls=(), wall_material=(210e9, 0.35, 1e12), growth_limit=1.5):
        self.R = np.asarray(R, float)
        self.E = np.asarray(E, float)
        self.nu = np.asarray(nu, float)
        self.psi_b = np.asarray(psi_b, float)
        self.sigma_y = np.asarray(sigma_y, float)
        self.wall_material = wall_material
        self.walls = [(np.asarray(p, float), np.asarray(n, float) / np.linalg.norm(n)) for p, n in walls]
        self.growth_limit = growth_limit
        self.rho = self.R.copy()
        self.active = np.zeros(len(self.R), bool)
        self.v_ref = np.zeros(len(self.R))

    def kappa(self, i):
        return self.E[i] / (3 * (1 - 2 * self.nu[i]))

    def volume(self, i):
        return 4 * math.pi * self.R[i] ** 3 / 3

    def law_area(self, i, j, h):
        """pi a^2 of the thesis's law for a contact loaded monotonically to overlap h (Hertz below h_y,
        eq. 2.6 above; tests/reference_law.py), j = None for a wall."""
        if j is None:
            Ew, nuw, sw = self.wall_material
            pair = reference_law.pair_from_materials(self.R[i], math.inf, self.E[i], self.nu[i], Ew, nuw, self.sigma_y[i], sw)
        else:
            pair = reference_law.pair_from_materials(self.R[i], self.R[j], self.E[i], self.nu[i], self.E[j], self.nu[j],
                                                     self.sigma_y[i], self.sigma_y[j])
        a = reference_law.a_plastic(pair, h) if h > pair.hy else reference_law.a_hertz(pair, h)
        return math.pi * a * a

    def planes(self, x, wall_pos=None):
        """Per sphere, [(c, law area)] of its contacts (real contacts of the material spheres): c = R - t
        the height of the cap the contact cuts from the material sphere, t the plane's distance from the
        centre; the law's contact area."""
        n = len(self.R)
        t = [[] for _ in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                d = np.linalg.norm(x[j] - x[i])
                h = self.R[i] + self.R[j] - d
                if h > 0:
                    area = self.law_area(i, j, h)
                    t[i].append((self.R[i] - plane_distance(self.R[i], self.R[j], d), area))
                    t[j].append((self.R[j] - plane_distance(self.R[j], self.R[i], d), area))
            for k, (p, nrm) in enumerate(self.walls):
                pk = p if wall_pos is None else wall_pos[k]
                dist = float(np.dot(x[i] - pk, nrm))
                if dist < self.R[i]:
                    t[i].append((self.R[i] - dist, self.law_area(i, None, self.R[i] - dist)))
        return t

    def geometry(self, rho, contacts):
        """(V_geo, psi) of the ball of radius rho less caps of heights c (each cut at the plane rho - c),
        psi = free curved surface / (free + the law's contact areas)."""
        ts = [rho - c for c, _ in contacts]
        caps = sum(cap_volume(rho, t) for t in ts)
        curved = sum(2 * math.pi * rho * (rho - t) for t in ts if t < rho)  # Archimedes: a cap's curved area
        v_geo = 4 * math.pi * rho ** 3 / 3 - caps
        free = max(0.0, 4 * math.pi * rho ** 2 - curved)
        law = sum(a for _, a in contacts)
        psi = free / (free + law) if free + law > 0 else 1.0
        return v_geo, psi

    def advance(self, x, wall_pos=None):
        """One step at positions x: grow the apparent radii of the free particles, confine those whose
        free surface fell below psi_b (the engine's update)."""
        ts = self.planes(x, wall_pos)
        for i in range(len(self.R)):
            if self.active[i]:
                continue
            V = self.volume(i)
            f = lambda r: self.geometry(r, ts[i])[0] - V  # noqa: E731
            rmax = self.growth_limit * self.R[i]
            capped = False
            if f(self.rho[i]) < 0:
                # the disjoint-cap volume peaks where it stops rising: search the root below its maximum
                peak = minimize_scalar(lambda r: -f(r), bounds=(self.rho[i], rmax), method="bounded",
                                       options=dict(xatol=1e-14 * self.R[i])).x
                top = rmax if f(rmax) >= f(peak) else peak
                if f(top) < 0:
                    self.rho[i], capped = top, True
                else:
                    self.rho[i] = brentq(f, self.rho[i], top, xtol=1e-16 * self.R[i], rtol=1e-15, maxiter=200)
            v_geo, psi = self.geometry(self.rho[i], ts[i])
            if capped or psi < self.psi_b[i]:
                self.active[i] = True
                self.v_ref[i] = min(V, v_geo)
        return self.state(x, wall_pos)

    def state(self, x, wall_pos=None):
        """(psi, V_geo, epsilon) per particle at positions x with the current radii and flags."""
        ts = self.planes(x, wall_pos)
        out = []
        for i in range(len(self.R)):
            v_geo, psi = self.geometry(self.rho[i], ts[i])
            eps = max(0.0, 1 - v_geo / self.v_ref[i]) if self.active[i] else 0.0
            out.append((psi, v_geo, eps))
        return np.array(out)

    def energy(self, x, wall_pos=None):
        s = self.state(x, wall_pos)
        return sum(0.5 * self.kappa(i) * self.v_ref[i] * s[i, 2] ** 2 for i in range(len(self.R)))

    def forces(self, x, wall_pos=None, step=None):
        """-dU/dx of every sphere (rows) and of every wall (-dU/d(wall position)), central differences
        at fixed radii and flags."""
        step = step if step is not None else 1e-7 * float(self.R.min())
        f = np.zeros_like(x)
        for i in range(len(x)):
            for k in range(3):
                xp, xm = x.copy(), x.copy()
                xp[i, k] += step
                xm[i, k] -= step
                f[i, k] = -(self.energy(xp, wall_pos) - self.energy(xm, wall_pos)) / (2 * step)
        fw = []
        base = [p for p, _ in self.walls] if wall_pos is None else list(wall_pos)
        for w in range(len(self.walls)):
            g = np.zeros(3)
            for k in range(3):
                wp = [np.array(p, float) for p in base]
                wm = [np.array(p, float) for p in base]
                wp[w][k] += step
                wm[w][k] -= step
                g[k] = -(self.energy(x, wp) - self.energy(x, wm)) / (2 * step)
            fw.append(g)
        return f, np.array(fw)
