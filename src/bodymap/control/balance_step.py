"""The feet's part of one QP step: contact points, foot phases, support polygon, held feet.

:class:`BalanceStep` ties the balance package (:mod:`bodymap.balance`) to the QP step. At a
run's first step (:meth:`BalanceStep.select`, :meth:`BalanceStep.start`) it picks the
contact points in the pose the robot stands in, the legs of each foot, the stance feet and
the ground; every step (:meth:`BalanceStep.step`) it measures each foot's lift, moves the
support polygon, advances the foot-phase planner (whose frozen
:class:`~bodymap.balance.gait.GaitDecision` the step's layout is chosen by), writes what the
balance constraints read into the step's :class:`~bodymap.control.constraints.StepKinematics`
(polygon, margin, re-entry progress, the held feet's and the airborne points' Jacobians and
targets) and returns what the step records (:class:`FeetRecord`).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from bodymap.balance import _feet_kernels, _geometry_kernels
from bodymap.balance.contacts import FootContacts, FootLegs, FootPrediction
from bodymap.balance.gait import STANCE, GaitDecision, GaitPlanner
from bodymap.balance.geometry import SupportPolygon
from bodymap.balance.options import BalanceOptions
from bodymap.balance.stance import HeldFeet, ReentryProfile, reentry_accel
from bodymap.control.constraints import StepKinematics
from bodymap.control.step_kinematics import RigKinematics

__all__ = ["BalanceStep", "FeetRecord"]


class FeetRecord(NamedTuple):
    """What the feet's part of a step records.

    Attributes:
        com_margin: Signed distance of the CoM to the support of the feet on the ground [m].
        support_margin: Its signed distance to the polygon the QP keeps it in [m] (None
            without balance).
        foot_phase: (n_feet,) int8 each foot's phase (read-only).
        foot_lift: (n_feet,) each foot's height above its ground [m].
    """

    com_margin: float
    support_margin: float | None
    foot_phase: np.ndarray
    foot_lift: np.ndarray


class BalanceStep:
    """The feet of a free-standing rig in the QP step (module doc).

    Args:
        options: The balance options.
        balance: Balance is on (otherwise the feet are only measured and recorded).
        contacts: The feet (their candidate frames added to the model).
        kin: The step's kinematics (its model and data).

    Attributes (after :meth:`select`): ``legs``, ``gait``; (after :meth:`start`)
    ``polygon``, ``decision``, ``com_accel``.
    """

    def __init__(self, options: BalanceOptions, balance: bool, contacts: FootContacts,
                 kin: RigKinematics) -> None:
        self.options = options
        self.balance = bool(balance)
        self.contacts = contacts
        self.feet = contacts.feet
        self._kin = kin
        self.legs: FootLegs | None = None
        self.gait: GaitPlanner | None = None
        self.polygon = SupportPolygon()
        # balance model "zmp": the support of every held foot (an unloading one too), which
        # the pendulum's ZMP stays in (the CoM is brought into ``polygon``)
        self.zmp_polygon = SupportPolygon() if options.model == "zmp" else None
        self._zmp_rows = np.zeros(0, dtype=np.intp)
        self.decision: GaitDecision | None = None
        self.com_accel = 1.0  # set at the first step
        self._pose: Any = None  # the pose the contacts were selected in
        self._sig: Any = None  # what the legs and the planner were made of
        self._base_from_world = False
        self._held: HeldFeet | None = None
        self._reentry: ReentryProfile | None = None
        self._foot_ground = np.zeros(0)
        self._hold: np.ndarray = np.zeros(0)
        self._rest_idx = np.zeros(0, dtype=np.intp)
        self._contact_tol = options.contact_tol  # read every step
        self._may_lift = False  # the subgoal may lift some foot (set at the first step)
        self._labels: tuple[int, ...] = ()  # the contact label each foot follows (-1: none)

    def pivot(self, angle: float) -> None:
        """The held feet that follow a contact label turn on the spot by ``angle`` [rad]
        about the vertical (the demonstrator turned by that much while standing on them)."""
        if self._held is None or self.decision is None:
            return
        for i in self.decision.held:
            if self._labels and self._labels[i] >= 0:
                self._held.turn(i, angle)

    def follow(self, labels: tuple[int, ...]) -> None:
        """Which of the demonstrator's contact labels each foot follows (n_feet,), -1 for
        none (:meth:`bodymap.balance.gait.GaitPlanner.follow`); from the next run on."""
        self._labels = tuple(int(v) for v in labels)

    # ------------------------------------------------------------------ first step
    def select(self, state: np.ndarray, base: np.ndarray | None, eps_idx: np.ndarray,
               rest_idx: np.ndarray) -> bool:
        """Pick the contact points in the pose of ``state`` on ``base`` (7,) (None: the
        identity) and, when they changed, the legs and the planner. True if the feet the QP
        is built on changed (its layouts must be rebuilt)."""
        kin, contacts = self._kin, self.contacts
        kin.forward(state, base)
        pose = (state.tobytes(), None if base is None else np.asarray(base).tobytes())
        if pose != self._pose:  # a run from where the last one started: as then
            self._pose = pose
            contacts.select(kin.data, kin.data_pred, self.options.contact_tol)
        sig = (tuple(contacts.frames), tuple(f.rows for f in self.feet), eps_idx.tobytes())
        if sig == self._sig:
            return False
        self._sig = sig
        self.legs = contacts.legs(kin.model, kin.v_of_dof, eps_idx, rest_idx)
        self.gait = GaitPlanner(self.options, contacts.owner, self.legs.affected,
                                self.legs.foot_eps, eps_idx)
        return True

    def start(self, ctx: StepKinematics, state: np.ndarray, base: np.ndarray,
              base_from_world: bool, dt: float, eps_idx: np.ndarray, lower_eps: np.ndarray,
              upper_eps: np.ndarray, rest_idx: np.ndarray, hold: np.ndarray) -> None:
        """The run's first step with the base placed at ``base`` (7,): the ground, the stance
        feet, their anchors, the re-entry profile. ``hold`` (m,) is the posture the DOFs
        nobody imitates hold (their entries ``rest_idx`` are rewritten when a phase
        changes)."""
        kin, contacts, bal = self._kin, self.contacts, self.options
        self._base_from_world = base_from_world
        self._hold, self._rest_idx = hold, rest_idx
        kin.forward(state, base)
        pts = contacts.points()
        z = contacts.heights(pts)
        ground = float(z.min())
        ctx.ground = ground
        self.com_accel = reentry_accel(bal, kin.com_height() - ground)
        self._reentry = ReentryProfile(bal.com_speed, self.com_accel, dt)
        predict = FootPrediction(kin.model, kin.data_pred, contacts, self.legs, kin.q, state,
                                 eps_idx, lower_eps, upper_eps, kin.q_of_dof, pts,
                                 math.isfinite(bal.move_threshold), kin.fill_state())
        self.gait.follow(self._labels or (-1,) * len(self.feet))
        decision = self.gait.start(z, ground, predict)
        self._may_lift = bal.lift_feet and self.gait.lifts
        self._held = HeldFeet(contacts, kin.data, bal.foot_gain, base_from_world)
        for i in range(len(self.feet)):
            self._held.anchor(i)
        # the height each foot's lift is measured from: in the kinematic world a foot
        # that stood is held (and put down again) at its own start height, which on a
        # level trunk differs between feet by a few mm (the a1's front toes stand 9 mm
        # lower than its rear ones); in physics the plane decides
        self._foot_ground = np.full(len(z), ground)
        if not base_from_world:
            st = np.array([p == STANCE for p in decision.phases])
            self._foot_ground[st] = z[st]
        self.polygon = SupportPolygon()
        ctx.foot_jacobians = np.zeros((len(self.feet), 6, kin.nv))
        ctx.contact_jacobians = np.zeros((len(contacts.frames), 6, kin.nv))
        self._configure(pts, decision)

    def _configure(self, pts: np.ndarray, decision: GaitDecision) -> None:
        """Take the gait's decision (a phase changed; rarely): the held feet, the polygon's
        vertices and the layout key, so that the step itself only refills."""
        self.decision = decision
        self._held.configure(decision.held)
        self.polygon.line_width = decision.line_width
        self.polygon.set_points(pts, decision.polygon_rows)
        if self.zmp_polygon is not None:
            self._zmp_rows = np.flatnonzero(decision.held_mask[self.contacts.owner])
            self.zmp_polygon.line_width = decision.line_width
            self.zmp_polygon.set_points(pts, self._zmp_rows)

    # ------------------------------------------------------------------ every step
    def step(self, ctx: StepKinematics, state: np.ndarray, subgoal: np.ndarray,
             com_xy: np.ndarray, contact: np.ndarray | None = None) -> FeetRecord:
        """The feet's part of one step (after the step's kinematics): lifts, phases,
        polygon and, with balance, what the balance constraints read into ``ctx``
        (``contact``: the demonstrator's contact labels of the step, or None)."""
        contacts, decision = self.contacts, self.decision
        pts = contacts.points()
        n_feet = len(self.feet)
        lift, touching = np.empty(n_feet), np.empty(n_feet, dtype=bool)  # recorded: new
        ctx.contact_z = pts[:, 2]
        _feet_kernels.foot_lift(pts, contacts.starts, self._foot_ground, self._contact_tol,
                                lift, touching)
        poly = self.polygon
        if not self.balance:
            if self._base_from_world:
                margin = self._contact_margin(touching, pts, com_xy)
            else:
                # without balance in the kinematic world nothing holds the feet on the ground
                # (the base stays where it is): the margin is to the polygon of the feet that
                # stood at the start, wherever they are now
                poly.move_points(pts, decision.polygon_rows)
                margin = poly.signed_distance(com_xy)
            return FeetRecord(margin, None, decision.phase_array, lift)
        if self._base_from_world:  # in physics the polygon moves with the feet (they slide)
            _geometry_kernels.polygon_move(pts, decision.polygon_rows, poly.index,
                                           poly.line_width, poly.vertices, poly.normals,
                                           poly.offsets)
            if self.zmp_polygon is not None:
                self.zmp_polygon.move_points(pts, self._zmp_rows)
        d, dmin, support = _support(poly, com_xy)
        gait = self.gait
        if self._may_lift and gait.advance(state, subgoal, support, com_xy, pts, lift,
                                             contact):
            for i in gait.landed:  # held where they are put down
                self._held.anchor(i, land=True)
            # the DOFs nobody imitates hold the posture they have now: pulled back to the
            # start after a weight shift they would shift it back, at full speed
            r = self._rest_idx
            self._hold[r] = state[r]
            self._configure(pts, gait.decide())
            decision = self.decision
            d, dmin, support = _support(poly, com_xy)
        margin = gait.com_margin
        ctx.margin = margin
        ctx.polygon_depth = d
        ctx.com_step = np.inf if d is None else self._reentry.step(margin - dmin)
        ctx.polygon = poly
        kin = self._kin
        model, data, lwa = kin.model, kin.data, pin.LOCAL_WORLD_ALIGNED
        held = self._held
        J = ctx.foot_jacobians
        for i, f in held.frames:
            J[i] = pin.getFrameJacobian(model, data, f, lwa)
        ctx.foot_targets = held.targets(J, pts)
        Jc = ctx.contact_jacobians
        frames = contacts.frames
        for k in decision.air_points:
            Jc[k] = pin.getFrameJacobian(model, data, frames[k], lwa)
        # the margin recorded is to the polygon of the feet on the ground (within
        # contact_tol), whatever the controller holds
        if touching.tobytes() == decision.stance_bytes:
            com_margin = support
        else:
            com_margin = self._contact_margin(touching, pts, com_xy)
        return FeetRecord(com_margin, support, decision.phase_array, lift)

    def _contact_margin(self, touching: np.ndarray, pts: np.ndarray,
                        com_xy: np.ndarray) -> float:
        """Signed distance of the CoM to the hull of the feet on the ground (positive inside)."""
        # the hull of the touching points as they are now (one kernel call); no contact
        # forces in the kinematic world: only the held feet carry the robot there (a
        # swinging foot skimming the ground does not)
        return _geometry_kernels.touching_hull_distance(
            touching, self.decision.held_mask, not self._base_from_world, self.contacts.owner,
            pts, float(com_xy[0]), float(com_xy[1]))


def _support(poly: SupportPolygon, com_xy: np.ndarray) -> tuple[Any, float, float]:
    """``(depths (h,) of the CoM inside each edge or None, their min, signed distance)``
    of the CoM to the polygon [m]."""
    if not poly.n_edges:
        return None, -math.inf, poly.signed_distance(com_xy)
    d = poly.depth
    dmin, dist = _geometry_kernels.support(poly.vertices, poly.normals, poly.offsets,
                                           float(com_xy[0]), float(com_xy[1]), d)
    return d, dmin, dist
