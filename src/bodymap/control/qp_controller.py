r"""The QP controller: every control step minimises a weighted induced metric under joint
limits, velocity bounds and balance.

Decision variable: ``x`` (n,), the motion of one step in Pinocchio's velocity order: the
joint displacements ``dq`` [rad], preceded for a free-standing rig by the base's free-flyer
motion (6: linear [m] then angular [rad], base frame). Cost, with ``E = diag(eps)`` the
paper's corrective term (eq. 6) and ``g`` the gain towards the subgoal:

.. math::

    w_{rel} \| E(dq - g(S_{sub} - S)) \| + w_{abs} \| E(T dq - g(S^{abs}_{sub} - S^{abs})) \|
    + w_{act} \| E(dq - A_{target}) \| + \tfrac{\lambda}{2} \|x\|^2

in squared L2 (``norm="l2"``, a smooth QP; each term then carries a factor 1/2) or in L1
(``norm="l1"``, the paper's own metric exactly, through one slack per row). ``S`` is the
imitator's relative state, ``T`` its absolute matrix (``S^abs = T S + c``), ``S_sub`` the
subgoal, ``A_target`` the induced target action (paper eqs. 3-7). Two small terms keep what
the metric leaves free in place: the DOFs with ``eps = 0`` hold their start (``posture``, as
the paper's controller holds them) and, with balance, the base turns back upright
(``level``).

Constraints (:mod:`bodymap.control.constraints`, one interface): joint limits intersected
with the velocity bound ``min(rate_limit, v_max dt)`` as a box; for a free-standing rig with
balance on, the held feet stay where they are (``J_foot x = b``, ``b`` a small correction of
drift), the CoM's horizontal projection stays in the support polygon of the stance feet
shrunk by ``margin`` (an outside CoM is brought back along a speed- and acceleration-limited
profile), and feet in the air stay above the ground.

Feet (:mod:`bodymap.balance`; wired into the step by
:class:`~bodymap.control.balance_step.BalanceStep`). A foot's contact points are the lowest
corners of its collision shapes in the pose the robot stands in at the first step (one
point: it may pivot, 3 rows; several: flat, 6 rows). Each foot is in *stance*, *unloading*
or *swing*, advanced every step by the foot-phase planner, whose frozen decision the step's
QP is built on; the held feet are kept at their anchors and an outside CoM brought back
along a limited profile. The unimitated joints of the legs in the air hold their posture
(``swing_posture``), those of the legs on the ground are nearly free (``posture``), so that
they shift the weight; the imitated ones of a foot about to lift do not imitate
(``held_weight``).

Dynamic balance (``BalanceOptions.model = "zmp"``, off by default;
:mod:`bodymap.control.zmp`): the step's ZMP (linear inverted pendulum and centroidal
angular momentum, from the step's CoM motion and the last step's) and its capture point
stay inside the support of the held feet, the CoM's vertical acceleration, the yaw moment
and the joints' accelerations are bounded; each step records its planned ``zmp_margin``.

Infeasibility never ends a run: the box is never empty (a joint outside its limits is moved
back at full speed), the polygon rows are soft while the CoM is being brought back, and if
the step is still infeasible it is solved again with soft feet and a soft polygon (status
``relaxed``); only if that fails too the robot stays still (status < 0). Every step's
status, slack, number of active constraints, CoM position and margins, foot phases and
heights and solve time are its :class:`~bodymap.control.step_record.StepRecord`
(:attr:`QPController.info`, hence ``trace.npz``).

The parts. :class:`QPController` only orchestrates; one step is

1. the kinematics (:class:`~bodymap.control.step_kinematics.RigKinematics`),
2. the feet: lifts, phases, polygon, held feet
   (:class:`~bodymap.control.balance_step.BalanceStep`; its decision gives the layout key),
3. the layout of that key (:mod:`bodymap.control.layouts`: a
   :class:`~bodymap.control.qp.QPProblem` built once per set of held feet with a constant
   Hessian, from the cost terms of :mod:`bodymap.control.tasks` and the constraints of
   :mod:`bodymap.control.constraints`), its targets and rows written in place,
4. the solve (:func:`bodymap.control.solvers.make_layout_solver`; a failed step solved
   again on the relaxed layout of the same feet),
5. the next state (and in the kinematic world the base) and the step's record.

The options are :class:`~bodymap.control.options.QPOptions` (cost, bounds, solver) and
:class:`~bodymap.balance.options.BalanceOptions` (feet and balance), checked once.

Solvers (:func:`bodymap.control.solvers.make_layout_solver`). ``"daqp"``, the default, is
the solver layer's fast path (one warm ``daqp.Model`` per layout, a primal check of the
answer); every other name (``"daqp-kkt"``, ``"osqp"``, ``"qpsolvers:<backend>"``) goes
through the generic layer: :meth:`QPProblem.update` and a KKT-checked solve.

Absolute target. The paper's absolute metric compares the imitator's absolute state with
``C`` applied to the demonstrator's *absolute* state, ``(T_a S^a + c_a) C``, which differs
from the imitator's absolute state at the relative subgoal, ``T S_sub + c``, unless ``C``
commutes with the two bodies' absolute matrices and offsets. The session passes the paper's
target (:meth:`bodymap.metrics.InducedMetrics.absolute_target` of the demonstration step
the subgoal comes from) as ``absolute_target=``; without it (a caller that has only the
subgoal) ``T S_sub + c`` is used, whose absolute term has the same minimiser as the
relative one when nothing binds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from bodymap.balance.contacts import FootContacts
from bodymap.balance.gait import PHASE_NAMES, GaitPlanner
from bodymap.balance.options import BalanceOptions
from bodymap.control import _kernels
from bodymap.control.balance_step import BalanceStep
from bodymap.control.collision_step import CollisionStep
from bodymap.control.constraints import JointBox, StepKinematics
from bodymap.control.layouts import Layout, LayoutBuilder, LayoutCache
from bodymap.control.options import QPOptions
from bodymap.control.qp import QPProblem
from bodymap.control.solvers import (
    DEFAULT_SOLVER,
    DAQPLayoutSolver,
    KKTLayoutSolver,
    LayoutSolution,
    make_layout_solver,
)
from bodymap.control.step_kinematics import RigKinematics
from bodymap.control.step_record import STATUS_CODES, StepRecord
from bodymap.control.tasks import TaskContext
from bodymap.control.zmp import DynamicBalance
from bodymap.effects.pairs import contact_names
from bodymap.errors import ConfigError, UnknownNameError
from bodymap.robot import match_dofs

__all__ = [
    "DEFAULT_SOLVER",
    "STATUS_CODES",
    "QPController",
    "StepRecord",
]

_NAN2 = np.full(2, np.nan)
_NAN2.setflags(write=False)
_FAILED = ("infeasible", "failed", "rejected", "max_iter", "unbounded")
_NO_STEP: Mapping[str, Any] = MappingProxyType({})  # the record before a run's first step


class QPController:
    """One QP per control step (module doc). The session's controller protocol:
    :meth:`reset`, :meth:`command`, :meth:`params`, :attr:`info`.

    Args:
        urdf_path: The imitator's URDF (an exported paper body or any robot with 1-DOF joints).
        dof_names: The run's DOF names (m,), matched to the file's joints by name (a paper
            DOF ``SEG.theta`` is the joint ``SEG_theta``).
        options: The cost, bounds and solver (:class:`~bodymap.control.options.QPOptions`).
        balance: The feet and the balance of a free-standing rig
            (:class:`~bodymap.balance.options.BalanceOptions`; default: its defaults, balance
            on for a floating base).
        floating_base: The rig stands free (Pinocchio free-flyer; the base's motion is part
            of ``x``) instead of on a mount.
        absolute_model: What defines the absolute state ``T S + c``: an object with
            ``absolute_matrix`` (m, m) and optionally ``absolute_offset`` (m,) in the run's
            DOF order (a :class:`~bodymap.body.Body` or :class:`~bodymap.robot.Robot`);
            default the URDF robot's own. Its ``feet``, if it declares them, are the default
            feet.
        effects: The map's effect pairs (:class:`bodymap.effects.EffectPair`): with an
            effect weight > 0 the effect term moves their frames towards the targets each
            :meth:`command` is given; a foot among their frames that follows a contact
            label is lifted while the label is off (:mod:`bodymap.balance.gait`).

    Attributes:
        info: The last step's :class:`~bodymap.control.step_record.StepRecord` (an empty
            mapping before a run's first step).
        last: The last step's :class:`~bodymap.control.solvers.LayoutSolution`.
        base_pose, base_command: (7,) the base pose of the step (a free-standing rig in the
            kinematic world: the pose this step reaches, which the world adopts), else None.
        start_base: (7,) the base pose of the run's first step (a free-standing rig).

    Raises:
        ConfigError: balance without a floating base, an absolute model of the wrong shape
            (the options were checked once, by their own classes).
        RobotLoadError: the URDF cannot be loaded.
        UnknownNameError: a DOF or foot name that does not exist.
        SolverError: an unknown or uninstalled solver (lists the available ones).
    """

    name = "qp"
    accepts_effects = True  # command() takes effect targets and contact labels

    def __init__(
        self,
        urdf_path: str | Path,
        dof_names: Sequence[str],
        options: QPOptions | None = None,
        balance: BalanceOptions | None = None,
        *,
        floating_base: bool = False,
        absolute_model: Any = None,
        effects: Sequence[Any] = (),
    ) -> None:
        from bodymap.robot import Robot

        opt = QPOptions() if options is None else options
        bal = BalanceOptions() if balance is None else balance
        if not isinstance(opt, QPOptions):
            raise ConfigError(f"options={opt!r}; expected a QPOptions")
        if not isinstance(bal, BalanceOptions):
            raise ConfigError(f"balance={bal!r}; expected a BalanceOptions")
        floating_base = bool(floating_base)
        on = bal.active(floating_base)
        if on and not floating_base:
            raise ConfigError("balance needs a free-standing rig (floating_base=True, "
                              "--free-base); a mounted rig cannot fall")
        self.options = opt  # read where used: checked and frozen
        self.balance_options = bal
        self.balance = on
        self.floating_base = floating_base
        self.posture = opt.posture_weight(on)  # the one place of the default's rule
        self.dof_names = tuple(dof_names)
        self.urdf_path = Path(urdf_path)
        # -- the model: our own Robot instance, with frames added at the contact points
        robot = Robot.from_urdf(self.urdf_path, floating_base=floating_base)
        self.robot = robot
        file_index = match_dofs(robot.joint_names, self.dof_names, self.urdf_path.name)
        self.n_dofs = m = len(self.dof_names)
        self._file_index = file_index
        self.nv = robot.model.nv
        self.lower = robot.lower[file_index]
        self.upper = robot.upper[file_index]
        self.velocity_limit = robot.velocity_limit[file_index]
        if absolute_model is None:
            T = robot.absolute_matrix[np.ix_(file_index, file_index)]
            c = np.zeros(m)
        else:
            T = np.asarray(absolute_model.absolute_matrix, dtype=float)
            c = np.asarray(getattr(absolute_model, "absolute_offset", np.zeros(m)), dtype=float)
            if T.shape != (m, m) or c.shape != (m,):
                raise ConfigError(f"absolute_model has absolute_matrix {T.shape} and offset "
                                  f"{c.shape}; expected ({m}, {m}) and ({m},)")
        self.absolute_matrix, self.absolute_offset = T, c
        contacts = None
        if floating_base:
            feet = bal.feet
            if feet is None:  # the body's own feet (a paper body declares them), else the robot's
                feet = tuple(getattr(absolute_model, "feet", ()) or ()) or robot.feet
            contacts = FootContacts(robot, self.urdf_path, tuple(feet))
        # the parts (the kinematics' data after the contact frames were added)
        self._kin = RigKinematics(robot.model, robot._pin_ids[file_index], floating_base)
        self._feet = (BalanceStep(bal, on, contacts, self._kin)
                      if contacts is not None and contacts.feet else None)
        self.effects = tuple(effects)
        self._effects = None
        if self.effects and opt.weights[3] > 0:
            frames = np.array([robot.frame_id(p.frame) for p in self.effects], dtype=np.intp)
            w = np.array([p.weight for p in self.effects], dtype=float)
            self._effects = (frames, w, self._kin.model, self._kin.data)
            self._kin.frames = True
        if self._feet is not None and self._effects is not None:
            self._feet.follow(_foot_labels(self.effects, [f.links for f in self._feet.feet]))
        self._layouts = LayoutCache()
        self._collide = (CollisionStep(
            robot, self_collision=opt.self_collision, ground=opt.ground,
            margin=opt.collision_margin,
            foot_frames=() if self._feet is None else tuple(f.body_frame for f in self._feet.feet))
            if opt.self_collision or opt.ground else None)
        self._task_ctx = TaskContext(m, opt.gain)
        self._levels = on and bal.level > 0  # a LevelTask reads the base's rotation
        self._solver: DAQPLayoutSolver | KKTLayoutSolver | None = None
        self._dyn = DynamicBalance.of(bal, on and self._feet is not None, m)  # model "zmp"
        # -- a run's (set by reset and the first step)
        self.dt = 0.05
        self.cap = np.zeros(m)
        self._physics = False
        self._eps_idx = self._rest_idx = np.zeros(0, dtype=np.intp)
        self._lower_eps = self._upper_eps = np.zeros(0)
        self._hold_state: np.ndarray | None = None
        self._reset_sig: Any = None
        self._box: JointBox | None = None
        self._ctx = StepKinematics(self.nv, np.zeros(m))
        self._base_from_world = False
        self._last_layout: Layout | None = None
        self.last: LayoutSolution | None = None
        self.info: Mapping[str, Any] = _NO_STEP
        self.base_pose: np.ndarray | None = None
        self.base_command: np.ndarray | None = None
        self.start_base: np.ndarray | None = None
        self._ready = False

    # ------------------------------------------------------------------ protocol
    def reset(self, dof_names: Sequence[str], eps: np.ndarray, **context: Any) -> None:
        """Prepare a run: DOF names (must be the controller's), ``eps`` (m,), and the
        session's context (``dt`` [s], ``start`` (m,), ``physics``: the world simulates
        physics, so the base pose each :meth:`command` is given is the world's, not the
        controller's own)."""
        if tuple(dof_names) != self.dof_names:
            raise ConfigError(f"the run's DOFs {tuple(dof_names)} are not the controller's "
                              f"{self.dof_names}")
        eps = np.asarray(eps, dtype=float)
        if eps.shape != (self.n_dofs,):
            raise ConfigError(f"eps has shape {eps.shape}; expected ({self.n_dofs},)")
        dt = float(context.get("dt", 0.05))
        if not (dt > 0 and math.isfinite(dt)):
            raise ConfigError(f"dt={dt!r}; expected a positive step [s]")
        opt = self.options
        self.dt = dt
        self._physics = bool(context.get("physics", False))
        self._eps_idx = np.flatnonzero(eps != 0)
        self._rest_idx = np.flatnonzero(eps == 0)
        self._lower_eps, self._upper_eps = self.lower[self._eps_idx], self.upper[self._eps_idx]
        self.cap = opt.caps(self.dof_names, self.velocity_limit, dt)  # [rad/step]
        start = context.get("start")
        self._hold_state = None if start is None else np.array(start, dtype=float)
        if self._collide is not None:  # the pairs touching in the start pose are left out
            s = (np.clip(np.zeros(self.n_dofs), self.lower, self.upper) if start is None
                 else self._hold_state)
            standing = np.empty(self.n_dofs)
            standing[self._file_index] = s  # in the robot's own DOF order
            self._collide.start(standing)
        # the fast path's models are kept across runs; a generic solver is new each run
        # (an unknown name fails now, before the run)
        if opt.solver != "daqp" or self._solver is None:
            self._solver = make_layout_solver(opt.solver, dict(opt.solver_settings), opt.check)
        # but not the warm active sets: with bounds active in a tie, where a solve starts
        # can decide the last bits of its answer, and a run must not depend on the one before
        self._solver.start_run(1.0 + float(np.max(self.cap)))
        sig = (self._eps_idx.tobytes(), self.cap.tobytes(), opt.solver)
        if sig != self._reset_sig:
            # the layouts (QPs built once) depend on these and on the contacts chosen at the
            # first step; a run like the last one keeps them
            self._reset_sig = sig
            o = self._kin.dof_of_vj  # velocity-order views of the per-DOF vectors
            # the box keeps limit_margin off each limit (never past the middle of the range)
            lm = np.minimum(opt.limit_margin, 0.5 * (self.upper - self.lower))
            self._box = JointBox(self.nv, (self.lower + lm)[o], (self.upper - lm)[o],
                                 self.cap[o], first=6 if self.floating_base else 0)
            self._layouts.rebuild(LayoutBuilder(
                opt, self.balance_options, self.balance, self.posture, self.nv,
                self.absolute_matrix, self.absolute_offset, self._kin.v_of_dof, self._box,
                self._eps_idx, self._rest_idx, self._feet, self._effects,
                self._dyn).build)
        self.base_pose = self.base_command = self.start_base = None
        self._heading: float | None = None
        self._last_layout = None
        self._ready = False
        self.info = _NO_STEP

    @property
    def rate_caps(self) -> np.ndarray:
        """Each DOF's velocity bound per step (m,) [rad/step] of the run (after ``reset``):
        ``min(rate_limit, v_max dt)``."""
        return self.cap

    def _first_step(self, state: np.ndarray, base: np.ndarray | None) -> None:
        """Place the base (kinematic world), find the ground and the stance feet."""
        self._kin.start()  # nothing of a previous run
        if not self.floating_base:
            base = None
        elif self._physics and base is None:
            raise ConfigError("a free-standing rig in a physics world: command() needs the "
                              "world's base pose (base=)")
        elif not self._physics:
            base = None  # the kinematic world's base starts where the controller places it
        self._base_from_world = base is not None
        feet = self._feet
        # base None: the identity, placed on the ground below
        if feet is not None and feet.select(state, base, self._eps_idx, self._rest_idx):
            self._layouts.clear()  # the feet the layouts hold changed
        if self.floating_base and base is None:
            base = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
            if feet is not None:  # the lowest contact geometry on the ground (standing_base's rule)
                base[2] = -feet.contacts.bottom(self._kin.data)
        self.base_pose = base
        self.start_base = None if base is None else np.array(base, dtype=float)
        if self._hold_state is None:
            self._hold_state = state.copy()
        bal = self.balance_options
        self._ctx = StepKinematics(self.nv, np.zeros(self.n_dofs), margin=bal.margin,
                                   com_step=bal.com_speed * self.dt)
        if feet is not None:
            feet.start(self._ctx, state, base, self._base_from_world, self.dt, self._eps_idx,
                       self._lower_eps, self._upper_eps, self._rest_idx, self._hold_state)
        if self._dyn is not None:
            self._dyn.start(self.dt, self._ctx.ground, feet.zmp_polygon, self._kin)
        self._ready = True

    def command(self, state: np.ndarray, subgoal: np.ndarray, target_action: np.ndarray,
                absolute_target: np.ndarray | None = None, *,
                base: np.ndarray | None = None, effect_target: np.ndarray | None = None,
                contact: np.ndarray | None = None,
                heading: float | None = None) -> np.ndarray:
        """The next joint state (m,): one QP step from ``state`` towards ``subgoal``.

        Args:
            state: (m,) the imitator's joint state [rad].
            subgoal: (m,) the current subgoal (relative target) [rad].
            target_action: (m,) the induced target action of this step [rad].
            absolute_target: (m,) absolute target; default ``T subgoal + c`` (module doc).
            base: (7,) the base pose the world observed (position [m], quaternion xyzw),
                for a free-standing rig: required in a physics world; in the kinematic world
                the pose of :attr:`base_command` handed back (default: the same).
            effect_target: (P, 3) the effect pairs' world targets [m] (the effect term's;
                None: the frames hold where they are).
            contact: (F,) bool the demonstrator's contact labels of the subgoal's step (the
                feet that follow them), or None.
            heading: The effect targets' heading yaw [rad] of that step: the held feet that
                follow labels pivot by its change since the last step (the demonstrator
                turning on a foot), or None.

        After the call, :attr:`info` is the step's record and :attr:`base_command` (7,) the
        base pose this step reaches (a free-standing rig in the kinematic world, which
        adopts it), else None.
        """
        t_start = time.perf_counter()
        state = np.asarray(state, dtype=float)
        subgoal = np.asarray(subgoal, dtype=float)
        if not self._ready:
            self._first_step(state, base)
        kin, feet = self._kin, self._feet
        # 1. kinematics
        if self.floating_base and not self._base_from_world:
            base = self.base_pose
        elif self.floating_base and base is None:
            raise ConfigError("command() needs the world's base pose (base=) in a physics "
                              "world")
        ctx = kin.compute(self._ctx, state, base)
        # 2. the feet and the gait's decision
        com_xy = ctx.com[:2].copy() if self.floating_base else _NAN2
        if self._effects is None:
            contact = None  # (without the effect term no foot follows the labels)
        elif heading is not None and feet is not None:
            if self._heading is not None:
                feet.pivot(float(heading) - self._heading)
            self._heading = float(heading)
        rec = None if feet is None else feet.step(ctx, state, subgoal, com_xy, contact)
        if self.balance:
            held, quiet = feet.decision.key if feet is not None else ((), ())
            level = 0 if ctx.com_step == math.inf else 1
        else:
            held, quiet, level = (), (), 0
        if self._collide is not None:  # (the held feet's points need no ground rows)
            self._collide.compute(ctx, kin, state,
                                  tuple(feet.feet[f].body_frame for f in held) if held else ())
        # 3.-4. targets, layout, solve (and the relaxed layout of the same feet if it fails)
        tasks = self._task_ctx.update(
            state, subgoal, np.asarray(target_action, dtype=float), self._hold_state,
            None if absolute_target is None else np.asarray(absolute_target, dtype=float),
            kin.base_rotation if self._levels else None, effect_target)
        ctx.tasks = tasks  # (for the QP layer's calls)
        lay = self._last_layout = self._layouts.get((held, quiet, level), ctx)
        result = self._solve(lay, ctx, tasks)
        if result.status in _FAILED and (lay.feet is not None or lay.polygon is not None):
            relaxed = self._solve(self._layouts.get((held, quiet, 2), ctx), ctx, tasks)
            if relaxed.status in ("solved", "solved_inaccurate"):
                relaxed.status = "relaxed"
                result = relaxed
        # 5. the next state, the base, the record
        x = result.x
        box = self._box
        nxt, excess = _kernels.advance(state, x, kin.v_of_dof, kin.dof_of_vj, box.lower,
                                       box.upper)
        base_p = base_o = None
        if self.floating_base and not self._base_from_world:
            self.base_pose = self.base_command = kin.integrate(x)
            base_p, base_o = self.base_pose[:3], self.base_pose[3:]
        self.last = result
        dyn = self._dyn
        zmp = None if dyn is None else dyn.finish(ctx.com, ctx.com_jacobian, x, self._box.first)
        self.info = StepRecord(  # (positional: kwargs would cost a microsecond)
            None if rec is None else rec.support_margin,
            math.nan if rec is None else rec.com_margin,
            None if rec is None else rec.foot_phase, None if rec is None else rec.foot_lift,
            com_xy, base_p, base_o, STATUS_CODES[result.status], result.slack,
            max(0.0, excess),  # qp_limit_excess (JointBox.excess, in the same call)
            result.active, result.solve_time, time.perf_counter() - t_start, zmp)
        return nxt

    def _solve(self, lay: Layout, ctx: StepKinematics, tasks: TaskContext) -> LayoutSolution:
        """One layout's targets and rows for this step, solved."""
        lay.write_targets(tasks)
        solver = self._solver
        if solver.refills:
            lay.refill(ctx)  # the fast path: the arrays written in place
        else:
            lay.update(ctx)
        return solver.solve(lay.problem)

    # ------------------------------------------------------------------ reporting
    @property
    def problem(self) -> QPProblem | None:
        """The QP of the last step (its arrays hold that step's numbers)."""
        return None if self._last_layout is None else self._last_layout.problem

    @property
    def balance_step(self) -> BalanceStep | None:
        """The feet's part of the step (a free-standing rig with feet), else None."""
        return self._feet

    @property
    def gait(self) -> GaitPlanner | None:
        """The foot-phase planner (after a run's first step; a rig with feet)."""
        return None if self._feet is None else self._feet.gait

    @property
    def feet(self) -> tuple[tuple[str, ...], ...]:
        """The feet (a floating base only), each as the links it is made of."""
        return () if self._feet is None else tuple(f.links for f in self._feet.feet)

    def foot_index(self, link: str) -> int:
        """Index (in ``foot_lift``, ``foot_phase``) of the foot that link belongs to."""
        for i, links in enumerate(self.feet):
            if link in links:
                return i
        raise UnknownNameError("foot link", link, [ln for f in self.feet for ln in f])

    def params(self) -> dict[str, Any]:
        """The controller's options and codes, for the run's summary (JSON-ready)."""
        opt, bal = self.options, self.balance_options
        rl = (dict(opt.rate_limit) if isinstance(opt.rate_limit, Mapping)
              else (None if math.isinf(opt.rate_limit) else float(opt.rate_limit)))
        w_rel, w_abs, w_act, w_eff = opt.weights
        return {
            "controller": self.name, "gain": opt.gain, "rate_limit": rl,
            "rate_limit_units": "rad/step", "velocity_bound": "min(rate_limit, v_max * dt)",
            "weights": {"relative_state": w_rel, "absolute_state": w_abs, "action": w_act,
                        "effect": w_eff},
            "effects": [p.name for p in self.effects],
            "norm": opt.norm, "solver": opt.solver, "balance": self.balance,
            "margin_m": bal.margin, "floating_base": self.floating_base,
            "feet": ["+".join(f) for f in self.feet], "damping": opt.damping,
            "penalty": opt.penalty, "posture": self.posture, "level": bal.level,
            "com_speed_m_per_s": bal.com_speed,
            "com_accel_m_per_s2": 1.0 if self._feet is None else self._feet.com_accel,
            "lift_height_m": bal.lift_height, "line_margin_m": bal.line_margin,
            "move_threshold_m": None if math.isinf(bal.move_threshold) else bal.move_threshold,
            "swing_posture": bal.swing_posture,
            "contact_tol_m": bal.contact_tol,
            "unload_depth": bal.unload_depth, "held_weight": bal.held_weight,
            "lift_feet": bal.lift_feet, "check": opt.check, "balance_model": bal.model,
            "limit_margin_rad": opt.limit_margin,
            "self_collision": opt.self_collision, "collision_margin_m": opt.collision_margin,
            "ground": opt.ground,
            "qp_status_codes": {v: k for k, v in STATUS_CODES.items()},
            "foot_phase_codes": dict(PHASE_NAMES),
            "absolute_target": "C applied to the demonstrator's absolute state (from the session); "
                               "T @ subgoal + c when none is given",
        }


def _foot_labels(effects: Sequence[Any], feet: Sequence[tuple[str, ...]]) -> tuple[int, ...]:
    """The contact label each foot follows: the index, among the pairs' distinct contact
    points (in order of first mention, as :class:`bodymap.effects.targets.EffectTargets`
    numbers them), of the label of the pair whose frame is one of the foot's links; -1 for
    a foot no pair with a label names."""
    names = list(contact_names(effects))
    labels = []
    for links in feet:
        found = [names.index(p.contact) for p in effects
                 if p.contact is not None and p.frame in links]
        labels.append(found[0] if found else -1)
    return tuple(labels)
