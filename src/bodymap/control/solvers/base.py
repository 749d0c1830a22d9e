"""The solver interface: :class:`QPSolver` (solve, check the answer, never raise), its
result :class:`QPSolution`, the status names, the lazy import of optional backends, and the
layout solvers' outcome :class:`LayoutSolution` (:class:`KKTLayoutSolver` wraps a generic
solver for the QP controller's layouts)."""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.control.qp import KKTResiduals, QPProblem
from bodymap.errors import ConfigError, SolverError

__all__ = [
    "FAILED",
    "INFEASIBLE",
    "MAX_ITER",
    "REJECTED",
    "SOLVED",
    "SOLVED_INACCURATE",
    "TIME_LIMIT",
    "UNBOUNDED",
    "KKTLayoutSolver",
    "LayoutSolution",
    "QPSolution",
    "QPSolver",
    "available_solvers",
]

SOLVED = "solved"
SOLVED_INACCURATE = "solved_inaccurate"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
MAX_ITER = "max_iter"
TIME_LIMIT = "time_limit"
REJECTED = "rejected"  # the backend said solved, the KKT check says otherwise
FAILED = "failed"  # anything else, including a backend exception


@dataclass
class QPSolution:
    """The result of one solve.

    Attributes:
        x: (n,) step; the zero step (stay still) when ``fallback`` is true.
        status: ``"solved"``, ``"solved_inaccurate"``, ``"infeasible"``, ``"unbounded"``,
            ``"max_iter"``, ``"time_limit"``, ``"rejected"`` or ``"failed"``.
        objective: cost of the assembled QP at the solver's answer (nan for a fallback).
        iterations: solver iterations, None if the backend does not say.
        solve_time: wall time of the backend call including data transfer and, for
            solvers that are not kept alive, their set-up [s].
        slack: per soft constraint, (k,) violation of its rows at ``x`` (>= 0).
        active: per constraint, the number of rows at (or, soft, beyond) a bound at ``x``.
        n_active: sum of ``active``.
        kkt: residuals of the solver's answer (``primal`` is inf without an answer).
        solver: name of the solver.
        fallback: true when ``x`` is the fallback, not the solver's answer.
        z: (N,) the backend's full primal vector (x and slacks), None if it gave none.
        message: backend status text or exception, for diagnosis.
    """

    x: np.ndarray
    status: str
    objective: float
    iterations: int | None
    solve_time: float
    slack: dict[str, np.ndarray]
    active: dict[str, int]
    n_active: int
    kkt: KKTResiduals
    solver: str
    fallback: bool
    z: np.ndarray | None = None
    message: str = ""

    @property
    def ok(self) -> bool:
        """True when x is the solver's answer ("solved" or "solved_inaccurate")."""
        return not self.fallback

    @property
    def max_slack(self) -> float:
        """Largest slack used by any soft constraint (0 if none)."""
        return max((float(np.max(s)) for s in self.slack.values() if s.size), default=0.0)


@dataclass(slots=True)
class LayoutSolution:
    """The outcome of one solve of a controller's layout (:meth:`LayoutSolver.solve`).

    Attributes:
        x: (n,) the step; zeros when the solve failed or the answer was rejected.
        status: ``"solved"``, ``"solved_inaccurate"``, ``"infeasible"``, ``"unbounded"``,
            ``"max_iter"``, ``"time_limit"``, ``"rejected"`` or ``"failed"`` (the QP
            controller marks a solve of its relaxed layout ``"relaxed"``).
        slack: largest slack used by a soft constraint (polygon [m], feet [m]; 0 without
            slacks; nan after a fast-path failure).
        active: number of active bounds and rows (the slacks' own bounds left out).
        solve_time: wall time of the solver's update(s) and solve(s) [s].
        iterations: solver iterations (None if unknown or after a failure).
        z: (N,) the solver's full primal vector (x and slacks), None after a failure.
    """

    x: np.ndarray
    status: str
    slack: float
    active: int
    solve_time: float
    iterations: int | None = None
    z: np.ndarray | None = None


@dataclass
class _Raw:
    """What a backend returned, before checking."""

    status: str
    z: np.ndarray | None = None
    y: np.ndarray | None = None  # (N + m,) stacked multipliers [bounds; rows], OSQP signs
    iterations: int | None = None
    message: str = ""


