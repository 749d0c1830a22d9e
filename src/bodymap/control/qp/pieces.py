"""QP-ready pieces: the named results that tasks and constraints return.

Following mink's NamedTuples: an objective term returns an :class:`Objective` or a
:class:`Residual`, a constraint a :class:`Constraint` (``G x <= h``), an :class:`Equality`
(``A x = b``) or a :class:`Box` (``lb <= x <= ub``). Also the argument checks the pieces'
producers share.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from bodymap.errors import ConfigError, ShapeError

__all__ = ["Box", "Constraint", "Equality", "Objective", "Residual"]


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
