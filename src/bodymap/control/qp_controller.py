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

Feet (:mod:`bodymap.balance`). A foot is a rigid body carrying contact links; its contact
points are the lowest corners of its collision shapes in the pose the robot stands in at the
first step (:class:`~bodymap.balance.contacts.FootContacts`; one point: it may pivot, 3 rows;
several: flat, 6 rows). Each foot has a phase: *stance* (held, in the polygon), *unloading*
(still held, out of the polygon) and *swing* (free), advanced every step by the foot-phase
planner (:class:`~bodymap.balance.gait.GaitPlanner`: which feet are wanted up, unloaded,
released, landed, put down again when the CoM leaves the support), whose frozen
:class:`~bodymap.balance.gait.GaitDecision` the step's QP is built on (held, stance and
quiet feet, the polygon's points, the layout key); the legs of quiet feet do not imitate
(``held_weight``). The held feet are kept at their anchors and an outside CoM brought back
along a limited profile (:mod:`bodymap.balance.stance`). The unimitated joints
of the legs in the air hold their posture (``swing_posture``); those of the legs on the
ground are nearly free (``posture``), so that they shift the weight.

Infeasibility never ends a run: the box is never empty (a joint outside its limits is moved
back at full speed), the polygon rows are soft while the CoM is being brought back, and if
the step is still infeasible it is solved again with soft feet and a soft polygon (status
``relaxed``); only if that fails too the robot stays still (status < 0). Every step's
status, slack, number of active constraints, CoM position and margins, foot phases and
heights and solve time go into :attr:`QPController.info` (hence ``trace.npz``).

Cost terms and layouts. Each term of the cost is a small task class
(:mod:`bodymap.control.tasks`: relative state, absolute state, action, level, posture), with
a constant Jacobian and weights and a target computed from the step's
:class:`~bodymap.control.tasks.TaskContext`. Each layout (a set of held feet; rebuilt only
when a phase changes, :mod:`bodymap.control.layouts`) is a
:class:`bodymap.control.qp.QPProblem` built once with a constant Hessian; each step writes
only the targets and linear term, the bounds and the constraint rows into its arrays.
The options are :class:`~bodymap.control.options.QPOptions` (cost, bounds, solver) and
:class:`~bodymap.balance.options.BalanceOptions` (feet and balance), checked once.

