"""Compiled loops of the collision part of a control step (numba,
:func:`bodymap._jit.kernel`): linearised distance and ground rows from Pinocchio's world
joint Jacobians."""

from __future__ import annotations

import numpy as np

from bodymap._jit import kernel

__all__ = ["ground_point_rows", "pair_rows"]


@kernel
def _point_row(J: np.ndarray, S: np.ndarray, j: int, p: np.ndarray, d: np.ndarray,
               sign: float, out: np.ndarray) -> None:
    """``out += sign * d^T J_p``: the rate of a world point ``p`` (3,) moving with joint
    ``j`` along ``d`` (3,), from the WORLD joint Jacobians ``J`` (6, n) (the columns of the
    joints supporting j, ``S[j] != 0``): ``d^T J_lin + (p x d)^T J_ang``."""
    cx = p[1] * d[2] - p[2] * d[1]
    cy = p[2] * d[0] - p[0] * d[2]
    cz = p[0] * d[1] - p[1] * d[0]
    for c in range(J.shape[1]):
        if S[j, c] != 0.0:
            out[c] += sign * (d[0] * J[0, c] + d[1] * J[1, c] + d[2] * J[2, c]
                              + cx * J[3, c] + cy * J[4, c] + cz * J[5, c])


@kernel
def pair_rows(J: np.ndarray, S: np.ndarray, order: np.ndarray, count: int,
              ja: np.ndarray, jb: np.ndarray, pa: np.ndarray, pb: np.ndarray,
              normal: np.ndarray, dist: np.ndarray, margin: float, G: np.ndarray,
              h: np.ndarray) -> None:
    """Self-collision rows ``G x <= h``: row r for pair ``k = order[r]`` (r < count) is
    ``-n^T (J_b(p_b) - J_a(p_a)) x <= d - margin``; the other rows ``0 <= inf``."""
    for r in range(G.shape[0]):
        for c in range(G.shape[1]):
            G[r, c] = 0.0
        if r >= count:
            h[r] = np.inf
            continue
        k = order[r]
        _point_row(J, S, jb[k], pb[k], normal[k], -1.0, G[r])
        _point_row(J, S, ja[k], pa[k], normal[k], 1.0, G[r])
        h[r] = dist[k] - margin


@kernel
def ground_point_rows(J: np.ndarray, S: np.ndarray, order: np.ndarray, count: int,
                      joint: np.ndarray, point: np.ndarray, ground: float, lift: np.ndarray,
                      G: np.ndarray, h: np.ndarray) -> None:
    """Ground rows ``G x <= h``: row r for point ``k = order[r]`` (r < count) is
    ``-J_z(p_k) x <= z_k - ground - lift[joint_k]``; the other rows ``0 <= inf``."""
    up = np.array([0.0, 0.0, 1.0])
    for r in range(G.shape[0]):
        for c in range(G.shape[1]):
            G[r, c] = 0.0
        if r >= count:
            h[r] = np.inf
            continue
        k = order[r]
        _point_row(J, S, joint[k], point[k], up, -1.0, G[r])
        h[r] = point[k, 2] - ground - lift[joint[k]]
