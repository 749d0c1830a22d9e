"""The QP controller's layouts: one fixed QP per set of held feet, built once, refilled.

A :class:`Layout` is a :class:`~bodymap.control.qp.QPProblem` whose shape never changes (its
cost terms, a joint box, the stance feet, the CoM polygon and the ground clearance of one
combination of foot phases) with constant Hessian; each step writes only its targets, its
linear term, its bounds and its rows into the problem's arrays, in place. A
:class:`LayoutCache` keeps the layouts of a run by key (built on first use; they change only
when a foot's phase does).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from typing import Any

import numpy as np

from bodymap.control import _kernels
from bodymap.control.constraints import (
    CoMPolygon,
    GroundClearance,
    JointBox,
    StanceFeet,
    StepKinematics,
)
from bodymap.control.qp import QPProblem
from bodymap.control.tasks import ConstantTask, TaskContext

__all__ = ["Layout", "LayoutCache"]


class Layout:
    """One fixed QP layout (a set of feet held) and what the fast path needs to refill it.

    Args:
        problem: The QP (its Hessian built once, from the tasks' constant Jacobians).
        tasks: Its cost terms (:class:`~bodymap.control.tasks.ConstantTask`).
        box: The joint box (always there).
        feet, polygon, clearance: The balance constraints, or None.
    """

    def __init__(self, problem: QPProblem, tasks: list[ConstantTask], box: JointBox,
                 feet: StanceFeet | None, polygon: CoMPolygon | None,
                 clearance: GroundClearance | None = None) -> None:
        self.problem = problem
        self.tasks = tasks
        self.box = box
        self.feet = feet
        self.polygon = polygon
        self.clearance = clearance
        n = problem.n
        # the L2 tasks' targets are views into one stacked vector t_l2, so that their whole
        # linear term is one product: q_x = -[W1 J1; W2 J2; ...]^T [t1; t2; ...]
        l2 = [t for t in tasks if t.norm == "l2"]
        n_l2 = sum(t.size for t in l2)
        self.t_l2 = np.zeros(n_l2)
        self.neg_WJT = np.zeros((n, n_l2))  # (n, n_l2), negated once (negation is exact)
        a = 0
        for task in l2:
            np.negative(task.WJT, out=self.neg_WJT[:, a:a + task.size])
            task.bind(self.t_l2[a:a + task.size])
            a += task.size
        self.l1 = []  # (task, its rows' upper bounds, its mirrored rows' lower bounds)
        for t in tasks:
            if t.norm == "l1":
                b = problem.block(t.name)
                self.l1.append((t, problem.u[b.rows], problem.l[b.rows2]))
        self.rows: list[tuple[str, Any, np.ndarray, np.ndarray, Any, Any]] = []
        for con in (feet, polygon, clearance):
            if con is None:
                continue
            b = problem.block(con.name)
            A = problem.A[b.rows, :n]
            u = problem.u[b.rows]
            if con.kind == "equality":
                if con.soft:
                    self.rows.append(("soft_eq", con, A, u, problem.A[b.rows2, :n],
                                      problem.l[b.rows2]))
                else:
                    self.rows.append(("eq", con, A, u, problem.l[b.rows], None))
            else:
                self.rows.append(("ineq", con, A, u, None, None))
        self.qx = problem.q[:n]
        self.lbx = problem.lb[:n]
        self.ubx = problem.ub[:n]
        # the joint entries of the box (the base's stay unbounded): written straight by the
        # box's kernel every step
        self.lbx[:box.first] = -np.inf
        self.ubx[:box.first] = np.inf
        self.lbj, self.ubj = self.lbx[box.first:], self.ubx[box.first:]
        self.soft = [problem.block(c.name) for c in (feet, polygon) if c is not None and c.soft]
        self.slack_cols = np.arange(n, problem.n_var)
        self.n_eq = int(problem.equality.sum())

    def write_targets(self, ctx: TaskContext) -> None:
        """This step's targets ``t`` of every cost term, and the L2 terms' linear cost
        ``q_x`` (n,), in place."""
        for task in self.tasks:
            task.target(ctx)
        _kernels.matvec(self.neg_WJT, self.t_l2, self.qx)

    def refill(self, ctx: StepKinematics) -> None:
        """Write this step's bounds and rows (the Hessian is constant, the linear term
        written with the targets; see QPProblem.update)."""
        for t, hi, lo in self.l1:
            hi[...] = t.t
            lo[...] = t.t
        box = self.box  # JointBox.fill without its per-call checks (the views are fixed)
        _kernels.joint_box(box.lower, box.upper, box.cap, ctx.joint_q, self.lbj, self.ubj)
        for kind, con, A, u, A2, l2 in self.rows:
            con.fill(A, u, ctx)
            if kind == "eq":
                A2[...] = u  # A2 is the lower bound here
            elif kind == "soft_eq":
                A2[...] = A
                l2[...] = u
        p = self.problem
        p.A_version += 1  # rows depend on the kinematics; solvers of the layer resend A
        p.updated = True


class LayoutCache:
    """The layouts of a run by key, each built once by ``build(key, ctx)`` on first use.

    Args:
        build: Builds the layout of a key (``ctx``: the step's kinematics, for the problem's
            constant parts).
    """

    def __init__(self, build: Callable[[Any, StepKinematics], Layout]) -> None:
        self._build = build
        self._layouts: dict[Hashable, Layout] = {}

    def get(self, key: Hashable, ctx: StepKinematics) -> Layout:
        """The layout of ``key`` (built now if it is new)."""
        lay = self._layouts.get(key)
        if lay is None:
            lay = self._layouts[key] = self._build(key, ctx)
        return lay

    def clear(self) -> None:
        """Forget every layout (what they were built from changed)."""
        self._layouts.clear()

    def __iter__(self) -> Iterator[Layout]:
        return iter(list(self._layouts.values()))

    def __len__(self) -> int:
        return len(self._layouts)
