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

:func:`find_standing` finds a standing pose for a free robot that declares none (a URDF given
by its path, with a map that has no ``[offset]`` or ``[robot] standing``): the joints nearest
the rest pose, the base upright, the feet's lowest points level, the CoM over their centroid.
:func:`choose_standing` picks a run's start pose (declared, the map's offset, found, or the
robot's own).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["FOUND_SOURCE", "STAND_TOL", "StandingChoice", "choose_standing", "find_standing",
           "foot_bottoms", "foot_report", "standing_base"]

#: How far [m] a foot's lowest point may be above the ground at the start and still be
#: taken as standing, when no run says otherwise (a run states its own, the balance's
#: ``contact_tol``, in ``summary.json``): the default ``contact_tol``.
STAND_TOL = 0.01

_IDENTITY_BASE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)

#: The spread [rad] of the fixed nudge :func:`find_standing` restarts from when its reference
#: is singular (a leg straight: its feet cannot be levelled to first order).
_NUDGE = 0.2

#: The source string of a pose :func:`find_standing` found (``summary.json``, ``inspect``).
FOUND_SOURCE = "found by bodymap: feet level on the ground, CoM over them"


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


# ---------------------------------------------------------------------------- finding a pose
def _foot_geometry(robot: Any, feet: Sequence[str]) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Per foot: its frame id, the points (k, 3) of its contact geometry in its frame (the
    candidates of :func:`_foot_z`, then its mesh vertices) and their reach (k,) [m]."""
    from bodymap.balance.contacts import foot_contact_candidates, mesh_vertices

    out = []
    for foot in feet:
        pts, reach = foot_contact_candidates(robot.path, foot)
        v = mesh_vertices(robot.path, foot)
        out.append((robot.frame_id(foot), np.vstack([pts, v]),
                    np.concatenate([reach, np.zeros(len(v))])))
    return out


def _lowest(robot: Any, geometry: list[tuple[int, np.ndarray, np.ndarray]], m: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each foot's lowest point (n, 3) [m] (the touching point: the candidate's xy, its z less
    its reach) and d point / d joints (n, 3, m), robot kinematics computed."""
    pts, jac = [], []
    for fid, local, reach in geometry:
        R, P = robot.frame_rotation(fid), robot.frame_position(fid)
        world = local @ R.T + P
        k = int(np.argmin(world[:, 2] - reach))
        d = world[k] - P
        J = robot.frame_jacobian(fid)[:, -m:]
        Jv, Jw = J[:3], J[3:]
        pts.append(np.array([world[k, 0], world[k, 1], world[k, 2] - reach[k]]))
        jac.append(Jv + np.cross(Jw.T, d).T)  # v + w x d, per joint column
    return np.array(pts), np.array(jac)