Solvers. ``"daqp"`` (the default) is a fast path: each layout's arrays go to one
``daqp.Model`` kept alive (warm active set within a run, a cold retry if the warm one
fails); the answer is checked for primal feasibility. Every other name of
:func:`bodymap.control.solvers.make_solver` (``"osqp"`` kept alive, ``"daqp-kkt"`` for the
layer's daqp with its full KKT check, ``"qpsolvers:<backend>"``) goes through the generic
layer: :meth:`QPProblem.update` and a KKT-checked solve. daqp is the default because it is
the fastest on these problems and exact (its steps equal a cold daqp's and quadprog's where
those are reliable), while OSQP, first order, ends "solved_inaccurate" on the Talos balance
problem and quadprog stops short of the optimum on the nearly dependent stance rows of
straight legs (measurements: ``tools/bench_control_step.py``, docs/benchmarks.md). The
step's small-array arithmetic on the balance side runs in compiled kernels
(:mod:`bodymap.control._kernels`, :mod:`bodymap.balance._geometry_kernels`,
:mod:`bodymap.balance._feet_kernels`).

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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.balance import _feet_kernels, _geometry_kernels
from bodymap.balance.contacts import FootContacts, FootPrediction
from bodymap.balance.gait import PHASE_NAMES, STANCE, GaitDecision, GaitPlanner
from bodymap.balance.geometry import SupportPolygon
from bodymap.balance.options import BalanceOptions
from bodymap.balance.stance import HeldFeet, ReentryProfile, reentry_accel
from bodymap.control import _kernels
from bodymap.control.constraints import (
    CoMPolygon,
    GroundClearance,
    JointBox,
    StanceFeet,
    StepKinematics,
)
from bodymap.control.layouts import Layout, LayoutCache
from bodymap.control.options import QPOptions
from bodymap.control.qp import QPProblem
from bodymap.control.solvers import DEFAULT_SOLVER, DAQPLayoutSolver
from bodymap.control.tasks import (
    AbsoluteStateTask,
    ActionTask,
    ConstantTask,
    LevelTask,
    PostureTask,
    RelativeStateTask,
    TaskContext,
)
from bodymap.errors import ConfigError, UnknownNameError
from bodymap.robot import match_dofs

__all__ = [
    "DEFAULT_SOLVER",
    "STATUS_CODES",
    "QPController",
    "StepResult",
]


#: ``qp_status`` codes recorded per step (also in :meth:`QPController.params`).
STATUS_CODES: dict[str, int] = {
    "solved": 0,
    "solved_inaccurate": 1,
    "relaxed": 2,  # infeasible with hard stance feet; solved with soft feet
    "infeasible": -1,
    "max_iter": -2,
    "unbounded": -3,
    "time_limit": -4,
    "rejected": -5,
    "failed": -6,
}




@dataclass
class StepResult:
    """What one solve returned (also summarised in :attr:`QPController.info`).

    Attributes:
        x: (n,) the step (zeros when the solve failed).
        status: a key of :data:`STATUS_CODES`.
        slack: largest slack used by a soft constraint (polygon [m], feet [m]).
        active: number of active constraints (bounds and rows; slacks' own bounds excluded).
        solve_time: wall time of the solver call [s].
        iterations: solver iterations (None if unknown).
        z: the solver's full primal vector (x and slacks), None after a failure.
    """

    x: np.ndarray
    status: str
    slack: float
    active: int
    solve_time: float
    iterations: int | None = None
    z: np.ndarray | None = None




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

    Raises:
        ConfigError: balance without a floating base, an absolute model of the wrong shape
            (the options were checked once, by their own classes).
        RobotLoadError: the URDF cannot be loaded.
        UnknownNameError: a DOF or foot name that does not exist.
        SolverError: an unknown or uninstalled solver (lists the available ones).
    """

    name = "qp"

    def __init__(
        self,
        urdf_path: str | Path,
        dof_names: Sequence[str],
        options: QPOptions | None = None,
        balance: BalanceOptions | None = None,
        *,
        floating_base: bool = False,
        absolute_model: Any = None,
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
        self.gain = opt.gain
        self.posture = opt.posture_weight(on)  # the one place of the default's rule
        self.solver_name = opt.solver
        self.check = opt.check
        self.solver_settings = dict(opt.solver_settings)
        # what the balance's set-up and steps read
        self.margin = bal.margin
        self.com_speed = bal.com_speed
        self.move_threshold = bal.move_threshold
        self.contact_tol = bal.contact_tol
        self.foot_gain = bal.foot_gain
        self.lift_feet = bal.lift_feet
        self._com_accel = 1.0
        feet = bal.feet
        self.dof_names = tuple(dof_names)

        # -- the model: our own Robot instance, with frames added at the contact points
        self.urdf_path = Path(urdf_path)
        robot = Robot.from_urdf(self.urdf_path, floating_base=floating_base)
        self.robot = robot
        file_index = match_dofs(robot.joint_names, self.dof_names, self.urdf_path.name)
        m = len(self.dof_names)
        self.n_dofs = m
        model = robot.model
        self.nv = model.nv
        self._first = 6 if floating_base else 0
        pin_ids = robot._pin_ids[file_index]  # Pinocchio joint of each of our DOFs
        self._v_of_dof = np.array([model.joints[int(j)].idx_v for j in pin_ids], dtype=np.intp)
        self._q_of_dof = np.array([model.joints[int(j)].idx_q for j in pin_ids], dtype=np.intp)
        nq_of_dof = np.array([model.joints[int(j)].nq for j in pin_ids])
        self._continuous = nq_of_dof == 2
        self._any_continuous = bool(self._continuous.any())
        # joint entries of x in velocity order -> our DOF index
        self._dof_of_vj = np.argsort(self._v_of_dof)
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

        self._contacts: FootContacts | None = None
        if floating_base:
            if feet is None:  # the body's own feet (a paper body declares them), else the robot's
                feet = tuple(getattr(absolute_model, "feet", ()) or ()) or robot.feet
            self._contacts = FootContacts(robot, self.urdf_path, tuple(feet))
        self._feet = [] if self._contacts is None else self._contacts.feet
        self._model = model
        self._data = model.createData()  # after the frames were added
        self._data_pred = model.createData()  # for predicted foot positions
        self._q = pin.neutral(model)
        self._pin_ok = self._pin_contiguous()
        self._solver: Any = None
        self._daqp: DAQPLayoutSolver | None = None  # the fast path (solver "daqp")
        self._layouts = LayoutCache(self._build_layout)
        self._task_ctx = TaskContext(m, self.gain)
        self._levels = self.balance and bal.level > 0  # a LevelTask reads the base's rotation
        self._reset_sig: Any = None
        self._contact_sig: Any = None
        self._contact_pose: Any = None
        self._last_layout: Layout | None = None
        self.info: dict[str, Any] = {}
        self._ready = False

    # ------------------------------------------------------------------ set-up helpers
    def _pin_contiguous(self) -> bool:
        """True when our DOFs fill q (after the base) in order: state -> q is one slice."""
        first_q = 7 if self.floating_base else 0
        return (not self._continuous.any()
                and np.array_equal(self._q_of_dof, np.arange(first_q, first_q + self.n_dofs)))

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
        self.dt = dt
        self._physics = bool(context.get("physics", False))
        self._eps_idx = np.flatnonzero(eps != 0)
        self._lower_eps, self._upper_eps = self.lower[self._eps_idx], self.upper[self._eps_idx]
        self._eps = (eps != 0).astype(float)
        rate_limit = self.options.rate_limit
        if isinstance(rate_limit, Mapping):
            unknown = set(rate_limit) - set(self.dof_names)
            if unknown:
                raise UnknownNameError("imitator DOF (rate limit)", min(unknown),
                                       self.dof_names)
            rate = np.array([rate_limit.get(n, self.options.default_rate)
                             for n in self.dof_names])
        else:
            rate = np.full(self.n_dofs, float(rate_limit))
        self.cap = np.minimum(rate, self.velocity_limit * dt)  # [rad/step], our DOF order
        self._check_scale = 1.0 + float(np.max(self.cap))
        n = self.nv
        self._rest_idx = np.flatnonzero(self._eps == 0)
        self._all_mapped = len(self._eps_idx) == self.n_dofs
        self._level_v = np.zeros(2)
        start = context.get("start")
        self._hold_state = None if start is None else np.array(start, dtype=float)
        self._solver = None
        if self.solver_name != "daqp":
            from bodymap.control.solvers import make_solver

            name = "daqp" if self.solver_name == "daqp-kkt" else self.solver_name
            self._solver_factory = lambda: make_solver(name, **self.solver_settings)
            self._solver_factory()  # fail now, before the run, on an unknown name
        elif self._daqp is None:
            self._daqp = DAQPLayoutSolver(self.solver_settings, check=self.check,
                                          result=StepResult)
        # velocity-order views of the per-DOF vectors (joint entries of x)
        o = self._dof_of_vj
        sig = (self._eps_idx.tobytes(), self.cap.tobytes(), self.solver_name)
        if sig != self._reset_sig:
            # the layouts (QPs built once) depend on these and on the contacts chosen at the
            # first step; a run like the last one keeps them
            self._reset_sig = sig
            self._layouts.clear()
            # the box keeps limit_margin off each limit (never past the middle of the range)
            m = np.minimum(self.options.limit_margin, 0.5 * (self.upper - self.lower))
            self._box = JointBox(n, (self.lower + m)[o], (self.upper - m)[o], self.cap[o],
                                 first=self._first)
        if self._daqp is not None:
            # but not their solvers' warm active sets: with bounds active in a tie, where a
            # solve starts can decide the last bits of its answer, and a run must not depend
            # on the one before (the set-ups are kept)
            self._daqp.start_run(self._check_scale)
        self._joint_q_v = np.zeros(self.n_dofs)  # the joints in velocity order (a step's)
        self.base_pose = None
        self.base_command: np.ndarray | None = None
        self.start_base = None  # the base pose (7,) of the run's first step, set then
        self._ready = False
        self.info = {}

    def _make_tasks(self, n: int, quiet: np.ndarray,
                    held: tuple[int, ...] = ()) -> list[ConstantTask]:
        """The cost terms of one layout; ``quiet`` (m,) bool marks the imitated DOFs of held
        feet the subgoal wants to lift (their weight is scaled by ``held_weight``); the
        DOFs nobody imitates on the legs of feet in the air (not in ``held``) hold their
        posture with ``swing_posture``, the others with ``posture``."""
        k = self._eps_idx
        cols = self._v_of_dof[k]  # the mapped DOFs' entries of x
        opt, bal = self.options, self.balance_options
        scale = np.where(quiet[k], bal.held_weight, 1.0)
        tasks: list[ConstantTask] = []
        w_rel, w_abs, w_act = opt.weights
        if w_rel > 0 and len(k):
            tasks.append(RelativeStateTask(n, k, cols, w_rel * scale, norm=opt.norm))
        if w_abs > 0 and len(k):
            tasks.append(AbsoluteStateTask(n, k, self.absolute_matrix, self.absolute_offset,
                                           self._v_of_dof, w_abs * scale, norm=opt.norm))
        if w_act > 0 and len(k):
            tasks.append(ActionTask(n, k, cols, w_act * scale, norm=opt.norm))
        if self.balance and bal.level > 0:
            tasks.append(LevelTask(n, bal.level))
        rest = self._rest_idx
        if self.posture > 0 and len(rest):
            w = np.full(len(rest), self.posture)
            if self.balance and self._feet:
                owner = self._rest_foot
                w[(owner >= 0) & ~_member(owner, held)] = bal.swing_posture
            tasks.append(PostureTask(n, rest, self._v_of_dof[rest], w))
        return tasks

    def _build_layout(self, key: tuple[tuple[int, ...], tuple[int, ...], int],
                      ctx: StepKinematics) -> Layout:
        """The layout of ``key = (held feet, quiet feet, relaxed)`` (built once per key by
        the layout cache); ``relaxed``: 0 all hard, 1 soft polygon (the CoM is coming back
        into it: the progress asked may be more than the joints can give in one step), 2
        soft polygon and soft feet (a step infeasible otherwise)."""
        held, quiet_feet, relaxed = key
        constraints: list[Any] = [self._box]
        feet = polygon = None
        if self.balance and held:
            feet = StanceFeet(held, tuple(self._feet[f].rows for f in held), soft=relaxed == 2,
                              penalty=self.options.penalty, name="stance_feet")
            constraints.append(feet)
        if self.balance:
            # hard here (its rows already let an outside CoM come back at com_step); soft,
            # with the feet, in the relaxed layout of a step that is infeasible
            rows = max(len(self._contact_frames),
                       4 if self.balance_options.line_margin > 0 else 0)
            polygon = CoMPolygon(rows, soft=relaxed > 0,
                                 penalty=self.options.penalty, name="com_polygon")
            constraints.append(polygon)
        clearance = None
        air = (tuple(i for i, f in enumerate(self._contact_owner) if f not in held)
               if self._feet else ())
        if self.balance and air:
            clearance = GroundClearance(air, name="ground_clearance")
            constraints.append(clearance)
        quiet = np.zeros(self.n_dofs, dtype=bool)
        for i in quiet_feet:
            quiet[self._foot_eps[i]] = True
        tasks = self._make_tasks(self.nv, quiet, held)
        # slacks get a unit quadratic weight: with only the linear penalty the problem is
        # nearly an LP and daqp's active set can cycle on it
        problem = QPProblem(self.nv, tasks, constraints, damping=self.options.damping,
                            slack_damping=1.0, default_penalty=self.options.penalty)
        problem.update(ctx)  # the constant parts (Hessian, L1 rows, slack costs), once
        return Layout(problem, tasks, self._box, feet, polygon, clearance)

    # ------------------------------------------------------------------ kinematics
    def _fill_q(self, state: np.ndarray, base: np.ndarray | None,
                q: np.ndarray | None = None) -> None:
        """Write a state (m,) and a base pose (7,) into a Pinocchio configuration (default ours)."""
        if q is None:
            q = self._q
        if self._pin_ok:
            q[self._q_of_dof[0]:self._q_of_dof[0] + self.n_dofs] = state
        elif not self._any_continuous:
            q[self._q_of_dof] = state
        else:
            c = self._continuous
            q[self._q_of_dof[~c]] = state[~c]
            q[self._q_of_dof[c]] = np.cos(state[c])
            q[self._q_of_dof[c] + 1] = np.sin(state[c])
        if base is not None:
            q[:7] = base

    def _kinematics(self, state: np.ndarray, base: np.ndarray | None) -> StepKinematics:
        """Joint entries, and for a floating base Pinocchio's kinematics, CoM and its Jacobian."""
        ctx = self._ctx
        if self.floating_base and not self._any_continuous:
            # the base pose and the joints into q, the joints in velocity order (one call)
            ctx.joint_q = self._joint_q_v
            _kernels.set_configuration(state, base, self._q_of_dof, self._dof_of_vj, self._q,
                                       self._joint_q_v)
        elif self._pin_ok:
            ctx.joint_q = state
        else:
            ctx.joint_q = state[self._dof_of_vj]
        if self.floating_base:
            model, data = self._model, self._data
            if self._any_continuous:
                self._fill_q(state, base)
            pin.computeJointJacobians(model, data, self._q)
            pin.updateFramePlacements(model, data)
            ctx.com_jacobian = pin.jacobianCenterOfMass(model, data, False)
            ctx.com = data.com[0]
        return ctx

    def _first_step(self, state: np.ndarray, base: np.ndarray | None) -> None:
        """Place the base (kinematic world), find the ground and the stance feet."""
        self._q = pin.neutral(self._model)  # nothing of a previous run
        if not self.floating_base:
            base = None
        elif self._physics and base is None:
            raise ConfigError("a free-standing rig in a physics world: command() needs the "
                              "world's base pose (base=)")
        elif not self._physics:
            base = None  # the kinematic world's base starts where the controller places it
        self._base_from_world = base is not None
        contacts = self._contacts
        if self.floating_base and self._feet:
            self._fill_q(state, base)  # base None: the identity, placed on the ground below
            pin.framesForwardKinematics(self._model, self._data, self._q)
            pose = (state.tobytes(), None if base is None else np.asarray(base).tobytes())
            if pose != self._contact_pose:  # a run from where the last one started: as then
                self._contact_pose = pose
                contacts.select(self._data, self._data_pred, self.contact_tol)
            sig = (tuple(contacts.frames), tuple(f.rows for f in self._feet),
                   self._eps_idx.tobytes())
            if sig != self._contact_sig:
                self._contact_sig = sig
                self._layouts.clear()
                legs = contacts.legs(self._model, self._v_of_dof, self._eps_idx,
                                     self._rest_idx)
                self._legs = legs
                self._gait = GaitPlanner(self.balance_options, contacts.owner, legs.affected,
                                         legs.foot_eps, self._eps_idx)
                # what the QP's layouts read of the feet
                self._contact_frames, self._contact_owner = contacts.frames, contacts.owner
                self._foot_eps, self._rest_foot = legs.foot_eps, legs.rest_foot
        if self.floating_base and base is None:
            base = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
            if self._feet:  # the lowest contact geometry on the ground (standing_base's rule)
                base[2] = -contacts.bottom(self._data)
        self.base_pose = base
        self.start_base = None if base is None else np.array(base, dtype=float)
        if self._hold_state is None:
            self._hold_state = state.copy()
        self._ctx = StepKinematics(self.nv, np.zeros(self.n_dofs), margin=self.margin,
                                   com_step=self.com_speed * self.dt)
        if self.floating_base and self._feet:
            self._fill_q(state, base)
            pin.framesForwardKinematics(self.robot.model, self._data, self._q)
            pts = contacts.points()
            z = contacts.heights(pts)
            ground = float(z.min())
            self._ctx.ground = ground
            pin.centerOfMass(self.robot.model, self._data, self._q)
            self._com_accel = reentry_accel(self.balance_options,
                                            float(self._data.com[0][2]) - ground)
            self._reentry = ReentryProfile(self.com_speed, self._com_accel, self.dt)
            fill = ((lambda s, q: self._fill_q(s, None, q)) if self._any_continuous else None)
            predict = FootPrediction(self._model, self._data_pred, contacts, self._legs,
                                     self._q, state, self._eps_idx, self._lower_eps,
                                     self._upper_eps, self._q_of_dof, pts,
                                     math.isfinite(self.move_threshold), fill)
            decision = self._gait.start(z, ground, predict)
            self._held_feet = HeldFeet(contacts, self._data, self.foot_gain,
                                       self._base_from_world)
            for i in range(len(self._feet)):
                self._held_feet.anchor(i)
            # the height each foot's lift is measured from: in the kinematic world a foot
            # that stood is held (and put down again) at its own start height, which on a
            # level trunk differs between feet by a few mm (the a1's front toes stand 9 mm
            # lower than its rear ones); in physics the plane decides
            self._foot_ground = np.full(len(z), ground)
            if not self._base_from_world:
                st = np.array([p == STANCE for p in decision.phases])
                self._foot_ground[st] = z[st]
            self._polygon = SupportPolygon()
            self._ctx.foot_jacobians = np.zeros((len(self._feet), 6, self.nv))
            self._ctx.contact_jacobians = np.zeros((len(contacts.frames), 6, self.nv))
            self._configure(state, pts, decision)
        self._ready = True

    def _configure(self, state: np.ndarray, pts: np.ndarray, decision: GaitDecision) -> None:
        """Take the gait's decision (a phase changed; rarely): the held feet, the polygon's
        vertices and the layout key, so that the step itself only refills."""
        self._decision = decision
        self._held_feet.configure(decision.held)
        self._polygon.line_width = decision.line_width
        self._polygon.set_points(pts, decision.polygon_rows)

    def command(self, state: np.ndarray, subgoal: np.ndarray, target_action: np.ndarray,
                absolute_target: np.ndarray | None = None, *,
                base: np.ndarray | None = None) -> np.ndarray:
        """The next joint state (m,): one QP step from ``state`` towards ``subgoal``.

        Args:
            state: (m,) the imitator's joint state [rad].
            subgoal: (m,) the current subgoal (relative target) [rad].
            target_action: (m,) the induced target action of this step [rad].
            absolute_target: (m,) absolute target; default ``T subgoal + c`` (module doc).
            base: (7,) the base pose the world observed (position [m], quaternion xyzw),
                for a free-standing rig: required in a physics world; in the kinematic world
                the pose of :attr:`base_command` handed back (default: the same).

        After the call, :attr:`base_command` (7,) is the base pose this step reaches (a
        free-standing rig in the kinematic world, which adopts it), else None.
        """
        t_start = time.perf_counter()
        state = np.asarray(state, dtype=float)
        subgoal = np.asarray(subgoal, dtype=float)
        if not self._ready:
            self._first_step(state, base)
        info: dict[str, Any] = {}
        if self.floating_base:
            if self._base_from_world:
                if base is None:
                    raise ConfigError("command() needs the world's base pose (base=) in a "
                                      "physics world")
            else:
                base = self.base_pose
            ctx = self._kinematics(state, base)
            com_xy = ctx.com[:2].copy()
            if self._feet:
                self._balance_step(ctx, info, state, subgoal, com_xy)
            else:
                info["com_margin"] = math.nan
            info["com_xy"] = com_xy
        else:
            ctx = self._kinematics(state, None)
            info["com_xy"] = _NAN2
            info["com_margin"] = math.nan
        if self.balance:
            held, quiet = self._decision.key
            level = 0 if ctx.com_step == math.inf else 1
        else:
            held, quiet, level = (), (), 0
        tasks = self._task_context(state, subgoal, target_action, absolute_target)
        lay = self._layouts.get((held, quiet, level), ctx)
        lay.write_targets(tasks)
        result = self._solve(lay, ctx)
        self._last_layout = lay
        if result.status in _FAILED and (lay.feet is not None or lay.polygon is not None):
            soft = self._layouts.get((held, quiet, 2), ctx)
            soft.write_targets(tasks)
            relaxed = self._solve(soft, ctx)
            if relaxed.status in ("solved", "solved_inaccurate"):
                relaxed.status = "relaxed"
                result = relaxed
        x = result.x
        box = self._box
        nxt, excess = _kernels.advance(state, x, self._v_of_dof, self._dof_of_vj, box.lower,
                                       box.upper)
        if self.floating_base and not self._base_from_world:
            self._q = pin.integrate(self._model, self._q, x)
            self.base_pose = self.base_command = self._q[:7].copy()
            info["base_position"] = self.base_pose[:3]
            info["base_orientation"] = self.base_pose[3:]
        info["qp_status"] = STATUS_CODES[result.status]
        info["qp_slack"] = result.slack
        info["qp_limit_excess"] = max(0.0, excess)  # (JointBox.excess, in the same call)
        info["qp_active"] = result.active
        info["qp_solve_time"] = result.solve_time
        info["qp_step_time"] = time.perf_counter() - t_start
        self.info = info
        self.last = result
        return nxt

    def _balance_step(self, ctx: StepKinematics, info: dict[str, Any], state: np.ndarray,
                      subgoal: np.ndarray, com_xy: np.ndarray) -> None:
        """Feet, phases, polygon and the recorded margins of one step (a rig with feet)."""
        contacts, decision = self._contacts, self._decision
        pts = contacts.points()
        n_feet = len(self._feet)
        lift, touching = np.empty(n_feet), np.empty(n_feet, dtype=bool)  # recorded: new
        ctx.contact_z = pts[:, 2]
        _feet_kernels.foot_lift(pts, contacts.starts, self._foot_ground, self.contact_tol,
                                lift, touching)
        if not self.balance:
            if self._base_from_world:
                info["com_margin"] = self._contact_margin(touching, pts, com_xy)
            else:
                # without balance in the kinematic world nothing holds the feet on the ground
                # (the base stays where it is): the margin is to the polygon of the feet that
                # stood at the start, wherever they are now
                self._polygon.move_points(pts, decision.polygon_rows)
                info["com_margin"] = self._polygon.signed_distance(com_xy)
            info["foot_phase"] = decision.phase_array
            info["foot_lift"] = lift
            return
        poly = self._polygon
        if self._base_from_world:  # in physics the polygon moves with the feet (they slide)
            _geometry_kernels.polygon_move(pts, decision.polygon_rows, poly.index,
                                           poly.line_width, poly.vertices, poly.normals,
                                           poly.offsets)
        d, dmin, support = self._support(poly, com_xy)
        gait = self._gait
        if self.lift_feet and gait.lifts and gait.advance(state, subgoal, support, com_xy,
                                                          pts, lift):
            for i in gait.landed:  # held where they are put down
                self._held_feet.anchor(i, land=True)
            # the DOFs nobody imitates hold the posture they have now: pulled back to the
            # start after a weight shift they would shift it back, at full speed
            r = self._rest_idx
            self._hold_state[r] = state[r]
            self._configure(state, pts, gait.decide())
            decision = self._decision
            d, dmin, support = self._support(poly, com_xy)
        margin = gait.com_margin
        ctx.margin = margin
        ctx.polygon_depth = d
        ctx.com_step = np.inf if d is None else self._reentry.step(margin - dmin)
        ctx.polygon = poly
        model, data, lwa = self._model, self._data, pin.LOCAL_WORLD_ALIGNED
        held = self._held_feet
        J = ctx.foot_jacobians
        for i, f in held.frames:
            J[i] = pin.getFrameJacobian(model, data, f, lwa)
        ctx.foot_targets = held.targets(J, pts)
        Jc = ctx.contact_jacobians
        frames = contacts.frames
        for k in decision.air_points:
            Jc[k] = pin.getFrameJacobian(model, data, frames[k], lwa)
        info["support_margin"] = support
        # the margin recorded is to the polygon of the feet on the ground (within
        # contact_tol), whatever the controller holds
        if touching.tobytes() == decision.stance_bytes:
            info["com_margin"] = support
        else:
            info["com_margin"] = self._contact_margin(touching, pts, com_xy)
        info["foot_phase"] = decision.phase_array
        info["foot_lift"] = lift

    @staticmethod
    def _support(poly: SupportPolygon, com_xy: np.ndarray) -> tuple[Any, float, float]:
        """``(depths (h,) of the CoM inside each edge or None, their min, signed distance)``
        of the CoM to the polygon [m]."""
        if not poly.n_edges:
            return None, -math.inf, poly.signed_distance(com_xy)
        d = poly.depth
        dmin, dist = _geometry_kernels.support(poly.vertices, poly.normals, poly.offsets,
                                      float(com_xy[0]), float(com_xy[1]), d)
        return d, dmin, dist

    def _contact_margin(self, touching: np.ndarray, pts: np.ndarray,
                        com_xy: np.ndarray) -> float:
        """Signed distance of the CoM to the hull of the feet on the ground (positive inside)."""
        # the hull of the touching points as they are now (one kernel call); no contact
        # forces in the kinematic world: only the held feet carry the robot there (a
        # swinging foot skimming the ground does not)
        return _geometry_kernels.touching_hull_distance(touching, self._decision.held_mask,
                                               not self._base_from_world, self._contact_owner,
                                               pts, float(com_xy[0]), float(com_xy[1]))

    def _task_context(self, state: np.ndarray, subgoal: np.ndarray,
                      target_action: np.ndarray,
                      absolute_target: np.ndarray | None) -> TaskContext:
        """What this step's cost terms read (refilled in place; also ``ctx.tasks`` for the
        QP layer's calls)."""
        tasks = self._task_ctx.update(
            state, subgoal, np.asarray(target_action, dtype=float), self._hold_state,
            None if absolute_target is None else np.asarray(absolute_target, dtype=float),
            self._data.oMi[1].rotation if self._levels else None)
        self._ctx.tasks = tasks
        return tasks

    def _solve(self, lay: Layout, ctx: StepKinematics) -> StepResult:
        if self.solver_name == "daqp":
            lay.refill(ctx)
            return self._daqp.solve(lay.problem)
        p = lay.problem
        p.update(ctx)
        if self._solver is None:
            self._solver = self._solver_factory()
        sol = self._solver.solve(p)
        z = sol.z if sol.ok else None
        # slack used: the soft rows' violation at x (the layer computes it)
        slack = sol.max_slack
        return StepResult(sol.x, sol.status, slack, sol.n_active, sol.solve_time,
                          sol.iterations, z)

    # ------------------------------------------------------------------ reporting
    @property
    def problem(self) -> QPProblem | None:
        """The QP of the last step (its arrays hold that step's numbers)."""
        return None if self._last_layout is None else self._last_layout.problem

    @property
    def feet(self) -> tuple[tuple[str, ...], ...]:
        """The feet (a floating base only), each as the links it is made of."""
        return tuple(f.links for f in self._feet)

    def foot_index(self, link: str) -> int:
        """Index (in ``foot_lift``, ``foot_phase``) of the foot that link belongs to."""
        for i, f in enumerate(self._feet):
            if link in f.links:
                return i
        raise UnknownNameError("foot link", link, [ln for f in self._feet for ln in f.links])

    def params(self) -> dict[str, Any]:
        """The controller's options and codes, for the run's summary (JSON-ready)."""
        opt, bal = self.options, self.balance_options
        rl = (dict(opt.rate_limit) if isinstance(opt.rate_limit, Mapping)
              else (None if math.isinf(opt.rate_limit) else float(opt.rate_limit)))
        w_rel, w_abs, w_act = opt.weights
        return {
            "controller": self.name, "gain": opt.gain, "rate_limit": rl,
            "rate_limit_units": "rad/step", "velocity_bound": "min(rate_limit, v_max * dt)",
            "weights": {"relative_state": w_rel, "absolute_state": w_abs, "action": w_act},
            "norm": opt.norm, "solver": opt.solver, "balance": self.balance,
            "margin_m": bal.margin, "floating_base": self.floating_base,
            "feet": ["+".join(f) for f in self.feet], "damping": opt.damping,
            "penalty": opt.penalty, "posture": self.posture, "level": bal.level,
            "com_speed_m_per_s": bal.com_speed, "com_accel_m_per_s2": self._com_accel,
            "lift_height_m": bal.lift_height, "line_margin_m": bal.line_margin,
            "move_threshold_m": None if math.isinf(bal.move_threshold) else bal.move_threshold,
            "swing_posture": bal.swing_posture,
            "contact_tol_m": bal.contact_tol,
            "unload_depth": bal.unload_depth, "held_weight": bal.held_weight,
            "lift_feet": bal.lift_feet, "check": opt.check,
            "limit_margin_rad": opt.limit_margin,
            "qp_status_codes": {v: k for k, v in STATUS_CODES.items()},
            "foot_phase_codes": dict(PHASE_NAMES),
            "absolute_target": "C applied to the demonstrator's absolute state (from the session); "
                               "T @ subgoal + c when none is given",
        }


_NAN2 = np.full(2, np.nan)
_NAN2.setflags(write=False)
_FAILED = ("infeasible", "failed", "rejected", "max_iter", "unbounded")


def _member(a: np.ndarray, values: Sequence[int]) -> np.ndarray:
    """``np.isin(a, values)`` for a few small integers (np.isin costs ~15 us a call here)."""
    v = set(values)
    return np.fromiter((int(x) in v for x in a), dtype=bool, count=len(a))

