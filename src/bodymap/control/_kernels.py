"""Compiled inner loops of a control step (numba; compiled on first use, cached on disk).

A step's arrays are small (tens of entries): a numpy call on them costs ~0.3-1 us of
dispatch for nanoseconds of arithmetic, and a step made of ~100 such calls spends most of
its time on dispatch. Each kernel here does what several numpy calls did, in one call of
~0.3-0.8 us. They are plain loops over float64 arrays, with numpy's NaN semantics where a
bound is clipped (a NaN stays a NaN, so a broken state still reaches the solver's checks).

``BODYMAP_NO_JIT=1`` in the environment runs the same functions as plain Python (slow;
for debugging and for checking the compiled ones against their source).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

if os.environ.get("BODYMAP_NO_JIT"):
    def _jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        return fn
else:
    import numba
    from numba.core import event as _event

    _jit = numba.njit(cache=True, nogil=True)

    class _FirstCompile(_event.Listener):  # type: ignore[misc]
        """Says once, on stderr, that the kernels are being compiled (numba reports no
        compile when it loads them from its cache: the first run after an install only)."""

        said = False

        def on_start(self, ev: Any) -> None:
            fn = getattr(ev.data.get("dispatcher"), "py_func", None)
            if not _FirstCompile.said and getattr(fn, "__module__", None) == __name__:
                _FirstCompile.said = True
                sys.stderr.write("bodymap: compiling the QP step's kernels (once after an "
                                 "install, 10-15 s; cached for later runs)\n")

        def on_end(self, ev: Any) -> None:
            pass

    _event.register("numba:compile", _FirstCompile())

__all__ = ["advance", "answer_check", "band", "capacity", "convex_hull",
           "drift_projection", "feet_support", "foot_heights", "foot_lift", "ground_rows",
           "hull_distance", "inradius", "joint_box", "largest_gap", "limit_excess",
           "point_drift", "point_foot_targets", "polygon_depths", "polygon_distance",
           "polygon_edges", "polygon_from", "polygon_move", "polygon_rows",
           "polygon_setup", "set_clipped", "set_configuration", "stance_rows", "support",
           "task_targets", "touching_hull_distance"]


@_jit
def _violation(lo: float, v: float, hi: float) -> float:
    """How far v is outside [lo, hi], ``max(lo - v, v - hi)`` (NaN if either is NaN)."""
    w = lo - v
    e = v - hi
    return e if e > w or e != e else w


@_jit
def _worst(a: float, b: float) -> float:
    """The running maximum of a and b; a NaN stays (in either place)."""
    return b if b > a or b != b else a


@_jit
def joint_box(lower: np.ndarray, upper: np.ndarray, cap: np.ndarray, q: np.ndarray,
              lo: np.ndarray, hi: np.ndarray) -> None:
    """``lo = clip(lower - q, -cap, cap)``, ``hi = clip(upper - q, -cap, cap)`` (clip in
    the order max then min for ``lo``, min then max for ``hi``: the box is never empty)."""
    for i in range(q.shape[0]):
        c = cap[i]
        a = lower[i] - q[i]
        if a < -c:
            a = -c
        if a > c:
            a = c
        lo[i] = a
        b = upper[i] - q[i]
        if b > c:
            b = c
        if b < -c:
            b = -c
        hi[i] = b


@_jit
def polygon_rows(normals: np.ndarray, com_jacobian: np.ndarray, depth: np.ndarray,
                 margin: float, com_step: float, G: np.ndarray, h: np.ndarray) -> None:
    """The CoM polygon's rows ``G[i] = N_i J_xy``, ``h[i] = max(depth_i - margin,
    -com_step)`` for the polygon's ``len(normals)`` edges (the rows after them untouched)."""
    n = com_jacobian.shape[1]
    for i in range(normals.shape[0]):
        nx, ny = normals[i, 0], normals[i, 1]
        for j in range(n):
            G[i, j] = nx * com_jacobian[0, j] + ny * com_jacobian[1, j]
        d = depth[i] - margin
        if d < -com_step:
            d = -com_step
        h[i] = d


