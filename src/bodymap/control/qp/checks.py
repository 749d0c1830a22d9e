"""Checks of an answer against the assembled problem: KKT residuals, slacks, active rows.

:class:`AnswerChecks` is the part of :class:`bodymap.control.qp.QPProblem` that evaluates a
candidate ``z``; it reads the problem's arrays and the per-row bookkeeping it builds once
(:meth:`AnswerChecks._build_checks`, called at the end of the problem's assembly).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from bodymap.control.qp.problem import _Block

__all__ = ["AnswerChecks", "KKTResiduals"]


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


class AnswerChecks:
    """Evaluation of candidates (mixed into :class:`~bodymap.control.qp.QPProblem`).

    Needs the problem's ``n``, ``n_var``, ``m``, ``P``, ``q``, ``A``, ``l``, ``u``, ``lo``,
    ``hi``, ``constant``, ``_IA`` (the stacked ``[I; A]``), ``_blocks`` and ``_box_scratch``.
    """

    n: int
    n_var: int
    m: int
    P: np.ndarray
    q: np.ndarray
    A: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    constant: float
    _IA: np.ndarray
    _blocks: list[_Block]
    _box_scratch: dict[str, tuple[np.ndarray, np.ndarray]]

    def _build_checks(self) -> None:
        """Per-row bookkeeping for evaluating answers quickly (once, after assembly)."""
        N, m, n = self.n_var, self.m, self.n
        blocks = self._blocks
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

