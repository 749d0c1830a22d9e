"""Any URDF robot as an imitator: a Pinocchio model with bodymap's names, limits and order.

A :class:`Robot` wraps a Pinocchio model of a URDF file and speaks bodymap's language:

* **DOFs** are the file's 1-DOF joints (revolute, continuous, prismatic) in *PyBullet's
  order*: a depth-first walk from the root link, children in the order their joints appear
  in the file. This is also the order of ``getJointInfo`` over the non-fixed joints, so a
  state vector means the same thing to the control model and to the simulated world.
  Pinocchio orders sibling sub-trees alphabetically by joint name instead (urdfdom keeps
  joints in a sorted map): for the a1 (file order FR, FL, RR, RL) the two differ.
* A **state** is an array of shape (m,), one value per DOF, [rad] or [m]. A floating-base
  robot also has a **base pose**, an array of shape (7,): position xyz [m] in the world,
  then the unit quaternion xyzw of the root link (PyBullet's and Pinocchio's convention).
* **Velocity-space quantities** (Jacobian columns) follow the same order: for a fixed base
  the m DOFs; for a floating base first the 6 free-flyer velocities of Pinocchio (linear,
  then angular, in the root link's frame), then the m DOFs; ``nv`` of them.
* **Absolute state** (DESIGN.md §4): the sum of the joint angles along the path to the root
  over joints whose axes are parallel in the reference (zero) pose, ``absolute_state(s) =
  T @ s`` with the constant matrix :attr:`Robot.absolute_matrix`.

Kinematics is computed once per state by :meth:`Robot.update`; the queries after it
(:meth:`Robot.frame_position`, :meth:`Robot.com`, :meth:`Robot.com_jacobian`,
:meth:`Robot.frame_jacobian`) only read or finish what the update left in Pinocchio's data.

The file's tree, joint types and limits are read by :func:`bodymap.urdf_reader.read_urdf`
(yourdfpy); Pinocchio builds the kinematic model from the same file.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from bodymap.errors import ConfigError, RobotLoadError, ShapeError, UnknownNameError
from bodymap.fileio import parsed
from bodymap.native_output import quiet_native_output
from bodymap.urdf_reader import (
    DEFAULT_EFFORT_LIMIT,
    DEFAULT_VELOCITY_LIMIT,
    UrdfJoint,
    UrdfPhysicsError,
    UrdfTree,
    limit_or_default,
    read_urdf,
    read_urdf_tree,
)

__all__ = [
    "DEFAULT_EFFORT_LIMIT",
    "DEFAULT_VELOCITY_LIMIT",
    "NEUTRAL_BASE",
    "Robot",
    "UrdfJoint",
    "pybullet_data_path",
    "read_urdf_tree",
]

log = logging.getLogger(__name__)

#: The identity base pose: position (0, 0, 0) [m], quaternion xyzw (0, 0, 0, 1).
NEUTRAL_BASE = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])

_MOVABLE = ("revolute", "continuous", "prismatic")
_URDF_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_PARALLEL_TOL = 1e-6  # 1 - |cos| below which two joint axes count as parallel


def match_dofs(joint_names: Sequence[str], dof_names: Sequence[str], what: str) -> np.ndarray:
    """Index into ``joint_names`` of each DOF, one-to-one (intp array, DOF order).

    A DOF matches the joint of the same name or, for a paper DOF ``SEG.angle``, the joint
    ``SEG_angle`` (the URDF export's name).

    Raises:
        UnknownNameError: a DOF with no joint (lists the file's joints).
        ConfigError: the DOFs do not cover the joints one-to-one.
    """
    index = {n: i for i, n in enumerate(joint_names)}
    out = []
    for d in dof_names:
        k = index.get(d)
        if k is None and "." in d:
            seg, _, angle = d.rpartition(".")
            k = index.get(f"{seg}_{angle}")
        if k is None:
            raise UnknownNameError(f"joint of {what}", d, joint_names)
        out.append(k)
    if len(out) != len(joint_names) or len(set(out)) != len(out):
        raise ConfigError(f"{what}: the DOFs ({', '.join(dof_names)}) do not match the file's "
                          f"movable joints one-to-one ({', '.join(joint_names)})")
    return np.array(out, dtype=np.intp)


def pybullet_data_path(rel: str | os.PathLike[str]) -> Path:
    """Absolute path of a file shipped with ``pybullet_data`` (e.g. ``"a1/a1.urdf"``).

    Raises:
        RobotLoadError: the file is not in ``pybullet_data``.
    """
    import pybullet_data

    root = Path(pybullet_data.getDataPath())
    path = root / rel
    if not path.is_file():
        raise RobotLoadError(f"{rel} is not in pybullet_data ({root})")
    return path


def _parser_reasons(text: str) -> list[str]:
    """The ``Error: ...`` lines of urdfdom's output, without the source locations."""
    return [line.strip()[len("Error:"):].strip() for line in text.splitlines()
            if line.strip().startswith("Error:")]


def _build_model(path: Path, floating_base: bool) -> pin.Model:
    try:
        with quiet_native_output() as said:
            if floating_base:
                model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
            else:
                model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:  # Pinocchio raises ValueError / RuntimeError
        reasons = _parser_reasons("".join(said))
        try:
            joints = read_urdf(path).joints
        except RobotLoadError:
            joints = ()
        odd = [f"joint {j.name!r} has type {j.type!r}" for j in joints if j.type not in _URDF_TYPES]
        msg = f"Pinocchio cannot load URDF {path}: {exc}"
        if reasons:
            msg += " Parser: " + "; ".join(reasons) + "."
        if odd:
            msg += (" Not URDF joint types (PyBullet accepts 'spherical', Pinocchio and URDF do"
                    " not): " + ", ".join(odd) + ".")
        raise RobotLoadError(msg) from exc
    noise = "".join(said).strip()
    if noise:
        log.warning("Pinocchio on %s: %s", path, noise)
    return model


def _welded_mass(model: pin.Model, floating_base: bool) -> tuple[float, float, np.ndarray]:
    """Mass welded to the world by a fixed base, which Pinocchio's CoM leaves out: ``(its mass
    [kg], the moving links' share of the total, its moment / total (3,) [m])``."""
    fixed = model.inertias[0]
    fixed_mass = 0.0 if floating_base else float(fixed.mass)
    moving = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
    total = moving + fixed_mass
    if not total > 0:
        return fixed_mass, 1.0, np.zeros(3)
    return fixed_mass, moving / total, fixed_mass * np.asarray(fixed.lever) / total


def _parent_indices(link_names: Sequence[str], tree: UrdfTree) -> np.ndarray:
    """Index of each link's parent link in ``link_names`` (-1 for the root)."""
    parent_of = {j.child: j.parent for j in tree.joints}
    index = {ln: k for k, ln in enumerate(link_names)}
    return np.array([index.get(parent_of.get(ln, ""), -1) for ln in link_names], dtype=int)


def _lowest_leaves(link_names: Sequence[str], heights: np.ndarray,
                   leaves: Sequence[str]) -> tuple[str, ...]:
    """The leaf links lowest along up (``heights`` (k,) [m]), within 1 cm or 5 % of the
    robot's height of the lowest one."""
    leaf = np.array([ln in leaves for ln in link_names])
    tol = max(0.01, 0.05 * float(heights.max() - heights.min()))
    low = heights[leaf].min()
    return tuple(ln for ln, h, is_leaf in zip(link_names, heights, leaf)
                 if is_leaf and h <= low + tol)


# ---------------------------------------------------------------------------- Robot

def _matrix(J: np.ndarray, rows: int) -> np.ndarray:
    """Pinocchio's Jacobian ``J`` as a (rows, nv) matrix: with one velocity coordinate
    its binding returns a 1-D (rows,) vector."""
    return J if J.ndim == 2 else J.reshape(rows, -1)


def _model_and_tree(p: Path, floating_base: bool) -> tuple[pin.Model, UrdfTree]:
    """Pinocchio's model and the kinematic tree of a URDF file; read once per file version
    (:func:`bodymap.fileio.parsed`), so callers take a copy of the model (frames get
    added). A file the reader refuses for its physics is not handed to Pinocchio (which
    would log urdfdom's complaints about it); otherwise Pinocchio is asked first, so that
    its reasons are reported."""
    try:
        tree = read_urdf(p).tree
    except UrdfPhysicsError:
        raise
    except RobotLoadError:
        _build_model(p, floating_base)  # raises with the parser's reasons if it fails too
        raise
    return _build_model(p, floating_base), tree


class Robot:
    """A URDF robot: Pinocchio kinematics with bodymap's DOF names, order and limits.

    Build one with :meth:`Robot.from_urdf`. Attributes (all read-only by convention):

    Attributes:
        name: Robot name (the file's ``<robot name>`` unless given).
        path: The URDF file.
        floating_base: Whether the root is a free-flyer (base pose part of the configuration).
        model, data: The Pinocchio model and its data (Pinocchio's own joint order).
        dof_names: DOF names, shape (m,), in PyBullet's joint order.
        joint_names: The file's joint names of the DOFs, same order.
        joint_types: ``"revolute" | "continuous" | "prismatic"`` per DOF.
        lower, upper: Position limits, shape (m,) [rad] or [m]; ``-inf``/``inf`` for
            continuous joints.
        velocity_limit: Shape (m,) [rad/s] or [m/s], from the file;
            :data:`DEFAULT_VELOCITY_LIMIT` where it gives none, 0 or an infinite value.
        effort_limit: Shape (m,) [N m] or [N]; :data:`DEFAULT_EFFORT_LIMIT` likewise.
        defaulted_velocity, defaulted_effort: Boolean masks, shape (m,): which limits are defaults.
        link_names: Every link, in PyBullet's order (root first; PyBullet link index + 1).
        feet: Names of the contact links (see :meth:`from_urdf`).
        absolute_matrix: ``T``, shape (m, m), entries in {-1, 0, 1}; see :meth:`absolute_state`.
        absolute_offset: Zeros, shape (m,) (interface shared with :class:`bodymap.body.Body`).
        nv: Number of velocity coordinates: m, plus 6 for a floating base.
    """

    def __init__(self, path: Path, model: pin.Model, tree: UrdfTree, floating_base: bool,
                 dof_names: Sequence[str] | None, name: str | None, feet: Sequence[str] | None,
                 up: Sequence[float], default_velocity_limit: float,
                 default_effort_limit: float) -> None:
        self.path = path
        self.model = model
        self.data = model.createData()
        self.floating_base = floating_base
        self.name = name or tree.robot_name
        self.root_link = tree.root

        movable = [j for j in tree.joints if j.type in _MOVABLE]
        unsupported = [f"{j.name!r} ({j.type})" for j in tree.joints
                       if j.type not in _MOVABLE and j.type != "fixed"]
        if unsupported:
            raise RobotLoadError(
                f"URDF {path}: bodymap's Robot handles 1-DOF joints only (revolute, continuous,"
                f" prismatic; a free root via floating_base=True); found {', '.join(unsupported)}")
        self.joint_names = tuple(j.name for j in movable)
        self.joint_types = tuple(j.type for j in movable)
        m = len(movable)
        if dof_names is None:
            self.dof_names = self.joint_names
        else:
            self.dof_names = tuple(dof_names)
            if len(self.dof_names) != m:
                raise ConfigError(
                    f"dof_names has {len(self.dof_names)} names; {path.name} has {m} movable "
                    f"joints: {', '.join(self.joint_names)}")
        if len(set(self.dof_names)) != m:
            raise ConfigError(f"dof_names are not unique: {self.dof_names}")
        self._dof_index = {n: i for i, n in enumerate(self.dof_names)}
        self._joint_index = {n: i for i, n in enumerate(self.joint_names)}

        # --- index maps between bodymap's order and Pinocchio's q / v
        pin_ids = []
        for jn in self.joint_names:
            if not model.existJointName(jn):
                raise RobotLoadError(f"URDF {path}: Pinocchio has no joint {jn!r}")
            pin_ids.append(model.getJointId(jn))
        self._pin_ids = np.array(pin_ids, dtype=int)
        n_base_v = 6 if floating_base else 0
        if model.nv != n_base_v + m:
            raise RobotLoadError(f"URDF {path}: Pinocchio model has nv={model.nv}, expected "
                                 f"{n_base_v + m} ({m} 1-DOF joints)")
        self.nv = model.nv
        idx_q = np.array([model.joints[i].idx_q for i in pin_ids], dtype=int)
        idx_v = np.array([model.joints[i].idx_v for i in pin_ids], dtype=int)
        nq_j = np.array([model.joints[i].nq for i in pin_ids], dtype=int)
        self.continuous = nq_j == 2  # Pinocchio stores (cos, sin) for unbounded joints
        self._bounded = np.flatnonzero(~self.continuous)
        self._unbounded = np.flatnonzero(self.continuous)
        self._q_bounded = idx_q[self._bounded]
        self._q_cos = idx_q[self._unbounded]
        self._q_sin = self._q_cos + 1
        self._any_unbounded = bool(self._unbounded.size)
        self._state_shape = (m,)
        contiguous = m > 0 and np.array_equal(idx_q, np.arange(idx_q[0], idx_q[0] + m))
        self._q_dofs: slice | np.ndarray = slice(int(idx_q[0]), int(idx_q[0]) + m) if contiguous else idx_q
        self.idx_v = idx_v  # Pinocchio v index of each DOF
        col = np.concatenate([np.arange(n_base_v), idx_v])  # our column k = Pinocchio column col[k]
        self._col = None if np.array_equal(col, np.arange(self.nv)) else col
        self._q = pin.neutral(model)

        # --- limits
        # the file's (continuous: -inf, inf), equal to Pinocchio's lower/upperPositionLimit
        self.lower = np.array([j.lower for j in movable])
        self.upper = np.array([j.upper for j in movable])
        self.velocity_limit, self.defaulted_velocity = limit_or_default(
            np.array([j.velocity for j in movable]), default_velocity_limit)
        self.effort_limit, self.defaulted_effort = limit_or_default(
            np.array([j.effort for j in movable]), default_effort_limit)
        self.absolute_offset = np.zeros(m)

        # --- frames: every link (BODY frame), then the other frames by name
        self.link_names = tree.links
        body_frames = {f.name: k for k, f in enumerate(model.frames) if f.type == pin.FrameType.BODY}
        self._frame = {f.name: k for k, f in enumerate(model.frames)}
        self._frame.update(body_frames)  # a link name wins over a joint of the same name
        missing = [ln for ln in self.link_names if ln not in body_frames]
        if missing:
            raise RobotLoadError(f"URDF {path}: Pinocchio has no frame for links {missing}")
        self._link_fids = [body_frames[ln] for ln in self.link_names]
        self._up = np.asarray(up, dtype=float)
        if self._up.shape != (3,) or not np.linalg.norm(self._up) > 0:
            raise ConfigError(f"up must be a non-zero 3-vector, got {up!r}")
        self._up = self._up / np.linalg.norm(self._up)

        self._com_valid = False
        self._fixed_mass, self._moving_share, self._fixed_moment = _welded_mass(model,
                                                                                floating_base)
        # link_parents[k]: index of link k's parent link (-1 for the root), for drawing.
        self.link_parents = _parent_indices(self.link_names, tree)
        self._leaf_links = tuple(ln for ln in self.link_names
                                 if not any(j.parent == ln for j in tree.joints))
        self.absolute_matrix = self._compute_absolute_matrix()
        self.feet = self._choose_feet(feet)
        self._foot_fids = [self._frame[f] for f in self.feet]
        self.update(self.neutral_state())

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path: str | os.PathLike[str], floating_base: bool = False,
                  dof_names: Sequence[str] | None = None, name: str | None = None, *,
                  feet: Sequence[str] | None = None, up: Sequence[float] = (0.0, 0.0, 1.0),
                  default_velocity_limit: float = DEFAULT_VELOCITY_LIMIT,
                  default_effort_limit: float = DEFAULT_EFFORT_LIMIT) -> Robot:
        """Load a URDF file with Pinocchio.

        Args:
            path: The URDF file.
            floating_base: Attach the root link to the world with a free-flyer joint (a
                walking robot) instead of fixing it (a mounted arm).
            dof_names: Names to use for the m movable joints, in PyBullet's order (e.g.
                ``SEG.theta`` for a joint the file calls ``SEG_theta``); default the file's.
            name: Robot name; default the file's ``<robot name>``.
            feet: Contact links. Default: for a floating base, the leaf links that are lowest
                along ``up`` at the zero pose (within 1 cm or 5 % of the robot's height);
                for a fixed base, none.
            up: The world's up direction as seen in the root link's frame, used only to find
                the feet; ``(0, 1, 0)`` for a y-up file such as laikago's.
            default_velocity_limit: Used where the file gives no velocity limit, [rad/s] or [m/s].
            default_effort_limit: Used where the file gives no effort limit, [N m] or [N].

        Raises:
            RobotLoadError: missing or unreadable file, a file Pinocchio rejects (the message
                names the file and gives the parser's reasons), or joints other than 1-DOF.
            UnknownNameError: a name in ``feet`` is not a link.
            ConfigError: ``dof_names`` of the wrong length or not unique; a bad ``up``.
        """
        p = Path(path)
        if not p.is_file():
            raise RobotLoadError(f"URDF file {p} does not exist" if not p.exists()
                                 else f"URDF path {p} is not a file")
        model, tree = parsed(p, _model_and_tree, bool(floating_base))
        return cls(p, pin.Model(model), tree, floating_base, dof_names, name, feet, up,
                   float(default_velocity_limit), float(default_effort_limit))

    def _compute_absolute_matrix(self) -> np.ndarray:
        m = self.n_dofs
        model, data = self.model, self.data
        q = pin.neutral(model)
        J = _matrix(pin.computeJointJacobians(model, data, q), 6)
        axes = np.zeros((m, 3))
        revolute = np.zeros(m, dtype=bool)
        for k, (jid, iv) in enumerate(zip(self._pin_ids, self.idx_v)):
            ang = J[3:, iv]
            if np.linalg.norm(ang) > 0.5:
                revolute[k] = True
                axes[k] = ang / np.linalg.norm(ang)
        dof_of_joint = {int(j): k for k, j in enumerate(self._pin_ids)}
        T = np.eye(m)
        for i in range(m):
            if not revolute[i]:
                continue
            anc = int(model.parents[int(self._pin_ids[i])])
            while anc > 0:
                j = dof_of_joint.get(anc)
                if j is not None and revolute[j]:
                    c = float(axes[i] @ axes[j])
                    if abs(c) > 1.0 - _PARALLEL_TOL:
                        T[i, j] = math.copysign(1.0, c)
                anc = int(model.parents[anc])
        return T

    def _choose_feet(self, feet: Sequence[str] | None) -> tuple[str, ...]:
        if feet is not None:
            for f in feet:
                if f not in self.link_names:
                    raise UnknownNameError(f"link of robot {self.name!r}", f, self.link_names)
            return tuple(feet)
        if not self.floating_base:
            return ()
        self.update(self.neutral_state())
        return _lowest_leaves(self.link_names, self.link_positions() @ self._up,
                              self._leaf_links)

    # ------------------------------------------------------------------ names and vectors
    @property
    def n_dofs(self) -> int:
        """Number of DOFs m."""
        return len(self.dof_names)

    def dof_index(self, name: str) -> int:
        """Index of DOF ``name`` (or of the file's joint ``name``) in the state vector."""
        i = self._dof_index.get(name)
        if i is None:
            i = self._joint_index.get(name)
            if i is None:
                raise UnknownNameError(f"DOF of robot {self.name!r}", name, self.dof_names)
        return i

    def neutral_state(self) -> np.ndarray:
        """The URDF's zero pose, shape (m,): all joints 0 (may lie outside the limits, e.g. a1's calves)."""
        return np.zeros(self.n_dofs)

    def rest_state(self) -> np.ndarray:
        """0 clipped into each DOF's range, shape (m,) (as :meth:`bodymap.body.Body.rest_state`)."""
        return np.clip(np.zeros(self.n_dofs), self.lower, self.upper)

    def state(self, values: dict[str, float] | None = None, base: np.ndarray | None = None) -> np.ndarray:
        """A state vector from ``{dof name: value}`` on top of ``base`` (default :meth:`rest_state`)."""
        s = self.rest_state() if base is None else np.array(base, dtype=float)
        for n, v in (values or {}).items():
            s[self.dof_index(n)] = v
        return s

    def check_state(self, state: np.ndarray, what: str = "state") -> np.ndarray:
        """``state`` as a float array of shape (..., m); :class:`ShapeError` otherwise."""
        s = np.asarray(state, dtype=float)
        if s.shape[-1:] != (self.n_dofs,):
            raise ShapeError(f"{what} for robot {self.name!r} has shape {s.shape}; "
                             f"expected (..., {self.n_dofs}) (one value per DOF)")
        return s

    def clip(self, state: np.ndarray) -> np.ndarray:
        """``state`` clipped into [lower, upper], shape (..., m)."""
        return np.clip(self.check_state(state), self.lower, self.upper)

    def within_limits(self, state: np.ndarray, tol: float = 0.0) -> bool:
        s = self.check_state(state)
        return bool(np.all(s >= self.lower - tol) and np.all(s <= self.upper + tol))

    def absolute_state(self, state: np.ndarray) -> np.ndarray:
        """``T @ state`` for (m,) or ``state @ T.T`` for (n, m) arrays [rad].

        ``T[i, j]`` is 1 where revolute joint j is on the path from joint i to the root
        (i itself included) and its axis, in the zero pose, points the same way as i's;
        -1 where it points the opposite way (a rotation about -a is one about a, negated,
        so the entry does not depend on how the file happens to sign the axis); 0 otherwise.
        A prismatic DOF's absolute value is itself.
        """
        return self.check_state(state) @ self.absolute_matrix.T

    absolute = absolute_state  # the name used by bodymap.body.Body

    # ------------------------------------------------------------------ q <-> state
    def to_q(self, state: np.ndarray, base: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio configuration, shape (nq,), from a state (m,) and base pose (7,)."""
        self._fill_q(self.check_state(state), base)
        return self._q.copy()

    def from_q(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """``(state (m,), base pose (7,) or None)`` from a Pinocchio configuration (nq,)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise ShapeError(f"q for robot {self.name!r} has shape {q.shape}; expected ({self.model.nq},)")
        s = np.empty(self.n_dofs)
        s[self._bounded] = q[self._q_bounded]
        s[self._unbounded] = np.arctan2(q[self._q_sin], q[self._q_cos])
        return s, (q[:7].copy() if self.floating_base else None)

    def _fill_q(self, state: np.ndarray, base: np.ndarray | None) -> None:
        q = self._q
        if state.shape != self._state_shape:
            raise ShapeError(f"state for robot {self.name!r} has shape {state.shape}; "
                             f"expected ({self.n_dofs},)")
        if self._any_unbounded:
            q[self._q_bounded] = state[self._bounded]
            a = state[self._unbounded]
            q[self._q_cos] = np.cos(a)
            q[self._q_sin] = np.sin(a)
        else:
            q[self._q_dofs] = state  # a slice when Pinocchio's order is ours, else an index array
        if self.floating_base:
            if base is None:
                q[:7] = NEUTRAL_BASE
            else:
                q[:7] = base
                n = math.hypot(q[3], q[4], q[5], q[6])
                if abs(n - 1.0) > 1e-12:
                    q[3:7] /= n
        elif base is not None:
            raise ConfigError(f"robot {self.name!r} has a fixed base; got a base pose")

    # ------------------------------------------------------------------ kinematics
    def update(self, state: np.ndarray, base: np.ndarray | None = None) -> None:
        """Compute kinematics for a state, once; the queries below then read it.

        Args:
            state: Shape (m,) [rad] or [m], float64.
            base: Floating base only: pose (7,), position xyz [m] then quaternion xyzw
                (normalised here); default the identity. Must be None for a fixed base.
        """
        self._fill_q(np.asarray(state, dtype=float), base)
        pin.computeJointJacobians(self.model, self.data, self._q)  # forward kinematics + joint Jacobians
        pin.updateFramePlacements(self.model, self.data)
        self._com_valid = False

    @property
    def q(self) -> np.ndarray:
        """The Pinocchio configuration of the last :meth:`update` (a view; do not modify)."""
        return self._q

    def frame_id(self, name: str) -> int:
        """Pinocchio frame index of a link (or joint) name, to pass to the queries."""
        fid = self._frame.get(name)
        if fid is None:
            raise UnknownNameError(f"link of robot {self.name!r}", name, self.link_names)
        return fid

    def frame_position(self, name: str | int) -> np.ndarray:
        """World position (3,) [m] of a link's (or joint's) frame origin."""
        fid = name if isinstance(name, int) else self.frame_id(name)
        return self.data.oMf[fid].translation.copy()

    def frame_rotation(self, name: str | int) -> np.ndarray:
        """World orientation (3, 3) of a link's (or joint's) frame."""
        fid = name if isinstance(name, int) else self.frame_id(name)
        return self.data.oMf[fid].rotation.copy()

    def link_positions(self) -> np.ndarray:
        """World position of every link origin, shape (n_links, 3) [m], in :attr:`link_names` order."""
        oMf = self.data.oMf
        return np.array([oMf[f].translation for f in self._link_fids])

    def foot_positions(self) -> np.ndarray:
        """World positions of :attr:`feet`, shape (n_feet, 3) [m]."""
        oMf = self.data.oMf
        return np.array([oMf[f].translation for f in self._foot_fids]).reshape(-1, 3)

    def _ensure_com(self) -> None:
        if not self._com_valid:
            pin.jacobianCenterOfMass(self.model, self.data, True)  # uses the joint Jacobians; sets com too
            self._com_valid = True

    def com(self) -> np.ndarray:
        """Centre of mass of the whole robot in the world, (3,) [m].

        For a fixed base this includes the links welded to the world (the root link), which
        Pinocchio's own ``centerOfMass`` leaves out.
        """
        self._ensure_com()
        if self._fixed_mass == 0.0:
            return self.data.com[0].copy()
        return self._moving_share * self.data.com[0] + self._fixed_moment

    def com_jacobian(self) -> np.ndarray:
        """d com / d v of the whole robot, shape (3, nv) [m per unit of v], columns in
        bodymap's velocity order."""
        self._ensure_com()
        J = _matrix(self.data.Jcom, 3)
        J = J.copy() if self._col is None else J[:, self._col]
        if self._fixed_mass != 0.0:
            J *= self._moving_share
        return J

    def frame_jacobian(self, name: str | int) -> np.ndarray:
        """Frame Jacobian, shape (6, nv), LOCAL_WORLD_ALIGNED: rows linear [m] then angular;
        columns in bodymap's velocity order."""
        fid = name if isinstance(name, int) else self.frame_id(name)
        J = _matrix(pin.getFrameJacobian(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED), 6)
        return J if self._col is None else J[:, self._col]

    @property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(self.model.inertias[i].mass for i in range(self.model.njoints)))

    def __repr__(self) -> str:
        base = "floating" if self.floating_base else "fixed"
        return f"Robot({self.name!r}, {self.n_dofs} DOFs, {base} base, file={self.path.name})"

    def describe(self) -> str:
        """One line per DOF: name, file joint, type, limits."""
        lines = [repr(self)]
        for k, n in enumerate(self.dof_names):
            lines.append(f"  {k:2d} {n:32s} {self.joint_types[k]:10s} [{self.lower[k]:+.3f}, "
                         f"{self.upper[k]:+.3f}] v<={self.velocity_limit[k]:g} "
                         f"effort<={self.effort_limit[k]:g}")
        if self.feet:
            lines.append("  feet: " + ", ".join(self.feet))
        return "\n".join(lines)
