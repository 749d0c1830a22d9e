"""The collision part of a control step: which link pairs are close and which links are low,
linearised into the rows of :class:`~bodymap.control.constraints.SelfCollision` and
:class:`~bodymap.control.constraints.AboveGround`.

Every step, after the kinematics (Pinocchio's joint placements and WORLD joint Jacobians of
the step's configuration), :class:`CollisionStep` asks the rig's
:class:`~bodymap.collision.CollisionModel`

* for the signed distances of the candidate pairs within ``activation`` of the margin (the
  broad phase leaves the others out), and keeps the :attr:`CollisionStep.pair_rows` closest;
* for the ground points (those that may become a shape's lowest when it turns: a foot's
  corners, not only the one lowest now) of the shapes reaching below ``activation`` above
  the ground, and keeps the :attr:`CollisionStep.ground_rows` lowest;

and writes their rows into :class:`~bodymap.control.constraints.StepKinematics`
(``collision_G/h``, ``ground_G/h``): a fixed number of rows each, unused ones neutral, so
that the layouts' QPs keep their shape. A point ``p`` on the body of joint ``j`` moves at
``J_p x = (J_lin - [p]_x J_ang) x`` (the WORLD Jacobian's columns of the joints supporting
``j``); a pair's distance changes at ``n^T (J_b(p_b) - J_a(p_a)) x`` (first order: the
witness points stay, the normal turns with the links).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.collision import CollisionModel
from bodymap.control import _collision_kernels
from bodymap.control.constraints import StepKinematics
from bodymap.errors import ConfigError

__all__ = ["CollisionStep"]


def support_columns(model: pin.Model) -> np.ndarray:
    """(njoints, nv): 1 where velocity column c moves joint j's body (a joint on its path
    from the root, j included), else 0."""
    S = np.zeros((model.njoints, model.nv))
    for j in range(1, model.njoints):
        S[j] = S[model.parents[j]]
        jm = model.joints[j]
        S[j, jm.idx_v:jm.idx_v + jm.nv] = 1.0
    return S


class CollisionStep:
    """Self-collision and ground rows of each control step (module doc).

    Args:
        robot: The rig's :class:`~bodymap.robot.Robot` (the controller's: its model is the
            one the step's kinematics are computed with).
        self_collision: Write self-collision rows.
        ground: Write ground rows (a free-standing rig).
        margin: Distance kept between two links [m].
        pair_rows: K, the number of self-collision rows.
        ground_rows: K, the number of ground rows.
        activation: Pairs closer than ``margin + activation`` and links lower than
            ``activation`` above the ground get rows [m].
        ground_height: The ground's height [m].
        clearance: Points of links other than the feet are kept this far above the ground
            [m] (what the first-order rows miss of a fast-turning link's fall, a few mm).
        foot_frames: The frames of the feet's bodies (their points get no clearance: a foot
            lands on the ground).

    Attributes:
        model: The :class:`~bodymap.collision.CollisionModel` (after :meth:`start`).
        last_distances: The last step's pairs (a :class:`~bodymap.collision.PairDistances`).
        last_lowest: The last step's ground points: ``(points (k, 3), joints (k,))``.
    """

    def __init__(self, robot: Any, *, self_collision: bool, ground: bool, margin: float,
                 pair_rows: int = 16, ground_rows: int = 24, activation: float = 0.05,
                 ground_height: float = 0.0, clearance: float = 0.003,
                 foot_frames: tuple[int, ...] = ()) -> None:
        if ground and not robot.floating_base:
            raise ConfigError("ground (--ground) keeps a free-standing robot's links above the "
                              "ground; this rig is mounted (use a free base)")
        self.robot = robot
        self.self_collision = bool(self_collision)
        self.ground = bool(ground)
        self.margin = float(margin)
        self.activation = float(activation)
        self.ground_height = float(ground_height)
        self.pair_rows = int(pair_rows) if self_collision else 0
        self.ground_rows = int(ground_rows) if ground else 0
        nv = robot.model.nv
        self._S = support_columns(robot.model)
        self._skip = np.zeros(robot.model.njoints, dtype=bool)
        self._frame_joint = [int(f.parentJoint) for f in robot.model.frames]
        self._lift = np.full(robot.model.njoints, float(clearance))  # per joint
        for f in foot_frames:
            self._lift[self._frame_joint[f]] = 0.0
        self._order = np.arange(max(self.pair_rows, self.ground_rows), dtype=np.int64)
        self._G = np.zeros((self.pair_rows, nv))
        self._h = np.full(self.pair_rows, np.inf)
        self._Gg = np.zeros((self.ground_rows, nv))
        self._hg = np.full(self.ground_rows, np.inf)
        self.model: CollisionModel | None = None
        self._standing: bytes | None = None
        self.last_distances: Any = None
        self.last_lowest: Any = None

    def start(self, standing: np.ndarray) -> None:
        """A run starts in ``standing`` (m,) (the robot's DOF order): the pairs touching in
        it are left out (:mod:`bodymap.collision.pairs`; found once per pose, cached)."""
        s = np.asarray(standing, dtype=float)
        key = s.tobytes()
        if self.model is None or key != self._standing:
            self.model = CollisionModel(self.robot, s)
            self._standing = key

    def compute(self, ctx: StepKinematics, kin: Any, state: np.ndarray,
                held: tuple[int, ...] = ()) -> None:
        """This step's rows into ``ctx`` (after :meth:`RigKinematics.compute`; a mounted rig's
        joint Jacobians are computed here). ``held``: the frames of the feet held on the
        ground this step, whose points get no ground rows (their stance rows keep them
        where they are; rows of both would be redundant, which the solver does not
        like)."""
        cm = self.model
        assert cm is not None, "CollisionStep.start before the first step"
        data = kin.data
        if not kin.floating_base:  # the kinematics computed nothing for a mounted rig
            kin.fill_q(state, None)
            pin.computeJointJacobians(kin.model, data, kin.q)
        cm.place(data)
        J = data.J
        if self.pair_rows:
            d = self.last_distances = cm.nearest(self.pair_rows, self.margin + self.activation)
            order = self._order[:len(d.distance)]
            _collision_kernels.pair_rows(J, self._S, order, len(order), d.joint_a, d.joint_b,
                                         d.point_a, d.point_b, d.normal, d.distance,
                                         self.margin, self._G, self._h)
        if self.ground_rows:
            top = self.ground_height + self.activation
            skip = self._skip
            skip[:] = False
            for f in held:
                skip[self._frame_joint[f]] = True
            points, joints = self.last_lowest = cm.ground_points(self.ground_rows, top,
                                                                 skip=skip)
            order = self._order[:len(joints)]
            _collision_kernels.ground_point_rows(J, self._S, order, len(order), joints,
                                                 points, self.ground_height, self._lift,
                                                 self._Gg, self._hg)
        ctx.collision_G, ctx.collision_h = self._G, self._h
        ctx.ground_G, ctx.ground_h = self._Gg, self._hg

    def closest(self) -> float:
        """The last step's smallest pair distance [m] (``inf``: none within reach)."""
        d = self.last_distances
        return math.inf if d is None or not len(d.distance) else float(d.distance.min())
