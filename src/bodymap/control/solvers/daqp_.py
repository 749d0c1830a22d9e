"""daqp's dual active-set solver, called through its own Python API (``daqp.Model``).

Two solvers share the set-up (:func:`daqp_model`, :func:`daqp_senses`):

* :class:`DAQPSolver`, a :class:`~bodymap.control.solvers.QPSolver` of the generic layer
  (one model, the full KKT check of every answer);
* :class:`DAQPLayoutSolver`, the QP controller's fast path (solver ``"daqp"``): one warm
  model per fixed problem, a cold retry, only the linear term, the bounds and the rows
  refreshed, and a primal check of the answer in one compiled pass; its answers are
  :class:`~bodymap.control.solvers.base.LayoutSolution` records.
"""

from __future__ import annotations

import math
import time
import weakref
from typing import Any

import numpy as np

from bodymap.control.qp import QPProblem
from bodymap.control.solvers.base import (
    FAILED,
    INFEASIBLE,
    MAX_ITER,
    REJECTED,
    SOLVED,
    SOLVED_INACCURATE,
    UNBOUNDED,
    LayoutSolution,
    QPSolver,
    _import,
    _Raw,
)
from bodymap.errors import ConfigError

__all__ = [
    "DAQPLayoutSolver",
    "DAQPSolver",
    "LayoutSolution",
    "daqp_model",
    "daqp_senses",
]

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


def _import_daqp(settings: dict[str, Any]) -> Any:
    """The daqp module, once the settings' keys are checked against its own."""
    daqp = _import("daqp", "daqp")
    valid = set(daqp.Model().settings)
    unknown = set(settings) - valid
    if unknown:
        raise ConfigError(f"unknown daqp settings {sorted(unknown)}; valid: {sorted(valid)}")
    return daqp


class DAQPSolver(QPSolver):
    """daqp's dual active-set solver through ``daqp.Model``, kept across steps.

    Set-up once per problem layout; then only the changed arrays are passed to
    ``Model.update`` and the previous active set warm-starts the solve.

    Settings: any key of ``daqp.Model().settings`` (``primal_tol``, ``iter_limit``, ...).
    """

    name = "daqp"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._daqp = _import_daqp(self.settings)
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
# the fast path: one warm model per fixed problem, primal check only
# ----------------------------------------------------------------------------------------

CHECKS = ("primal", "none")


class _Warm:
    """One problem's daqp model and whether its next solve starts cold."""

    __slots__ = ("P_version", "cold", "model", "sense")

    def __init__(self) -> None:
        self.model: Any = None  # daqp.Model, set up on first use (None after a failure)
        self.sense: np.ndarray | None = None  # its constraint senses at set-up
        self.cold = False  # the next solve starts from an empty working set
        self.P_version = -1  # the problem's Hessian version the model holds


