"""Standing a free robot on the ground: where its base goes for a pose, and how its feet sit.

:func:`standing_base` is the one rule every world places a free-standing robot by at the
start of a run (the kinematic world through the QP controller's first step, PyBullet through
the rig's spawn height, given by the runner): the base upright (identity orientation) at the
height that puts the lowest point of the feet's contact geometry on the plane z = 0. The
contact geometry is that of :func:`bodymap.balance.contacts.foot_contact_candidates` (a
sphere's centre and radius, a cylinder's end centres and radius, a box's corners) and the
vertices of the foot links' meshes (:func:`bodymap.balance.contacts.mesh_vertices`, read
with coal), so a mesh foot (the Go2's) stands on its bottom, not on its link origin.

:func:`foot_bottoms` gives each foot's lowest point in a pose (the check reported in
``summary.json``: a foot more than :data:`STAND_TOL` above the ground at the start is a
warning, not a lifted foot taken silently).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["STAND_TOL", "StandingChoice", "choose_standing", "foot_bottoms", "foot_report",
           "standing_base"]

#: How far [m] a foot's lowest point may be above the ground at the start and still be
#: taken as standing, when no run says otherwise (a run states its own, the balance's
#: ``contact_tol``, in ``summary.json``): the default ``contact_tol``.
STAND_TOL = 0.01

_IDENTITY_BASE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)


def foot_bottoms(robot: Any, pose: np.ndarray, feet: Sequence[str] | None = None,
                 base: np.ndarray | None = None) -> np.ndarray:
    """Lowest point [m] of each foot's contact geometry (n_feet,), robot at ``pose``.

    Args:
        robot: A :class:`bodymap.robot.Robot` (its kinematics are updated to the pose).
        pose: (m,) joint positions [rad].
        feet: Foot links (default ``robot.feet``); links of one rigid body are not merged.
        base: (7,) base pose (xyz [m], quaternion xyzw); default the identity.
    """
    feet = tuple(robot.feet if feet is None else feet)
    robot.update(np.asarray(pose, dtype=float),
                 None if base is None or not robot.floating_base else np.asarray(base))
    return np.array([_foot_z(robot, foot).min() for foot in feet])


def _foot_z(robot: Any, foot: str) -> np.ndarray:
    """Heights [m] of a foot's contact points less their reach, then of its mesh vertices
    (robot kinematics computed)."""
    from bodymap.balance.contacts import foot_contact_candidates, mesh_vertices

    R, p = robot.frame_rotation(foot), robot.frame_position(foot)
    pts, reach = foot_contact_candidates(robot.path, foot)
    v = mesh_vertices(robot.path, foot)
    return np.concatenate([(pts @ R[2]) + p[2] - reach, v @ R[2] + p[2]])


def standing_base(robot: Any, pose: np.ndarray, feet: Sequence[str] | None = None
                  ) -> np.ndarray:
    """Base pose (7,) (xyz [m], quaternion xyzw) standing ``robot`` at ``pose`` on z = 0.

    Upright (identity orientation), x = y = 0, and z such that the lowest point of the feet's
    contact geometry (:func:`foot_bottoms`) touches the plane. A robot without feet (or a
    fixed base) gets the identity.

    Used by the QP controller's first step (kinematic world), by the PyBullet rig's spawn
    (through the runner) and by ``bodymap inspect``.
    """
    base = np.array(_IDENTITY_BASE)
    feet = tuple(robot.feet if feet is None else feet)
    if not feet:
        return base
    base[2] = -float(foot_bottoms(robot, pose, feet).min())
    return base


# ---------------------------------------------------------------------------- the run's pose
@dataclass(frozen=True)
class StandingChoice:
    """The pose a run starts in and why.

    Attributes:
        pose: (m,) joint positions [rad], within the limits.
        source: Where it came from, for ``summary.json`` (one line).
        clipped: DOF names whose given value was outside the limits (clipped into them).
    """

    pose: np.ndarray
    source: str
    clipped: tuple[str, ...] = ()


def choose_standing(model: Any, default: np.ndarray, default_source: str, C: Any = None,
                    demonstrator: Any = None, declared: Mapping[str, float] | None = None,
                    ) -> StandingChoice:
    """The start pose of a run, in this order of precedence:

    1. ``declared`` ``{DOF name: value}`` (a map's ``[robot] standing`` table), over
       ``default`` for the DOFs it does not name;
    2. an affine map's target for the demonstrator at rest (``C.target_state`` of the rest
       state: the ``[offset]`` where the rest maps to 0), on every DOF the map weights or
       offsets, over ``default`` for the others: the map's offset is the standing pose;
    3. ``default`` (a named robot's standing pose, a rig's or a URDF's rest state).

    Args:
        model: The imitator's model (``dof_names``, ``dof_index``, ``lower``, ``upper``).
        default: (m,) the imitator's own standing pose [rad].
        default_source: What ``default`` is (for the summary).
        C: The run's correspondence (conformed to the bodies), or None.
        demonstrator: The demonstrator body (its ``rest_state``), with ``C``.
        declared: A standing pose declared for the run.

    Raises:
        UnknownNameError: a declared name that is no DOF of the model.
    """
    pose = np.array(default, dtype=float)
    if declared:
        for name, v in declared.items():
            pose[model.dof_index(name)] = float(v)
        source = "declared in the map's [robot] standing table"
    elif C is not None and demonstrator is not None and C.has_offset:
        rest = np.asarray(demonstrator.rest_state(), dtype=float)
        target = C.target_state(rest[None, :])[0]
        used = (np.asarray(C.eps) > 0) | (np.asarray(C.offset) != 0)
        pose[used] = target[used]
        source = "the map's [offset] (the map's target for the demonstrator at rest)"
    else:
        return StandingChoice(pose, default_source)
    lower, upper = np.asarray(model.lower), np.asarray(model.upper)
    out = (pose < lower) | (pose > upper)
    clipped = tuple(n for n, o in zip(model.dof_names, out) if o)
    return StandingChoice(np.clip(pose, lower, upper), source, clipped)


def foot_report(robot: Any, pose: np.ndarray, base: np.ndarray, tol: float,
                feet: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
    """Each foot at the start: ``{link: {"height_m": lowest point above z = 0 [m],
    "contact": "point" | "flat", "points": contact points within tol of its lowest}}``."""
    feet = tuple(robot.feet if feet is None else feet)
    robot.update(np.asarray(pose, dtype=float), np.asarray(base) if robot.floating_base else None)
    out: dict[str, dict[str, Any]] = {}
    for foot in feet:
        z = _foot_z(robot, foot)
        n = int(np.count_nonzero(z <= z.min() + tol))
        out[foot] = {"height_m": float(z.min()), "contact": "point" if n == 1 else "flat",
                     "points": n}
    return out
