"""Any backend of :func:`qpsolvers.solve_problem`, rebuilt every call (for comparison)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from bodymap.control.qp import QPProblem
from bodymap.control.solvers.base import (
    FAILED,
    INFEASIBLE,
    MAX_ITER,
    SOLVED,
    QPSolver,
    _import,
    _Raw,
    available_solvers,
)
from bodymap.control.solvers.osqp_ import _osqp_status, _QuietStdout
from bodymap.errors import SolverError

__all__ = ["QpsolversSolver"]

# Tolerances tighter than some backends' defaults (proxqp's eps_abs is 1e-3; at 1e-8 it
# still stops 2e-5 short of active bounds on small problems, at 1e-9 it does not).
_QPSOLVERS_DEFAULTS: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-6, "eps_rel": 1e-6, "polishing": True},
    "proxqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
}


class QpsolversSolver(QPSolver):
    """One backend of :func:`qpsolvers.solve_problem`, called afresh every step.

    The two-sided rows are split into qpsolvers' ``G z <= h`` (finite upper bounds, and
    negated finite lower bounds) and ``A z = b`` (hard equalities); the variable bounds go
    to ``lb, ub``. Settings are passed to the backend.
    """

    def __init__(self, backend: str, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        qpsolvers = _import("qpsolvers", "qpsolvers")
        if backend not in qpsolvers.available_solvers:
            raise SolverError(
                f"qpsolvers backend {backend!r} is not installed; available solvers: "
                + ", ".join(available_solvers())
            )
        self.backend = backend
        self.name = f"qpsolvers:{backend}"
        self.options = {**_QPSOLVERS_DEFAULTS.get(backend, {}), **self.settings}
        self._qpsolvers = qpsolvers
        polish = self.options.get("polishing", self.options.get("polish", False))
        self._quiet = _QuietStdout() if backend == "osqp" and polish else None

    def _solve(self, problem: QPProblem) -> _Raw:
        qps = self._qpsolvers
        A, l, u, eq = problem.A, problem.l, problem.u, problem.equality
        up = np.flatnonzero(~eq & np.isfinite(u))
        low = np.flatnonzero(~eq & np.isfinite(l))
        G = np.vstack([A[up], -A[low]])
        h = np.concatenate([u[up], -l[low]])
        qp = qps.Problem(
            problem.P,
            problem.q,
            G if h.size else None,
            h if h.size else None,
            A[eq] if eq.any() else None,
            u[eq] if eq.any() else None,
            problem.lb,
            problem.ub,
        )
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if self._quiet is not None:
                sol = self._quiet.call(
                    lambda: qps.solve_problem(qp, solver=self.backend, **self.options)
                )
            else:
                sol = qps.solve_problem(qp, solver=self.backend, **self.options)
        message = "; ".join(str(w.message) for w in caught)
        if not sol.found or sol.x is None:
            return _Raw(_qpsolvers_failure(sol), message=message or "not found")
        N, m = problem.n_var, problem.m
        y = None
        z_lin = _as_vec(sol.z)
        z_box = _as_vec(sol.z_box)
        y_eq = _as_vec(sol.y)
        if (
            z_lin is not None
            and z_lin.size == h.size
            and z_box is not None
            and z_box.size == N
            and (not eq.any() or (y_eq is not None and y_eq.size == int(eq.sum())))
        ):
            y = np.zeros(N + m)
            y[:N] = z_box
            y_rows = y[N:]
            y_rows[up] += z_lin[: up.size]
            y_rows[low] -= z_lin[up.size :]
            if eq.any():
                y_rows[eq] = y_eq
        return _Raw(
            SOLVED,
            z=np.array(sol.x, dtype=float),
            y=y,
            iterations=_qpsolvers_iterations(sol),
            message="",  # conversion notices of a found answer are noise
        )


def _as_vec(v: Any) -> np.ndarray | None:
    if v is None:
        return None
    return np.asarray(v, dtype=float).ravel()


def _qpsolvers_failure(sol: Any) -> str:
    """Best-effort status of a qpsolvers answer that was not found."""
    info = (getattr(sol, "extras", None) or {}).get("info")
    status_val = getattr(info, "status_val", None)  # osqp
    if status_val is not None:
        return _osqp_status(status_val)
    status = str(getattr(info, "status", "")).lower()
    if "infeas" in status:
        return INFEASIBLE
    if "max_iter" in status or "iter" in status:
        return MAX_ITER
    return FAILED


def _qpsolvers_iterations(sol: Any) -> int | None:
    extras = getattr(sol, "extras", None) or {}
    info = extras.get("info")
    for attr in ("iter", "iter_ext", "iterations"):
        v = getattr(info, attr, None)
        if v is not None:
            try:
                return int(v)
            except (TypeError, ValueError):
                pass
    it = extras.get("iterations")  # quadprog: [iterations, inactive-set drops]
    if it is not None:
        try:
            return int(np.ravel(it)[0])
        except (TypeError, ValueError, IndexError):
            return None
    return None
