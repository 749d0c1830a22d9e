"""The assembled problem: one control step's QP with a fixed layout, refilled in place.

See :mod:`bodymap.control.qp` for the layout of ``z = [x, s]`` and of the rows of ``A``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from bodymap.control.qp.checks import AnswerChecks
from bodymap.control.qp.constraints import QPConstraint
from bodymap.control.qp.pieces import _check_pattern, _check_size, _copy_checked
from bodymap.control.qp.tasks import QPTask
from bodymap.errors import ConfigError, ShapeError

__all__ = ["QPProblem", "SparseStructure", "StandardForm"]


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

class QPProblem(AnswerChecks):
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
        self._build_checks()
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
