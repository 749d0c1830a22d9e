r"""Quadratic programs for one control step, assembled once and refilled every step.

The decision vector is ``z = [x, s]``: ``x`` (n,) is the joint displacement of one step
(whatever the caller's variables are; this module knows nothing about robots) and ``s`` are
slack variables added by soft constraints and L1 tasks. The assembled problem is

.. math::

    \min_z \tfrac12 z^T P z + q^T z + \text{const}
    \quad\text{s.t.}\quad lb \le z \le ub, \quad l \le A z \le u

in one fixed layout: the number of variables, the number of rows and the sparsity pattern of
``P`` and ``A`` are decided when :class:`QPProblem` is built; :meth:`QPProblem.update` only
writes numbers into preallocated arrays. Solvers (see :mod:`bodymap.control.solvers`) can
therefore keep their factorisation and warm start between steps.

Pieces (following Pink's ``compute_qp_inequalities`` and mink's NamedTuples):

- a **task** (:class:`QPTask`) is a weighted residual ``r = J x - t`` minimised either in
  squared L2 (``0.5 * sum_j w_j r_j^2``, smooth) or exactly in L1 (``sum_j w_j |r_j|``, with
  one slack ``s_j >= |r_j|`` per row and a linear cost ``w_j s_j``);
- a **constraint** (:class:`InequalityConstraint`, :class:`EqualityConstraint`,
  :class:`BoxConstraint`) returns QP-ready pieces (:class:`Constraint`, :class:`Equality`,
  :class:`Box`) of a fixed size. A constraint may be **soft**: each of its rows gets a slack
  ``s >= 0`` with linear cost ``penalty * s`` (an exact penalty: when the hard version is
  feasible and ``penalty`` exceeds its largest Lagrange multiplier the slack is zero), so an
  infeasible step never crashes and the slack used is reported;
- a damping term ``0.5 * damping * ||x||^2`` (and ``0.5 * slack_damping * ||s||^2``) always
  keeps ``P`` positive definite.

Row layout of ``A`` (``m`` rows), in the order tasks then constraints were given:

==========================  =====================================  ============================
piece                       rows                                   slacks
==========================  =====================================  ============================
L2 task                     none (adds ``J^T W J`` to ``P``)       none
L1 task (k rows)            ``J x - s <= t``, ``J x + s >= t``     k, cost ``w``
hard inequality (k)         ``G x <= h``                           none
soft inequality (k)         ``G x - s <= h``                       k, cost ``penalty``
hard equality (k)           ``A x = b`` (``l = u = b``)            none
soft equality (k)           ``A x - s <= b``, ``A x + s >= b``     k, cost ``penalty``
hard box (n)                none (intersected into ``lb, ub``)     none
soft box (n)                ``x - s <= ub``, ``x + s >= lb``       n, cost ``penalty``
==========================  =====================================  ============================

Large linear costs (soft penalties, L1 weights) make the problem LP-like. Active-set solvers
(daqp, quadprog) do not mind; first-order ones do: OSQP needs ~10x the iterations with a
penalty of 1e3 and often hits its iteration limit on L1 tasks, and proxqp (through
qpsolvers) reports such problems primal infeasible. See ``tools/bench_qp_solvers.py``.
"""

from __future__ import annotations

import itertools
import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from bodymap.errors import ConfigError, ShapeError

__all__ = [
    "Box",
    "BoxConstraint",
    "Constraint",
    "Equality",
    "EqualityConstraint",
    "InequalityConstraint",
    "KKTResiduals",
    "LinearEquality",
    "LinearInequality",
    "LinearTask",
    "Objective",
    "QPConstraint",
    "QPProblem",
    "QPTask",
    "Residual",
    "StandardForm",
    "VariableBounds",
]

NORMS = ("l2", "l1")


# ----------------------------------------------------------------------------------------
# QP-ready pieces
# ----------------------------------------------------------------------------------------


class Objective(NamedTuple):
    """Quadratic cost ``0.5 x^T H x + c^T x + constant``.

    Attributes:
        H: (n, n) symmetric positive semidefinite Hessian.
        c: (n,) linear term.
        constant: scalar added to the cost (reporting only; it does not move the optimum).
    """

    H: np.ndarray
    c: np.ndarray
    constant: float = 0.0


class Residual(NamedTuple):
    """Weighted linear residual ``r = J x - t``.

    Attributes:
        J: (k, n) Jacobian of the residual with respect to the step ``x``.
        t: (k,) target, in the residual's units.
        w: (k,) non-negative weights.
    """

    J: np.ndarray
    t: np.ndarray
    w: np.ndarray


class Constraint(NamedTuple):
    """Linear inequalities ``G x <= h``.

    Attributes:
        G: (k, n) matrix.
        h: (k,) upper bounds; ``+inf`` disables a row.
    """

    G: np.ndarray
    h: np.ndarray


class Equality(NamedTuple):
    """Linear equalities ``A x = b``.

    Attributes:
        A: (k, n) matrix.
        b: (k,) right-hand side.
    """

    A: np.ndarray
    b: np.ndarray


class Box(NamedTuple):
    """Box ``lb <= x <= ub``.

    Attributes:
        lb: (n,) lower bounds; ``-inf`` for none.
        ub: (n,) upper bounds; ``+inf`` for none.
    """

    lb: np.ndarray
    ub: np.ndarray


