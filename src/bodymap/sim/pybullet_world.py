"""The PyBullet world: a rig under gravity on a ground plane, driven by position motors.

One :class:`PyBulletWorld` owns one PyBullet connection (DIRECT by default) holding the
plane, the rig (the imitator, a URDF robot) and optionally kinematic :class:`Ghost` bodies
(a demonstrator replayed beside the rig, posed by ``resetJointState`` and never colliding).

Each control step, :meth:`PyBulletWorld.apply` sends POSITION_CONTROL targets for every DOF
with force = the URDF effort limit and then steps physics ``physics_hz / control_hz`` times;
:meth:`PyBulletWorld.read` returns what PyBullet reads back.

PyBullet facts this module relies on (checked in ``tests/test_pybullet_world.py``):

* ``setJointMotorControlArray`` takes no ``maxVelocity``; ``setJointMotorControl2`` does,
  and the velocity clamp it sets on a joint's motor persists when later commands for that
  joint come through ``setJointMotorControlArray``. So the clamp is set once per joint at
  set-up and every step uses the array call. The clamp bounds the motor's velocity
  correction; a joint pushed by gravity or contacts can still move faster.
* ``loadURDF`` places the base's URDF link frame, but ``getBasePositionAndOrientation`` and
  ``resetBasePositionAndOrientation`` use the base's *inertial* frame. Base poses in and out
  of this module are the URDF link frame (as Pinocchio's free-flyer), converted here.

PyBullet writes its banner and its model warnings to the process's stdout and stderr (C
code, past ``sys.stdout``); they are held back (:func:`quiet_native_output`): pybullet is
imported here (the other ``bodymap.sim`` modules take ``p`` from this one), and ``connect``
and ``loadURDF`` run inside that block. A file PyBullet cannot load raises
:class:`~bodymap.errors.RobotLoadError` quoting what PyBullet said.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from time import perf_counter

import numpy as np
import pybullet_data

from bodymap.errors import ConfigError, RobotLoadError, ShapeError, UnknownNameError
from bodymap.native_output import quiet_native_output
from bodymap.robot import DEFAULT_EFFORT_LIMIT, DEFAULT_VELOCITY_LIMIT, Robot

__all__ = ["Ghost", "PyBulletWorld", "WorldState", "quiet_native_output"]

log = logging.getLogger(__name__)


_B3_HEADER = re.compile(r"(b3(?:Warning|Printf|Error))(?:\[[^\]]*\])?:|\n")


def _pybullet_reasons(text: str, errors_only: bool = False) -> list[str]:
    """PyBullet's messages without their source locations and without the banner.

    PyBullet writes ``b3Warning[file,line]:`` (or ``b3Error``, ``b3Printf``) then the
    message, often without a newline before the next header; a message naming a link or
    joint comes as a second one-word message, joined here to the first (``No inertial data
    for link, ...: wheel``). ``errors_only``: the ``b3Error`` messages only, if there are any.
    """
    found: list[tuple[str, str]] = []  # (kind, message)
    kind = ""
    parts = _B3_HEADER.split(text)  # text, kind, text, kind, ... (kind None for a newline)
    for k, part in enumerate(parts):
        if k % 2:
            kind = part or kind
            continue
        msg = " ".join(part.split())
        if not msg or msg.startswith("pybullet build time"):
            continue
        if found and " " not in msg:
            found[-1] = (found[-1][0], f"{found[-1][1]}: {msg}")
        else:
            found.append((kind, msg))
    errors = [m for c, m in found if c == "b3Error"]
    return errors if errors_only and errors else [m for _, m in found]


with quiet_native_output():  # the banner line
    import pybullet as p

GRAVITY = -9.81  # [m/s^2] along z
_ONE_DOF = (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)
_GHOST_FORCE = 1e4  # [N m] of the motors that hold a ghost's pose between resets


def check_dof_vector(values: Sequence[float], dof_names: Sequence[str], what: str) -> np.ndarray:
    """``values`` as a float array of one value per DOF, or a :class:`ShapeError` naming them."""
    a = np.asarray(values, dtype=float)
    if a.shape != (len(dof_names),):
        raise ShapeError(f"{what} has shape {a.shape}; expected ({len(dof_names)},) "
                         f"for DOFs {', '.join(dof_names)}")
    return a


@dataclass(frozen=True)
class WorldState:
    """What PyBullet reads back after a control step.

    Attributes:
        time: Simulated time [s].
        positions: Joint positions, shape (m,) [rad] or [m], in the world's DOF order.
        velocities: Joint velocities, shape (m,) [rad/s] or [m/s].
        base_position: Root link origin in the world, (3,) [m].
        base_orientation: Root link orientation, quaternion xyzw (4,).
        base_linear_velocity: Velocity of the root link origin, world frame, (3,) [m/s].
        base_angular_velocity: Angular velocity of the root link, world frame, (3,) [rad/s].
    """

    time: float
    positions: np.ndarray
    velocities: np.ndarray
    base_position: np.ndarray
    base_orientation: np.ndarray
    base_linear_velocity: np.ndarray
    base_angular_velocity: np.ndarray

    @property
    def base(self) -> np.ndarray:
        """Base pose (7,): position xyz then quaternion xyzw, as :meth:`Robot.update` takes it."""
        return np.concatenate([self.base_position, self.base_orientation])


def _tilt(quat_xyzw: Sequence[float], up: Sequence[float] = (0.0, 0.0, 1.0)) -> float:
    """Angle [rad] between the body's ``up`` axis (body frame) and the world's z axis."""
    row = np.array(p.getMatrixFromQuaternion(quat_xyzw)[6:9])  # third row of R: world z in body
    u = np.asarray(up, dtype=float)
    c = float(row @ u) / float(np.linalg.norm(u))
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


class _Body:
    """A URDF body in a PyBullet connection, with base link-frame <-> inertial-frame conversion."""

    def __init__(self, cid: int, path: Path, fixed_base: bool, position: Sequence[float],
                 orientation: Sequence[float], flags: int = 0) -> None:
        self._cid = cid
        self.path = path
        try:
            with quiet_native_output() as said:
                self.id = p.loadURDF(str(path), list(position), list(orientation),
                                     useFixedBase=fixed_base, flags=flags, physicsClientId=cid)
        except p.error as exc:
            reasons = _pybullet_reasons("".join(said), errors_only=True)
            why = f" ({'; '.join(reasons)})" if reasons else ""
            raise RobotLoadError(f"PyBullet cannot load URDF {path}: {exc}{why}") from exc
        #: What PyBullet said while loading the file (warnings: missing axes, inertias).
        self.load_messages = tuple(_pybullet_reasons("".join(said)))
        if self.load_messages:
            log.debug("PyBullet on %s: %s", path, "; ".join(self.load_messages))
        info = [p.getJointInfo(self.id, j, physicsClientId=cid)
                for j in range(p.getNumJoints(self.id, physicsClientId=cid))]
        self.joint_info = info
        self.base_link = p.getBodyInfo(self.id, physicsClientId=cid)[0].decode()
        self.link_index = {self.base_link: -1}
        self.link_index.update({j[12].decode(): j[0] for j in info})
        local = p.getDynamicsInfo(self.id, -1, physicsClientId=cid)[3:5]
        self._local = (tuple(local[0]), tuple(local[1]))  # inertial frame in the link frame
        self._local_inv = p.invertTransform(*self._local)

    def link(self, name: str) -> int:
        """PyBullet link index of a link name (-1 for the base)."""
        try:
            return self.link_index[name]
        except KeyError:
            raise UnknownNameError(f"link of {self.path.name}", name, list(self.link_index)) from None

    def set_base(self, position: Sequence[float], orientation: Sequence[float]) -> None:
        """Put the base's URDF link frame at ``position`` (3,) [m], ``orientation`` xyzw (4,)."""
        pos, orn = p.multiplyTransforms(position, orientation, *self._local)
        p.resetBasePositionAndOrientation(self.id, pos, orn, physicsClientId=self._cid)

    def base_pose(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The base's URDF link frame: position (3,) [m], quaternion xyzw (4,)."""
        pos, orn = p.getBasePositionAndOrientation(self.id, physicsClientId=self._cid)
        return p.multiplyTransforms(pos, orn, *self._local_inv)

    def lowest_point(self) -> float:
        """Lowest z [m] of the collision shapes' bounding boxes (base and every link)."""
        n = len(self.joint_info)
        return min(p.getAABB(self.id, k, physicsClientId=self._cid)[0][2] for k in range(-1, n))


class Ghost:
    """A kinematic copy of a body beside the rig: fixed base, no collisions, posed directly.

    Made by :meth:`PyBulletWorld.add_ghost`. Its joints are every non-fixed joint of the
    file (spherical joints included, e.g. ``humanoid/humanoid.urdf``).

    Attributes:
        joint_names: Non-fixed joints in PyBullet order.
        joint_sizes: Position size per joint: 1 (revolute, prismatic) or 4 (spherical, xyzw).
    """

    def __init__(self, world: PyBulletWorld, body: _Body) -> None:
        self._world = world
        self._body = body
        self.id = body.id
        joints = [j for j in body.joint_info if j[2] != p.JOINT_FIXED]
        self._idx = [j[0] for j in joints]
        self.joint_names = tuple(j[1].decode() for j in joints)
        self.joint_sizes = tuple(4 if j[2] == p.JOINT_SPHERICAL else 1 for j in joints)
        self._simple = all(s == 1 for s in self.joint_sizes)
        # motors hold the pose between resets (PyBullet's default spherical-joint motors
        # would pull back to the identity quaternion, gravity would bend the rest)
        self._hold = [[_GHOST_FORCE] * (3 if s == 4 else 1) for s in self.joint_sizes]
        cid = world.client_id
        for k in range(-1, len(body.joint_info)):
            p.setCollisionFilterGroupMask(self.id, k, 0, 0, physicsClientId=cid)

    def set_state(self, positions: Sequence[float] | Sequence[Sequence[float]],
                  base_position: Sequence[float] | None = None,
                  base_orientation: Sequence[float] | None = None) -> None:
        """Pose the ghost.

        Args:
            positions: One entry per joint of :attr:`joint_names`: a float [rad] / [m] for a
                1-DOF joint, a quaternion xyzw for a spherical joint. For a body with 1-DOF
                joints only, an array of shape (n,).
            base_position, base_orientation: Optional new base pose (link frame), (3,) [m] and xyzw.
        """
        cid = self._world.client_id
        if len(positions) != len(self._idx):
            raise ShapeError(f"ghost {self._body.path.name} has {len(self._idx)} joints "
                             f"({', '.join(self.joint_names)}); got {len(positions)} values")
        if self._idx:
            if self._simple:
                if isinstance(positions, np.ndarray):
                    positions = positions.tolist()  # Python floats, one conversion
                values = [[float(v)] for v in positions]
            else:
                values = [list(v) if s == 4 else [float(v)]  # type: ignore[arg-type]
                          for v, s in zip(positions, self.joint_sizes)]
            p.resetJointStatesMultiDof(self.id, self._idx, targetValues=values, physicsClientId=cid)
            p.setJointMotorControlMultiDofArray(self.id, self._idx, p.POSITION_CONTROL,
                                                targetPositions=values, forces=self._hold,
                                                physicsClientId=cid)
        if base_position is not None or base_orientation is not None:
            pos, orn = self._body.base_pose()
            self._body.set_base(base_position if base_position is not None else pos,
                                base_orientation if base_orientation is not None else orn)

    def set_color(self, rgba: Sequence[float]) -> None:
        """Tint every visual shape (e.g. translucent ``(0.3, 0.5, 1.0, 0.5)``)."""
        for k in range(-1, len(self._body.joint_info)):
            p.changeVisualShape(self.id, k, rgbaColor=list(rgba), physicsClientId=self._world.client_id)


class PyBulletWorld:
    """Gravity, a ground plane and one rig driven by position-controlled motors.

    Args:
        robot_urdf: The rig's URDF file, or a :class:`~bodymap.robot.Robot` (its file and DOF
            names are used).
        fixed_base: Mount the rig's root link in place (an arm) or let it stand free on the
            plane (a walking robot).
        base_position: Root link position (3,) [m]. For a free-standing rig only x and y are
            used unless ``spawn_on_ground=False``: it is lowered or raised until its lowest
            point touches the plane.
        base_orientation: Root link orientation, quaternion xyzw (4,).
        gui: Open PyBullet's GUI (needs ``$DISPLAY``); otherwise DIRECT mode.
        physics_hz: Physics rate [Hz].
        control_hz: Control rate [Hz]; must divide ``physics_hz``.
        dof_names: Names for the rig's 1-DOF joints in PyBullet order (default the file's,
            or the Robot's).
        initial_state: Joint positions (m,) set with ``resetJointState`` before the first step
            (and before spawning on the ground). Default: 0 clipped into the limits.
        spawn_on_ground: Default ``not fixed_base``.
        ground: Load ``plane.urdf`` at z = 0.
        position_gain, velocity_gain: PyBullet POSITION_CONTROL gains (``positionGain``,
            ``velocityGain``); None keeps PyBullet's defaults (0.1, 1.0).
        flags: Extra ``loadURDF`` flags (e.g. ``p.URDF_USE_SELF_COLLISION``).

    Attributes:
        dof_names, joint_names: The rig's DOFs (names used by bodymap, names in the file).
        lower, upper, velocity_limit, effort_limit: Limits (m,) as read by PyBullet from the
            file; continuous joints have +-inf, missing velocity / effort limits get
            :data:`~bodymap.robot.DEFAULT_VELOCITY_LIMIT` / ``DEFAULT_EFFORT_LIMIT`` (the
            same rule as :class:`~bodymap.robot.Robot`).
        substeps: Physics steps per control step.
        physics_time: Time [s] spent stepping physics in :meth:`apply` (and :meth:`step`)
            since set-up: the substep loop, timed as a whole (``tools/bench_retarget.py``
            sets the framework's own time per step against it).

    Raises:
        ConfigError: GUI without a display, rates that do not divide, bad names or shapes.
        RobotLoadError: PyBullet cannot load the file.
    """

    def __init__(self, robot_urdf: str | os.PathLike[str] | Robot, fixed_base: bool,
                 base_position: Sequence[float] = (0.0, 0.0, 0.0),
                 base_orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
                 gui: bool = False, physics_hz: float = 240.0, control_hz: float = 60.0,
                 dof_names: Sequence[str] | None = None,
                 initial_state: Sequence[float] | None = None,
                 spawn_on_ground: bool | None = None, ground: bool = True,
                 position_gain: float | None = None, velocity_gain: float | None = None,
                 flags: int = 0) -> None:
        if isinstance(robot_urdf, Robot):
            path = robot_urdf.path
            if dof_names is None:
                dof_names = robot_urdf.dof_names
        else:
            path = Path(robot_urdf)
        if not path.is_file():
            raise RobotLoadError(f"URDF file {path} does not exist")
        if physics_hz <= 0 or control_hz <= 0:
            raise ConfigError(f"physics_hz and control_hz must be > 0; got {physics_hz}, {control_hz}")
        ratio = physics_hz / control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ConfigError(f"control_hz={control_hz} must divide physics_hz={physics_hz} "
                              f"(e.g. {physics_hz / 4:g}, {physics_hz / 2:g}, {physics_hz:g})")
        self.substeps = round(ratio)
        self.physics_hz, self.control_hz = float(physics_hz), float(control_hz)
        self.dt = 1.0 / self.control_hz
        self.fixed_base = fixed_base
        if gui and not os.environ.get("DISPLAY"):
            raise ConfigError("gui=True needs a display, but $DISPLAY is not set; use gui=False "
                              "(DIRECT mode) and record a video instead")
        with quiet_native_output():
            self.client_id = p.connect(p.GUI if gui else p.DIRECT)
        if self.client_id < 0:
            raise ConfigError("could not connect to PyBullet")
        self._closed = False
        try:
            self._setup(path, fixed_base, base_position, base_orientation, dof_names,
                        initial_state, spawn_on_ground, ground, position_gain, velocity_gain, flags)
        except BaseException:
            self.close()
            raise

    def _setup(self, path: Path, fixed_base: bool, base_position: Sequence[float],
               base_orientation: Sequence[float], dof_names: Sequence[str] | None,
               initial_state: Sequence[float] | None, spawn_on_ground: bool | None, ground: bool,
               position_gain: float | None, velocity_gain: float | None, flags: int) -> None:
        cid = self.client_id
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0.0, 0.0, GRAVITY, physicsClientId=cid)
        p.setTimeStep(1.0 / self.physics_hz, physicsClientId=cid)
        self.plane_id = -1
        if ground:
            with quiet_native_output():
                self.plane_id = p.loadURDF(os.path.join(pybullet_data.getDataPath(),
                                                        "plane.urdf"), physicsClientId=cid)
        if len(base_position) != 3 or len(base_orientation) != 4:
            raise ConfigError("base_position must have 3 values [m] and base_orientation 4 (xyzw)")
        self._rig = _Body(cid, path, fixed_base, base_position, base_orientation, flags)
        self.robot_id = self._rig.id
        info = self._rig.joint_info
        moving = [j for j in info if j[2] != p.JOINT_FIXED]
        odd = [f"{j[1].decode()!r}" for j in moving if j[2] not in _ONE_DOF]
        if odd:
            raise ConfigError(f"the rig {path.name} has multi-DOF joints {', '.join(odd)}; "
                              "a rig needs 1-DOF joints (a ghost may have any)")
        self.joint_names = tuple(j[1].decode() for j in moving)
        by_name = {j[1].decode(): j[0] for j in moving}
        m = len(moving)
        if dof_names is None:
            self.dof_names = self.joint_names
        else:
            self.dof_names = tuple(dof_names)
            if len(self.dof_names) != m:
                raise ConfigError(f"dof_names has {len(self.dof_names)} names; {path.name} has {m} "
                                  f"movable joints: {', '.join(self.joint_names)}")
        self._dof_index = {n: i for i, n in enumerate(self.dof_names)}
        self.joint_indices = [by_name[n] for n in self.joint_names]  # PyBullet index per DOF
        lo = np.array([j[8] for j in moving], dtype=float)
        hi = np.array([j[9] for j in moving], dtype=float)
        unlimited = lo > hi  # PyBullet reports (0, -1) for a continuous joint
        lo[unlimited], hi[unlimited] = -np.inf, np.inf
        self.lower, self.upper = lo, hi
        eff = np.array([j[10] for j in moving], dtype=float)
        vel = np.array([j[11] for j in moving], dtype=float)
        self.effort_limit = np.where((eff > 0) & np.isfinite(eff), eff, DEFAULT_EFFORT_LIMIT)
        self.velocity_limit = np.where((vel > 0) & np.isfinite(vel), vel, DEFAULT_VELOCITY_LIMIT)
        # what every step's motor call sends besides the targets, built once (tuples)
        self._joint_ids = tuple(self.joint_indices)
        self._forces = tuple(self.effort_limit.tolist())
        self._gains: dict[str, tuple[float, ...]] = {}
        if position_gain is not None:
            self._gains["positionGains"] = (float(position_gain),) * m
        if velocity_gain is not None:
            self._gains["velocityGains"] = (float(velocity_gain),) * m

        state = (np.clip(np.zeros(m), lo, hi) if initial_state is None
                 else self._check(initial_state, "initial_state"))
        for k, jid in enumerate(self.joint_indices):
            p.resetJointState(self.robot_id, jid, float(state[k]), 0.0, physicsClientId=cid)
            # the one call that sets a motor's velocity clamp; later array calls keep it
            extra = {}
            if position_gain is not None:
                extra["positionGain"] = float(position_gain)
            if velocity_gain is not None:
                extra["velocityGain"] = float(velocity_gain)
            p.setJointMotorControl2(self.robot_id, jid, p.POSITION_CONTROL,
                                    targetPosition=float(state[k]), force=self._forces[k],
                                    maxVelocity=float(self.velocity_limit[k]),
                                    physicsClientId=cid, **extra)
        self._targets = state.copy()
        if spawn_on_ground is None:
            spawn_on_ground = not fixed_base
        if spawn_on_ground:
            if fixed_base:
                raise ConfigError("spawn_on_ground needs a free-standing rig (fixed_base=False)")
            pos, orn = self._rig.base_pose()
            lift = -self._rig.lowest_point()
            self._rig.set_base((pos[0], pos[1], pos[2] + lift), orn)
        self._ghosts: list[Ghost] = []
        self.step_count = 0
        self.physics_time = 0.0

    # ------------------------------------------------------------------ helpers
    def _check(self, values: Sequence[float], what: str) -> np.ndarray:
        return check_dof_vector(values, self.dof_names, what)

    @property
    def n_dofs(self) -> int:
        return len(self.dof_names)

    @property
    def time(self) -> float:
        """Simulated time [s] since set-up."""
        return self.step_count * self.dt

    def dof_index(self, name: str) -> int:
        try:
            return self._dof_index[name]
        except KeyError:
            raise UnknownNameError("DOF of the rig", name, self.dof_names) from None

    def link_index(self, name: str) -> int:
        """PyBullet link index of one of the rig's links (-1 for the base)."""
        return self._rig.link(name)

    @property
    def base_link(self) -> str:
        """The name of the rig's root link."""
        return self._rig.base_link

    @property
    def load_messages(self) -> tuple[str, ...]:
        """What PyBullet said while loading the rig's file (held back from the terminal):
        missing axes, bad inertias it replaced, ..."""
        return self._rig.load_messages

    # ------------------------------------------------------------------ stepping
    def apply(self, targets: np.ndarray) -> None:
        """Send position targets (m,) [rad] or [m] and advance one control step.

        Targets are clipped into [lower, upper]; each motor uses force = its effort limit and
        is velocity-clamped at its velocity limit. Physics steps ``substeps`` times.
        """
        t = np.asarray(targets, dtype=float)
        out = self._targets
        if t.shape != out.shape:
            raise ShapeError(f"targets have shape {t.shape}; expected {out.shape}")
        t.clip(self.lower, self.upper, out=out)  # what np.clip calls, minus two wrappers
        cid = self.client_id
        p.setJointMotorControlArray(self.robot_id, self._joint_ids, p.POSITION_CONTROL,
                                    targetPositions=out.tolist(), forces=self._forces,
                                    physicsClientId=cid, **self._gains)
        step = p.stepSimulation
        t0 = perf_counter()
        for _ in range(self.substeps):
            step(cid)
        self.physics_time += perf_counter() - t0
        self.step_count += 1

    def step(self, n: int = 1) -> None:
        """Advance ``n`` control steps holding the last targets."""
        for _ in range(n):
            self.apply(self._targets)

    def read(self) -> WorldState:
        """Joint positions and velocities, base pose and velocity, as PyBullet has them now."""
        cid = self.client_id
        states = p.getJointStates(self.robot_id, self.joint_indices, physicsClientId=cid)
        pos, vel, _, _ = zip(*states) if states else ((), (), (), ())
        com_pos, com_orn = p.getBasePositionAndOrientation(self.robot_id, physicsClientId=cid)
        bpos, born = p.multiplyTransforms(com_pos, com_orn, *self._rig._local_inv)
        (vx, vy, vz), (wx, wy, wz) = p.getBaseVelocity(self.robot_id, physicsClientId=cid)
        # velocity of the link origin = inertial frame's + w x (origin - com)
        rx, ry, rz = bpos[0] - com_pos[0], bpos[1] - com_pos[1], bpos[2] - com_pos[2]
        v_origin = np.array([vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx])
        return WorldState(self.time, np.array(pos), np.array(vel), np.array(bpos), np.array(born),
                          v_origin, np.array([wx, wy, wz]))

    def reset(self, state: Sequence[float], base_position: Sequence[float] | None = None,
              base_orientation: Sequence[float] | None = None) -> None:
        """Teleport the rig: joint positions (m,), zero velocities, optional base pose (link
        frame); the motors are aimed at the new positions (clipped into the limits), so that
        the rig holds them until the next :meth:`apply`."""
        s = self._check(state, "state")
        cid = self.client_id
        for k, jid in enumerate(self.joint_indices):
            p.resetJointState(self.robot_id, jid, float(s[k]), 0.0, physicsClientId=cid)
        if base_position is not None or base_orientation is not None:
            pos, orn = self._rig.base_pose()
            self._rig.set_base(base_position if base_position is not None else pos,
                               base_orientation if base_orientation is not None else orn)
        p.resetBaseVelocity(self.robot_id, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=cid)
        self._targets[:] = np.clip(s, self.lower, self.upper)
        p.setJointMotorControlArray(self.robot_id, self._joint_ids, p.POSITION_CONTROL,
                                    targetPositions=self._targets.tolist(), forces=self._forces,
                                    physicsClientId=cid, **self._gains)

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The rig's root link pose now: position (3,) [m], quaternion xyzw (4,)."""
        pos, orn = self._rig.base_pose()
        return np.array(pos), np.array(orn)

    def base_tilt(self, up: Sequence[float] = (0.0, 0.0, 1.0)) -> float:
        """Angle [rad] between the rig's root ``up`` axis (root frame; ``(0, 1, 0)`` for a
        y-up file such as laikago's) and the world's z axis."""
        return _tilt(self._rig.base_pose()[1], up)

    # ------------------------------------------------------------------ contacts
    def contact_points(self, link: str | None = None) -> list[tuple]:
        """PyBullet contact points between the rig (one link, or all) and the ground plane."""
        cid = self.client_id
        if link is None:
            return list(p.getContactPoints(self.robot_id, self.plane_id, physicsClientId=cid))
        return list(p.getContactPoints(self.robot_id, self.plane_id, linkIndexA=self._rig.link(link),
                                       physicsClientId=cid))

    def contact_forces(self, links: Sequence[str]) -> np.ndarray:
        """Total normal force [N] of the ground on each of ``links`` (shape (k,)); 0 = no contact."""
        index = {self._rig.link(name): k for k, name in enumerate(links)}
        out = np.zeros(len(links))
        for c in p.getContactPoints(self.robot_id, self.plane_id, physicsClientId=self.client_id):
            k = index.get(c[3])
            if k is not None:
                out[k] += c[9]
        return out

    def in_contact(self, links: Sequence[str]) -> np.ndarray:
        """Boolean (k,): which of ``links`` touch the ground."""
        return self.contact_forces(links) > 0.0

    # ------------------------------------------------------------------ ghosts
    def add_ghost(self, urdf: str | os.PathLike[str], base_position: Sequence[float] = (0.0, 1.0, 0.0),
                  base_orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
                  rgba: Sequence[float] | None = (0.4, 0.6, 1.0, 0.6), flags: int = 0) -> Ghost:
        """Load a kinematic, non-colliding copy of a body (the demonstrator) beside the rig.

        Pose it with :meth:`Ghost.set_state` after each :meth:`apply`; ``rgba=None`` keeps
        the file's colours.
        """
        path = Path(urdf)
        if not path.is_file():
            raise RobotLoadError(f"URDF file {path} does not exist")
        body = _Body(self.client_id, path, True, base_position, base_orientation, flags)
        ghost = Ghost(self, body)
        if rgba is not None:
            ghost.set_color(rgba)
        self._ghosts.append(ghost)
        return ghost

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Disconnect from PyBullet (idempotent)."""
        if not self._closed:
            self._closed = True
            try:
                p.disconnect(physicsClientId=self.client_id)
            except p.error:
                pass

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> PyBulletWorld:  # noqa: PYI034 (typing.Self needs 3.11)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        if not getattr(self, "_closed", True):
            self.close()
