"""The 2D assembly's histories analysed, pure numpy: the points P0..P3 on the hammer's speed
(:func:`detect_points`), the shock's compaction cycles through the rows (:func:`compaction_cycles`),
the row averages of a lattice (:func:`row_averages`)."""
import numpy as np


def detect_points(t, u):
    """Indices of P0..P3 on the hammer's downward speed u(t) (see module doc)."""
    t, u = np.asarray(t), np.asarray(u)
    i0 = 0
    below = np.where(u <= 0)[0]
    i3 = int(below[0]) if len(below) else len(u) - 1
    if i3 <= i0 + 1:
        return [i0, i0, i0, i3]
    seg = slice(i0, i3 + 1)
    chord = u[i0] + (u[i3] - u[i0]) * (t[seg] - t[i0]) / (t[i3] - t[i0])
    i2 = i0 + int(np.argmax(u[seg] - chord))
    half = 0.5 * (u[i0] + u[i2])
    k = np.where(u[i0:i2 + 1] <= half)[0]
    i1 = i0 + int(k[0]) if len(k) else i2
    return [i0, i1, i2, i3]


def compaction_cycles(t, front, n_rows, tol=None):
    """Cycles of the shock through the rows (rows ordered from the hammer): each cycle is the front
    going from the hammer to the bottom (turning point: deepest row reached once within ``tol`` rows
    of the bottom, default max(2, n/20)) and back to the hammer (shallowest row once within ``tol``
    rows of the top). Returns a list of dicts with the sample indices and times of both turns; a last
    cycle that does not come back has ``top`` None."""
    t = np.asarray(t)
    front = np.asarray(front)
    n = n_rows
    tol = max(2, n // 20) if tol is None else tol
    cycles = []
    active = np.where(front >= 0)[0]
    if len(active) == 0 or n < 2 * tol + 3:
        return cycles
    i = int(active[0])

    def first(cond, start):
        k = np.where(cond[start:])[0]
        return start + int(k[0]) if len(k) else None

    while i < len(front):
        mid = first((front >= n // 2) & (front < n - 1 - tol), i)
        a = first(front >= n - 1 - tol, mid) if mid is not None else None
        if a is None:
            break
        b = first((front >= 0) & (front < n - 1 - tol), a)
        b = len(front) if b is None else b
        s_bot = a + int(np.argmax(front[a:b]))
        cyc = dict(bottom_sample=s_bot, t_bottom_s=float(t[s_bot]), bottom_row=int(front[s_bot]), top_sample=None, t_top_s=None)
        cycles.append(cyc)
        mid = first((front > tol) & (front <= n // 2), b) if b < len(front) else None
        c = first((front >= 0) & (front <= tol), mid) if mid is not None else None
        if c is None:
            break
        e = first(front > tol, c)
        e = len(front) if e is None else e
        seg = np.where(front[c:e] >= 0, front[c:e], n)
        s_top = c + int(np.argmin(seg))
        cyc.update(top_sample=s_top, t_top_s=float(t[s_top]), top_row=int(front[s_top]))
        i = e
    return cycles


def row_averages(series, rows, n_rows):
    """Row-averaged y net force, y velocity and deformation (samples x rows), rows ordered from the
    hammer (column 0 = the top row)."""
    out = {}
    order = [n_rows - 1 - j for j in range(n_rows)]
    for key, field in (("row_force", "net_force_y"), ("row_velocity", "vel_y"), ("row_deformation", "deformation")):
        a = series[field]
        out[key] = np.column_stack([a[:, rows == j].mean(axis=1) for j in order])
    return out
