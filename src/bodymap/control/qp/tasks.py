"""Objective terms: a weighted residual ``r = J x - t`` of fixed size, in L2 or L1."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from bodymap.control.qp.pieces import Objective, Residual, _check_size, _copy_checked
from bodymap.errors import ConfigError

__all__ = ["NORMS", "LinearTask", "QPTask"]

NORMS = ("l2", "l1")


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

    @abstractmethod
    def compute_residual(self, context: Any) -> Residual:
        """Residual of this task for the current step.

        Args:
            context: whatever the caller passed to :meth:`QPProblem.update`.

        Returns:
            ``Residual(J (k, n), t (k,), w (k,))``.
        """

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