@_jit
def ground_rows(jacobians: np.ndarray, points: np.ndarray, z: np.ndarray, ground: float,
                G: np.ndarray, h: np.ndarray) -> None:
    """Ground clearance rows: ``G[r] = -J_z`` of contact point ``i = points[r]`` (its
    Jacobian ``jacobians[i]``, (6, n)), ``h[r] = z[i] - ground``."""
    n = G.shape[1]
    for r in range(points.shape[0]):
        i = points[r]
        for j in range(n):
            G[r, j] = -jacobians[i, 2, j]
        h[r] = z[i] - ground


@_jit
def answer_check(A: np.ndarray, z: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 lam: np.ndarray, n: int) -> tuple[float, int, float]:
    """Of a solver's answer ``z`` (N,) to ``lo <= [z; A z] <= hi``: the largest violation of
    a bound or row, the number of active bounds and rows (nonzero multipliers ``lam``,
    the slacks' own bounds ``z[n:] >= 0`` left out) and the largest slack ``max z[n:]``
    (0 without slacks)."""
    N = z.shape[0]
    viol = -np.inf
    for i in range(N):
        viol = _worst(viol, _violation(lo[i], z[i], hi[i]))
    for r in range(A.shape[0]):
        s = 0.0
        for j in range(N):
            s += A[r, j] * z[j]
        viol = _worst(viol, _violation(lo[N + r], s, hi[N + r]))
    active = 0
    for i in range(lam.shape[0]):
        if lam[i] != 0.0 and not (n <= i < N):
            active += 1
    slack = 0.0
    if N > n:
        slack = -np.inf
        for i in range(n, N):
            if z[i] > slack:
                slack = z[i]
    return viol, active, slack


#: Task codes of :func:`task_targets` (one row ``(code, start, size)`` per cost term).
RELATIVE, ABSOLUTE, ACTION, LEVEL, POSTURE = 0, 1, 2, 3, 4


@_jit
def task_targets(program: np.ndarray, t: np.ndarray, state: np.ndarray, subgoal: np.ndarray,
                 action: np.ndarray, hold: np.ndarray, mapped: np.ndarray, rest: np.ndarray,
                 gain: float, R: np.ndarray, T: np.ndarray, c: np.ndarray,
                 absolute_target: np.ndarray, to_target: bool, neg_WJT: np.ndarray,
                 n_l2: int, qx: np.ndarray) -> None:
    """This step's targets of a layout's cost terms, and the L2 terms' linear cost.

    ``program`` rows ``(code, start, size)`` write ``t[start:start + size]``:

    * RELATIVE: ``gain (subgoal - state)`` at the mapped DOFs;
    * ABSOLUTE: ``T_k gain (subgoal - state)`` (``T_k`` the mapped rows ``T`` (k, m)), or
      with ``to_target`` ``gain (absolute_target_k - (T_k state + c))`` (``c`` (k,));
    * ACTION: ``action`` at the mapped DOFs;
    * LEVEL: the base's z axis back onto the world's, ``R^T (g R[1, 2], -g R[0, 2], 0)``
      in the base frame (``R`` the base's rotation);
    * POSTURE: ``hold - state`` at the unmapped DOFs ``rest``.

    Then ``qx = neg_WJT @ t[:n_l2]`` (the L2 terms come first in ``t``).
    """
    m = state.shape[0]
    for p in range(program.shape[0]):
        code, a, size = program[p, 0], program[p, 1], program[p, 2]
        if code == RELATIVE:
            for i in range(size):
                k = mapped[i]
                t[a + i] = (subgoal[k] - state[k]) * gain
        elif code == ABSOLUTE and not to_target:
            for i in range(size):
                s = 0.0
                for j in range(m):
                    s += T[i, j] * ((subgoal[j] - state[j]) * gain)
                t[a + i] = s
        elif code == ABSOLUTE:
            for i in range(size):
                s = 0.0
                for j in range(m):
                    s += T[i, j] * state[j]
                t[a + i] = gain * (absolute_target[mapped[i]] - (s + c[i]))
        elif code == ACTION:
            for i in range(size):
                t[a + i] = action[mapped[i]]
        elif code == LEVEL:
            v0 = gain * R[1, 2]
            v1 = -gain * R[0, 2]
            for j in range(3):
                t[a + j] = v0 * R[0, j] + v1 * R[1, j]
        elif code == POSTURE:
            for i in range(size):
                k = rest[i]
                t[a + i] = hold[k] - state[k]
    for i in range(qx.shape[0]):
        s = 0.0
        for j in range(n_l2):
            s += neg_WJT[i, j] * t[j]
        qx[i] = s


