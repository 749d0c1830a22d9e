"""A PyBullet rig: the imitator of a run as a simulated robot, on its mount or free on its feet.

:class:`PyBulletRig` is the world of ``bodymap run SCENARIO --world pybullet``
(:func:`bodymap.run.factory.make_world` builds it). It wraps one
:class:`~bodymap.sim.pybullet_world.PyBulletWorld` (gravity, a ground plane, DIRECT mode
unless a GUI is asked for) and speaks the session's World protocol
(:class:`bodymap.run.session.World`), answering each call with an
:class:`~bodymap.sim.observation.Observation`:

* ``reset(state) -> Observation``: teleport the joints (and, for a free rig, stand it on the
  plane);
* ``apply(command) -> Observation``: send the command as POSITION_CONTROL targets (force =
  the URDF effort limit, velocity clamp = the URDF velocity limit, targets clipped into the
  position limits), step physics ``substeps`` times (240 Hz by default: 12 substeps for the
  paper's 0.05 s control step) and return what **PyBullet reads back**: the joint positions,
  the root link frame's pose (7,) (position [m], quaternion xyzw) and, as extras,
  ``joint_velocity`` (m,) [rad/s]; the session records them into ``trace.npz`` beside its
  own ``command`` (the targets);
* ``on_step(k, demonstrator_state, imitator_state)``: pose the demonstrator's ghost (a
  kinematic, non-colliding copy beside the rig) and capture a video frame every
  ``video_every`` steps;
* ``finish() -> dict``: write the video; ``close()``: disconnect (always; idempotent).

Mounts. A *mounted* rig (``fixed_base=True``; the paper's AIBO hangs on a tripod, the dual-arm
rig is on a rack, the upper-torso humanoid on a stand) has its root link fixed at the height
where the lowest collision shape in the rest pose is ``clearance`` above the plane: the
humanoid's feet just clear it (waist at 1.003 m), the dog's legs hang free. The mount is
set up once, for the rest pose, and stays put; a pose reaching lower than the rest pose can
touch the plane (the built-in dual-arm rig's arms rest horizontal): pass ``mount_height``
for such a rig. A *free* rig
(``fixed_base=False``) is spawned upright with its lowest point on the plane (or at the root
height given, ``base_height``: :func:`bodymap.standing.standing_base`) and lowered
onto it gently (:meth:`PyBulletRig._set_down`); it then stands on its own feet.

DOF order. The rig's DOFs are the file's movable joints; each DOF name must be the joint's
name, or for a paper body ``SEG.theta`` <-> joint ``SEG_theta`` (:func:`bodymap.urdf.urdf_joint_name`).
Names are matched once at set-up; if the body's order differs from the file's, states and
commands are permuted with one fancy index per step (for the exported built-in bodies the
orders agree and nothing is permuted).

Motor gain. PyBullet's position motor is a velocity constraint aiming at ``positionGain *
error / physics_dt``: with PyBullet's default gain 0.1 at 240 Hz a joint closes its error
with a time constant of 42 ms, nearly the whole 50 ms control step of the paper's runs, and
the imitator lags its own commands. :data:`DEFAULT_POSITION_GAIN` = 0.3 (14 ms) cuts the
lag the physics adds to the mean relative-state metric during a demonstration from
+90-160 % to +1-13 % of the kinematic world's (fig4-identity: 0.39 and 0.17 rad against
0.15 rad) and the steady-state error by 3x; 0.4 and more start to ring (joint speeds up to
16 rad/s at 1.0). The gain is the same for every joint (PyBulletWorld sets one).

Tolerances. The motors leave a steady-state error (the constraint solver stops at 50
iterations; loaded joints sit ~1e-4 rad off their targets), and with the paper's rule
(half the error per step) the relative-state metric settles at twice the summed motor
error. Measured plateaus with the default gain, L1 over the mapped DOFs [rad]:

===================== ========= =====================
scenario              plateau   (PyBullet's gain 0.1)
===================== ========= =====================
fig4-identity         2.2e-4    6.7e-4
fig4-mirror           2.8e-4    8.4e-4
fig5-quadruped-legs   3.0e-5    9.0e-5
fig5-puppeteer        3.8e-5    1.1e-4
fig6-partial          3.7e-4    1.1e-3
fig6-impersistence    6.0e-5
fig7-v-arm            2.7e-5    8.1e-5
fig7-v-arm-leg        3.7e-4    1.1e-3
===================== ========= =====================

So every scenario still converges at the CLI's default ``--tol 1e-3``; :data:`PHYSICS_TOL`
= 5e-3 is the bar the tests hold PyBullet runs to: over 10x the worst plateau, and
still < 0.2 mrad per mapped DOF of the humanoid. Recorded joint positions pass their URDF
limits by at most 2.6e-4 rad (a knee hanging at its 0 limit; PyBullet's limits are
soft): :data:`LIMIT_TOL` = 2e-3.

Cost. Per control step the rig adds to the ``substeps`` calls of ``stepSimulation``: one
motor call for every joint (index, force and gain tuples built once), one ``getJointStates``
for every joint, one base-pose read (a free rig only: a mounted rig's base pose is read once,
when it is mounted) and the arrays of the observation; posing the ghost adds one call. The
measurements are in ``docs/benchmarks.md`` (``tools/bench_retarget.py``). The ghost
is put to sleep (it moves only when posed): awake, its hold motors would make each physics
step 2-6 times dearer.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bodymap.errors import ConfigError
from bodymap.limits import check_control_dt
from bodymap.robot import match_dofs
from bodymap.sim.observation import Observation
from bodymap.sim.pybullet_world import GRAVITY, PyBulletWorld, check_dof_vector, p

if TYPE_CHECKING:
    from typing_extensions import Self

__all__ = ["DEFAULT_CLEARANCE", "DEFAULT_POSITION_GAIN", "LIMIT_TOL", "PHYSICS_HZ", "PHYSICS_TOL",
           "PyBulletRig"]

PHYSICS_HZ = 240.0
"""Default physics rate [Hz] (PyBullet's own default time step, 1/240 s)."""
DEFAULT_CLEARANCE = 0.03
"""Gap [m] between a mounted rig's lowest point in the rest pose and the plane."""
DEFAULT_POSITION_GAIN = 0.3
"""POSITION_CONTROL ``positionGain`` of the rig's motors (module doc: why not PyBullet's 0.1)."""
PHYSICS_TOL = 5e-3
"""Tolerance [rad] on the induced relative-state L1 metric for runs in PyBullet (module doc)."""
LIMIT_TOL = 2e-3
"""How far [rad] a recorded joint position may pass its URDF limit (PyBullet's limits are soft)."""
GHOST_RGBA = (0.35, 0.55, 1.0, 0.55)
_IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def _dof_permutation(joint_names: Sequence[str], dof_names: Sequence[str],
                     what: str) -> np.ndarray | None:
    """Index ``perm`` with ``file_values[perm] == dof_values``; None if the orders agree.

    A DOF matches the joint of the same name or, for a paper DOF ``SEG.angle``, the joint
    ``SEG_angle``.

    Raises:
        ConfigError: the names do not match one-to-one (lists both sides; see
            :func:`bodymap.robot.match_dofs`).
    """
    perm = match_dofs(joint_names, dof_names, what)
    return None if np.array_equal(perm, np.arange(len(perm))) else perm


def _aabb(cid: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner (3,) [m] of the union of a body's link AABBs (base included)."""
    boxes = [p.getAABB(body, k, physicsClientId=cid)
             for k in range(-1, p.getNumJoints(body, physicsClientId=cid))]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    return lo, hi


class PyBulletRig:
    """The imitator as a PyBullet robot under gravity, with the demonstrator as a ghost.

    Args:
        urdf_path: The imitator's URDF (an exported paper body or any robot with 1-DOF joints).
        dof_names: The imitator's DOF names, in the order of the run's state vectors (m,).
        fixed_base: True: on a mount (root link fixed, feet ``clearance`` above the plane);
            False: free, standing on the plane.
        control_dt: Control step [s], within :data:`~bodymap.limits.CONTROL_DT_RANGE`;
            ``physics_hz * control_dt`` must be an integer (the number of physics substeps
            per control step).
        demonstrator_urdf, demonstrator_dofs: The demonstrator's URDF and DOF names; with
            them a ghost replays the demonstrator beside the rig (see ``ghost``).
        video: Path of a video of the run, ``.gif`` or ``.mp4`` (needs ``imageio``); None: no video.
        gui: Open PyBullet's GUI (needs ``$DISPLAY``); default DIRECT mode.
        physics_hz: Physics rate [Hz].
        clearance: Gap [m] under a mounted rig in the rest pose.
        mount_height: Root link height [m] of a mounted rig instead (e.g. an upper body at a
            human's waist height); it must leave the rest pose clear of the plane.
        settle_time: A free rig is lowered onto the plane over this time [s] at set-up and
            at every reset (:meth:`_set_down`); 0 drops it.
        rest_state: The pose (m,) the mount height and the free spawn are computed for; default
            0 clipped into the limits (the rest pose of every built-in body).
        base_height: A free rig's root link height [m] at the spawn, upright in the rest
            pose: the runner gives :func:`bodymap.standing.standing_base`'s, the height the
            kinematic world stands the robot at too. Default: the lowest point of the links'
            bounding boxes on the plane (too high for mesh feet: a box is no contact point).
        base_xy: Position (2,) [m] of the rig's root on the plane.
        ghost: Add the ghost: True, False, or None = whenever a demonstrator is given.
        ghost_offset: The ghost's root is this far to the rig's left (+y) [m]; default
            ``0.35 * (size of the rig + size of the ghost)``, sizes being the largest extents of
            their bounding boxes at rest (two 1.8 m humans: 1.26 m; a dog beside a human: 0.75 m).
        position_gain, velocity_gain: POSITION_CONTROL gains; None keeps PyBullet's own
            (0.1, 1.0). Default :data:`DEFAULT_POSITION_GAIN` and PyBullet's 1.0 (module doc).
        lateral_friction: Friction coefficient of the rig's links, if given (PyBullet's default 0.5).
        video_every: Capture a frame every this many control steps.
        video_size: ``(width, height)`` of the video [px].
        video_view: The camera's angle, a name of :data:`bodymap.sim.video.VIEWS`; a free
            rig's camera follows its base.
        flags: ``loadURDF`` flags of the rig; default ``URDF_USE_INERTIA_FROM_FILE`` (PyBullet
            otherwise replaces the file's inertias by its own estimate from the shapes).

    Attributes:
        world: The :class:`~bodymap.sim.pybullet_world.PyBulletWorld`.
        ghost: The demonstrator's :class:`~bodymap.sim.pybullet_world.Ghost`, or None.
        video: The :class:`~bodymap.sim.video.VideoRecorder`, or None.
        dof_names, lower, upper, velocity_limit, effort_limit: In the run's DOF order (m,).
        substeps: Physics steps per control step.
        base_height: Root link height [m] at set-up (the mount height, or the standing height).
        base: The root link's pose (7,) read back last (position [m], quaternion xyzw).

    Raises:
        ConfigError: rates that do not divide, names that do not match the file, a bad video
            path or MP4 without imageio, GUI without a display: all before the run starts.
        RobotLoadError: PyBullet cannot load a file.
    """

    name = "pybullet"
    physics = True

    def __init__(self, urdf_path: str | os.PathLike[str], dof_names: Sequence[str], *,
                 fixed_base: bool = True, control_dt: float = 0.05,
                 demonstrator_urdf: str | os.PathLike[str] | None = None,
                 demonstrator_dofs: Sequence[str] | None = None,
                 video: str | os.PathLike[str] | None = None, gui: bool = False,
                 physics_hz: float = PHYSICS_HZ, clearance: float = DEFAULT_CLEARANCE,
                 mount_height: float | None = None, settle_time: float = 0.5,
                 rest_state: Sequence[float] | None = None,
                 base_height: float | None = None, base_xy: Sequence[float] = (0.0, 0.0), ghost: bool | None = None,
                 ghost_offset: float | None = None,
                 position_gain: float | None = DEFAULT_POSITION_GAIN,
                 velocity_gain: float | None = None, lateral_friction: float | None = None,
                 video_every: int = 2, video_size: tuple[int, int] = (320, 240),
                 video_view: str = "front",
                 flags: int = p.URDF_USE_INERTIA_FROM_FILE) -> None:
        from bodymap.sim.video import VIEWS

        control_dt = check_control_dt(control_dt, "control_dt")
        if video_view not in VIEWS:
            raise ConfigError(f"video view {video_view!r}; expected one of {', '.join(VIEWS)}")
        self._view = video_view
        if not (clearance >= 0):
            raise ConfigError(f"clearance={clearance!r}; expected >= 0 [m]")
        if mount_height is not None and not fixed_base:
            raise ConfigError("mount_height is for a mounted rig (fixed_base=True); a free rig "
                              "stands on the plane")
        if int(video_every) < 1:
            raise ConfigError(f"video_every={video_every!r}; expected an integer >= 1")
        if len(base_xy) != 2:
            raise ConfigError(f"base_xy={base_xy!r}; expected (x, y) [m]")
        if base_height is not None and (fixed_base or not np.isfinite(base_height)):
            raise ConfigError(f"base_height={base_height!r}: a finite root height [m] of a free "
                              "rig (fixed_base=False); a mounted rig takes mount_height")
        self._stand_z = None if base_height is None else float(base_height)
        self.urdf_path = Path(urdf_path)
        self.fixed_base = bool(fixed_base)
        self.control_dt = float(control_dt)
        self.clearance = float(clearance)
        self.mount_height = None if mount_height is None else float(mount_height)
        if not (settle_time >= 0):
            raise ConfigError(f"settle_time={settle_time!r}; expected >= 0 [s]")
        self.settle_time = float(settle_time)
        self.ghost = None
        self.video = None
        self.base: np.ndarray | None = None
        self._finished = False
        self._closed = False
        # A free rig is spawned on the ground by the world itself; a mounted one is lifted below.
        self.world = PyBulletWorld(urdf_path, fixed_base=self.fixed_base,
                                   base_position=(float(base_xy[0]), float(base_xy[1]), 0.0),
                                   gui=gui, physics_hz=physics_hz,
                                   control_hz=1.0 / self.control_dt, initial_state=None,
                                   position_gain=position_gain, velocity_gain=velocity_gain,
                                   flags=flags)
        try:
            self._setup(dof_names, rest_state, demonstrator_urdf, demonstrator_dofs, video,
                        ghost, ghost_offset, lateral_friction, int(video_every), video_size, gui)
        except BaseException:
            self.world.close()
            raise

    # ------------------------------------------------------------------ set-up
    def _setup(self, dof_names: Sequence[str], rest_state: Sequence[float] | None,
               demonstrator_urdf: Any, demonstrator_dofs: Sequence[str] | None, video: Any,
               ghost: bool | None, ghost_offset: float | None, lateral_friction: float | None,
               video_every: int, video_size: tuple[int, int], gui: bool) -> None:
        w = self.world
        cid, rid = w.client_id, w.robot_id
        self._cid, self._rid = cid, rid
        self.dof_names = tuple(dof_names)
        self._perm = _dof_permutation(w.joint_names, self.dof_names, f"rig {self.urdf_path.name}")
        if self._perm is None:
            self._inv = None
            order = np.arange(len(self.dof_names))
        else:
            self._inv = np.argsort(self._perm)
            order = self._perm
        self.lower, self.upper = w.lower[order], w.upper[order]
        self.velocity_limit, self.effort_limit = w.velocity_limit[order], w.effort_limit[order]
        self.substeps = w.substeps
        self.physics_hz = w.physics_hz
        if lateral_friction is not None:
            for k in range(-1, p.getNumJoints(rid, physicsClientId=cid)):
                p.changeDynamics(rid, k, lateralFriction=float(lateral_friction),
                                 physicsClientId=cid)
        rest = (np.clip(np.zeros(len(self.dof_names)), self.lower, self.upper)
                if rest_state is None else self._check(rest_state, "rest_state"))
        self.rest_state = rest
        self._joints = w._joint_ids
        self._weight = -GRAVITY * sum(p.getDynamicsInfo(rid, k, physicsClientId=cid)[0]
                                      for k in range(-1, p.getNumJoints(rid, physicsClientId=cid)))
        # base pose in and out: PyBullet reports the base's inertial frame, we the link frame
        local = p.getDynamicsInfo(rid, -1, physicsClientId=cid)[3:5]
        self._local = (tuple(local[0]), tuple(local[1]))
        inv = p.invertTransform(*self._local)
        self._local_inv = None if np.allclose(np.concatenate(inv), np.concatenate(_IDENTITY),
                                              atol=1e-12) else inv
        self._orientation = tuple(w.base_pose()[1])
        xy = tuple(w.base_pose()[0][:2])
        self._xy = (float(xy[0]), float(xy[1]))
        self._mount_z: float | None = None
        self._mount_pose: tuple[tuple[float, ...], tuple[float, ...]] | None = None
        self._place(rest)
        self.base_height = float(w.base_pose()[0][2])
        lo, hi = _aabb(cid, rid)
        self._size = float(np.max(hi - lo))
        self._center = (lo + hi) / 2.0
        self._box = (np.asarray(lo, float), np.asarray(hi, float))
        self._video_aspect = float(video_size[0]) / float(video_size[1])
        if ghost is None:
            ghost = demonstrator_urdf is not None
        if ghost:
            if demonstrator_urdf is None or demonstrator_dofs is None:
                raise ConfigError("a ghost needs demonstrator_urdf and demonstrator_dofs")
            self._add_ghost(demonstrator_urdf, demonstrator_dofs, ghost_offset)
        if video is not None:
            self._add_video(Path(video), video_every, video_size)
        if gui:
            t, dist = self._camera()
            p.resetDebugVisualizerCamera(dist, 90.0, -15.0, t, physicsClientId=cid)

    def _place(self, state: np.ndarray) -> None:
        """Joints to ``state``, zero velocities, the root on its mount or standing on the plane."""
        w = self.world
        file_state = state if self._inv is None else state[self._inv]
        w.reset(file_state)  # joints and motor targets; the base keeps its pose for now
        if self.fixed_base and self._mount_z is not None:  # the mount stays where it was set up
            return
        if self._stand_z is not None:
            z = self._stand_z
        else:
            z = float(w.base_pose()[0][2]) - _aabb(self._cid, self._rid)[0][2]
        if self.fixed_base:
            if self.mount_height is None:
                z += self.clearance
            elif self.mount_height < z:
                raise ConfigError(f"mount_height={self.mount_height} m puts the rig into the "
                                  f"plane; its rest pose needs a root at >= {z:.3f} m")
            else:
                z = self.mount_height
        w.reset(file_state, base_position=(*self._xy, z), base_orientation=self._orientation)
        if self.fixed_base:
            self._mount_z = z
            # a fixed base does not move: read its pose once, not at every step
            self._mount_pose = self._read_base()
        else:
            self._set_down()

    def _set_down(self) -> None:
        """Lower a free rig onto the plane gently: its base is held by a fixed constraint whose
        force limit ramps from twice the rig's weight to 0 over ``settle_time``.

        Dropped at once, the landing impulse saturates weak ankles (the built-in humanoid's are
        11 N m) and tips a rig whose centre of mass is close to the edge of its feet (the
        humanoid's is 3 mm in front of its heels) over before the run starts.
        """
        cid, rid = self._cid, self._rid
        n = round(self.settle_time * self.physics_hz)
        if n <= 0:
            return
        pos, orn = p.getBasePositionAndOrientation(rid, physicsClientId=cid)
        c = p.createConstraint(rid, -1, -1, -1, p.JOINT_FIXED, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                               pos, childFrameOrientation=orn, physicsClientId=cid)
        try:
            for k in range(n):
                p.changeConstraint(c, pos, orn, maxForce=2.0 * self._weight * (1.0 - k / n),
                                   physicsClientId=cid)
                p.stepSimulation(physicsClientId=cid)
        finally:
            p.removeConstraint(c, physicsClientId=cid)

    def _add_ghost(self, urdf: Any, dofs: Sequence[str], offset: float | None) -> None:
        w = self.world
        ghost = w.add_ghost(urdf, base_position=(0.0, 0.0, 0.0), rgba=GHOST_RGBA)
        self._ghost_dofs = tuple(dofs)
        gperm = _dof_permutation(ghost.joint_names, self._ghost_dofs, f"ghost {Path(urdf).name}")
        if any(s != 1 for s in ghost.joint_sizes):
            raise ConfigError(f"ghost {Path(urdf).name}: a replayed demonstrator needs 1-DOF joints")
        self._ghost_inv = None if gperm is None else np.argsort(gperm)
        lo, hi = _aabb(self._cid, ghost.id)
        size = float(np.max(hi - lo))
        if offset is None:
            offset = 0.35 * (self._size + size)
        # the ghost hangs like a mounted rig (its lowest point at rest ``clearance`` above the
        # plane), its root no lower than the rig's: a "V" beside a human is at waist height
        z = max(self.clearance - float(lo[2]), self.base_height)
        self._ghost_base = (self._xy[0], self._xy[1] + float(offset), z)
        ghost.set_state(np.zeros(len(ghost.joint_names)), base_position=self._ghost_base)
        # Asleep and unable to wake, the ghost costs no physics and moves only when posed (its
        # hold motors alone would make every physics step 2-6 times dearer: a human ghost's 28
        # motor rows cost ~260 us a step, the upper-torso rig itself ~50 us). The order matters:
        # a multibody must be allowed to sleep before it can be put to sleep.
        for state in (p.ACTIVATION_STATE_ENABLE_SLEEPING, p.ACTIVATION_STATE_SLEEP,
                      p.ACTIVATION_STATE_DISABLE_WAKEUP):
            p.changeDynamics(ghost.id, -1, activationState=state, physicsClientId=self._cid)
        self.ghost = ghost
        self.ghost_offset = float(offset)
        self._ghost_size = size
        g = np.asarray(self._ghost_base, float)
        self._ghost_box = (np.asarray(lo, float) + g, np.asarray(hi, float) + g)

    def _camera(self) -> tuple[tuple[float, float, float], float]:
        """Camera target (3,) [m] and distance [m] that frame the rig and its ghost: the
        centre of their bounding boxes at rest, far enough (60 deg vertical field of view,
        the video's aspect) for the boxes' extent across and up the picture from the view's
        angle, with 10 % to spare."""
        from bodymap.sim.video import VIEWS

        lo, hi = self._box
        if self.ghost is not None:
            lo, hi = np.minimum(lo, self._ghost_box[0]), np.maximum(hi, self._ghost_box[1])
        lo = np.array([lo[0], lo[1], max(float(lo[2]), 0.0)])  # the plane is the floor
        c, ext = (lo + hi) / 2.0, hi - lo
        yaw, pitch = (math.radians(a) for a in VIEWS[self._view])
        across = abs(ext[0] * math.cos(yaw)) + abs(ext[1] * math.sin(yaw))
        depth = abs(ext[0] * math.sin(yaw)) + abs(ext[1] * math.cos(yaw))
        up = abs(ext[2] * math.cos(pitch)) + abs(depth * math.sin(pitch))
        half = math.tan(math.radians(30.0))
        dist = 1.1 * max(up / 2.0 / half, across / 2.0 / (half * self._video_aspect)) + depth / 2.0
        return (float(c[0]), float(c[1]), float(c[2])), max(dist, 0.3)

    def _add_video(self, path: Path, every: int, size: tuple[int, int]) -> None:
        from bodymap.sim.video import VIEWS, VideoRecorder

        target, distance = self._camera()
        yaw, pitch = VIEWS[self._view]
        # checks the suffix and, for MP4, that imageio is there; writes nothing yet
        video = VideoRecorder(self.world, path, size=size, target=target, distance=distance,
                              yaw=yaw, pitch=pitch, every=every,
                              fps=self.world.control_hz / every, follow=not self.fixed_base)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError(f"--video {str(path)!r}: cannot create its folder: {e.strerror}") from None
        if not os.access(path.parent, os.W_OK):
            raise ConfigError(f"--video {str(path)!r}: its folder is not writable")
        self.video = video

    def _check(self, values: Sequence[float], what: str) -> np.ndarray:
        return check_dof_vector(values, self.dof_names, what)

    # ------------------------------------------------------------------ the World protocol
    def reset(self, state: np.ndarray) -> Observation:
        """Teleport to ``state`` (m,) at rest (on the mount, or standing on the plane);
        return what is read back."""
        self._place(self._check(state, "state"))
        return self._read()

    def apply(self, command: np.ndarray, base: np.ndarray | None = None) -> Observation:
        """Position targets ``command`` (m,) [rad]; one control step; what is read back.
        ``base`` (a controller's own base pose) is ignored: physics moves the base."""
        self.world.apply(command if self._inv is None else command[self._inv])
        return self._read()

    def pose(self, state: np.ndarray, base: np.ndarray | None = None) -> None:
        """Show a recorded pose without a physics step (a replay): the joints at ``state``
        (m,), the root at ``base`` (7,: position [m], quaternion xyzw, the root link's frame)
        or, without one, where :meth:`reset` puts it."""
        s = self._check(state, "state")
        if base is None or self.fixed_base:
            self._place(s)
        else:
            self.world.reset(s if self._inv is None else s[self._inv],
                             base_position=base[:3], base_orientation=base[3:])

    def _read(self) -> Observation:
        """The joint positions (m,), the base pose (7,) and the joint velocities (m,) now.

        Two PyBullet queries a step: every joint at once, then the base pose (none for a
        mounted rig, whose base stays where :meth:`_place` put it).
        """
        cid, rid = self._cid, self._rid
        pos, vel, _, _ = zip(*p.getJointStates(rid, self._joints, cid))
        bp, bo = self._read_base() if self._mount_pose is None else self._mount_pose
        q = np.array(pos)
        if self._perm is not None:
            q, vel = q[self._perm], np.array(vel)[self._perm]
        self.base = base = np.array((*bp, *bo))
        return Observation(q, base, {"joint_velocity": vel})

    def _read_base(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The root link's pose as PyBullet has it now: position (3,) [m], quaternion xyzw."""
        bp, bo = p.getBasePositionAndOrientation(self._rid, self._cid)
        if self._local_inv is not None:
            bp, bo = p.multiplyTransforms(bp, bo, *self._local_inv)
        return bp, bo

    def on_step(self, k: int, demonstrator_state: np.ndarray, imitator_state: np.ndarray) -> None:
        """Pose the ghost as the demonstrator at step ``k``; capture a video frame if due."""
        if self.ghost is not None:
            s = demonstrator_state if self._ghost_inv is None else demonstrator_state[self._ghost_inv]
            self.ghost.set_state(s)
        if self.video is not None:
            self.video.step()

    def finish(self) -> dict[str, Any]:
        """Write the video (if any); what the run should know about the world."""
        self._finished = True
        out: dict[str, Any] = {"physics_hz": self.physics_hz, "substeps": self.substeps,
                               "mounted": self.fixed_base, "base_height": self.base_height}
        if self.video is not None:
            self.video.close()
            out["video"] = str(self.video.path)
            out["video_frames"] = len(self.video)
        return out

    def close(self) -> None:
        """Disconnect from PyBullet (idempotent). An unfinished video is dropped, not written."""
        if self._closed:
            return
        self._closed = True
        try:
            if self.video is not None and not self._finished:
                self.video.discard()
        finally:
            self.world.close()

    # ------------------------------------------------------------------ conveniences
    @property
    def closed(self) -> bool:
        return self._closed

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The root link's pose now: position (3,) [m], quaternion xyzw (4,)."""
        return self.world.base_pose()

    def base_tilt(self) -> float:
        """Angle [rad] between the root's z axis and the world's z axis."""
        return self.world.base_tilt()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        mount = "mounted" if self.fixed_base else "free"
        return (f"PyBulletRig({self.urdf_path.name}, {len(self.dof_names)} DOFs, "
                f"{mount}, {self.physics_hz:g} Hz physics x {self.substeps} per control step)")
