"""State and action metrics (paper eqs. 1, 2) and the metrics a correspondence induces (5, 7).

All functions work on single vectors (shape (m,)) and on time series (shape (T, m)): the
norm is taken over the last axis. ``p`` selects the L^p norm, ``p >= 1`` or ``math.inf``;
the paper's choice, the L1 norm ``sum_j |x_j|``, is the default.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError, ShapeError

METRICS = ("relative_state", "absolute_state", "action")


def check_p(p: float) -> float:
    """Validate an L^p exponent: a number >= 1 or ``math.inf``."""
    if isinstance(p, bool) or not isinstance(p, (int, float)) or not (p >= 1):
        raise ConfigError(f"L^p norm exponent p={p!r} is not valid; expected p >= 1 or inf")
    return float(p)


def lp_norm(x: np.ndarray, p: float = 1.0, weights: np.ndarray | None = None) -> np.ndarray:
    """``(sum_j w_j |x_j|^p)^(1/p)`` over the last axis (``max_j w_j |x_j|`` for p = inf)."""
    p = check_p(p)
    a = np.abs(np.asarray(x, dtype=float))
    if weights is not None:
        if p == math.inf:
            a = a * weights
        elif p == 1.0:  # a**1 and s**1 are a and s (numpy copies them)
            return np.sum(weights * a, axis=-1)
        else:
            return np.sum(weights * a**p, axis=-1) ** (1.0 / p)
    if p == math.inf:
        return np.max(a, axis=-1, initial=0.0)
    if p == 1.0:
        return np.sum(a, axis=-1)
    return np.sum(a**p, axis=-1) ** (1.0 / p)


def _same_shape(a: np.ndarray, b: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ShapeError(f"{what}: shapes {a.shape} and {b.shape} differ; expected equal shapes")
    return a, b


def state_metric(s_a: np.ndarray, s_b: np.ndarray, p: float = 1.0) -> np.ndarray:
    """Eq. (1): ``mu_state = sum_j |S^a_j - S^b_j|`` (or its L^p version)."""
    a, b = _same_shape(s_a, s_b, "state metric")
    return lp_norm(a - b, p)


def action_metric(a_a: np.ndarray, a_b: np.ndarray, p: float = 1.0) -> np.ndarray:
    """Eq. (2): ``mu_action = sum_j |A^a_j - A^b_j|`` (or its L^p version)."""
    a, b = _same_shape(a_a, a_b, "action metric")
    return lp_norm(a - b, p)


def induced_state_metric(C: Correspondence, s_a: np.ndarray, s_b: np.ndarray,
                         p: float = 1.0) -> np.ndarray:
    """Eq. (5): ``sum_j eps_j |(S^a C)_j - S^b_j|``; relative or absolute by the states given."""
    target, b = _same_shape(C.target_state(s_a), s_b, "induced state metric (target vs imitator)")
    return lp_norm(target - b, p, C.eps)


def induced_action_metric(C: Correspondence, a_a: np.ndarray, a_b: np.ndarray,
                          p: float = 1.0) -> np.ndarray:
    """Eq. (7): ``sum_j eps_j |(A^a C)_j - A^b_j|``."""
    target, b = _same_shape(C.target_action(a_a), a_b, "induced action metric (target vs imitator)")
    return lp_norm(target - b, p, C.eps)


def actions(states: np.ndarray) -> np.ndarray:
    """Actions of a state series (T, m): ``A_t = S_t - S_{t-1}``, with ``A_0 = 0``."""
    s = np.asarray(states, dtype=float)
    out = np.zeros_like(s)
    out[1:] = s[1:] - s[:-1]
    return out


class Absolutisable(Protocol):
    """A body or robot that maps relative states to absolute ones."""

    def absolute(self, state: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class InducedMetrics:
    """The three induced metrics of a run (Figs. 8-15): relative state, absolute state, action.

    Args:
        C: The correspondence.
        demonstrator, imitator: Bodies (or robots) with ``absolute(state)``.
        p: L^p exponent (default 1, the paper's).
    """

    C: Correspondence
    demonstrator: Absolutisable
    imitator: Absolutisable
    p: float = 1.0

    def __post_init__(self) -> None:
        check_p(self.p)

    def relative_state(self, s_a: np.ndarray, s_b: np.ndarray) -> np.ndarray:
        return induced_state_metric(self.C, s_a, s_b, self.p)

    def absolute_state(self, s_a: np.ndarray, s_b: np.ndarray,
                       target: np.ndarray | None = None) -> np.ndarray:
        """Eq. (5) on absolute states: C applied to the demonstrator's absolute state.

        An affine map's offset ``b`` is a relative pose of the imitator; its absolute image
        ``T_b b`` is added instead of ``b``, so the metric at (demonstrator state, imitator
        state + b) equals the linear map's at (demonstrator state, imitator state).
        ``target``: :meth:`absolute_target` of ``s_a`` if the caller has it already.
        """
        if target is None:
            target = self.absolute_target(s_a)
        target, b = _same_shape(target, self.imitator.absolute(s_b),
                                "induced absolute state metric (target vs imitator)")
        return lp_norm(target - b, self.p, self.C.eps)

    def absolute_target(self, s_a: np.ndarray) -> np.ndarray:
        """The absolute-state target: C applied to the demonstrator's absolute state, (.., m).

        An affine map's offset ``b`` contributes its absolute image ``T_b b``.
        """
        C = self.C
        if not C.has_offset:
            return C.target_state(self.demonstrator.absolute(s_a))
        zero = np.zeros(len(C.columns))
        offset = self.imitator.absolute(C.offset) - self.imitator.absolute(zero)
        # the map with that offset (C.with_offset(offset).target_state), without building
        # and checking a second Correspondence: its linear part (target_action: the product
        # with C alone), plus the offset unless it is all zero
        out = C.target_action(self.demonstrator.absolute(s_a))
        if np.any(offset):
            out += offset
        return out

    def action(self, a_a: np.ndarray, a_b: np.ndarray) -> np.ndarray:
        return induced_action_metric(self.C, a_a, a_b, self.p)

    def series(self, demonstrator_states: np.ndarray, imitator_states: np.ndarray,
               absolute_targets: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """All three metrics along a run: states (T, n) and (T, m) -> three (T,) arrays
        (``absolute_targets``: :meth:`absolute_target` of the demonstrator's states, if the
        caller has them).

        Actions are differences of consecutive relative states (the first is 0).
        """
        sa = np.asarray(demonstrator_states, dtype=float)
        sb = np.asarray(imitator_states, dtype=float)
        return {
            "relative_state": self.relative_state(sa, sb),
            "absolute_state": self.absolute_state(sa, sb, absolute_targets),
            "action": self.action(actions(sa), actions(sb)),
        }


def weighted_metric(values: Mapping[str, np.ndarray], weights: Mapping[str, float]) -> np.ndarray:
    """A weighted combination ``sum_k w_k mu_k`` of metric values (scalars or series)."""
    unknown = set(weights) - set(values)
    if unknown:
        raise ConfigError(f"weights for unknown metrics {sorted(unknown)}; "
                          f"available: {sorted(values)}")
    total: np.ndarray | float = 0.0
    for k, w in weights.items():
        if not math.isfinite(w) or w < 0:
            raise ConfigError(f"weight of metric {k!r} is {w!r}; expected a finite number >= 0")
        total = total + w * np.asarray(values[k], dtype=float)
    return np.asarray(total)


__all__ = [
    "METRICS", "InducedMetrics", "action_metric", "actions", "check_p", "induced_action_metric",
    "induced_state_metric", "lp_norm", "state_metric", "weighted_metric",
]