def find_standing(robot: Any, feet: Sequence[str] | None = None,
                  reference: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, Any]]:
    """A standing pose for a free robot that declares none: the joints nearest ``reference``
    (default 0 clipped into the limits, :meth:`bodymap.robot.Robot.rest_state`) within the
    limits such that, the base upright, every foot's lowest point is at the same height and
    the CoM's horizontal projection is over the centroid of those points.

    A small SLSQP problem over the joints (minimise ``|q - reference|^2`` subject to those
    equalities, with Pinocchio's Jacobians of the feet's lowest points and of the CoM), so a
    robot whose rest pose already stands barely moves. Deterministic.

    Args:
        robot: A floating-base :class:`bodymap.robot.Robot`.
        feet: Foot links (default ``robot.feet``).
        reference: (m,) the neutral pose [rad] to stay near.

    Returns:
        ``(pose (m,), report)``; the report: ``converged``, ``iterations``, ``feet_level_mm``
        (the spread of the feet's heights), ``com_offset_mm`` (CoM to the feet's centroid,
        horizontally), ``moved_rad`` (the largest change from ``reference``).
    """
    from scipy.optimize import minimize

    feet = tuple(robot.feet if feet is None else feet)
    lower, upper = np.asarray(robot.lower, dtype=float), np.asarray(robot.upper, dtype=float)
    x0 = np.clip(np.asarray(robot.rest_state() if reference is None else reference,
                            dtype=float), lower, upper)
    m = x0.size
    if len(feet) < 2 or m == 0:
        return x0, {"converged": True, "iterations": 0, "feet_level_mm": 0.0,
                    "com_offset_mm": 0.0, "moved_rad": 0.0}
    geometry = _foot_geometry(robot, feet)
    n = len(feet)
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def residual(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = x.tobytes()
        if key not in cache:
            robot.update(x)
            pts, J = _lowest(robot, geometry, m)
            com, Jc = robot.com(), robot.com_jacobian()[:, -m:]
            r = np.concatenate([pts[1:, 2] - pts[0, 2], com[:2] - pts[:, :2].mean(axis=0)])
            dr = np.vstack([J[1:, 2] - J[0, 2], Jc[:2] - J[:, :2].mean(axis=0)])
            cache.clear()
            cache[key] = (r, dr)
        return cache[key]

    bounds = [(lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None)
              for lo, hi in zip(lower, upper)]

    def solve(start: np.ndarray) -> tuple[np.ndarray, np.ndarray, Any]:
        res = minimize(lambda x: 0.5 * float((x - x0) @ (x - x0)), start, jac=lambda x: x - x0,
                       method="SLSQP", bounds=bounds,
                       constraints=[{"type": "eq", "fun": lambda x: residual(x)[0],
                                     "jac": lambda x: residual(x)[1]}],
                       options={"maxiter": 200, "ftol": 1e-12})
        pose = np.clip(res.x, lower, upper)
        return pose, residual(pose)[0], res

    def ok(r: np.ndarray) -> bool:
        return bool(np.all(np.isfinite(r)) and np.ptp(np.r_[0.0, r[:n - 1]]) < 1e-3
                    and np.hypot(*r[n - 1:]) < 1e-3)

    pose, r, res = solve(x0)
    if not ok(r):  # a singular start (legs straight): again from a fixed nudge of it
        nudge = np.random.default_rng(0).normal(0.0, _NUDGE, m)
        pose, r, res = solve(np.clip(x0 + nudge, lower, upper))
    found = ok(r)
    if not found:  # no pose found: the reference, said so
        pose, r = x0, residual(x0)[0]
    return pose, {"converged": found, "iterations": int(res.nit),
                  "feet_level_mm": float(np.ptp(np.r_[0.0, r[:n - 1]])) * 1000,
                  "com_offset_mm": float(np.hypot(*r[n - 1:])) * 1000,
                  "moved_rad": float(np.abs(pose - x0).max())}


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
                    find: bool = False) -> StandingChoice:
    """The start pose of a run, in this order of precedence:

    1. ``declared`` ``{DOF name: value}`` (a map's ``[robot] standing`` table), over
       ``default`` for the DOFs it does not name;
    2. an affine map's target for the demonstrator at rest (``C.target_state`` of the rest
       state: the ``[offset]`` where the rest maps to 0), on every DOF the map weights or
       offsets, over ``default`` for the others: the map's offset is the standing pose;
    3. with ``find`` (a free robot given by its URDF, which declares no pose): the pose
       :func:`find_standing` finds near ``default`` on the model's feet (source
       :data:`FOUND_SOURCE`), unless it finds none;
    4. ``default`` (a named robot's standing pose, a rig's or a URDF's rest state).

    Args:
        model: The imitator's model (``dof_names``, ``dof_index``, ``lower``, ``upper``).
        default: (m,) the imitator's own standing pose [rad].
        default_source: What ``default`` is (for the summary).
        C: The run's correspondence (conformed to the bodies), or None.
        demonstrator: The demonstrator body (its ``rest_state``), with ``C``.
        declared: A standing pose declared for the run.
        find: Find a standing pose when none is declared or given by an offset.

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
    elif find:
        found, report = find_standing(model, model.feet, pose)
        return StandingChoice(found, FOUND_SOURCE if report["converged"] else default_source)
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