# ---------------------------------------------------------------------------- support polygons
# The geometry of bodymap.control.balance.SupportPolygon: a few vertices, built at every
# change of the feet on the ground and measured against every step.

@_jit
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


@_jit
def _cross(P: np.ndarray, o: int, a: int, b: int) -> float:
    return ((P[a, 0] - P[o, 0]) * (P[b, 1] - P[o, 1])
            - (P[a, 1] - P[o, 1]) * (P[b, 0] - P[o, 0]))


@_jit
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


@_jit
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


@_jit
def polygon_depths(normals: np.ndarray, offsets: np.ndarray, px: float, py: float,
                   out: np.ndarray) -> float:
    """``out = offsets - normals @ (px, py)`` (how far inside each edge's line) and its min."""
    s = np.inf
    for i in range(normals.shape[0]):
        d = offsets[i] - (normals[i, 0] * px + normals[i, 1] * py)
        out[i] = d
        s = min(s, d)
    return s


@_jit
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


# ---------------------------------------------------------------------------- feet
@_jit
def stance_rows(J: np.ndarray, feet: np.ndarray, rows: np.ndarray, targets: np.ndarray,
                A: np.ndarray, b: np.ndarray) -> None:
    """The held feet's rows ``J_f x = t_f``: for each held foot ``feet[p]`` its first
    ``rows[p]`` Jacobian rows (J (n_feet, 6, n)) stacked into A, its targets (targets
    (n_feet, 6), or (0, 6) for none) into b."""
    a = 0
    n = A.shape[1]
    for p in range(feet.shape[0]):
        f = feet[p]
        for r in range(rows[p]):
            for j in range(n):
                A[a + r, j] = J[f, r, j]
            b[a + r] = targets[f, r] if targets.shape[0] else 0.0
        a += rows[p]


@_jit
def point_drift(pts: np.ndarray, pt_rows: np.ndarray, anchors: np.ndarray, free_xy: bool,
                E: np.ndarray) -> float:
    """How far the held point feet are from where they are held: ``E[p] = pts[pt_rows[p]]
    - anchors[p]`` (xy zeroed with ``free_xy``: in physics the ground decides where a foot
    stands), and the largest ``|E|``."""
    worst = 0.0
    for p in range(pt_rows.shape[0]):
        for c in range(3):
            e = 0.0 if free_xy and c < 2 else pts[pt_rows[p], c] - anchors[p, c]
            E[p, c] = e
            worst = max(worst, abs(e))
    return worst


@_jit
def drift_projection(J: np.ndarray, feet: np.ndarray, rows: np.ndarray, b: np.ndarray,
                     damping: float, out: np.ndarray) -> None:
    """The held feet's corrections ``b`` (stacked, their rows ``rows[p]`` of foot
    ``feet[p]``) projected onto what their Jacobian rows can do: ``y = Js Js^T (Js Js^T +
    damping I)^-1 b`` (damped least squares; Js the stacked rows of J (n_feet, 6, n)),
    written back per foot into ``out`` (n_feet, 6)."""
    k = b.shape[0]
    n = J.shape[2]
    Js = np.empty((k, n))
    a = 0
    for p in range(feet.shape[0]):
        for r in range(rows[p]):
            Js[a + r] = J[feet[p], r]
        a += rows[p]
    M = Js @ Js.T
    for i in range(k):
        M[i, i] += damping
    y = np.linalg.solve(M, b)
    a = 0
    for p in range(feet.shape[0]):
        for r in range(rows[p]):
            out[feet[p], r] = b[a + r] - damping * y[a + r]  # (J J^T) y = b - damping y
        a += rows[p]


