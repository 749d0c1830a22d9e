"""QP solvers behind one interface, selectable by name.

=========================  ==================================================================
name                       what it does
=========================  ==================================================================
``"daqp"``                 daqp's own Python API, one ``daqp.Model`` kept across steps (its
                           active set warm-starts the next solve); dense.
``"osqp"``                 one OSQP instance kept alive: ``setup`` once, then ``update`` of
                           the changed vectors/matrix values and a warm start; sparse CSC
                           with the problem's fixed pattern.
``"qpsolvers:<backend>"``  any backend of :func:`qpsolvers.solve_problem` (``proxqp``,
                           ``quadprog``, ``osqp``, ``daqp``, ...); the problem is rebuilt and
                           the backend set up every call (slower; for comparison).
=========================  ==================================================================

Every solver returns a :class:`QPSolution`. A solve never raises for a numerical reason: an
infeasible, failed or wrong answer gets a non-"solved" status and the safe fallback step
``x = 0`` (stay still). Every answer a backend calls solved is checked against the KKT
conditions of the assembled problem (:meth:`QPProblem.kkt_residuals`): within ``check_tol``
it stays ``"solved"``, within ``reject_tol`` it is downgraded to ``"solved_inaccurate"``,
beyond that it is ``"rejected"`` and replaced by the fallback (qpsolvers' proxqp with its
default tolerance 1e-3 returns such answers; see DESIGN §5).
"""

from __future__ import annotations

import math
import time
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.control.qp import KKTResiduals, QPProblem
from bodymap.errors import ConfigError, SolverError

__all__ = [
    "DEFAULT_SOLVER",
    "FAILED",
    "INFEASIBLE",
    "MAX_ITER",
    "REJECTED",
    "SOLVED",
    "SOLVED_INACCURATE",
    "TIME_LIMIT",
    "UNBOUNDED",
    "DAQPSolver",
    "OSQPSolver",
    "QPSolution",
    "QPSolver",
    "QpsolversSolver",
    "available_solvers",
    "make_solver",
]

DEFAULT_SOLVER = "daqp"  # fastest and most robust here (tools/bench_qp_solvers.py)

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


# ----------------------------------------------------------------------------------------
# daqp, called directly
# ----------------------------------------------------------------------------------------

_DAQP_STATUS = {
    1: SOLVED,
    2: SOLVED,  # "soft optimal": only daqp's own soft constraints, which are not used here
    -1: INFEASIBLE,
    -3: UNBOUNDED,
    -4: MAX_ITER,
}


def daqp_model(daqp: Any, problem: QPProblem, settings: dict[str, Any] | None) -> tuple[Any, int]:
    """A daqp ``Model`` set up on ``problem``'s layout (rows flagged equality get sense 5).

    Returns ``(model, exitflag)``; a negative flag means the set-up failed.
    """
    model = daqp.Model()
    if settings:
        s = model.settings
        s.update(settings)
        model.settings = s
    flag, _ = model.setup(problem.P, problem.q, problem.A, problem.hi, problem.lo,
                          daqp_senses(problem))
    return model, int(flag)


def daqp_senses(problem: QPProblem) -> np.ndarray:
    """daqp's constraint senses of a problem before any solve: 5 (equality, always active)
    for rows flagged equality, 0 (inactive inequality) for the bounds and the other rows.
    Handed to ``Model.update`` they also clear the working set of the solves before."""
    N = problem.n_var
    sense = np.zeros(N + problem.m, dtype=np.intc)
    sense[N:][problem.equality] = 5
    return sense


class DAQPSolver(QPSolver):
    """daqp's dual active-set solver through ``daqp.Model``, kept across steps.

    Set-up once per problem layout; then only the changed arrays are passed to
    ``Model.update`` and the previous active set warm-starts the solve.

    Settings: any key of ``daqp.Model().settings`` (``primal_tol``, ``iter_limit``, ...).
    """

    name = "daqp"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        daqp = _import("daqp", "daqp")
        valid = set(daqp.Model().settings)
        unknown = set(self.settings) - valid
        if unknown:
            raise ConfigError(f"unknown daqp settings {sorted(unknown)}; valid: {sorted(valid)}")
        self._daqp = daqp
        self.reset()

    def reset(self) -> None:
        self._model: Any = None
        self._key: int | None = None

    def _after_failure(self) -> None:
        self.reset()  # the warm active set of a failed solve is no good

    def _solve(self, problem: QPProblem) -> _Raw:
        N = problem.n_var
        if self._model is None or self._key != problem.key:
            model, flag = daqp_model(self._daqp, problem, self.settings)
            if flag < 0:
                self.reset()
                return _Raw(FAILED, message=f"daqp setup exitflag {flag}")
            self._model, self._key = model, problem.key
            self._versions = (problem.P_version, problem.A_version)
        else:
            kw: dict[str, Any] = {"f": problem.q, "bupper": problem.hi, "blower": problem.lo}
            if problem.P_version != self._versions[0]:
                kw["H"] = problem.P
            if problem.A_version != self._versions[1]:
                kw["A"] = problem.A
            self._versions = (problem.P_version, problem.A_version)
            flag = self._model.update(**kw)
            if flag is not None and flag < 0:
                self.reset()
                return _Raw(FAILED, message=f"daqp update exitflag {flag}")
        x, _, exitflag, info = self._model.solve()
        status = _DAQP_STATUS.get(int(exitflag), FAILED)
        lam = np.asarray(info.get("lam"), dtype=float)
        return _Raw(
            status,
            z=np.asarray(x, dtype=float),
            y=lam if lam.size == N + problem.m else None,
            iterations=int(info.get("iterations", 0)),
            message=f"daqp exitflag {exitflag}",
        )


# ----------------------------------------------------------------------------------------
# OSQP, kept alive
# ----------------------------------------------------------------------------------------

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


# ----------------------------------------------------------------------------------------
# any qpsolvers backend (rebuilt every call)
# ----------------------------------------------------------------------------------------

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


# ----------------------------------------------------------------------------------------
# registry
# ----------------------------------------------------------------------------------------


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


def make_solver(name: str = DEFAULT_SOLVER, **settings: Any) -> QPSolver:
    """A solver by name: ``"daqp"``, ``"osqp"`` or ``"qpsolvers:<backend>"``.

    Args:
        name: solver name (see :func:`available_solvers`).
        **settings: ``check_tol``, ``reject_tol``, ``active_tol`` and backend settings.

    Raises:
        SolverError: the name is unknown or its package is not installed; the message lists
            the available names.
    """
    if name == "daqp" and _importable("daqp"):
        return DAQPSolver(**settings)
    if name == "osqp" and _importable("osqp"):
        return OSQPSolver(**settings)
    if name.startswith("qpsolvers:") and _importable("qpsolvers"):
        return QpsolversSolver(name.split(":", 1)[1], **settings)
    raise SolverError(
        f"unknown or not installed QP solver {name!r}; available solvers: "
        + ", ".join(available_solvers())
    )