def _copy_checked(out: np.ndarray, value: Any, what: str) -> None:
    value = np.asarray(value, dtype=float)
    if value.shape != out.shape:
        raise ShapeError(f"{what} has shape {value.shape}, expected {out.shape}")
    out[...] = value


def _check_size(size: Any, what: str) -> int:
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise ConfigError(f"{what} must be a positive integer, got {size!r}")
    return int(size)


def _check_pattern(pattern: Any, shape: tuple[int, int], what: str) -> np.ndarray | None:
    if pattern is None:
        return None
    pattern = np.asarray(pattern, dtype=bool)
    if pattern.shape != shape:
        raise ShapeError(f"{what}: pattern has shape {pattern.shape}, expected {shape}")
    return pattern


# ----------------------------------------------------------------------------------------
# Tasks (objective terms)
# ----------------------------------------------------------------------------------------


class QPTask(ABC):
    """An objective term: a weighted residual ``r = J x - t`` of fixed size.

    Subclasses implement :meth:`compute_residual`. An L2 task may instead override
    :meth:`compute_qp_objective` to return any :class:`Objective` directly.

    Args:
        size: number of residual rows k (fixed for the life of the problem).
        norm: ``"l2"`` for ``0.5 * sum_j w_j r_j^2`` or ``"l1"`` for ``sum_j w_j |r_j|``.
        name: label used in reports; defaults to the class name.
        pattern: optional (k, n) boolean sparsity pattern of ``J`` for L1 tasks (entries
            outside it must stay zero); default dense.
    """

    def __init__(
        self,
        size: int,
        *,
        norm: str = "l2",
        name: str | None = None,
        pattern: np.ndarray | None = None,
    ) -> None:
        self.size = _check_size(size, f"{type(self).__name__} size")
        if norm not in NORMS:
            raise ConfigError(f"norm must be one of {NORMS}, got {norm!r}")
        self.norm = norm
        self.name = name or type(self).__name__
        self.pattern = pattern

    def compute_residual(self, context: Any) -> Residual:
        """Residual of this task for the current step.

        Args:
            context: whatever the caller passed to :meth:`QPProblem.update`.

        Returns:
            ``Residual(J (k, n), t (k,), w (k,))``.
        """
        raise NotImplementedError(f"{type(self).__name__} does not define compute_residual")

    def compute_qp_objective(self, context: Any) -> Objective:
        """Squared-L2 cost of the residual: ``H = J^T W J``, ``c = -J^T W t``.

        Returns:
            ``Objective(H (n, n), c (n,), constant = 0.5 t^T W t)``.
        """
        J, t, w = self.compute_residual(context)
        J = np.asarray(J, dtype=float)
        t = np.asarray(t, dtype=float)
        w = np.asarray(w, dtype=float)
        WJ = w[:, None] * J
        return Objective(J.T @ WJ, -(WJ.T @ t), 0.5 * float(t @ (w * t)))


class LinearTask(QPTask):
    """A task with explicit arrays: minimise the weighted norm of ``J x - t``.

    Args:
        J: (k, n) Jacobian.
        t: (k,) target.
        w: (k,) non-negative weights, or a scalar; default 1.
        norm: ``"l2"`` or ``"l1"``.
        name: label used in reports.

    Change the numbers between steps with :meth:`set`; the shapes are fixed.
    """

    def __init__(
        self,
        J: np.ndarray,
        t: np.ndarray,
        w: np.ndarray | float = 1.0,
        *,
        norm: str = "l2",
        name: str | None = None,
        pattern: np.ndarray | None = None,
    ) -> None:
        J = np.array(J, dtype=float, ndmin=2)
        super().__init__(J.shape[0], norm=norm, name=name, pattern=pattern)
        self.J = J
        self.t = np.zeros(self.size)
        self.w = np.ones(self.size)
        self._WJ: np.ndarray | None = None  # cache of (W J, J^T W J) while J and w hold
        self._H: np.ndarray | None = None
        self.set(t=t, w=w)

    def set(
        self,
        *,
        J: np.ndarray | None = None,
        t: np.ndarray | None = None,
        w: np.ndarray | float | None = None,
    ) -> None:
        """Replace the Jacobian (k, n), target (k,) or weights (k,) in place.

        Write the arrays through this method (not ``task.J[...] = ...``): it also drops the
        cached Hessian.
        """
        if J is not None or w is not None:
            self._WJ = self._H = None
        if J is not None:
            _copy_checked(self.J, J, f"{self.name}: J")
        if t is not None:
            _copy_checked(self.t, t, f"{self.name}: t")
        if w is not None:
            w = np.broadcast_to(np.asarray(w, dtype=float), (self.size,))
            if np.any(w < 0) or not np.all(np.isfinite(w)):
                raise ConfigError(f"{self.name}: weights must be finite and >= 0, got {w}")
            self.w[:] = w

    def compute_residual(self, context: Any) -> Residual:
        return Residual(self.J, self.t, self.w)

    def compute_qp_objective(self, context: Any) -> Objective:
        if self._H is None:  # J and w rarely change; the target changes every step
            self._WJ = self.w[:, None] * self.J
            self._H = self.J.T @ self._WJ
        assert self._WJ is not None
        return Objective(self._H, -(self.t @ self._WJ), 0.5 * float(self.t @ (self.w * self.t)))


