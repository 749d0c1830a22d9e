"""Compiled kernels of the feet (:mod:`bodymap.balance`): how high each foot is, where a
subgoal would put it, and how far the held feet drifted from where they are held.

Each kernel is one step: the feet's lift above their ground (:func:`foot_lift`), their
heights of a predicted pose (:func:`foot_heights`, the pose written by
:func:`set_clipped`), how far a leg is from its target (:func:`largest_gap`), and the held
feet's drift (:func:`point_drift`) with its correction projected onto what their rows can do
(:func:`drift_projection`; both for point feet :func:`point_foot_targets`). Compiled by
:func:`bodymap._jit.kernel` (``BODYMAP_NO_JIT=1``: plain Python).
"""

from __future__ import annotations

import numpy as np

from bodymap._jit import NO_JIT, kernel

__all__ = ["drift_projection", "foot_heights", "foot_lift", "largest_gap", "point_drift",
           "point_foot_targets", "set_clipped"]

@kernel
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


@kernel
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


@kernel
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


@kernel
def largest_gap(a: np.ndarray, b: np.ndarray, idx: np.ndarray) -> float:
    """``max |a[k] - b[k]|`` over the indices ``idx`` (NaN if any is NaN; -inf for none)."""
    worst = -np.inf
    for i in range(idx.shape[0]):
        d = abs(a[idx[i]] - b[idx[i]])
        if d > worst or d != d:  # a NaN stays
            worst = d
    return worst


@kernel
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


if NO_JIT:  # plain Python: the BLAS and LAPACK calls numba makes, for the same bits
    from scipy.linalg import blas as _blas
    from scipy.linalg import lapack as _lapack

    def _gram(A: np.ndarray) -> np.ndarray:
        """``A A^T`` (k, k) of A (k, n), as numba's ``A @ A.T`` computes it."""
        return _blas.dgemm(1.0, A.T, A.T, trans_a=True)

    def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``M^-1 b`` (LU with partial pivoting), as numba's ``np.linalg.solve``."""
        return _lapack.dgesv(M, b)[2]
else:
    @kernel
    def _gram(A: np.ndarray) -> np.ndarray:
        """``A A^T`` (k, k) of A (k, n)."""
        return A @ A.T

    @kernel
    def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``M^-1 b`` (LU with partial pivoting)."""
        return np.linalg.solve(M, b)


@kernel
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
    M = _gram(Js)
    for i in range(k):
        M[i, i] += damping
    y = _solve(M, b)
    a = 0
    for p in range(feet.shape[0]):
        for r in range(rows[p]):
            out[feet[p], r] = b[a + r] - damping * y[a + r]  # (J J^T) y = b - damping y
        a += rows[p]


@kernel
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
