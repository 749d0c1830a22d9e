"""Compiled inner loops of a control step (numba; compiled on first use, cached on disk).

A step's arrays are small (tens of entries): on them a numpy call's dispatch costs far
more than its arithmetic, and a step made of many such calls spends most of its time on
dispatch. Each kernel here does what several numpy calls did, in one call (measurements:
``tools/bench_control_step.py``, docs/benchmarks.md). They are plain loops over float64
arrays, with numpy's NaN semantics where a bound is clipped (a NaN stays a NaN, so a broken
state still reaches the solver's checks).

Compiled by :func:`bodymap._jit.kernel` (``BODYMAP_NO_JIT=1``: plain Python). The support
geometry's kernels live beside it (:mod:`bodymap.balance._geometry_kernels`), the feet's in
:mod:`bodymap.balance._feet_kernels`.
"""

from __future__ import annotations

import numpy as np

from bodymap._jit import kernel

__all__ = ["advance", "answer_check", "gather", "gather_difference", "ground_rows",
           "joint_box", "limit_excess", "matvec", "polygon_rows", "set_configuration",
           "stance_rows"]


@kernel
def _violation(lo: float, v: float, hi: float) -> float:
    """How far v is outside [lo, hi], ``max(lo - v, v - hi)`` (NaN if either is NaN)."""
    w = lo - v
    e = v - hi
    return e if e > w or e != e else w


@kernel
def _worst(a: float, b: float) -> float:
    """The running maximum of a and b; a NaN stays (in either place)."""
    return b if b > a or b != b else a


@kernel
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


@kernel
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


@kernel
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


@kernel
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


# ---------------------------------------------------------------------------- cost terms
@kernel
def gather_difference(a: np.ndarray, b: np.ndarray, index: np.ndarray, scale: float,
                      out: np.ndarray) -> None:
    """``out[i] = (a[k] - b[k]) * scale`` for ``k = index[i]`` (a cost term's target: the
    scaled error of some DOFs)."""
    for i in range(index.shape[0]):
        k = index[i]
        out[i] = (a[k] - b[k]) * scale


@kernel
def gather(a: np.ndarray, index: np.ndarray, out: np.ndarray) -> None:
    """``out[i] = a[index[i]]``."""
    for i in range(index.shape[0]):
        out[i] = a[index[i]]


@kernel
def matvec(A: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out = A @ x`` (A (n, k)), each entry summed in order over ``k`` (the L2 cost
    terms' stacked linear term)."""
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        out[i] = s


# ---------------------------------------------------------------------------- held feet
@kernel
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


@kernel
def limit_excess(lower: np.ndarray, upper: np.ndarray, q: np.ndarray) -> float:
    """``max(lower - q, q - upper)`` over the joints (NaN if any is NaN)."""
    e = -np.inf
    for i in range(q.shape[0]):
        e = _worst(e, _violation(lower[i], q[i], upper[i]))
    return e


@kernel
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


@kernel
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
