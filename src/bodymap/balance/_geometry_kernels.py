"""Compiled kernels of the support geometry (:mod:`bodymap.balance.geometry`): a polygon of a
few vertices in the ground plane (x, y) [m], built at every change of the feet on the ground
and measured against every step.

Each kernel is one step of that geometry: the hull of points (:func:`convex_hull`), a
polygon's edges (:func:`polygon_edges`), the polygon of chosen points (:func:`polygon_from`,
:func:`polygon_setup`, in place :func:`polygon_move`; a line stands for a band,
:func:`band`), how deep a point is inside it (:func:`polygon_depths`,
:func:`polygon_distance`, both at once :func:`support`), its largest inscribed circle
(:func:`inradius`; of a candidate support :func:`capacity`) and the distance to the hull of
some points (:func:`hull_distance`; of the feet on the ground :func:`touching_hull_distance`).
Compiled by :func:`bodymap._jit.kernel` (``BODYMAP_NO_JIT=1``: plain Python).
"""

from __future__ import annotations

import numpy as np

from bodymap._jit import kernel

__all__ = ["band", "capacity", "convex_hull", "hull_distance", "inradius", "polygon_depths",
           "polygon_distance", "polygon_edges", "polygon_from", "polygon_move",
           "polygon_setup", "support", "touching_hull_distance"]

