"""A retargeted robot motion as the arrays training code reads (:class:`RobotMotion`), made
from a run in memory (:meth:`RobotMotion.from_retargeting`) or from a run folder on disk
(:meth:`RobotMotion.from_run`).

Every array is indexed by frame; the joint columns are named (``joint_names``, the URDF's
joint names in the run's DOF order, which is the order of the run's map columns as written to
its ``correspondence.toml`` and ``trace.npz``'s ``imitator_dofs``). The root quaternion is
``x, y, z, w`` (scalar last, as GMR and most RL motion libraries store it).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import ConfigError, MotionFileError, ShapeError

#: What a robot motion's files say they are.
MOTION_FORMAT = "bodymap-robot-motion/1"
#: The identity root pose's quaternion, x y z w.
_IDENTITY_XYZW = (0.0, 0.0, 0.0, 1.0)


@dataclass
class RobotMotion:
    """A robot's motion, one row per frame.

    Attributes:
        fps: Frames per second [1/s] (the run's control rate), > 0 and finite.
        root_pos: (T, 3) root link position [m], world frame, z up.
        root_rot: (T, 4) root link orientation, unit quaternion x, y, z, w (world frame).
        dof_pos: (T, m) joint positions [rad; m for prismatic joints], ``joint_names`` order.
        joint_names: (m,) the joint of each ``dof_pos`` column.
        link_positions: Optional world positions (T, 3) [m] of named links' frame origins.
        robot: The robot's name, if known.
    """

    fps: float
    root_pos: np.ndarray
    root_rot: np.ndarray
    dof_pos: np.ndarray
    joint_names: tuple[str, ...]
    link_positions: dict[str, np.ndarray] = field(default_factory=dict)
    robot: str | None = None

    def __post_init__(self) -> None:
        self.fps = float(self.fps)
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise ConfigError(f"fps={self.fps!r}; expected a finite rate > 0 [1/s]")
        self.joint_names = tuple(str(n) for n in self.joint_names)
        self.dof_pos = _array(self.dof_pos, (None, len(self.joint_names)), "dof_pos")
        T = len(self.dof_pos)
        self.root_pos = _array(self.root_pos, (T, 3), "root_pos")
        self.root_rot = _array(self.root_rot, (T, 4), "root_rot")
        if len(set(self.joint_names)) != len(self.joint_names):
            dup = sorted({n for n in self.joint_names if self.joint_names.count(n) > 1})
            raise ConfigError(f"joint_names repeat {', '.join(dup)}; expected one name per "
                              "dof_pos column")
        self.link_positions = {str(k): _array(v, (T, 3), f"link_positions[{k!r}]")
                               for k, v in self.link_positions.items()}

    @property
    def n_frames(self) -> int:
        return len(self.dof_pos)

    @property
    def times(self) -> np.ndarray:
        """(T,) the time of each frame [s], ``k / fps``."""
        return np.arange(self.n_frames) / self.fps

    def column(self, joint: str) -> np.ndarray:
        """(T,) the positions of the joint named ``joint``."""
        try:
            return self.dof_pos[:, self.joint_names.index(joint)]
        except ValueError:
            from bodymap.errors import UnknownNameError

            raise UnknownNameError("joint", joint, self.joint_names) from None

    def reordered(self, joint_names: Sequence[str]) -> RobotMotion:
        """The same motion, its ``dof_pos`` columns in the order ``joint_names`` (the same
        names, e.g. a training code's own order)."""
        if sorted(joint_names) != sorted(self.joint_names):
            raise ConfigError(f"joint order {list(joint_names)}: expected the motion's joints "
                              f"({', '.join(self.joint_names)}) in some order")
        idx = [self.joint_names.index(n) for n in joint_names]
        return RobotMotion(self.fps, self.root_pos, self.root_rot, self.dof_pos[:, idx],
                           tuple(joint_names), self.link_positions, self.robot)

    def with_links(self, model: Any, links: Sequence[str],
                   dof_names: Sequence[str] | None = None) -> RobotMotion:
        """This motion plus the world positions of ``links`` (frame origins), computed with
        ``model``'s forward kinematics (a :class:`bodymap.robot.Robot`) at every frame.
        ``dof_names``: the model's DOF name of each column (default ``joint_names``)."""
        if not links:
            return self
        if not hasattr(model, "frame_position"):
            raise ConfigError(f"link positions ({', '.join(links)}) need a URDF robot; "
                              f"{getattr(model, 'name', model)!r} is a built-in rig")
        names = tuple(dof_names) if dof_names is not None else self.joint_names
        order = [names.index(n) for n in model.dof_names] if tuple(model.dof_names) != names \
            else slice(None)
        fids = [model.frame_id(n) for n in links]
        pos = np.empty((len(links), self.n_frames, 3))
        floating = bool(getattr(model, "floating_base", False))
        for k in range(self.n_frames):
            base = np.concatenate([self.root_pos[k], self.root_rot[k]]) if floating else None
            model.update(self.dof_pos[k, order], base)
            for i, f in enumerate(fids):
                pos[i, k] = model.frame_position(f)
        if not floating:  # a fixed root: the robot stands where its root pose says
            R = _rotations(self.root_rot)
            pos = np.einsum("tij,ltj->lti", R, pos) + self.root_pos[None]
        return RobotMotion(self.fps, self.root_pos, self.root_rot, self.dof_pos,
                           self.joint_names, {**self.link_positions, **dict(zip(links, pos))},
                           self.robot)

    def allclose(self, other: RobotMotion, rtol: float = 0.0, atol: float = 0.0) -> bool:
        """Same joints in the same order, same links, arrays within tolerance (exact by
        default), same fps within ``rtol``."""
        return (self.joint_names == other.joint_names
                and self.link_positions.keys() == other.link_positions.keys()
                and abs(self.fps - other.fps) <= rtol * abs(other.fps) + atol
                and all(a.shape == b.shape and np.allclose(a, b, rtol=rtol, atol=atol)
                        for a, b in ((self.root_pos, other.root_pos),
                                     (self.root_rot, other.root_rot),
                                     (self.dof_pos, other.dof_pos),
                                     *((v, other.link_positions[k])
                                       for k, v in self.link_positions.items()))))

    # ------------------------------------------------------------------ sources
    @classmethod
    def from_retargeting(cls, r: Any, links: Sequence[str] = ()) -> RobotMotion:
        """The motion of a :class:`bodymap.retarget.files.Retargeting` (in memory, exact)."""
        base = np.asarray(r.base, dtype=float)  # (K, 7): xyz, quaternion wxyz
        motion = cls(1.0 / float(r.summary["dt"]), base[:, :3], base[:, [4, 5, 6, 3]],
                     np.asarray(r.joints, dtype=float), tuple(r.imitator.joint_names),
                     robot=r.imitator.name)
        return motion.with_links(r.imitator.model, links, r.imitator.dof_names) if links \
            else motion

    @classmethod
    def from_run(cls, folder: str | os.PathLike[str], links: Sequence[str] = ()) -> RobotMotion:
        """The motion a run folder holds (``bodymap retarget``, ``bodymap batch``).

        The joints are ``trace.npz``'s ``imitator_state`` (columns ``imitator_dofs``, named
        by the summary's URDF joint names); the root pose is ``trace.npz``'s
        ``base_position`` / ``base_orientation`` where the run recorded it (PyBullet; the
        kinematic world with the QP on a free robot), and otherwise (row 0, or runs that
        record none) ``motion.json``'s, written to 9 significant digits. A folder with
        neither (a fixed-base run of ``bodymap run``) stands at the origin.

        Raises:
            MotionFileError: the folder holds no readable ``trace.npz`` / ``summary.json``,
                or they disagree; the message names the file.
        """
        folder = Path(folder)
        trace_p, summary_p = folder / "trace.npz", folder / "summary.json"
        trace = _load_trace(trace_p)
        summary = _load_json(summary_p)
        if "imitator_state" not in trace or "t" not in trace:
            raise MotionFileError(f"{trace_p}: no imitator_state / t series; expected the "
                                  "trace of a bodymap run")
        q = np.asarray(trace["imitator_state"], dtype=float)
        K = len(q)
        dofs = tuple(str(n) for n in trace.get("imitator_dofs", ()))
        if len(dofs) != q.shape[1]:
            raise MotionFileError(f"{trace_p}: imitator_dofs names {len(dofs)} DOFs, "
                                  f"imitator_state has {q.shape[1]} columns")
        robot = summary.get("retarget", {}).get("robot", {})
        joints = tuple(robot.get("joint_names") or dofs)
        if len(joints) != len(dofs):
            raise MotionFileError(f"{summary_p}: retarget.robot.joint_names has {len(joints)} "
                                  f"names; trace.npz has {len(dofs)} DOFs")
        dt = summary.get("dt")
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise MotionFileError(f"{summary_p}: dt={dt!r}; expected the run's step [s] > 0")
        pos = np.full((K, 3), np.nan)
        rot = np.full((K, 4), np.nan)
        if "base_position" in trace and "base_orientation" in trace:
            pos[:] = trace["base_position"]
            rot[:] = trace["base_orientation"]
        missing = ~(np.isfinite(pos).all(1) & np.isfinite(rot).all(1))
        if missing.any():
            base = _motion_json_base(folder / "motion.json", K)
            if base is None:
                if robot.get("floating_base"):
                    raise MotionFileError(f"{trace_p}: no base pose recorded and no "
                                          "motion.json beside it; expected one of the two for "
                                          "a free-standing robot")
                base = np.tile([0.0, 0.0, 0.0, *_IDENTITY_XYZW], (K, 1))
            pos[missing], rot[missing] = base[missing, :3], base[missing, 3:]
        motion = cls(1.0 / float(dt), pos, rot, q, joints, robot=robot.get("name"))
        if not links:
            return motion
        from bodymap.robot import Robot

        urdf = robot.get("urdf")
        if not urdf:
            raise ConfigError(f"{summary_p}: link positions ({', '.join(links)}) need a URDF "
                              "robot; this run's robot has no URDF")
        model = Robot.from_urdf(urdf, floating_base=bool(robot.get("floating_base")))
        return motion.with_links(model, links, dofs)


def check_links(model: Any, links: Sequence[str]) -> None:
    """Raise before a run unless ``model`` (a URDF robot) has every link of ``links``."""
    if not links:
        return
    if not hasattr(model, "frame_id"):
        raise ConfigError(f"--links {','.join(links)}: link positions need a URDF robot; "
                          f"{getattr(model, 'name', model)!r} is a built-in rig")
    for n in links:
        model.frame_id(n)  # UnknownNameError listing the robot's links


def _array(v: Any, shape: tuple[int | None, ...], what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.ndim != len(shape) or any(s is not None and n != s for n, s in zip(a.shape, shape)):
        want = "(" + ", ".join("T" if s is None else str(s) for s in shape) + ")"
        raise ShapeError(f"{what} has shape {a.shape}; expected {want}")
    if not np.isfinite(a).all():
        k = int(np.argwhere(~np.isfinite(a.reshape(len(a), -1)).all(1))[0, 0])
        raise ConfigError(f"{what}: frame {k} is not finite; expected finite values")
    return a


def _rotations(xyzw: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotation matrices of unit quaternions x, y, z, w (normalised here)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(xyzw).as_matrix()


def _load_trace(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise MotionFileError(f"{path}: no such file; expected a run folder's trace.npz") from None
    except (OSError, ValueError) as e:
        raise MotionFileError(f"{path}: not a readable trace ({e}); expected a run folder's "
                              "trace.npz") from None


def _load_json(path: Path) -> dict[str, Any]:
    try:
        d = json.loads(path.read_text())
    except FileNotFoundError:
        raise MotionFileError(f"{path}: no such file; expected a run folder's "
                              f"{path.name}") from None
    except (OSError, ValueError) as e:
        raise MotionFileError(f"{path}: not readable JSON ({e})") from None
    if not isinstance(d, Mapping):
        raise MotionFileError(f"{path}: expected a JSON object")
    return dict(d)


def _motion_json_base(path: Path, K: int) -> np.ndarray | None:
    """(K, 7) root poses (xyz, quaternion xyzw) of a run folder's ``motion.json``; None if
    there is none."""
    if not path.exists():
        return None
    d = _load_json(path)
    try:
        frames = np.asarray(d["Frames"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise MotionFileError(f"{path}: no numeric Frames; expected bodymap's "
                              "motion.json") from None
    if frames.ndim != 2 or frames.shape[0] != K or frames.shape[1] < 8:
        raise MotionFileError(f"{path}: Frames has shape {frames.shape}; expected ({K}, >= 8), "
                              "one row per trace.npz row")
    return np.column_stack([frames[:, 1:4], frames[:, 5:8], frames[:, 4:5]])


__all__ = ["MOTION_FORMAT", "RobotMotion", "check_links"]