class QPSolver(ABC):
    """Base of all solvers: solve a :class:`QPProblem`, check the answer, never raise.

    Args:
        check_tol: relative KKT tolerance for "solved".
        reject_tol: relative KKT tolerance beyond which a "solved" answer is rejected.
        active_tol: absolute tolerance for counting a row as active.
        check_dual: check stationarity and complementarity too, not only feasibility
            (costs ~10 us per solve; a feasible but suboptimal answer passes without it).
        **settings: backend settings (checked in the constructor where the backend allows).
    """

    name: str = ""

    def __init__(
        self,
        *,
        check_tol: float = 1e-5,
        reject_tol: float = 1e-3,
        active_tol: float = 1e-5,
        check_dual: bool = True,
        **settings: Any,
    ) -> None:
        for label, v in (
            ("check_tol", check_tol),
            ("reject_tol", reject_tol),
            ("active_tol", active_tol),
        ):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{label} must be finite and > 0, got {v!r}")
        if reject_tol < check_tol:
            raise ConfigError(f"reject_tol ({reject_tol}) must be >= check_tol ({check_tol})")
        self.check_tol = float(check_tol)
        self.reject_tol = float(reject_tol)
        self.active_tol = float(active_tol)
        self.check_dual = bool(check_dual)
        self.settings = settings

    def solve(self, problem: QPProblem) -> QPSolution:
        """Solve the problem as it was last updated.

        Raises:
            SolverError: only if the problem was never updated (a programming error).
        """
        if not problem.updated:
            raise SolverError("QPProblem.update() must be called before solving")
        t0 = time.perf_counter()
        if (problem.lo > problem.hi).any():
            raw = _Raw(INFEASIBLE, message="a lower bound exceeds its upper bound")
        else:
            try:
                raw = self._solve(problem)
            except Exception as exc:  # noqa: BLE001 - a backend failure must not end a run
                self.reset()
                raw = _Raw(FAILED, message=f"{type(exc).__name__}: {exc}")
        solve_time = time.perf_counter() - t0
        return self._finalize(problem, raw, solve_time)

    def _finalize(self, problem: QPProblem, raw: _Raw, solve_time: float) -> QPSolution:
        status = raw.status
        z = raw.z
        usable = status in (SOLVED, SOLVED_INACCURATE)
        kkt, objective, slack, active = problem.assess(
            z if usable else None, raw.y, self.active_tol, self.check_dual
        )
        if usable and not kkt.ok(self.check_tol):
            if kkt.ok(self.reject_tol):
                status = SOLVED_INACCURATE
            else:
                status = REJECTED
                raw.message += (
                    f" [rejected: primal {kkt.primal_rel:.2e}, dual {kkt.dual_rel:.2e} "
                    f"> {self.reject_tol:.0e}]"
                )
                # report slacks and active rows of the fallback, not of the wrong answer
                _, _, slack, active = problem.assess(None, None, self.active_tol)
        fallback = status not in (SOLVED, SOLVED_INACCURATE)
        if fallback:
            x = np.zeros(problem.n)
            objective = math.nan
            if not usable:  # keep the residuals of what the backend returned, if anything
                kkt = problem.kkt_residuals(z, raw.y) if z is not None else kkt
            self._after_failure()
        else:
            assert z is not None
            x = z[: problem.n].copy()
        return QPSolution(
            x=x,
            status=status,
            objective=objective,
            iterations=raw.iterations,
            solve_time=solve_time,
            slack=slack,
            active=active,
            n_active=sum(active.values()),
            kkt=kkt,
            solver=self.name,
            fallback=fallback,
            z=z,
            message=raw.message.strip(),
        )

    @abstractmethod
    def _solve(self, problem: QPProblem) -> _Raw:
        """Call the backend on the problem's current numbers."""

    def reset(self) -> None:
        """Forget any state kept between solves (the next solve sets up afresh)."""

    def _after_failure(self) -> None:
        """Hook: clear warm-start state after a failed step (default: nothing)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.settings})"


class KKTLayoutSolver:
    """A solver of the generic layer on a controller's layouts: the problem updated through
    :meth:`QPProblem.update`, the answer KKT-checked, the outcome a :class:`LayoutSolution`.

    Args:
        solver: The generic solver (:func:`bodymap.control.solvers.make_solver`).
    """

    refills = False  # the caller updates the problem (QPProblem.update), not in place

    def __init__(self, solver: QPSolver) -> None:
        self.solver = solver
        self.name = solver.name

    def start_run(self, scale: float = 1.0) -> None:
        """A run starts (the KKT check is relative to the problem: nothing to scale)."""

    def solve(self, problem: QPProblem) -> LayoutSolution:
        """Solve the problem as it was last updated (never raises for a numerical reason)."""
        sol = self.solver.solve(problem)
        # slack used: the soft rows' violation at x (the layer computes it)
        return LayoutSolution(sol.x, sol.status, sol.max_slack, sol.n_active, sol.solve_time,
                              sol.iterations, sol.z if sol.ok else None)


def _import(module: str, package: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise SolverError(
            f"solver needs the {package!r} package (pip install {package}); "
            f"available solvers: {', '.join(available_solvers())}"
        ) from exc


def _importable(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def available_solvers() -> list[str]:
    """Names accepted by :func:`make_solver` on this installation."""
    names = [name for name, mod in (("daqp", "daqp"), ("osqp", "osqp")) if _importable(mod)]
    if _importable("qpsolvers"):
        import qpsolvers

        names += [f"qpsolvers:{b}" for b in qpsolvers.available_solvers]
    return names

