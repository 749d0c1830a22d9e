"""OSQP, kept alive across steps (sparse CSC with the problem's fixed pattern)."""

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
    SOLVED_INACCURATE,
    TIME_LIMIT,
    UNBOUNDED,
    QPSolver,
    _import,
    _Raw,
)
from bodymap.errors import ConfigError

__all__ = ["OSQPSolver"]

_OSQP_DEFAULTS: dict[str, Any] = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "polishing": True,
    "warm_starting": True,
    "verbose": False,
}
_OSQP_EXTRA_KEYS = {"polish", "warm_start", "solver_type", "cg_preconditioner", "rho"}


class _Discard:
    """A write-only text stream that drops everything."""

    def write(self, text: str) -> int:
        return len(text)

    def flush(self) -> None:
        pass


class _QuietStdout:
    """Drop what a call writes to ``sys.stdout``.

    OSQP 1.1's Python extension prints "Polishing not needed - no active set detected at
    optimal point" (through ``PySys_WriteStdout``, i.e. to ``sys.stdout``) on every
    polished solve without an active row, whatever ``verbose`` says; in a control loop
    that floods the output. ``sys.stdout`` is swapped for the duration of the call only
    (a fraction of a microsecond); other threads printing in that window lose their text.
    """

    _discard = _Discard()

    def call(self, fn: Any) -> Any:
        import sys

        saved = sys.stdout
        sys.stdout = self._discard  # type: ignore[assignment]
        try:
            return fn()
        finally:
            sys.stdout = saved


def _osqp_status(value: int) -> str:
    return {
        1: SOLVED,
        2: SOLVED_INACCURATE,
        3: INFEASIBLE,
        4: INFEASIBLE,
        5: UNBOUNDED,
        6: UNBOUNDED,
        7: MAX_ITER,
        8: TIME_LIMIT,
    }.get(int(value), FAILED)


class OSQPSolver(QPSolver):
    """OSQP kept alive across steps: ``setup`` once per layout, then ``update`` + warm start.

    Only what changed is sent: ``q, l, u`` every step, ``Px`` / ``Ax`` only when the matrix
    values differ from the previous step (a matrix update costs a refactorisation).

    Settings: OSQP settings; defaults ``eps_abs = eps_rel = 1e-6``, ``polishing = True``,
    ``warm_starting = True``; and ``quiet`` (default True): silence the message OSQP 1.1
    prints on polished solves without active rows (see :class:`_QuietStdout`).
    """

    name = "osqp"

    def __init__(self, **kwargs: Any) -> None:
        quiet = bool(kwargs.pop("quiet", True))
        super().__init__(**kwargs)
        osqp = _import("osqp", "osqp")
        probe = osqp.OSQP()
        valid = {k for k in dir(probe.ext.OSQPSettings) if not k.startswith("_")}
        valid |= _OSQP_EXTRA_KEYS
        unknown = set(self.settings) - valid
        if unknown:
            raise ConfigError(f"unknown OSQP settings {sorted(unknown)}; valid: {sorted(valid)}")
        self._osqp_mod = osqp
        self.options = {**_OSQP_DEFAULTS, **self.settings}
        polish = self.options.get("polishing", self.options.get("polish", False))
        self._quiet = _QuietStdout() if quiet and polish else None
        self.reset()

    def reset(self) -> None:
        self._solver: Any = None
        self._key: int | None = None

    def _after_failure(self) -> None:
        if self._solver is not None:  # diverged iterates would slow the next warm start
            try:
                self._solver.warm_start(x=np.zeros(self._N), y=np.zeros(self._M))
            except Exception:  # noqa: BLE001
                self.reset()

    def _setup(self, problem: QPProblem) -> None:
        S = problem.sparse_structure()
        P = S.P_csc.copy()
        P.data[:] = problem.P.ravel()[S.P_take]
        A = S.A_csc.copy()
        A.data[S.A_pos] = problem.A.ravel()[S.A_take]
        solver = self._osqp_mod.OSQP()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            solver.setup(P, problem.q, A, problem.lo, problem.hi, **self.options)
        self._solver, self._key, self._S = solver, problem.key, S
        self._Px = P.data.copy()
        self._Ax = A.data.copy()
        self._versions = (problem.P_version, problem.A_version)
        self._N, self._M = problem.n_var, problem.n_var + problem.m

    def _solve(self, problem: QPProblem) -> _Raw:
        if self._solver is None or self._key != problem.key:
            self._setup(problem)
        else:
            S = self._S
            kw: dict[str, Any] = {"q": problem.q, "l": problem.lo, "u": problem.hi}
            if problem.P_version != self._versions[0]:
                kw["Px"] = np.take(problem.P.ravel(), S.P_take, out=self._Px)
            if problem.A_version != self._versions[1]:
                self._Ax[S.A_pos] = problem.A.ravel()[S.A_take]
                kw["Ax"] = self._Ax
            self._versions = (problem.P_version, problem.A_version)
            self._solver.update(**kw)
        if self._quiet is not None:
            res = self._quiet.call(lambda: self._solver.solve(raise_error=False))
        else:
            res = self._solver.solve(raise_error=False)
        info = res.info
        y = None if res.y is None else np.array(res.y, dtype=float)
        return _Raw(
            _osqp_status(info.status_val),
            z=None if res.x is None else np.array(res.x, dtype=float),
            y=y,
            iterations=int(info.iter),
            message=f"osqp: {info.status} (polish {info.status_polish})",
        )