# ----------------------------------------------------------------------------------------
# Constraints
# ----------------------------------------------------------------------------------------


class QPConstraint(ABC):
    """A constraint of fixed size that writes QP-ready pieces every step.

    Subclass one of :class:`InequalityConstraint`, :class:`EqualityConstraint` or
    :class:`BoxConstraint` and implement its ``compute_qp_*`` method. For a hot path,
    override :meth:`fill` to write into the preallocated views without allocating.

    Args:
        size: number of rows k (for a box: the number of variables n).
        soft: if true, each row gets a slack with linear cost ``penalty`` instead of
            being enforced exactly.
        penalty: cost per unit of violation (per row) for a soft constraint; default: the
            problem's ``default_penalty``. Must exceed the Lagrange multiplier the hard
            constraint would have, or the slack is used although the row could hold.
        name: label used in reports; defaults to the class name.
        pattern: optional (k, n) boolean sparsity pattern of the matrix (inequality and
            equality only); entries outside it must stay zero. Default dense.
    """

    kind: ClassVar[str] = ""

    def __init__(
        self,
        size: int,
        *,
        soft: bool = False,
        penalty: float | None = None,
        name: str | None = None,
        pattern: np.ndarray | None = None,
    ) -> None:
        self.size = _check_size(size, f"{type(self).__name__} size")
        self.soft = bool(soft)
        if penalty is not None and not (np.isfinite(penalty) and penalty > 0):
            raise ConfigError(f"penalty must be finite and > 0, got {penalty!r}")
        self.penalty = penalty
        self.name = name or type(self).__name__
        self.pattern = pattern

    @abstractmethod
    def fill(
        self, out_matrix_or_lb: np.ndarray, out_vector_or_ub: np.ndarray, context: Any
    ) -> None:
        """Write this step's numbers into preallocated views (see the subclasses)."""


class InequalityConstraint(QPConstraint):
    """Rows ``G x <= h``; implement :meth:`compute_qp_inequalities`."""

    kind = "inequality"

    @abstractmethod
    def compute_qp_inequalities(self, context: Any) -> Constraint:
        """Return ``Constraint(G (k, n), h (k,))`` for the current step."""

    def fill(self, G_out: np.ndarray, h_out: np.ndarray, context: Any) -> None:
        """Write ``G`` into ``G_out`` (k, n) and ``h`` into ``h_out`` (k,)."""
        G, h = self.compute_qp_inequalities(context)
        _copy_checked(G_out, G, f"{self.name}: G")
        _copy_checked(h_out, h, f"{self.name}: h")


class EqualityConstraint(QPConstraint):
    """Rows ``A x = b``; implement :meth:`compute_qp_equalities`."""

    kind = "equality"

    @abstractmethod
    def compute_qp_equalities(self, context: Any) -> Equality:
        """Return ``Equality(A (k, n), b (k,))`` for the current step."""

    def fill(self, A_out: np.ndarray, b_out: np.ndarray, context: Any) -> None:
        """Write ``A`` into ``A_out`` (k, n) and ``b`` into ``b_out`` (k,)."""
        A, b = self.compute_qp_equalities(context)
        _copy_checked(A_out, A, f"{self.name}: A")
        _copy_checked(b_out, b, f"{self.name}: b")


class BoxConstraint(QPConstraint):
    """Bounds ``lb <= x <= ub`` on every variable (size = n); implement
    :meth:`compute_qp_box`. Several hard boxes are intersected."""

    kind = "box"

    @abstractmethod
    def compute_qp_box(self, context: Any) -> Box:
        """Return ``Box(lb (n,), ub (n,))`` for the current step (``±inf`` for none)."""

    def fill(self, lb_out: np.ndarray, ub_out: np.ndarray, context: Any) -> None:
        """Write ``lb`` into ``lb_out`` (n,) and ``ub`` into ``ub_out`` (n,)."""
        lb, ub = self.compute_qp_box(context)
        _copy_checked(lb_out, lb, f"{self.name}: lb")
        _copy_checked(ub_out, ub, f"{self.name}: ub")


class LinearInequality(InequalityConstraint):
    """Explicit ``G x <= h``; change the numbers with :meth:`set`.

    Args:
        G: (k, n) matrix.
        h: (k,) bounds.
    """

    def __init__(self, G: np.ndarray, h: np.ndarray, **kwargs: Any) -> None:
        G = np.array(G, dtype=float, ndmin=2)
        super().__init__(G.shape[0], **kwargs)
        self.G = G
        self.h = np.zeros(self.size)
        self.set(h=h)

    def set(self, *, G: np.ndarray | None = None, h: np.ndarray | None = None) -> None:
        """Replace ``G`` (k, n) or ``h`` (k,) in place."""
        if G is not None:
            _copy_checked(self.G, G, f"{self.name}: G")
        if h is not None:
            _copy_checked(self.h, h, f"{self.name}: h")

    def compute_qp_inequalities(self, context: Any) -> Constraint:
        return Constraint(self.G, self.h)


