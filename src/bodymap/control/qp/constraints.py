"""Constraints of fixed size that write QP-ready pieces every step (Pink's
``compute_qp_inequalities``): the three interfaces and their explicit-array versions."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from bodymap.control.qp.pieces import Box, Constraint, Equality, _check_size, _copy_checked
from bodymap.errors import ConfigError

__all__ = [
    "BoxConstraint",
    "EqualityConstraint",
    "InequalityConstraint",
    "LinearEquality",
    "LinearInequality",
    "QPConstraint",
    "VariableBounds",
]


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