@_jit
def point_foot_targets(pts: np.ndarray, pt_rows: np.ndarray, anchors: np.ndarray,
                       free_xy: bool, gain: float, deadband: float, J: np.ndarray,
                       feet: np.ndarray, rows: np.ndarray, damping: float, E: np.ndarray,
                       b: np.ndarray, out: np.ndarray) -> float:
    """Held point feet: their drift (:func:`point_drift`, its largest entry returned) and,
    past ``deadband``, the corrections ``-gain E`` projected onto what their rows can do
    (:func:`drift_projection`, into ``out``; ``b`` the stacked right-hand side)."""
    worst = point_drift(pts, pt_rows, anchors, free_xy, E)
    if worst > deadband:
        g = -gain
        k = 0
        for p in range(E.shape[0]):
            for c in range(3):
                b[k] = E[p, c] * g
                k += 1
        drift_projection(J, feet, rows, b, damping, out)
    return worst


@_jit
def foot_lift(pts: np.ndarray, starts: np.ndarray, ground: np.ndarray, tol: float,
              lift: np.ndarray, touching: np.ndarray) -> None:
    """Per foot, the height of its lowest contact point above its ground, ``lift`` (n_feet,)
    [m], and ``touching = lift <= tol``; the feet's points are the rows ``starts[i]`` up to
    ``starts[i + 1]`` of pts (k, 3)."""
    n = starts.shape[0]
    k = pts.shape[0]
    for i in range(n):
        end = starts[i + 1] if i + 1 < n else k
        z = pts[starts[i], 2]
        for r in range(starts[i] + 1, end):
            z = min(z, pts[r, 2])
        lift[i] = z - ground[i]
        touching[i] = lift[i] <= tol


@_jit
def support(V: np.ndarray, normals: np.ndarray, offsets: np.ndarray, px: float, py: float,
            depth: np.ndarray) -> tuple[float, float]:
    """Of the CoM (px, py) and a polygon of h >= 3 vertices: how far inside each edge's
    line (``depth`` (h,), written), the least of these, and the signed distance to the
    boundary (the least depth when inside)."""
    dmin = polygon_depths(normals, offsets, px, py, depth)
    if dmin >= 0.0:
        return dmin, dmin
    return dmin, polygon_distance(V, normals, offsets, px, py)


@_jit
def feet_support(pts: np.ndarray, starts: np.ndarray, ground: np.ndarray, tol: float,
                 lift: np.ndarray, touching: np.ndarray, move: bool, rows: np.ndarray,
                 index: np.ndarray, line_width: float, V: np.ndarray, normals: np.ndarray,
                 offsets: np.ndarray, px: float, py: float, depth: np.ndarray
                 ) -> tuple[float, float]:
    """What a balance step reads off the contact points pts (k, 3), in one call: the feet's
    lift and touching (:func:`foot_lift`); with ``move`` the stance polygon moved to its
    points ``pts[rows]`` (:func:`polygon_move`); and for a polygon with edges the CoM's
    depths and distance (:func:`support`; ``(-inf, nan)`` without edges)."""
    foot_lift(pts, starts, ground, tol, lift, touching)
    if move:
        polygon_move(pts, rows, index, line_width, V, normals, offsets)
    if normals.shape[0] == 0:
        return -np.inf, np.nan
    return support(V, normals, offsets, px, py, depth)


@_jit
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


