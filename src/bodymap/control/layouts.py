"""The QP controller's layouts: one fixed QP per set of held feet, built once, refilled.

A :class:`Layout` is a :class:`~bodymap.control.qp.QPProblem` whose shape never changes (its
cost terms, a joint box, the stance feet, the CoM polygon and the ground clearance of one
combination of foot phases) with constant Hessian; each step writes only its targets, its
linear term, its bounds and its rows into the problem's arrays, in place. A
:class:`LayoutCache` keeps the layouts of a run by key (built on first use; they change only
when a foot's phase does), each built by a :class:`LayoutBuilder` from what the run's
layouts share (options, the DOFs imitated, the joint box, the feet).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.control import _kernels
from bodymap.control.constraints import (
    AboveGround,
    CoMPolygon,
    GroundClearance,
    JointBox,
    SelfCollision,
    StanceFeet,
    StepKinematics,
)
from bodymap.control.options import QPOptions
from bodymap.control.qp import QPProblem
from bodymap.control.tasks import (
    AbsoluteStateTask,
    ActionTask,
    EffectTask,
    LevelTask,
    PostureTask,
    RelativeStateTask,
    TaskContext,
)
from bodymap.control.zmp import DynamicBalance, JointAccelBox, ZMPRows

if TYPE_CHECKING:
    from bodymap.control.balance_step import BalanceStep

__all__ = ["Layout", "LayoutBuilder", "LayoutCache", "LayoutKey"]

#: ``(held feet, quiet feet, relaxed)``: ``relaxed`` 0 all hard, 1 soft polygon (the CoM is
#: coming back into it: the progress asked may be more than the joints can give in one
#: step), 2 soft polygon and soft feet (a step infeasible otherwise).
LayoutKey = tuple[tuple[int, ...], tuple[int, ...], int]


class Layout:
    """One fixed QP layout (a set of feet held) and what the fast path needs to refill it.

    Args:
        problem: The QP (its Hessian built once, from the tasks' constant Jacobians).
        tasks: Its cost terms (:class:`~bodymap.control.tasks.ConstantTask`, and varying
            ones such as :class:`~bodymap.control.tasks.EffectTask`, whose ``J^T W J`` is
            added to the constant Hessian each step).
        box: The joint box (always there).
        feet, polygon, clearance: The balance constraints, or None.
        constant_hessian: (n, n) the Hessian of the constant terms and the damping (the
            problem's, when no task varies).
        extra: More constraints whose rows are refilled each step (self-collision, ground).
    """

    def __init__(self, problem: QPProblem, tasks: list[Any], box: JointBox,
                 feet: StanceFeet | None, polygon: CoMPolygon | None,
                 clearance: GroundClearance | None = None,
                 constant_hessian: np.ndarray | None = None,
                 extra: Sequence[Any] = (), zmp: ZMPRows | None = None,
                 accel: JointAccelBox | None = None) -> None:
        self.problem = problem
        self.varying = [t for t in tasks if getattr(t, "varying", False)]
        tasks = [t for t in tasks if not getattr(t, "varying", False)]
        self.tasks = tasks
        self.box = box
        self.feet = feet
        self.polygon = polygon
        self.clearance = clearance
        self.zmp = zmp
        self.accel = accel
        n = problem.n
        self.P_constant = (problem.P[:n, :n].copy() if constant_hessian is None
                           else constant_hessian)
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
        for con in (feet, polygon, clearance, *extra, zmp):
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
        self.soft = [problem.block(c.name) for c in (feet, polygon, zmp)
                     if c is not None and c.soft]
        self.slack_cols = np.arange(n, problem.n_var)
        self.n_eq = int(problem.equality.sum())

    def write_targets(self, ctx: TaskContext) -> None:
        """This step's targets ``t`` of every cost term, and the L2 terms' linear cost
        ``q_x`` (n,), in place."""
        for task in self.tasks:
            task.target(ctx)
        _kernels.matvec(self.neg_WJT, self.t_l2, self.qx)

    def update(self, ctx: StepKinematics) -> None:
        """The generic path's refill (:meth:`QPProblem.update`), the joints' acceleration
        bounds intersected into its box."""
        self.problem.update(ctx)
        if self.accel is not None:
            self.accel.clamp(self.lbj, self.ubj)

    def refill(self, ctx: StepKinematics) -> None:
        """Write this step's bounds and rows (the Hessian is constant, the linear term
        written with the targets; see QPProblem.update)."""
        for t, hi, lo in self.l1:
            hi[...] = t.t
            lo[...] = t.t
        box = self.box  # JointBox.fill without its per-call checks (the views are fixed)
        _kernels.joint_box(box.lower, box.upper, box.cap, ctx.joint_q, self.lbj, self.ubj)
        if self.accel is not None:
            self.accel.clamp(self.lbj, self.ubj)
        for kind, con, A, u, A2, l2 in self.rows:
            con.fill(A, u, ctx)
            if kind == "eq":
                A2[...] = u  # A2 is the lower bound here
            elif kind == "soft_eq":
                A2[...] = A
                l2[...] = u
        p = self.problem
        if self.varying:  # their J^T W J onto the constant Hessian, -J^T W t onto q_x
            Pxx = p.P[:p.n, :p.n]
            Pxx[...] = self.P_constant
            for task in self.varying:
                task.fill(ctx.tasks)
                WJ = task.w[:, None] * task.J
                Pxx += task.J.T @ WJ
                self.qx -= WJ.T @ task.t
            p.P_version += 1
        p.A_version += 1  # rows depend on the kinematics; solvers of the layer resend A
        p.updated = True


class LayoutBuilder:
    """What the layouts of a run share, and :meth:`build` of one key.

    Args:
        options, balance_options: The controller's options.
        balance: Balance is on (feet, polygon and clearance constraints, the level term).
        posture: The posture term's weight (:meth:`QPOptions.posture_weight`).
        nv: Number of step variables.
        absolute_matrix, absolute_offset: ``T`` (m, m) and ``c`` (m,) of the absolute state.
        v_of_dof: (m,) each DOF's entry of ``x``.
        box: The joint box.
        eps_idx, rest_idx: The DOFs imitated and those nobody imitates.
        feet: The feet's part of the step (read when a layout is built: its contact points
            are chosen at the first step), None for a rig without feet.
        effects: ``(frame ids (P,), weights (P,), model, data)`` of the effect pairs (the
            effect term, with the effect weight > 0), or None.
        dynamic: The dynamic balance (balance model ``"zmp"``: the CoM's motion the ZMP
            rows read, the joints' acceleration bounds), else None.
    """

    def __init__(self, options: QPOptions, balance_options: BalanceOptions, balance: bool,
                 posture: float, nv: int, absolute_matrix: np.ndarray,
                 absolute_offset: np.ndarray, v_of_dof: np.ndarray, box: JointBox,
                 eps_idx: np.ndarray, rest_idx: np.ndarray,
                 feet: BalanceStep | None, effects: tuple[Any, ...] | None = None,
                 dynamic: DynamicBalance | None = None) -> None:
        self.options, self.balance_options, self.balance = options, balance_options, balance
        self.com_history = None if dynamic is None else dynamic.history
        self.accel = None if dynamic is None else dynamic.accel
        self.posture, self.nv = posture, nv
        self.absolute_matrix, self.absolute_offset = absolute_matrix, absolute_offset
        self.v_of_dof, self.box = v_of_dof, box
        self.eps_idx, self.rest_idx = eps_idx, rest_idx
        self.feet = feet
        self.effects = effects

    def tasks(self, quiet: np.ndarray, held: tuple[int, ...] = ()) -> list[Any]:
        """The cost terms of one layout; ``quiet`` (m,) bool marks the imitated DOFs of held
        feet the subgoal wants to lift (their weight is scaled by ``held_weight``); the
        DOFs nobody imitates on the legs of feet in the air (not in ``held``) hold their
        posture with ``swing_posture``, the others with ``posture``."""
        n, k = self.nv, self.eps_idx
        cols = self.v_of_dof[k]  # the mapped DOFs' entries of x
        opt, bal = self.options, self.balance_options
        scale = np.where(quiet[k], bal.held_weight, 1.0)
        tasks: list[Any] = []
        w_rel, w_abs, w_act, w_eff = opt.weights
        if w_rel > 0 and len(k):
            tasks.append(RelativeStateTask(n, k, cols, w_rel * scale, norm=opt.norm))
        if w_abs > 0 and len(k):
            tasks.append(AbsoluteStateTask(n, k, self.absolute_matrix, self.absolute_offset,
                                           self.v_of_dof, w_abs * scale, norm=opt.norm))
        if w_act > 0 and len(k):
            tasks.append(ActionTask(n, k, cols, w_act * scale, norm=opt.norm))
        if w_eff > 0 and self.effects is not None:
            frames, w, model, data = self.effects
            tasks.append(EffectTask(n, frames, w_eff * w, model, data))
        if self.balance and bal.level > 0:
            tasks.append(LevelTask(n, bal.level))
        rest = self.rest_idx
        if self.posture > 0 and len(rest):
            w = np.full(len(rest), self.posture)
            if self.balance and self.feet is not None:
                owner = self.feet.legs.rest_foot
                w[(owner >= 0) & ~_member(owner, held)] = bal.swing_posture
            tasks.append(PostureTask(n, rest, self.v_of_dof[rest], w))
        return tasks

    def build(self, key: LayoutKey, ctx: StepKinematics) -> Layout:
        """The layout of ``key`` (:data:`LayoutKey`; built once per key by the cache)."""
        held, quiet_feet, relaxed = key
        opt, feet_part = self.options, self.feet
        feet_list = [] if feet_part is None else feet_part.feet
        constraints: list[Any] = [self.box]
        feet = polygon = clearance = None
        if self.balance and held:
            feet = StanceFeet(held, tuple(feet_list[f].rows for f in held), soft=relaxed == 2,
                              penalty=opt.penalty, name="stance_feet")
            constraints.append(feet)
        if self.balance and self.balance_options.com_support:
            # hard here (its rows already let an outside CoM come back at com_step); soft,
            # with the feet, in the relaxed layout of a step that is infeasible
            n_points = 0 if feet_part is None else len(feet_part.contacts.frames)
            rows = max(n_points, 4 if self.balance_options.line_margin > 0 else 0)
            polygon = CoMPolygon(rows, soft=relaxed > 0, penalty=opt.penalty,
                                 name="com_polygon")
            constraints.append(polygon)
        zmp = None
        if self.balance and self.com_history is not None:
            bal = self.balance_options
            n_points = 0 if feet_part is None else len(feet_part.contacts.frames)
            zmp = ZMPRows(max(n_points, 4), self.com_history, bal.com_accel_z, bal.yaw_moment,
                          penalty=opt.penalty, name="zmp")
            constraints.append(zmp)
        air = (tuple(i for i, f in enumerate(feet_part.contacts.owner) if f not in held)
               if feet_list else ())
        if self.balance and air:
            clearance = GroundClearance(air, name="ground_clearance")
            constraints.append(clearance)
        extra = _collision_constraints(opt, ctx)
        constraints += extra
        quiet = np.zeros(len(self.v_of_dof), dtype=bool)
        for i in quiet_feet:
            quiet[feet_part.legs.foot_eps[i]] = True
        tasks = self.tasks(quiet, held)
        # slacks get a unit quadratic weight: with only the linear penalty the problem is
        # nearly an LP and daqp's active set can cycle on it
        problem = QPProblem(self.nv, tasks, constraints, damping=opt.damping,
                            slack_damping=1.0, default_penalty=opt.penalty)
        varying = [t for t in tasks if getattr(t, "varying", False)]
        for t in varying:
            t.enabled = False
        problem.update(ctx)  # the constant parts (Hessian, L1 rows, slack costs), once
        constant = problem.P[:self.nv, :self.nv].copy()
        for t in varying:
            t.enabled = True
        return Layout(problem, tasks, self.box, feet, polygon, clearance, constant, extra, zmp,
                      self.accel)


def _collision_constraints(opt: QPOptions, ctx: StepKinematics) -> list[Any]:
    """The self-collision and ground constraints of the options, sized by the rows the
    step's :class:`~bodymap.control.collision_step.CollisionStep` wrote into ``ctx``."""
    out: list[Any] = []
    if opt.self_collision and len(ctx.collision_h):
        out.append(SelfCollision(len(ctx.collision_h), penalty=opt.penalty,
                                 name="self_collision"))
    if opt.ground and len(ctx.ground_h):
        out.append(AboveGround(len(ctx.ground_h), penalty=opt.penalty, name="above_ground"))
    return out


def _member(a: np.ndarray, values: Sequence[int]) -> np.ndarray:
    """``np.isin(a, values)`` for a few small integers (np.isin costs ~15 us a call here)."""
    v = set(values)
    return np.fromiter((int(x) in v for x in a), dtype=bool, count=len(a))


class LayoutCache:
    """The layouts of a run by key, each built once by ``build(key, ctx)`` on first use.

    Args:
        build: Builds the layout of a key (``ctx``: the step's kinematics, for the problem's
            constant parts), e.g. :meth:`LayoutBuilder.build`; None until :meth:`rebuild`.
    """

    def __init__(self, build: Callable[[Any, StepKinematics], Layout] | None = None) -> None:
        self._build = build
        self._layouts: dict[Hashable, Layout] = {}

    def get(self, key: Hashable, ctx: StepKinematics) -> Layout:
        """The layout of ``key`` (built now if it is new)."""
        lay = self._layouts.get(key)
        if lay is None:
            lay = self._layouts[key] = self._build(key, ctx)
        return lay

    def rebuild(self, build: Callable[[Any, StepKinematics], Layout]) -> None:
        """Build the layouts from now on with ``build`` (forgets every layout)."""
        self._build = build
        self._layouts.clear()

    def clear(self) -> None:
        """Forget every layout (what they were built from changed)."""
        self._layouts.clear()

    def __iter__(self) -> Iterator[Layout]:
        return iter(list(self._layouts.values()))

    def __len__(self) -> int:
        return len(self._layouts)