class LinearEquality(EqualityConstraint):
    """Explicit ``A x = b``; change the numbers with :meth:`set`.

    Args:
        A: (k, n) matrix.
        b: (k,) right-hand side.
    """

    def __init__(self, A: np.ndarray, b: np.ndarray, **kwargs: Any) -> None:
        A = np.array(A, dtype=float, ndmin=2)
        super().__init__(A.shape[0], **kwargs)
        self.A = A
        self.b = np.zeros(self.size)
        self.set(b=b)

    def set(self, *, A: np.ndarray | None = None, b: np.ndarray | None = None) -> None:
        """Replace ``A`` (k, n) or ``b`` (k,) in place."""
        if A is not None:
            _copy_checked(self.A, A, f"{self.name}: A")
        if b is not None:
            _copy_checked(self.b, b, f"{self.name}: b")

    def compute_qp_equalities(self, context: Any) -> Equality:
        return Equality(self.A, self.b)


class VariableBounds(BoxConstraint):
    """Explicit ``lb <= x <= ub``; change the numbers with :meth:`set`.

    Args:
        lb: (n,) lower bounds (``-inf`` for none).
        ub: (n,) upper bounds (``+inf`` for none).
    """

    def __init__(self, lb: np.ndarray, ub: np.ndarray, **kwargs: Any) -> None:
        lb = np.array(lb, dtype=float, ndmin=1)
        super().__init__(lb.shape[0], **kwargs)
        self.lb = lb
        self.ub = np.zeros(self.size)
        self.set(ub=ub)

    def set(self, *, lb: np.ndarray | None = None, ub: np.ndarray | None = None) -> None:
        """Replace ``lb`` (n,) or ``ub`` (n,) in place."""
        if lb is not None:
            _copy_checked(self.lb, lb, f"{self.name}: lb")
        if ub is not None:
            _copy_checked(self.ub, ub, f"{self.name}: ub")

    def compute_qp_box(self, context: Any) -> Box:
        return Box(self.lb, self.ub)


# ----------------------------------------------------------------------------------------
# The assembled problem
# ----------------------------------------------------------------------------------------


class KKTResiduals(NamedTuple):
    """How far a candidate solution is from optimality.

    Attributes:
        primal: max violation of ``lb <= z <= ub`` and ``l <= A z <= u`` (absolute).
        dual: max of ``|P z + q + A^T y + y_box|`` (absolute; None without multipliers).
        complementarity: max over bounds and rows of ``min(|y_i|, distance to the bound
            the sign of y_i points at)`` (None without multipliers).
        primal_rel: ``primal / (1 + max(|A z|, |z|))``.
        dual_rel: max of stationarity per component divided by ``1 + |P z|_i + |q_i|``
            (so a slack with a large penalty is judged on its own scale, a joint on its
            own) and of the complementarity divided by ``1 + max(|A z|, |z|)``; 0 without
            multipliers or when the dual check is off (nothing to check).
    """

    primal: float
    dual: float | None
    complementarity: float | None
    primal_rel: float
    dual_rel: float

    def ok(self, tol: float) -> bool:
        """True when both relative residuals are within tol."""
        return self.primal_rel <= tol and self.dual_rel <= tol


class StandardForm(NamedTuple):
    """The assembled problem as arrays (views into the problem's storage).

    ``min 0.5 z^T P z + q^T z + constant  s.t.  lb <= z <= ub,  l <= A z <= u``.

    Attributes:
        P: (N, N) symmetric positive definite.
        q: (N,).
        A: (m, N).
        l: (m,), ``-inf`` where a row has no lower bound.
        u: (m,), ``+inf`` where a row has no upper bound.
        lb: (N,).
        ub: (N,).
        equality: (m,) bool, rows that are hard equalities (``l == u`` by construction).
        constant: scalar.
    """

    P: np.ndarray
    q: np.ndarray
    A: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    equality: np.ndarray
    constant: float


@dataclass(frozen=True)
class _Block:
    """Where one task or constraint lives in the assembled problem."""

    name: str
    term: Any
    role: str  # "l2" | "l1" | "inequality" | "equality" | "box"
    soft: bool
    rows: slice  # first row group (empty slice if none)
    rows2: slice  # second row group of a two-sided soft block (empty if none)
    slack: slice  # slack columns in z (empty if none)


@dataclass(frozen=True)
class SparseStructure:
    """Fixed CSC patterns for sparse solvers (OSQP).

    ``P_csc`` is the upper triangle of ``P``; ``A_csc`` stacks an (N, N) identity (the
    variable bounds) on top of ``A``, so its bounds are ``[lb; l]`` and ``[ub; u]``. The
    numbers of a step are ``P.ravel()[P_take]`` and, for ``A_csc``, ``A.ravel()[A_take]``
    written at positions ``A_pos`` (the identity entries stay 1).
    """

    P_csc: Any
    A_csc: Any
    P_take: np.ndarray
    A_take: np.ndarray
    A_pos: np.ndarray


_problem_ids = itertools.count(1)


