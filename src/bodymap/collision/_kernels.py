"""Compiled loops of the collision queries (numba, :func:`bodymap._jit.kernel`): the
bounding spheres in the world, the broad phase's lower bounds and each shape's lowest point."""

from __future__ import annotations

import numpy as np

from bodymap._jit import kernel

__all__ = ["ground_candidates", "link_minimum", "lowest_links", "lowest_shapes", "pair_bounds",
           "place_bounds"]


@kernel
def _apply(M: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    for i in range(3):
        out[i] = M[i, 0] * p[0] + M[i, 1] * p[1] + M[i, 2] * p[2] + M[i, 3]


@kernel
def place_bounds(H: np.ndarray, slot: np.ndarray, center: np.ndarray, segment: np.ndarray,
                 C_out: np.ndarray, S_out: np.ndarray) -> None:
    """World bounding volumes: shape g's sphere centre ``center[g]`` and capsule segment
    ``segment[g]`` (2, 3), given in the frame of joint pose ``H[slot[g]]`` (4, 4), into
    ``C_out`` (G, 3) and ``S_out`` (G, 2, 3)."""
    for g in range(center.shape[0]):
        M = H[slot[g]]
        _apply(M, center[g], C_out[g])
        _apply(M, segment[g, 0], S_out[g, 0])
        _apply(M, segment[g, 1], S_out[g, 1])


@kernel
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (min(x, 1.0))


@kernel
def segment_distance(S: np.ndarray, a: int, b: int) -> float:
    """Distance between segments ``S[a]`` and ``S[b]`` ((2, 3) ends each; the closest
    points clamped to both)."""
    d1x, d1y, d1z = S[a, 1, 0] - S[a, 0, 0], S[a, 1, 1] - S[a, 0, 1], S[a, 1, 2] - S[a, 0, 2]
    d2x, d2y, d2z = S[b, 1, 0] - S[b, 0, 0], S[b, 1, 1] - S[b, 0, 1], S[b, 1, 2] - S[b, 0, 2]
    rx, ry, rz = S[a, 0, 0] - S[b, 0, 0], S[a, 0, 1] - S[b, 0, 1], S[a, 0, 2] - S[b, 0, 2]
    aa = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    if aa <= 1e-18 and e <= 1e-18:
        s = t = 0.0
    elif aa <= 1e-18:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= 1e-18:
            t = 0.0
            s = _clamp01(-c / aa)
        else:
            bb = d1x * d2x + d1y * d2y + d1z * d2z
            den = aa * e - bb * bb
            s = _clamp01((bb * f - c * e) / den) if den > 1e-18 else 0.0
            t = (bb * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / aa)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((bb - c) / aa)
    wx = rx + s * d1x - t * d2x
    wy = ry + s * d1y - t * d2y
    wz = rz + s * d1z - t * d2z
    return np.sqrt(wx * wx + wy * wy + wz * wz)


@kernel
def pair_bounds(C: np.ndarray, bound: np.ndarray, S: np.ndarray, capsule: np.ndarray,
                ga: np.ndarray, gb: np.ndarray, out: np.ndarray) -> None:
    """Lower bounds ``out`` (K,) of the distance of shape pairs ``(ga[k], gb[k])``: the
    larger of their bounding spheres' gap (centres ``C`` (G, 3), radii ``bound``) and of
    their bounding capsules' (segments ``S`` (G, 2, 3), radii ``capsule``)."""
    for k in range(ga.shape[0]):
        a, b = ga[k], gb[k]
        dx = C[a, 0] - C[b, 0]
        dy = C[a, 1] - C[b, 1]
        dz = C[a, 2] - C[b, 2]
        ls = np.sqrt(dx * dx + dy * dy + dz * dz) - bound[a] - bound[b]
        lc = segment_distance(S, a, b) - capsule[a] - capsule[b]
        out[k] = max(lc, ls)


@kernel
def lowest_links(shape_link: np.ndarray, joint: np.ndarray, z: np.ndarray, p: np.ndarray,
                 exact: np.ndarray, lz: np.ndarray, lp: np.ndarray, lj: np.ndarray,
                 lex: np.ndarray) -> None:
    """Per link the lowest of its shapes' lowest points (``shape_link`` (G,) each shape's
    link): height ``lz``, point ``lp``, joint ``lj``, exactness ``lex``."""
    lz[:] = np.inf
    for g in range(shape_link.shape[0]):
        k = shape_link[g]
        if z[g] < lz[k]:
            lz[k] = z[g]
            lp[k, 0] = p[g, 0]
            lp[k, 1] = p[g, 1]
            lp[k, 2] = p[g, 2]
            lj[k] = joint[g]
            lex[k] = exact[g]


@kernel
def lowest_shapes(H: np.ndarray, slot: np.ndarray, points: np.ndarray, radius: np.ndarray,
                  start: np.ndarray, C: np.ndarray, bound: np.ndarray, below: float,
                  z_out: np.ndarray, p_out: np.ndarray, exact: np.ndarray) -> None:
    """Each shape's lowest world point: ``z_out`` (G,) its height, ``p_out`` (G, 3) the point
    (``z - radius`` under the lowest of its points). A shape whose bounding sphere (world
    centres ``C``) stays above ``below`` is not looked into: its sphere's bottom is written
    (a lower bound) with ``exact[g] = False``."""
    for g in range(slot.shape[0]):
        zc = C[g, 2] - bound[g]
        if zc > below:
            z_out[g] = zc
            p_out[g, 0] = C[g, 0]
            p_out[g, 1] = C[g, 1]
            p_out[g, 2] = zc
            exact[g] = False
            continue
        M = H[slot[g]]
        best = np.inf
        kb = start[g]
        for k in range(start[g], start[g + 1]):
            z = M[2, 0] * points[k, 0] + M[2, 1] * points[k, 1] + M[2, 2] * points[k, 2] \
                - radius[k]
            if z < best:
                best = z
                kb = k
        for i in range(2):
            p_out[g, i] = (M[i, 0] * points[kb, 0] + M[i, 1] * points[kb, 1]
                           + M[i, 2] * points[kb, 2] + M[i, 3])
        z_out[g] = best + M[2, 3]
        p_out[g, 2] = z_out[g]
        exact[g] = True


@kernel
def _insert(z: float, M: np.ndarray, point: np.ndarray, first: int, n: int, per_shape: int,
            z_out: np.ndarray, p_out: np.ndarray) -> int:
    """Insert a point of height ``z`` (its frame ``M``) into the sorted list
    ``z_out[first:n]`` of at most ``per_shape`` entries; returns the new ``n``."""
    m = n - first
    if m == per_shape and z >= z_out[n - 1]:
        return n
    at = first + (m if m < per_shape else per_shape - 1)
    while at > first and z_out[at - 1] > z:
        if at < first + per_shape:
            z_out[at] = z_out[at - 1]
            p_out[at] = p_out[at - 1]
        at -= 1
    z_out[at] = z
    for a in range(2):
        p_out[at, a] = M[a, 0] * point[0] + M[a, 1] * point[1] + M[a, 2] * point[2] + M[a, 3]
    p_out[at, 2] = z
    return n + 1 if m < per_shape else n


@kernel
def ground_candidates(H: np.ndarray, slot: np.ndarray, joint: np.ndarray,
                      points: np.ndarray, radius: np.ndarray, start: np.ndarray,
                      ground: np.ndarray, gstart: np.ndarray, C: np.ndarray,
                      bound: np.ndarray, below: float, per_shape: int, z_out: np.ndarray,
                      p_out: np.ndarray, j_out: np.ndarray) -> int:
    """The ``per_shape`` lowest of the ground points (``points[ground[...]]``) and the
    lowest point (of all its points) of each shape whose bounding sphere reaches below
    ``below``, pushed down by their radii, in the world: heights ``z_out``, points
    ``p_out``, joints ``j_out``; returns how many were written."""
    n = 0
    for g in range(slot.shape[0]):
        if C[g, 2] - bound[g] > below:
            continue
        M = H[slot[g]]
        first = n
        best = np.inf
        kb = start[g]
        for k in range(start[g], start[g + 1]):
            z = M[2, 0] * points[k, 0] + M[2, 1] * points[k, 1] + M[2, 2] * points[k, 2] \
                - radius[k]
            if z < best:
                best = z
                kb = k
        n = _insert(best + M[2, 3], M, points[kb], first, n, per_shape, z_out, p_out)
        for i in range(gstart[g], gstart[g + 1]):
            k = ground[i]
            if k == kb:
                continue
            z = (M[2, 0] * points[k, 0] + M[2, 1] * points[k, 1] + M[2, 2] * points[k, 2]
                 + M[2, 3] - radius[k])
            n = _insert(z, M, points[k], first, n, per_shape, z_out, p_out)
        for i in range(first, n):
            j_out[i] = joint[g]
    return n


@kernel
def link_minimum(todo: np.ndarray, d: np.ndarray, owner: np.ndarray, dist: np.ndarray,
                 best: np.ndarray) -> None:
    """Per link pair the smallest distance ``dist`` of its evaluated shape pairs (``todo``
    (k,) their indices, ``d`` (k,) their distances, ``owner`` each shape pair's link pair)
    and the position in ``todo`` it comes from (``best``; -1: none evaluated)."""
    dist[:] = np.inf
    best[:] = -1
    for i in range(todo.shape[0]):
        p = owner[todo[i]]
        if d[i] < dist[p]:
            dist[p] = d[i]
            best[p] = i
