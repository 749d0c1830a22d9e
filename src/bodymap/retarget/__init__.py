r"""Retargeting: real human motion onto a robot, through the paper's correspondence matrices.

One retargeting run, from the file to the files::

    motion file ──► MotionClip ──► perception ──► Demonstration of the paper humanoid (or "V")
    (DeepMimic,      (joint world    (marker map,      │
     BVH)             positions)      rigid-chain FK)  ▼
                                          Correspondence C, affine: S_target = S^a C + b
                                                       │
                       subgoals ──► controller (paper rule | QP) ──► world (kinematic | PyBullet)
                                                       │
                      run folder: summary.json, trace.npz, correspondence.toml, figures,
                      joints.csv (time + one column per joint), motion.json (DeepMimic-style)

* **Perception** inverts the **rigid-chain** FK by default (``fk="rigid"``), the FK of the
  URDF the robots are: the paper's additive-angle FK cannot reach most poses of a walk
  within the humanoid's ranges (the torso leans, so spherical angles stop adding up) and
  clips them; the rigid inversion reaches every frame of ``humanoid3d_walk.txt``.
* **Standing offsets.** A correspondence matrix cannot add a constant, yet a robot such as
  the a1 cannot stand at 0 (its calves' limits are -2.70..-0.92 rad). The ready-made maps are
  therefore affine, ``S_target = S^a C + b`` with ``b`` (their ``[offset]`` table,
  :class:`~bodymap.correspondence.Correspondence`) the robot's standing pose: the human's rest
  pose (0) lands on the robot standing and human motion moves it about that pose. Actions
  ``A^a C`` and ``eps`` are unchanged (a constant cancels in differences). The run starts
  the robot at its standing pose (:attr:`bodymap.robots.Imitator.standing`), so DOFs the map
  leaves out hold that pose.
* **Nothing half-written.** Every input is read and checked before the run (motion file,
  map names against both bodies, output folder); the run happens in memory; the folder is
  written into a hidden sibling and renamed into place at the end (file by file, summary
  last, when the folder already exists), so an error or an interrupt leaves no partial run
  folder that looks complete.

The written joint trajectory has one row per recorded step of the run (row 0 = the start):

* ``joints.csv``: header ``time,<joint>,...``; ``time`` [s], joint positions [rad] (prismatic
  joints [m]), columns in the robot's DOF order (PyBullet's joint order), named by the URDF
  joint names (``SEG_theta`` for a built-in paper body).
* ``motion.json``: ``{"Loop": "wrap" | "none", "Frames": [[duration, base x, y, z,
  base qw, qx, qy, qz, joint...], ...]}`` like a DeepMimic clip (durations [s], the last 0),
  with the layout spelled out in the file (``"Layout"``, ``"JointNames"``, ``"FrameTime"``).
  The base pose is the root link's in the world (z up): read back from PyBullet, or the QP's
  own free-flyer motion in the kinematic world, or fixed (standing on the plane / on the
  mount) when nothing moves it.

A run plays the clip's frames, then goes on at most ``settle`` seconds until the final pose
is reached within ``tol`` or, in the kinematic world, has come no closer for
``SETTLE_PATIENCE`` (0.2 s) (default: 1 s with reactive subgoals; with a subgoal memory,
until the memory is done or ``max_steps``). ``summary.json`` gains a
``"retarget"`` section: perception (clipped frames, largest residual), robot (joint names,
standing pose), map (file, affine or not, mapped joints), tracking (the induced
relative-state metric during the clip and at the end, RMS and largest joint error over the
mapped joints [rad]), joint limits (violations beyond 0 in the kinematic world, beyond
:data:`bodymap.sim.rig.LIMIT_TOL` in PyBullet), balance (free base: largest tilt, lowest
root, fell or not; with the QP: CoM margin, slack, solver status counts) and timing.

API: :func:`retarget` for one clip; :class:`Retargeter` for many clips onto one robot (the
robot model, the map and the controller are loaded once); :func:`read_motion`,
:func:`marker_map_for` / :func:`bvh_marker_map`, :func:`see_clip` (perception);
:func:`load_map`, :func:`map_names` (ready-made maps in ``bodymap/data/maps``),
:func:`conform` (a hand-written map placed onto two bodies' DOFs).
"""

from __future__ import annotations

from bodymap.retarget.command import retarget_command
from bodymap.retarget.files import MOTION_LAYOUT, Retargeting
from bodymap.retarget.maps import conform, load_map, map_names, map_path
from bodymap.retarget.motion import bvh_marker_map, marker_map_for, read_motion, see_clip
from bodymap.retarget.runner import (
    BALANCE_SPEED,
    DEFAULT_SETTLE,
    PHYSICS_LIMIT_MARGIN,
    SETTLE_PATIENCE,
    Retargeter,
    prepare,
    retarget,
    run_prepared,
)
from bodymap.retarget.summary import FALL_TILT

__all__ = [
    "BALANCE_SPEED",
    "DEFAULT_SETTLE",
    "FALL_TILT",
    "MOTION_LAYOUT",
    "PHYSICS_LIMIT_MARGIN",
    "SETTLE_PATIENCE",
    "Retargeter",
    "Retargeting",
    "bvh_marker_map",
    "conform",
    "load_map",
    "map_names",
    "map_path",
    "marker_map_for",
    "prepare",
    "read_motion",
    "retarget",
    "retarget_command",
    "run_prepared",
    "see_clip",
]