class QPProblem:
    """One control step's QP with fixed dimensions; only numbers change between steps.

    Args:
        n: number of step variables x (joint displacements, base motion, ...).
        tasks: objective terms (:class:`QPTask`).
        constraints: constraints (:class:`QPConstraint`).
        damping: weight of ``0.5 * damping * ||x||^2`` (> 0), keeps ``P`` positive definite
            and picks the smallest step among equally good ones.
        slack_damping: weight of ``0.5 * slack_damping * ||s||^2`` (> 0); default ``damping``.
        default_penalty: linear cost per unit of slack of soft constraints that give no
            ``penalty`` of their own.

    Example:
        >>> import numpy as np
        >>> task = LinearTask(np.eye(2), [0.3, -0.2])
        >>> box = VariableBounds([-0.1, -0.1], [0.1, 0.1])
        >>> problem = QPProblem(2, [task], [box]).update()
        >>> problem.standard_form().ub[:2]
        array([0.1, 0.1])
    """

    def __init__(
        self,
        n: int,
        tasks: Iterable[QPTask] = (),
        constraints: Iterable[QPConstraint] = (),
        *,
        damping: float = 1e-6,
        slack_damping: float | None = None,
        default_penalty: float = 1e3,
    ) -> None:
        self.n = _check_size(n, "n")
        self.tasks = list(tasks)
        self.constraints = list(constraints)
        if not (np.isfinite(damping) and damping > 0):
            raise ConfigError(f"damping must be finite and > 0, got {damping!r}")
        slack_damping = damping if slack_damping is None else slack_damping
        if not (np.isfinite(slack_damping) and slack_damping > 0):
            raise ConfigError(f"slack_damping must be finite and > 0, got {slack_damping!r}")
        if not (np.isfinite(default_penalty) and default_penalty > 0):
            raise ConfigError(f"default_penalty must be finite and > 0, got {default_penalty!r}")
        self.damping = float(damping)
        self.slack_damping = float(slack_damping)
        self.default_penalty = float(default_penalty)
        self.key = next(_problem_ids)  # identity of this layout, for solvers that keep state
        self.updated = False
        self._sparse: SparseStructure | None = None
        self._build()

    # -- assembly -------------------------------------------------------------------------

    def _build(self) -> None:
        n = self.n
        terms: list[tuple[Any, str]] = []
        for task in self.tasks:
            if not isinstance(task, QPTask):
                raise ConfigError(f"tasks must be QPTask instances, got {type(task).__name__}")
            terms.append((task, task.norm))
        for con in self.constraints:
            if not isinstance(con, QPConstraint) or con.kind not in (
                "inequality",
                "equality",
                "box",
            ):
                raise ConfigError(
                    "constraints must subclass InequalityConstraint, EqualityConstraint or "
                    f"BoxConstraint, got {type(con).__name__}"
                )
            if con.kind == "box" and con.size != n:
                raise ShapeError(f"{con.name}: a box has size n = {n}, got {con.size}")
            terms.append((con, con.kind))

        names = _unique_names([t.name for t, _ in terms])
        blocks: list[_Block] = []
        m = 0
        n_slack = 0
        empty = slice(0, 0)
        for (term, role), name in zip(terms, names):
            k = term.size
            soft = role == "l1" or getattr(term, "soft", False)
            rows = rows2 = slack = empty
            if role == "l2":
                pass
            elif role == "inequality" or role == "equality" and not soft:
                rows = slice(m, m + k)
                m += k
            elif role == "box" and not soft:
                pass
            else:  # two-sided soft: l1 task, soft equality, soft box
                rows = slice(m, m + k)
                rows2 = slice(m + k, m + 2 * k)
                m += 2 * k
            if soft:
                slack = slice(n + n_slack, n + n_slack + k)
                n_slack += k
            blocks.append(_Block(name, term, role, soft, rows, rows2, slack))
        self._blocks = blocks
        self.names = names
        self.n_slack = n_slack
        self.n_var = N = n + n_slack
        self.m = m

        # storage; bounds of variables and rows share one array so that solvers taking
        # "[simple bounds; rows]" (daqp, OSQP with an identity block) need no copy
        self.P = np.zeros((N, N))
        self.q = np.zeros(N)
        # [I; A] in one array: [z; A z] and y_box + A^T y_rows are one product each
        self._IA = np.zeros((N + m, N))
        self._IA[:N] = np.eye(N)
        self.A = self._IA[N:]
        self.lo = np.full(N + m, -np.inf)  # [lb; l]
        self.hi = np.full(N + m, np.inf)  # [ub; u]
        self.lb = self.lo[:N]
        self.ub = self.hi[:N]
        self.l = self.lo[N:]
        self.u = self.hi[N:]
        self.equality = np.zeros(m, dtype=bool)
        self.constant = 0.0
        self._Pxx = self.P[:n, :n]
        self._diag = np.arange(n)
        self._box_scratch: dict[str, tuple[np.ndarray, np.ndarray]] = {}

        # fixed structure: slack columns, identity rows of soft boxes, slack cost, patterns
        pattern = np.zeros((m, N), dtype=bool)
        idx = np.arange(N)
        self.P[idx[n:], idx[n:]] = self.slack_damping
        self.lb[n:] = 0.0
        for b in blocks:
            k = b.term.size
            if b.role == "box":
                self._box_scratch[b.name] = (np.full(n, -np.inf), np.full(n, np.inf))
            if b.role in ("inequality", "equality", "l1") and b.rows.stop > b.rows.start:
                p = _check_pattern(b.term.pattern, (k, n), b.name)
                for r in (b.rows, b.rows2):
                    if r.stop > r.start:
                        pattern[r, :n] = True if p is None else p
            if b.role == "box" and b.soft:
                eye = np.eye(k, dtype=bool)
                for r in (b.rows, b.rows2):
                    self.A[r, :n] = np.eye(k)
                    pattern[r, :n] = eye
            if b.role == "equality" and not b.soft:
                self.equality[b.rows] = True
            if b.soft:
                cols = np.arange(b.slack.start, b.slack.stop)
                r1 = np.arange(b.rows.start, b.rows.stop)
                self.A[r1, cols] = -1.0
                pattern[r1, cols] = True
                if b.rows2.stop > b.rows2.start:
                    r2 = np.arange(b.rows2.start, b.rows2.stop)
                    self.A[r2, cols] = 1.0
                    pattern[r2, cols] = True
        self.pattern = pattern
        # bookkeeping for evaluating answers quickly
        self._v = np.zeros(N + m)
        self._soft_blocks = [b for b in blocks if b.soft and b.role != "l1"]
        self._con_blocks = [b for b in blocks if b.role not in ("l1", "l2")]
        self._con_names = [b.name for b in self._con_blocks]
        self._hard_boxes = [
            (i, b) for i, b in enumerate(self._con_blocks) if b.role == "box" and not b.soft
        ]
        # per entry of [z; A z]: which constraint it belongs to, whether it is counted as
        # active when at a bound, whether it always counts (equalities). The x entries
        # belong to the hard box when there is exactly one (its bounds are then lb, ub);
        # with several, each is counted against its own bounds in a loop.
        owner = np.zeros(N + m, dtype=int)
        count = np.zeros(N + m, dtype=bool)
        always = np.zeros(N + m, dtype=bool)
        for i, b in enumerate(self._con_blocks):
            for r in (b.rows, b.rows2):
                owner[N + r.start : N + r.stop] = i
            count[N + b.rows.start : N + b.rows.stop] = True
            if b.role == "equality":
                always[N + b.rows.start : N + b.rows.stop] = True  # hard, or soft's first rows
            elif b.role == "box":
                count[N + b.rows2.start : N + b.rows2.stop] = True  # soft box lower rows
        if len(self._hard_boxes) == 1:
            owner[:n] = self._hard_boxes[0][0]
            count[:n] = True
            self._box_loop: list[tuple[int, _Block]] = []
        else:
            self._box_loop = self._hard_boxes
        self._owner, self._count, self._always = owner, count, always
        self.P_version = 0
        self.A_version = 0
        self._P_prev = np.full_like(self.P, np.nan)
        self._A_prev = np.full_like(self.A, np.nan)
        self._P_same = np.zeros(self.P.shape, dtype=bool)
        self._A_same = np.zeros(self.A.shape, dtype=bool)
        self._check_offpattern = any(getattr(b.term, "pattern", None) is not None for b in blocks)

    # -- per step -------------------------------------------------------------------------

    def update(self, context: Any = None) -> QPProblem:
        """Ask every task and constraint for this step's numbers and write them in place.

        Args:
            context: passed unchanged to every ``compute_*``/``fill`` call (e.g. the robot
                configuration and the time step).

        Returns:
            self, for chaining.
        """
        n = self.n
        Pxx = self._Pxx
        Pxx[...] = 0.0
        qx = self.q[:n]
        qx[...] = 0.0
        lbx = self.lb[:n]
        ubx = self.ub[:n]
        lbx[...] = -np.inf
        ubx[...] = np.inf
        constant = 0.0
        A, lo_rows, hi_rows, q = self.A, self.l, self.u, self.q
        for b in self._blocks:
            term = b.term
            role = b.role
            if role == "l2":
                H, c, const = term.compute_qp_objective(context)
                H = np.asarray(H, dtype=float)
                c = np.asarray(c, dtype=float)
                if H.shape != (n, n) or c.shape != (n,):
                    raise ShapeError(
                        f"{b.name}: objective has H {H.shape}, c {c.shape}; "
                        f"expected H ({n}, {n}), c ({n},)"
                    )
                Pxx += H
                qx += c
                constant += float(const)
            elif role == "l1":
                J, t, w = term.compute_residual(context)
                r1, r2 = b.rows, b.rows2
                _copy_checked(A[r1, :n], J, f"{b.name}: J")
                A[r2, :n] = A[r1, :n]
                _copy_checked(hi_rows[r1], t, f"{b.name}: t")
                lo_rows[r2] = hi_rows[r1]
                _copy_checked(q[b.slack], w, f"{b.name}: w")
                if np.any(q[b.slack] < 0):
                    raise ConfigError(f"{b.name}: L1 weights must be >= 0, got {q[b.slack]}")
            elif role == "inequality":
                term.fill(A[b.rows, :n], hi_rows[b.rows], context)
            elif role == "equality":
                term.fill(A[b.rows, :n], hi_rows[b.rows], context)
                if b.soft:
                    A[b.rows2, :n] = A[b.rows, :n]
                    lo_rows[b.rows2] = hi_rows[b.rows]
                else:
                    lo_rows[b.rows] = hi_rows[b.rows]
            else:  # box
                blb, bub = self._box_scratch[b.name]
                term.fill(blb, bub, context)
                if b.soft:
                    hi_rows[b.rows] = bub
                    lo_rows[b.rows2] = blb
                else:
                    np.maximum(lbx, blb, out=lbx)
                    np.minimum(ubx, bub, out=ubx)
            if b.soft and role != "l1":
                q[b.slack] = self.default_penalty if term.penalty is None else term.penalty
        # symmetrise (solvers read one triangle or both) and damp
        Pxx += Pxx.T
        Pxx *= 0.5
        Pxx[self._diag, self._diag] += self.damping
        self.constant = constant
        if self._check_offpattern and np.any(self.A[~self.pattern]):
            bad = np.argwhere(self.A * ~self.pattern)[0]
            raise ShapeError(
                f"row {bad[0]} ({self._row_owner_name(int(bad[0]))}) has a nonzero at column "
                f"{bad[1]}, outside its declared sparsity pattern"
            )
        # matrix versions: solvers that keep a factorisation resend a matrix only when its
        # version moved (q, l, u change every step anyway)
        if not np.equal(self.P, self._P_prev, out=self._P_same).all():
            self._P_prev[...] = self.P
            self.P_version += 1
        if not np.equal(self.A, self._A_prev, out=self._A_same).all():
            self._A_prev[...] = self.A
            self.A_version += 1
        self.updated = True
        return self

    def _row_owner_name(self, row: int) -> str:
        for b in self._blocks:
            for r in (b.rows, b.rows2):
                if r.start <= row < r.stop:
                    return b.name
        return "?"

    # -- views for solvers and tests --------------------------------------------------------

    def standard_form(self) -> StandardForm:
        """The assembled arrays (views, not copies)."""
        return StandardForm(
            self.P, self.q, self.A, self.l, self.u, self.lb, self.ub, self.equality, self.constant
        )

    def sparse_structure(self) -> SparseStructure:
        """Fixed CSC patterns and the index maps to refill them (built once, on demand)."""
        if self._sparse is None:
            import scipy.sparse as sp

            N, m = self.n_var, self.m
            n = self.n
            # P: upper triangle; the x block is dense, slacks are diagonal
            Ppat = np.zeros((N, N), dtype=bool)
            Ppat[:n, :n] = np.triu(np.ones((n, n), dtype=bool))
            Ppat[np.arange(n, N), np.arange(n, N)] = True
            cols, rows = np.nonzero(Ppat.T)  # column-major order = CSC order
            P_take = rows * N + cols
            P_csc = sp.csc_matrix((self.P.ravel()[P_take], rows, _indptr(cols, N)), shape=(N, N))
            # A: identity (bounds) stacked on the row pattern
            Apat = np.vstack([np.eye(N, dtype=bool), self.pattern])
            cols, rows = np.nonzero(Apat.T)
            gen = rows >= N
            A_pos = np.flatnonzero(gen)
            A_take = (rows[gen] - N) * N + cols[gen]
            data = np.ones(rows.size)
            data[A_pos] = self.A.ravel()[A_take]
            A_csc = sp.csc_matrix((data, rows, _indptr(cols, N)), shape=(N + m, N))
            self._sparse = SparseStructure(P_csc, A_csc, P_take, A_take, A_pos)
        return self._sparse

    # -- evaluating candidates ------------------------------------------------------------

    def objective_value(self, z: np.ndarray, Pz: np.ndarray | None = None) -> float:
        """Cost ``0.5 z^T P z + q^T z + constant`` at z (N,); ``Pz = P @ z`` if known."""
        if Pz is None:
            Pz = self.P @ z
        return float(z @ (0.5 * Pz + self.q)) + self.constant

    def kkt_residuals(self, z: np.ndarray | None, y: np.ndarray | None = None) -> KKTResiduals:
        """Check a candidate (z, multipliers) against the optimality conditions.

        Multipliers are stacked like the bounds, ``y = [y_box (N,); y_rows (m,)]``, in OSQP's
        convention: stationarity ``P z + q + y_box + A^T y_rows = 0``, ``y_i > 0`` where the
        upper bound is active, ``y_i < 0`` where the lower one is.

        Args:
            z: (N,) primal candidate.
            y: (N + m,) multipliers, or None when the backend gives none.
        """
        return self.assess(z, y)[0]

    def assess(
        self,
        z: np.ndarray | None,
        y: np.ndarray | None = None,
        active_tol: float = 1e-5,
        check_dual: bool = True,
    ) -> tuple[KKTResiduals, float, dict[str, np.ndarray], dict[str, int]]:
        """Everything a solver reports about an answer, in one pass over ``[z; A z]``.

        Args:
            z: (N,) primal answer.
            y: (N + m,) stacked multipliers (see :meth:`kkt_residuals`) or None.
            active_tol: absolute tolerance for counting active rows.
            check_dual: also check stationarity and complementarity (needs y).

        Returns:
            ``(kkt, objective, slacks, active counts)``; for an unusable z (None, wrong
            shape, nan) the residuals are inf and the rest is evaluated at x = 0.
        """
        N = self.n_var
        bad = KKTResiduals(np.inf, None, None, np.inf, np.inf)
        if z is None or z.shape != (N,):
            return (bad, np.nan, *self._at_zero(active_tol))
        v = np.matmul(self._IA, z, out=self._v)  # [z; A z]
        to_hi = self.hi - v
        to_lo = v - self.lo
        # nan anywhere propagates into the reductions, and nan <= tol is False
        worst = float(np.minimum(to_hi, to_lo).min()) if v.size else 0.0
        if math.isnan(worst):
            return (bad, np.nan, *self._at_zero(active_tol))
        viol = max(-worst, 0.0)
        scale_p = 1.0 + max(float(v.max()), -float(v.min()))
        Pz = self.P @ z
        objective = float(z @ (0.5 * Pz + self.q)) + self.constant
        if y is None or not check_dual:
            kkt = KKTResiduals(viol, None, None, viol / scale_p, 0.0)
        elif y.shape != (N + self.m,):
            kkt = KKTResiduals(viol, np.inf, np.inf, viol / scale_p, np.inf)
        else:
            stat = np.abs(Pz + self.q + self._IA.T @ y)
            scale_d = 1.0 + np.abs(Pz) + np.abs(self.q)
            # complementarity: min(|y_i|, distance to the bound its sign points at); y_i = 0
            # gives 0 whichever side is taken; infinite bounds give inf, never nan
            comp = float(np.minimum(np.abs(y), np.abs(np.where(y > 0, to_hi, to_lo))).max())
            dual_rel = max(float((stat / scale_d).max()), comp / scale_p)
            if math.isnan(dual_rel):
                dual_rel = np.inf
            kkt = KKTResiduals(viol, float(stat.max()), comp, viol / scale_p, dual_rel)
        # active rows: at (or beyond) a bound, from the same distances
        at = (to_hi <= active_tol) | (to_lo <= active_tol)
        x = z[: self.n]
        active = self._count_active(at, x, active_tol)
        slacks: dict[str, np.ndarray] = {}
        if self._soft_blocks:
            ax = v[N:].copy()  # A_x x = A z + s on rows whose slack enters with -1
            for b in self._soft_blocks:
                if b.role != "box":
                    ax[b.rows] += z[b.slack]
            slacks = self._slacks(x, ax)
        return kkt, objective, slacks, active

    def _count_active(self, at: np.ndarray, x: np.ndarray, tol: float) -> dict[str, int]:
        at |= self._always
        at &= self._count
        counts = np.bincount(self._owner[at], minlength=len(self._con_blocks))
        for i, b in self._box_loop:
            blb, bub = self._box_scratch[b.name]
            counts[i] += int(np.count_nonzero((x >= bub - tol) | (x <= blb + tol)))
        return dict(zip(self._con_names, counts.tolist()))

    def _at_zero(self, tol: float) -> tuple[dict[str, np.ndarray], dict[str, int]]:
        x = np.zeros(self.n)
        return self.slacks(x), self.active_counts(x, tol)

    def rows_at(self, x: np.ndarray) -> np.ndarray:
        """Row values ``A[:, :n] @ x`` (m,) of a step x (n,), slacks left out."""
        return self.A[:, : self.n] @ x

    def slacks(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Violation of each soft constraint's rows at step x (n,), >= 0.

        This is the slack the soft constraint needs at x (the optimal slack variables equal
        it); it is computed from x, so it is also meaningful for a fallback step.
        """
        if not self._soft_blocks:
            return {}
        return self._slacks(x, self.rows_at(x))

    def _slacks(self, x: np.ndarray, ax: np.ndarray) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for b in self._soft_blocks:
            if b.role == "inequality":
                s = ax[b.rows] - self.u[b.rows]
            elif b.role == "equality":
                s = np.abs(ax[b.rows] - self.u[b.rows])
            else:  # box
                s = np.maximum(x - self.u[b.rows], self.l[b.rows2] - x)
            out[b.name] = np.maximum(s, 0.0)
        return out

    def active_counts(self, x: np.ndarray, tol: float = 1e-5) -> dict[str, int]:
        """Number of rows of each constraint at (or, if soft, beyond) a bound at step x (n,).

        A row (or a variable of a box) counts once when within ``tol`` (absolute, in the
        row's units) of one of its finite bounds or beyond it; equalities count all their
        rows. Tasks are not constraints and are not counted. (Soft rows are evaluated
        without their slack: at or beyond the bound counts.)
        """
        N = self.n_var
        v = np.zeros(N + self.m)
        v[: self.n] = x
        v[N:] = self.rows_at(x)
        at = (v >= self.hi - tol) | (v <= self.lo + tol)
        at[self.n : N] = False  # slack variables are not constraints
        return self._count_active(at, x, tol)

    def block(self, name: str) -> _Block:
        """Layout of one task or constraint (rows, slack columns) by name."""
        for b in self._blocks:
            if b.name == name:
                return b
        from bodymap.errors import UnknownNameError

        raise UnknownNameError("QP block", name, self.names)

    def __repr__(self) -> str:
        return f"QPProblem(n={self.n}, slacks={self.n_slack}, rows={self.m}, blocks={self.names})"


def _unique_names(names: Sequence[str]) -> list[str]:
    seen: dict[str, int] = {}
    for name in names:
        seen[name] = seen.get(name, 0) + 1
    counter: dict[str, int] = {}
    out = []
    for name in names:
        if seen[name] == 1:
            out.append(name)
        else:
            counter[name] = counter.get(name, 0) + 1
            out.append(f"{name}#{counter[name]}")
    return out


def _indptr(cols: np.ndarray, n_cols: int) -> np.ndarray:
    counts = np.bincount(cols, minlength=n_cols)
    return np.concatenate([[0], np.cumsum(counts)])
