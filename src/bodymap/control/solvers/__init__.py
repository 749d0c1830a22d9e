"""QP solvers behind one interface, selectable by name.

=========================  ==================================================================
name                       what it does
=========================  ==================================================================
``"daqp"``                 daqp's own Python API, one ``daqp.Model`` kept across steps (its
                           active set warm-starts the next solve); dense. (``"daqp-kkt"``:
                           the same, the name the QP controller gives it.)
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

The QP controller solves its fixed layouts through :func:`make_layout_solver`: ``"daqp"`` is
the fast path (:class:`DAQPLayoutSolver`: one warm model per layout, a primal check of the
answer), every other name a solver of this layer wrapped in :class:`KKTLayoutSolver` (the
problem's own update, the KKT check); both return a :class:`LayoutSolution`. daqp is the
default because it is the fastest on these problems and exact, while OSQP, first order,
ends "solved_inaccurate" on the Talos balance problem and quadprog stops short of the
optimum on the nearly dependent stance rows of straight legs (``tools/bench_control_step.py``,
docs/benchmarks.md).
"""

from __future__ import annotations

from typing import Any

from bodymap.control.solvers.base import (
    FAILED,
    INFEASIBLE,
    MAX_ITER,
    REJECTED,
    SOLVED,
    SOLVED_INACCURATE,
    TIME_LIMIT,
    UNBOUNDED,
    KKTLayoutSolver,
    LayoutSolution,
    QPSolution,
    QPSolver,
    _importable,
    _Raw,
    available_solvers,
)
from bodymap.control.solvers.daqp_ import (
    DAQPLayoutSolver,
    DAQPSolver,
    daqp_model,
    daqp_senses,
)
from bodymap.control.solvers.osqp_ import OSQPSolver, _QuietStdout
from bodymap.control.solvers.qpsolvers_ import QpsolversSolver
from bodymap.errors import SolverError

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
    "DAQPLayoutSolver",
    "DAQPSolver",
    "KKTLayoutSolver",
    "LayoutSolution",
    "OSQPSolver",
    "QPSolution",
    "QPSolver",
    "QpsolversSolver",
    "available_solvers",
    "daqp_model",
    "daqp_senses",
    "make_layout_solver",
    "make_solver",
]

DEFAULT_SOLVER = "daqp"  # fastest and most robust here (tools/bench_qp_solvers.py)

# re-exported for the tests and tools that reach behind the interface
_PRIVATE = (_QuietStdout, _Raw)


def make_solver(name: str = DEFAULT_SOLVER, **settings: Any) -> QPSolver:
    """A solver by name: ``"daqp"`` (or ``"daqp-kkt"``), ``"osqp"`` or
    ``"qpsolvers:<backend>"``.

    Args:
        name: solver name (see :func:`available_solvers`).
        **settings: ``check_tol``, ``reject_tol``, ``active_tol`` and backend settings.

    Raises:
        SolverError: the name is unknown or its package is not installed; the message lists
            the available names.
    """
    if name in ("daqp", "daqp-kkt") and _importable("daqp"):
        return DAQPSolver(**settings)
    if name == "osqp" and _importable("osqp"):
        return OSQPSolver(**settings)
    if name.startswith("qpsolvers:") and _importable("qpsolvers"):
        return QpsolversSolver(name.split(":", 1)[1], **settings)
    raise SolverError(
        f"unknown or not installed QP solver {name!r}; available solvers: "
        + ", ".join(available_solvers())
    )


def make_layout_solver(name: str = DEFAULT_SOLVER, settings: dict[str, Any] | None = None,
                       check: str = "primal") -> DAQPLayoutSolver | KKTLayoutSolver:
    """The solver of the QP controller's layouts by name: ``"daqp"`` the fast path
    (:class:`DAQPLayoutSolver`, answers checked as ``check`` says), any other name of
    :func:`make_solver` through the generic layer (:class:`KKTLayoutSolver`).

    Raises:
        SolverError: the name is unknown or its package is not installed.
        ConfigError: an unknown setting or check.
    """
    if name == "daqp":
        return DAQPLayoutSolver(settings, check=check)
    return KKTLayoutSolver(make_solver(name, **(settings or {})))
