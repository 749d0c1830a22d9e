"""Forward kinematics of a whole motion at once: every frame's link poses and centre of mass.

:class:`MotionKinematics` walks a :class:`bodymap.robot.Robot`'s Pinocchio model joint by
joint (Pinocchio orders joints parents first) and composes the placements of all T frames
with one batched matrix product per joint, instead of one Pinocchio call and a Python loop
over the links per frame. The joint models handled are those the URDF parser builds for
1-DOF joints (revolute about x, y, z or any axis; continuous; prismatic) and the free-flyer
root; a model with any other joint falls back to Pinocchio frame by frame (same results).

Conventions: a root pose is position xyz [m] then the unit quaternion xyzw (normalised here);
states are (T, m) in the robot's DOF order [rad] or [m]; rotations are (…, 3, 3) world from
link, positions (…, 3) [m] in the world.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from bodymap.errors import ShapeError

__all__ = ["LinkPoses", "MotionKinematics", "MotionPoses", "motion_kinematics",
           "quat_xyzw_to_matrix"]

_KINEMATICS: weakref.WeakKeyDictionary[Any, dict[tuple[str, ...], MotionKinematics]] = (
    weakref.WeakKeyDictionary())

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]),
         "Z": np.array([0.0, 0.0, 1.0])}


class LinkPoses(NamedTuple):
    """World poses of some links over T frames.

    Attributes:
        rotation: (T, L, 3, 3) world from link.
        position: (T, L, 3) link origins in the world [m].
    """

    rotation: np.ndarray
    position: np.ndarray


class MotionPoses(NamedTuple):
    """What :meth:`MotionKinematics.poses` gives over T frames.

    Attributes:
        links: The poses of the links asked for.
        com: (T, 3) the centre of mass [m].
        joint_rotation: (T, nj, 3, 3) every Pinocchio joint's placement (world from joint).
        joint_position: (T, nj, 3) [m].
    """

    links: LinkPoses
    com: np.ndarray
    joint_rotation: np.ndarray
    joint_position: np.ndarray


def quat_xyzw_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) of quaternions (T, 4) xyzw (normalised first)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty((*q.shape[:-1], 3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def _axis_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotations by ``angle`` (T,) [rad] about the unit ``axis`` (3,) (Rodrigues)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _joint_kind(joint: Any) -> tuple[str, np.ndarray | None]:
    """``("revolute" | "prismatic" | "free", axis)`` of a Pinocchio joint model, or
    ``("other", None)`` for one this module does not compose."""
    name = joint.shortname()
    for prefix, kind in (("JointModelRUB", "revolute"), ("JointModelR", "revolute"),
                         ("JointModelP", "prismatic")):
        tail = name.removeprefix(prefix)
        if tail in _AXES:
            return kind, _AXES[tail]
    if name in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        return ("revolute" if "Revolute" in name else "prismatic"), axis / np.linalg.norm(axis)
    if name == "JointModelFreeFlyer":
        return "free", None
    return "other", None


class MotionKinematics:
    """Link poses and centre of mass of a robot over all the frames of a motion.

    Args:
        robot: A :class:`bodymap.robot.Robot`.
        links: The links to pose (default every link, :attr:`Robot.link_names` order).

    Attributes:
        links: The posed links, in the order of the pose arrays.
        vectorised: False when the model has a joint this module does not compose (then
            Pinocchio runs frame by frame).
    """

    def __init__(self, robot: Any, links: Sequence[str] | None = None) -> None:
        self.robot = robot
        model = robot.model
        self.links = tuple(robot.link_names if links is None else links)
        self._fids = [robot.frame_id(ln) for ln in self.links]
        frames = [model.frames[f] for f in self._fids]
        self._frame_joint = np.array([f.parentJoint for f in frames], dtype=np.intp)
        self._frame_R = np.array([f.placement.rotation for f in frames])
        self._frame_p = np.array([f.placement.translation for f in frames])
        dof_of_joint = {model.getJointId(jn): k for k, jn in enumerate(robot.joint_names)}
        self._plan: list[tuple[int, int, str, np.ndarray | None, int]] = []
        self.vectorised = True
        for i in range(1, model.njoints):
            kind, axis = _joint_kind(model.joints[i])
            if kind == "other" or (kind == "free" and model.parents[i] != 0):
                self.vectorised = False
            self._plan.append((i, int(model.parents[i]), kind, axis, dof_of_joint.get(i, -1)))
        self._place_R = np.array([model.jointPlacements[i].rotation for i in range(model.njoints)])
        self._place_p = np.array([model.jointPlacements[i].translation
                                  for i in range(model.njoints)])
        mass = np.array([model.inertias[i].mass for i in range(model.njoints)])
        if robot.floating_base:
            mass[0] = 0.0
        self._mass = mass
        self._lever = np.array([model.inertias[i].lever for i in range(model.njoints)])
        self._total = float(mass.sum())

    def _check(self, root: np.ndarray | None, state: np.ndarray) -> tuple[np.ndarray,
                                                                         np.ndarray | None]:
        s = np.asarray(state, dtype=float)
        if s.ndim != 2 or s.shape[1] != self.robot.n_dofs:
            raise ShapeError(f"joint positions have shape {s.shape}; expected (T, "
                             f"{self.robot.n_dofs}) for robot {self.robot.name!r}")
        if root is None:
            return s, None
        r = np.asarray(root, dtype=float)
        if r.shape != (len(s), 7):
            raise ShapeError(f"root poses have shape {r.shape}; expected ({len(s)}, 7) "
                             "(xyz [m], quaternion xyzw)")
        return s, r

    def joint_poses(self, root: np.ndarray | None, state: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
        """World placement of every Pinocchio joint over the frames: ``(R (T, nj, 3, 3),
        p (T, nj, 3))`` (joint 0: the world, or the welded root of a fixed base).

        Args:
            root: (T, 7) root poses (a floating base; None: the identity).
            state: (T, m) joint positions.
        """
        s, r = self._check(root, state)
        T = len(s)
        nj = len(self._place_R)
        R = np.empty((T, nj, 3, 3))
        p = np.empty((T, nj, 3))
        R[:, 0] = np.eye(3)
        p[:, 0] = 0.0
        for i, parent, kind, axis, dof in self._plan:
            Rp, pp = R[:, parent], p[:, parent]
            Rj = Rp @ self._place_R[i]
            pj = pp + Rp @ self._place_p[i]
            if kind == "free":
                if r is not None:
                    pj = pj + np.einsum("tij,tj->ti", Rj, r[:, :3])
                    Rj = Rj @ quat_xyzw_to_matrix(r[:, 3:])
            elif kind == "revolute":
                Rj = Rj @ _axis_rotation(axis, s[:, dof])
            elif kind == "prismatic":
                pj = pj + np.einsum("tij,j->ti", Rj, axis) * s[:, dof, None]
            R[:, i], p[:, i] = Rj, pj
        return R, p

    def _pinocchio_frames(self, root: np.ndarray | None, state: np.ndarray) -> MotionPoses:
        robot = self.robot
        model, data = robot.model, robot.model.createData()
        T, nj = len(state), model.njoints
        R = np.empty((T, len(self._fids), 3, 3))
        p = np.empty((T, len(self._fids), 3))
        Rj = np.empty((T, nj, 3, 3))
        pj = np.empty((T, nj, 3))
        com = np.empty((T, 3))
        for t in range(T):
            q = robot.to_q(state[t], None if root is None else root[t])
            pin.framesForwardKinematics(model, data, q)
            for k, f in enumerate(self._fids):
                R[t, k] = data.oMf[f].rotation
                p[t, k] = data.oMf[f].translation
            for i in range(nj):
                Rj[t, i] = data.oMi[i].rotation
                pj[t, i] = data.oMi[i].translation
            robot.update(state[t], None if root is None else root[t])
            com[t] = robot.com()
        return MotionPoses(LinkPoses(R, p), com, Rj, pj)

    def poses(self, root: np.ndarray | None, state: np.ndarray) -> MotionPoses:
        """The link poses of :attr:`links`, the centre of mass (T, 3) [m] and the joint
        placements over the frames (:class:`MotionPoses`).

        The centre of mass is the whole robot's (for a fixed base with the mass welded to
        the world, as :meth:`bodymap.robot.Robot.com`).
        """
        s, r = self._check(root, state)
        if not self.vectorised:
            return self._pinocchio_frames(r, s)
        Rj, pj = self.joint_poses(r, s)
        Rf = Rj[:, self._frame_joint] @ self._frame_R
        pf = pj[:, self._frame_joint] + np.einsum("tkij,kj->tki", Rj[:, self._frame_joint],
                                                  self._frame_p)
        if self._total > 0:
            x = pj + np.einsum("tkij,kj->tki", Rj, self._lever)
            com = np.einsum("k,tki->ti", self._mass, x) / self._total
        else:
            com = np.zeros((len(s), 3))
        return MotionPoses(LinkPoses(Rf, pf), com, Rj, pj)


def motion_kinematics(robot: Any, links: Sequence[str]) -> MotionKinematics:
    """The :class:`MotionKinematics` of ``robot`` for ``links``, built once per robot object
    (its model is not changed after loading)."""
    per = _KINEMATICS.setdefault(robot, {})
    key = tuple(links)
    kin = per.get(key)
    if kin is None:
        if len(per) >= 8:
            per.pop(next(iter(per)))
        kin = per[key] = MotionKinematics(robot, key)
    return kin