@_jit
def foot_heights(pts: np.ndarray, starts: np.ndarray, moved: np.ndarray, ref: np.ndarray,
                 out: np.ndarray) -> None:
    """Per foot the height of its lowest contact point (the rows ``starts[i]`` up to
    ``starts[i + 1]`` of pts (k, 3)) where ``moved[i]``, else ``ref[i]``."""
    n = starts.shape[0]
    k = pts.shape[0]
    for i in range(n):
        if not moved[i]:
            out[i] = ref[i]
            continue
        end = starts[i + 1] if i + 1 < n else k
        z = pts[starts[i], 2]
        for r in range(starts[i] + 1, end):
            z = min(z, pts[r, 2])
        out[i] = z


@_jit
def limit_excess(lower: np.ndarray, upper: np.ndarray, q: np.ndarray) -> float:
    """``max(lower - q, q - upper)`` over the joints (NaN if any is NaN)."""
    e = -np.inf
    for i in range(q.shape[0]):
        e = _worst(e, _violation(lower[i], q[i], upper[i]))
    return e


@_jit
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


@_jit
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


@_jit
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


@_jit
def polygon_setup(points: np.ndarray, rows: np.ndarray, tol: float, line_width: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The polygon of the points ``points[rows]`` (their first two columns): the hull's
    order (:func:`convex_hull` on the points rounded to 1 nm, as
    :func:`bodymap.control.balance.convex_hull`), then :func:`polygon_from`:
    ``(index, vertices, normals, offsets, depth buffer)``."""
    k = rows.shape[0]
    Q = np.empty((k, 2))
    for i in range(k):
        Q[i, 0], Q[i, 1] = points[rows[i], 0], points[rows[i], 1]
    index = convex_hull(np.round(Q, 9), tol)
    V, normals, offsets, depth = polygon_from(Q, index, line_width)
    return index, V, normals, offsets, depth


@_jit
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


@_jit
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


@_jit
def set_configuration(state: np.ndarray, base: np.ndarray, q_of_dof: np.ndarray,
                      dof_of_vj: np.ndarray, q: np.ndarray, joint_q: np.ndarray) -> None:
    """A free-flyer configuration q: the base pose (7,) first, each DOF ``state[i]`` at
    ``q[q_of_dof[i]]``; and the joint positions in velocity order, ``joint_q[j] =
    state[dof_of_vj[j]]``."""
    for i in range(7):
        q[i] = base[i]
    for i in range(state.shape[0]):
        q[q_of_dof[i]] = state[i]
        joint_q[i] = state[dof_of_vj[i]]


@_jit
def advance(state: np.ndarray, x: np.ndarray, v_of_dof: np.ndarray, dof_of_vj: np.ndarray,
            lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, float]:
    """The next state ``state[i] + x[v_of_dof[i]]`` and how far it leaves the limits
    (``lower``/``upper`` in velocity order; max over the joints, NaN if any is NaN)."""
    m = state.shape[0]
    nxt = np.empty(m)
    for i in range(m):
        nxt[i] = state[i] + x[v_of_dof[i]]
    e = -np.inf
    for j in range(m):
        e = _worst(e, _violation(lower[j], nxt[dof_of_vj[j]], upper[j]))
    return nxt, e


@_jit
def largest_gap(a: np.ndarray, b: np.ndarray, idx: np.ndarray) -> float:
    """``max |a[k] - b[k]|`` over the indices ``idx`` (NaN if any is NaN; -inf for none)."""
    worst = -np.inf
    for i in range(idx.shape[0]):
        worst = _worst(worst, abs(a[idx[i]] - b[idx[i]]))
    return worst


@_jit
def set_clipped(values: np.ndarray, idx: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                q_of_dof: np.ndarray, q: np.ndarray) -> None:
    """``q[q_of_dof[k]] = clip(values[k], lower[i], upper[i])`` for the DOFs ``k = idx[i]``
    (max then min, as numpy's: a NaN stays a NaN)."""
    for i in range(idx.shape[0]):
        k = idx[i]
        v = values[k]
        if v < lower[i]:
            v = lower[i]
        if v > upper[i]:
            v = upper[i]
        q[q_of_dof[k]] = v