@kernel
def convex_hull(P: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the convex hull of 2-D points P (k, 2), counter-clockwise (Andrew's
    monotone chain, from the lowest point in (x, y) order; ties keep the input order;
    cross products <= tol drop the middle point); one index for coincident points."""
    k = P.shape[0]
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.arange(k)
    for i in range(1, k):  # insertion sort on (x, y): stable, and k is a handful
        j = i
        while j > 0:
            a, b = order[j - 1], order[j]
            if P[a, 0] > P[b, 0] or (P[a, 0] == P[b, 0] and P[a, 1] > P[b, 1]):
                order[j - 1], order[j] = b, a
                j -= 1
            else:
                break
    hull = np.empty(2 * k, dtype=np.int64)
    n = 0
    for p in range(k):  # lower chain
        i = order[p]
        while n >= 2 and _cross(P, hull[n - 2], hull[n - 1], i) <= tol:
            n -= 1
        hull[n] = i
        n += 1
    n_lower = n
    m = 0
    upper = np.empty(k, dtype=np.int64)
    for p in range(k - 1, -1, -1):  # upper chain
        i = order[p]
        while m >= 2 and _cross(P, upper[m - 2], upper[m - 1], i) <= tol:
            m -= 1
        upper[m] = i
        m += 1
    out = np.empty(n_lower - 1 + m - 1, dtype=np.int64)
    out[:n_lower - 1] = hull[:n_lower - 1]
    out[n_lower - 1:] = upper[:m - 1]
    if out.shape[0] == 0:  # one point, or all points coincide
        return order[:1].copy()
    if out.shape[0] == 2:  # coincident points give a two-point "hull" of one point twice
        dx = P[out[0], 0] - P[out[1], 0]
        dy = P[out[0], 1] - P[out[1], 1]
        if np.hypot(dx, dy) <= np.sqrt(tol):
            return out[:1].copy()
    return out


@kernel
def _cross(P: np.ndarray, o: int, a: int, b: int) -> float:
    return ((P[a, 0] - P[o, 0]) * (P[b, 1] - P[o, 1])
            - (P[a, 1] - P[o, 1]) * (P[b, 0] - P[o, 0]))


@kernel
def polygon_edges(V: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> None:
    """Outward unit normals (h, 2) and offsets (h,) of the edges of a counter-clockwise
    polygon V (h, 2), edge i from vertex i to vertex i + 1: ``normals @ p <= offsets``
    inside."""
    h = V.shape[0]
    for i in range(h):
        j = i + 1 if i + 1 < h else 0
        ex, ey = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1]
        L = np.sqrt(ex * ex + ey * ey)
        nx, ny = ey / L, -ex / L
        normals[i, 0], normals[i, 1] = nx, ny
        offsets[i] = nx * V[i, 0] + ny * V[i, 1]


@kernel
def polygon_from(points: np.ndarray, index: np.ndarray, line_width: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The polygon of ``points[index]`` (its vertices, counter-clockwise): ``(vertices,
    normals, offsets, depth buffer)``; two vertices with ``line_width`` > 0 stand for the
    band around them (:func:`band`); fewer than three have no edges (empty normals)."""
    h = index.shape[0]
    V = np.empty((h, 2))
    for i in range(h):
        V[i, 0], V[i, 1] = points[index[i], 0], points[index[i], 1]
    if h == 2 and line_width > 0.0:
        V = band(V, line_width)
        h = 4
    if h < 3:
        return V, np.empty((0, 2)), np.empty(0), np.empty(0)
    normals, offsets = np.empty((h, 2)), np.empty(h)
    polygon_edges(V, normals, offsets)
    return V, normals, offsets, np.empty(h)


@kernel
def band(V: np.ndarray, w: float) -> np.ndarray:
    """The rectangle (4, 2), counter-clockwise, of half-width ``w`` around the segment
    V[0]-V[1] (its ends extended by ``w``) [m]."""
    ax, ay, bx, by = V[0, 0], V[0, 1], V[1, 0], V[1, 1]
    dx, dy = bx - ax, by - ay
    L = np.hypot(dx, dy)
    ux, uy = (dx / L, dy / L) if L > 0.0 else (1.0, 0.0)
    nx, ny = -uy * w, ux * w  # left of a -> b
    ux, uy = ux * w, uy * w
    out = np.empty((4, 2))
    out[0, 0], out[0, 1] = ax - ux - nx, ay - uy - ny
    out[1, 0], out[1, 1] = bx + ux - nx, by + uy - ny
    out[2, 0], out[2, 1] = bx + ux + nx, by + uy + ny
    out[3, 0], out[3, 1] = ax - ux + nx, ay - uy + ny
    return out


@kernel
def polygon_setup(points: np.ndarray, rows: np.ndarray, tol: float, line_width: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The polygon of the points ``points[rows]`` (their first two columns): the hull's
    order (:func:`convex_hull` on the points rounded to 1 nm, as
    :func:`bodymap.balance.geometry.convex_hull`), then :func:`polygon_from`:
    ``(index, vertices, normals, offsets, depth buffer)``."""
    k = rows.shape[0]
    Q = np.empty((k, 2))
    for i in range(k):
        Q[i, 0], Q[i, 1] = points[rows[i], 0], points[rows[i], 1]
    index = convex_hull(np.round(Q, 9), tol)
    V, normals, offsets, depth = polygon_from(Q, index, line_width)
    return index, V, normals, offsets, depth


@kernel
def polygon_move(points: np.ndarray, rows: np.ndarray, index: np.ndarray, line_width: float,
                 V: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> None:
    """:func:`polygon_from` in place, for the points ``points[rows]`` (the first two columns)
    of the same polygon moved: V (h, 2), normals and offsets keep their shapes (set up by
    :func:`polygon_from` on ``points[rows][index]`` with the same ``line_width``)."""
    h = index.shape[0]
    if h == 2 and line_width > 0.0:
        W = np.empty((2, 2))
        for i in range(2):
            W[i, 0], W[i, 1] = points[rows[index[i]], 0], points[rows[index[i]], 1]
        B = band(W, line_width)
        for i in range(4):
            V[i, 0], V[i, 1] = B[i, 0], B[i, 1]
    else:
        for i in range(h):
            V[i, 0], V[i, 1] = points[rows[index[i]], 0], points[rows[index[i]], 1]
    if normals.shape[0]:
        polygon_edges(V, normals, offsets)


@kernel
def polygon_depths(normals: np.ndarray, offsets: np.ndarray, px: float, py: float,
                   out: np.ndarray) -> float:
    """``out = offsets - normals @ (px, py)`` (how far inside each edge's line) and its min."""
    s = np.inf
    for i in range(normals.shape[0]):
        d = offsets[i] - (normals[i, 0] * px + normals[i, 1] * py)
        out[i] = d
        s = min(s, d)
    return s


@kernel
def polygon_distance(V: np.ndarray, normals: np.ndarray, offsets: np.ndarray,
                     px: float, py: float) -> float:
    """Signed distance of (px, py) to the boundary of a polygon of h >= 3 vertices (positive
    inside): the smallest depth inside the edges' lines, or outside minus the distance to
    the nearest edge."""
    h = V.shape[0]
    s = np.inf
    for i in range(h):
        s = min(s, offsets[i] - (normals[i, 0] * px + normals[i, 1] * py))
    if s >= 0.0:
        return s
    best = np.inf
    for i in range(h):
        j = i + 1 if i + 1 < h else 0
        vx, vy = V[i, 0], V[i, 1]
        ex, ey = V[j, 0] - vx, V[j, 1] - vy
        L2 = ex * ex + ey * ey
        t = 0.0
        if L2 != 0.0:
            t = min(1.0, max(0.0, ((px - vx) * ex + (py - vy) * ey) / L2))
        dx, dy = px - vx - t * ex, py - vy - t * ey
        best = min(best, dx * dx + dy * dy)
    return -np.sqrt(best)


@kernel
def support(V: np.ndarray, normals: np.ndarray, offsets: np.ndarray, px: float, py: float,
            depth: np.ndarray) -> tuple[float, float]:
    """Of the CoM (px, py) and a polygon of h >= 3 vertices: how far inside each edge's
    line (``depth`` (h,), written), the least of these, and the signed distance to the
    boundary (the least depth when inside)."""
    dmin = polygon_depths(normals, offsets, px, py, depth)
    if dmin >= 0.0:
        return dmin, dmin
    return dmin, polygon_distance(V, normals, offsets, px, py)


@kernel
def inradius(normals: np.ndarray, offsets: np.ndarray) -> float:
    """Largest margin any point can keep from every edge of a polygon (its Chebyshev
    centre's radius): the optimum touches three edges, and a support polygon has few, so
    every triple is solved (Cramer's rule) and the feasible ones compared; 0 for none."""
    h = normals.shape[0]
    best = 0.0
    for p in range(h):
        for q in range(p + 1, h):
            for r in range(q + 1, h):
                a1, b1, c1 = normals[p, 0], normals[p, 1], offsets[p]
                a2, b2, c2 = normals[q, 0], normals[q, 1], offsets[q]
                a3, b3, c3 = normals[r, 0], normals[r, 1], offsets[r]
                det = a1 * (b2 - b3) - b1 * (a2 - a3) + (a2 * b3 - a3 * b2)
                if abs(det) < 1e-12:
                    continue
                x = (c1 * (b2 - b3) - b1 * (c2 - c3) + (c2 * b3 - c3 * b2)) / det
                y = (a1 * (c2 - c3) - c1 * (a2 - a3) + (a2 * c3 - a3 * c2)) / det
                t = (a1 * (b2 * c3 - b3 * c2) - b1 * (a2 * c3 - a3 * c2)
                     + c1 * (a2 * b3 - a3 * b2)) / det
                if t > best:
                    ok = True
                    for e in range(h):
                        if not normals[e, 0] * x + normals[e, 1] * y + t <= offsets[e] + 1e-12:
                            ok = False
                            break
                    if ok:
                        best = t
    return best


@kernel
def capacity(P: np.ndarray, tol: float, line_width: float, px: float, py: float
             ) -> tuple[float, bool]:
    """Of the support the points P (k, 2) would give: ``(inradius, is a line)``; a line
    (fewer than three hull vertices) with ``line_width`` > 0 stands for its band, whose
    inradius counts only if (px, py) is already in it (0 otherwise)."""
    index = convex_hull(np.round(P, 9), tol)
    line = index.shape[0] < 3
    V, normals, offsets, _ = polygon_from(P, index, line_width)
    if normals.shape[0] == 0:
        return 0.0, line
    if line and line_width > 0.0 and polygon_distance(V, normals, offsets, px, py) < 0.0:
        return 0.0, line
    return inradius(normals, offsets), line


@kernel
def hull_distance(P: np.ndarray, keep: np.ndarray, tol: float, px: float, py: float) -> float:
    """Signed distance of (px, py) to the convex hull of the points ``P[keep]`` (k, 2)
    (positive inside; a point's or a segment's hull has no inside; -inf for no point)."""
    m = 0
    for i in range(keep.shape[0]):
        if keep[i]:
            m += 1
    if m == 0:
        return -np.inf
    Q = np.empty((m, 2))
    r = 0
    for i in range(keep.shape[0]):
        if keep[i]:
            Q[r, 0], Q[r, 1] = P[i, 0], P[i, 1]
            r += 1
    idx = convex_hull(np.round(Q, 9), tol)
    h = idx.shape[0]
    V = np.empty((h, 2))
    for i in range(h):
        V[i, 0], V[i, 1] = Q[idx[i], 0], Q[idx[i], 1]
    if h == 1:
        return -np.hypot(px - V[0, 0], py - V[0, 1])
    if h == 2:
        ex, ey = V[1, 0] - V[0, 0], V[1, 1] - V[0, 1]
        L2 = ex * ex + ey * ey
        t = 0.0
        if L2 != 0.0:
            t = min(1.0, max(0.0, ((px - V[0, 0]) * ex + (py - V[0, 1]) * ey) / L2))
        return -np.hypot(px - (V[0, 0] + t * ex), py - (V[0, 1] + t * ey))
    normals, offsets = np.empty((h, 2)), np.empty(h)
    polygon_edges(V, normals, offsets)
    return polygon_distance(V, normals, offsets, px, py)


@kernel
def touching_hull_distance(touching: np.ndarray, held: np.ndarray, only_held: bool,
                           owner: np.ndarray, pts: np.ndarray, px: float, py: float) -> float:
    """The CoM's signed distance to the hull of the feet on the ground (``touching``, and
    with ``only_held`` also held): :func:`hull_distance` of their contact points
    (``owner``: the foot of each point)."""
    keep = np.empty(owner.shape[0], dtype=np.bool_)
    for r in range(owner.shape[0]):
        f = owner[r]
        keep[r] = touching[f] and (held[f] or not only_held)
    return hull_distance(pts, keep, 1e-9, px, py)
