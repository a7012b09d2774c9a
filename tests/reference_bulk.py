"""An independent implementation of the high-density bulk response (cpp/BulkResponse.hpp), for the
tests: numpy/scipy, written from the model's definition (docs/model/high-density.rst), not from the
C++. Where the C++ uses closed forms it uses other routes:

- cap volumes by Archimedes' formula pi c^2 (3 rho - c) / 3 (the C++: pi c^2 (2 rho + t) / 3), checked
  against a numerical integral of the disc areas in the tests;
- the contact plane from the intersection circle of the two material spheres (a^2 = R_i^2 - t^2 on
  both sides);
- the free-surface ratio from Archimedes' curved cap areas 2 pi rho c;
- the apparent radius by scipy's brentq, below the peak of the disjoint-cap volume found by
  minimize_scalar;
- the forces as -dU/dx by central finite differences of the total bulk energy (the C++ applies the
  analytic p A s).
"""
import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar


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

    def __init__(self, R, E, nu, psi_b, walls=(), growth_limit=1.5):
        self.R = np.asarray(R, float)
        self.E = np.asarray(E, float)
        self.nu = np.asarray(nu, float)
        self.psi_b = np.asarray(psi_b, float)
        self.walls = [(np.asarray(p, float), np.asarray(n, float) / np.linalg.norm(n)) for p, n in walls]
        self.growth_limit = growth_limit
        self.rho = self.R.copy()
        self.active = np.zeros(len(self.R), bool)
        self.v_ref = np.zeros(len(self.R))

    def kappa(self, i):
        return self.E[i] / (3 * (1 - 2 * self.nu[i]))

    def volume(self, i):
        return 4 * math.pi * self.R[i] ** 3 / 3

    def planes(self, x, wall_pos=None):
        """Per sphere, the distances of its contact planes (real contacts of the material spheres)."""
        n = len(self.R)
        t = [[] for _ in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                d = np.linalg.norm(x[j] - x[i])
                if d < self.R[i] + self.R[j]:
                    t[i].append(plane_distance(self.R[i], self.R[j], d))
                    t[j].append(plane_distance(self.R[j], self.R[i], d))
            for k, (p, nrm) in enumerate(self.walls):
                pk = p if wall_pos is None else wall_pos[k]
                dist = float(np.dot(x[i] - pk, nrm))
                if dist < self.R[i]:
                    t[i].append(dist)
        return t

    def geometry(self, rho, ts):
        caps = sum(cap_volume(rho, t) for t in ts)
        flats = sum(math.pi * (rho * rho - t * t) for t in ts if t < rho)
        curved = sum(2 * math.pi * rho * (rho - t) for t in ts if t < rho)
        v_geo = 4 * math.pi * rho ** 3 / 3 - caps
        a_tot = 4 * math.pi * rho ** 2 - curved + flats
        psi = min(1.0, max(0.0, (a_tot - flats) / a_tot))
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
