"""Compiled loops of the collision queries (numba, :func:`bodymap._jit.kernel`): the
bounding spheres in the world, the broad phase's lower bounds and each shape's lowest point."""

from __future__ import annotations

import numpy as np

from bodymap._jit import kernel

__all__ = ["lowest_shapes", "pair_bounds", "sphere_centers"]


@kernel
def sphere_centers(H: np.ndarray, slot: np.ndarray, center: np.ndarray,
                   out: np.ndarray) -> None:
    """World centres ``out`` (G, 3) of the bounding spheres: shape g's centre ``center[g]``
    in the frame of joint pose ``H[slot[g]]`` (4, 4)."""
    for g in range(center.shape[0]):
        M = H[slot[g]]
        for i in range(3):
            out[g, i] = (M[i, 0] * center[g, 0] + M[i, 1] * center[g, 1]
                         + M[i, 2] * center[g, 2] + M[i, 3])


@kernel
def pair_bounds(C: np.ndarray, bound: np.ndarray, ga: np.ndarray, gb: np.ndarray,
                out: np.ndarray) -> None:
    """Lower bounds ``out`` (K,) of the distance of shape pairs ``(ga[k], gb[k])``:
    ``|c_a - c_b| - r_a - r_b`` of their bounding spheres (centres ``C`` (G, 3), radii
    ``bound`` (G,))."""
    for k in range(ga.shape[0]):
        a, b = ga[k], gb[k]
        dx = C[a, 0] - C[b, 0]
        dy = C[a, 1] - C[b, 1]
        dz = C[a, 2] - C[b, 2]
        out[k] = np.sqrt(dx * dx + dy * dy + dz * dz) - bound[a] - bound[b]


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
