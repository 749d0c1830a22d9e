"""A robot's feet over a motion: each foot's lowest point, its sole centre, its sole points.

A foot is one of the robot's foot links (:attr:`bodymap.robot.Robot.feet`, the links
:mod:`bodymap.balance.contacts` stands it on). Its contact geometry is the one every world
stands the robot by (:func:`bodymap.standing.standing_base`): the candidate points of its
collision shapes (:func:`bodymap.balance.contacts.foot_contact_candidates`: a sphere's
centre, a cylinder's end centres, a box's corners) less how far below each the shape
reaches, and the vertices of its collision meshes (:func:`bodymap.balance.contacts.mesh_vertices`).

* **bottom** (T, F) [m]: the lowest point of that geometry above the ground (z = 0);
* **centre** (T, F, 2) [m]: the horizontal position of the candidates' centroid (a point
  foot's sphere centre, a flat sole's middle): the point whose speed is the foot's;
* **points** (T, K, 3) [m]: the candidates' lowest points (their centres less the reach),
  for the support polygon; ``owner`` (K,) the foot of each.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from bodymap.balance.contacts import foot_contact_candidates, mesh_vertices
from bodymap.fileio import parsed
from bodymap.quality.kinematics import LinkPoses

__all__ = ["FootGeometry", "FootTracks"]


class FootTracks(NamedTuple):
    """The feet over T frames (module doc)."""

    bottom: np.ndarray  # (T, F) [m]
    centre: np.ndarray  # (T, F, 2) [m]
    points: np.ndarray  # (T, K, 3) [m]
    owner: np.ndarray  # (K,) foot index of each point


def _foot_shapes(path: Path, foot: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A foot link's contact candidates (k, 3), their reach (k,) and its mesh vertices
    (n, 3), in the link frame [m] (read once per file version)."""
    pts, reach = foot_contact_candidates(path, foot)
    out = (np.asarray(pts, dtype=float), np.asarray(reach, dtype=float),
           np.asarray(mesh_vertices(path, foot), dtype=float))
    for a in out:
        a.setflags(write=False)
    return out


class FootGeometry:
    """The contact geometry of a robot's feet, read once from its URDF.

    Args:
        robot: A :class:`bodymap.robot.Robot`.
        feet: Foot links (default ``robot.feet``).
    """

    def __init__(self, robot: Any, feet: Sequence[str] | None = None) -> None:
        self.feet = tuple(robot.feet if feet is None else feet)
        self._pts: list[np.ndarray] = []
        self._reach: list[np.ndarray] = []
        self._mesh: list[np.ndarray] = []
        for foot in self.feet:
            robot.frame_id(foot)  # an unknown link: UnknownNameError listing the links
            pts, reach, mesh = parsed(robot.path, _foot_shapes, foot)
            self._pts.append(pts)
            self._reach.append(reach)
            self._mesh.append(mesh)
        self.owner = np.array([i for i, p in enumerate(self._pts) for _ in range(len(p))],
                              dtype=np.intp)

    def tracks(self, poses: LinkPoses) -> FootTracks:
        """The feet over the frames, from the poses of the feet's links (``poses``: (T, F,
        ...) in :attr:`feet` order)."""
        R, p = poses.rotation, poses.position
        T, F = p.shape[0], len(self.feet)
        bottom = np.empty((T, F))
        centre = np.empty((T, F, 2))
        points = []
        for i in range(F):
            world = np.einsum("tij,kj->tki", R[:, i], self._pts[i]) + p[:, i, None]
            low = world.copy()
            low[..., 2] -= self._reach[i]
            z = low[..., 2].min(axis=1)
            if len(self._mesh[i]):
                z = np.minimum(z, (self._mesh[i] @ R[:, i, 2].T).min(axis=0) + p[:, i, 2])
            bottom[:, i] = z
            centre[:, i] = world[..., :2].mean(axis=1)
            points.append(low)
        pts = np.concatenate(points, axis=1) if points else np.zeros((T, 0, 3))
        return FootTracks(bottom, centre, pts, self.owner)