class DAQPLayoutSolver:
    """daqp on fixed problem layouts, kept warm: the controller's fast path.

    One ``daqp.Model`` per :class:`~bodymap.control.qp.QPProblem` (kept as long as the
    problem lives), set up on the problem's first solve. The caller writes the problem's
    arrays in place (``q``, the bounds ``lo, hi`` and, when ``m > 0``, the rows ``A``; the
    Hessian ``P`` is constant) and marks it updated; each solve hands those to
    ``Model.update`` and solves from the previous active set. A solve that fails warm is
    retried from a fresh set-up (a warm active set can mislead daqp on nearly singular
    rows; the cold answer is the reference). After a failure, or an answer the check
    downgrades, the next solve sets up afresh.

    The answer is checked for primal feasibility only (``check="primal"``): a violation of
    a bound or row above ``check_tol * scale`` makes it ``"solved_inaccurate"``, above
    ``reject_tol * scale`` ``"rejected"`` (the zero step). ``scale`` is the magnitude of
    the answers, given by :meth:`start_run`.

    Args:
        settings: daqp settings (any key of ``daqp.Model().settings``), checked here.
        check: ``"primal"`` or ``"none"``.
        check_tol: relative violation above which an answer is ``"solved_inaccurate"``.
        reject_tol: relative violation above which it is rejected.

    Raises:
        ConfigError: an unknown setting or check, or tolerances out of order.
        SolverError: daqp is not installed.
    """

    name = "daqp"
    refills = True  # the caller writes the problem's arrays in place (Layout.refill)

    def __init__(self, settings: dict[str, Any] | None = None, *, check: str = "primal",
                 check_tol: float = 1e-6, reject_tol: float = 1e-3) -> None:
        if check not in CHECKS:
            raise ConfigError(f"check={check!r}; expected one of {CHECKS}")
        for label, v in (("check_tol", check_tol), ("reject_tol", reject_tol)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{label} must be finite and > 0, got {v!r}")
        if reject_tol < check_tol:
            raise ConfigError(f"reject_tol ({reject_tol}) must be >= check_tol ({check_tol})")
        self.settings = dict(settings or {})
        self._daqp = _import_daqp(self.settings)
        from bodymap.control import _kernels  # compiled on first use; not for the generic layer

        self._answer_check = _kernels.answer_check
        self.check = check
        self.check_tol = float(check_tol)
        self.reject_tol = float(reject_tol)
        self._primal = check == "primal"
        self.scale = 1.0
        self._warm: weakref.WeakKeyDictionary[QPProblem, _Warm] = weakref.WeakKeyDictionary()
        self._last: QPProblem | None = None  # the problem of the last solve, and its state
        self._last_state = _Warm()

    def start_run(self, scale: float = 1.0) -> None:
        """A run starts: every problem's next solve starts from an empty working set (a run
        must not depend on the one before; the set-ups are kept, the first update hands
        daqp the starting constraint senses, which clears its working set).

        Args:
            scale: magnitude of the run's answers, ``1 +`` the largest step [units of x];
                the check's tolerances are relative to it.
        """
        if not (math.isfinite(scale) and scale > 0):
            raise ConfigError(f"scale must be finite and > 0, got {scale!r}")
        self.scale = float(scale)
        for st in self._warm.values():
            st.cold = True

    def reset(self) -> None:
        """Forget every model (the next solves set up afresh)."""
        self._warm = weakref.WeakKeyDictionary()
        self._last, self._last_state = None, _Warm()

    def _state(self, problem: QPProblem) -> _Warm:
        st = self._warm.get(problem)
        if st is None:
            st = self._warm[problem] = _Warm()
        self._last, self._last_state = problem, st
        return st

    def _setup(self, st: _Warm, problem: QPProblem) -> bool:
        model, flag = daqp_model(self._daqp, problem, self.settings)
        st.P_version = problem.P_version
        st.model = model if flag >= 0 else None
        st.cold = False
        if st.sense is None:
            st.sense = daqp_senses(problem)
        return flag >= 0

    def solve(self, problem: QPProblem) -> LayoutSolution:
        """Solve the problem as its arrays hold it now (never raises for a numerical reason)."""
        p = problem
        result = LayoutSolution
        st = self._last_state if p is self._last else self._state(p)
        t0 = time.perf_counter()
        warm = st.model is not None
        if not warm:
            if not self._setup(st, p):
                return result(np.zeros(p.n), FAILED, math.nan, 0, time.perf_counter() - t0)
        elif st.P_version != p.P_version:  # a varying cost term moved the Hessian
            st.P_version = p.P_version
            sense = st.sense if st.cold else None
            st.cold = False
            if p.m:
                st.model.update(H=p.P, f=p.q, A=p.A, bupper=p.hi, blower=p.lo, sense=sense)
            else:
                st.model.update(H=p.P, f=p.q, bupper=p.hi, blower=p.lo, sense=sense)
        elif st.cold:  # the first solve of a run: from an empty working set
            st.cold = False
            if p.m:
                st.model.update(f=p.q, A=p.A, bupper=p.hi, blower=p.lo, sense=st.sense)
            else:
                st.model.update(f=p.q, bupper=p.hi, blower=p.lo, sense=st.sense)
        elif p.m:
            st.model.update(f=p.q, A=p.A, bupper=p.hi, blower=p.lo)
        else:
            st.model.update(f=p.q, bupper=p.hi, blower=p.lo)
        z, _, exitflag, info = st.model.solve()
        status = _DAQP_STATUS.get(int(exitflag), FAILED)
        if status != SOLVED and warm and self._setup(st, p):
            # a warm active set can mislead daqp on nearly singular rows (straight legs);
            # the same problem from a cold start is the reference answer
            z, _, exitflag, info = st.model.solve()
            status = _DAQP_STATUS.get(int(exitflag), FAILED)
        solve_time = time.perf_counter() - t0
        if status != SOLVED:
            st.model = None  # a failed solve's active set is no warm start
            return result(np.zeros(p.n), status, math.nan, 0, solve_time)
        z = np.asarray(z)
        n = p.n
        # the answer's largest violation; active: bounds and rows in the optimal working set
        # (the slacks' own bounds left out)
        viol, active, slack = self._answer_check(p.A, z, p.lo, p.hi, info["lam"], n)
        if self._primal:
            scale = self.scale  # steps are at most a few caps large
            if not viol <= self.check_tol * scale:  # nan fails too
                st.model = None
                if not viol <= self.reject_tol * scale:
                    return result(np.zeros(p.n), REJECTED, math.nan, 0, solve_time)
                status = SOLVED_INACCURATE
        return result(z[:n], status, slack, active, solve_time, int(info["iterations"]), z)
