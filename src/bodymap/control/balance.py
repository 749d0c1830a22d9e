"""Contact points of a foot from the link's collision shapes in the URDF: a sphere touches
with its centre over the ground, a cylinder or capsule with the centres of its two ends (a
lying cylinder touches along the segment between them, a standing one under one end), a box
with its corners. Of these candidates only those within ``tol`` of the foot's lowest one in a
reference pose are kept (:func:`bodymap.balance.geometry.lowest_points`): the tip of a leg
that stands on its end, both ends of a lying foot, the four bottom corners of a flat sole.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bodymap.urdf_reader import read_urdf

__all__ = [
    "foot_contact_candidates",
    "foot_contact_points",
]


def foot_contact_points(urdf: str | Path, link: str, shapes_only: bool = False) -> np.ndarray:
    """Candidate contact points (k, 3) of a link in its frame [m]; see
    :func:`foot_contact_candidates` (which also gives how far below each the shape reaches)."""
    return foot_contact_candidates(urdf, link, shapes_only)[0]


def foot_contact_candidates(urdf: str | Path, link: str,
                            shapes_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Candidate contact points of a link, from its collision shapes, in the link frame [m].

    Sphere: its centre. Cylinder or capsule: the centres of its two ends. Box: its eight
    corners. Mesh (or no collision shape): the link origin. Pick the touching ones with
    :func:`bodymap.balance.geometry.lowest_points`.

    Args:
        urdf: The URDF file.
        link: The link's name.
        shapes_only: Give no point for a link without collision shapes (instead of its origin).

    Returns:
        ``(points (k, 3) in the link frame [m], reach (k,) [m])``: how far below a point the
        shape may touch (a sphere's or cylinder's radius, 0 for a box corner or an origin);
        k = 0 only with ``shapes_only``.

    Raises:
        RobotLoadError: unreadable file or no such link.
    """
    shapes = read_urdf(urdf).link(link).collisions
    points: list[np.ndarray] = []
    reach: list[float] = []
    for shape in shapes:
        xyz = shape.xyz
        if shape.kind == "sphere":
            points.append(xyz.copy())
            reach.append(shape.size[0])
        elif shape.kind in ("cylinder", "capsule"):
            radius, length = shape.size
            half = 0.5 * length
            axis = shape.rotation[:, 2]
            points += [xyz + axis * half, xyz - axis * half]
            reach += [radius] * 2
        elif shape.kind == "box":
            sx, sy, sz = 0.5 * np.array(shape.size)
            R = shape.rotation
            for cx in (-sx, sx):
                for cy in (-sy, sy):
                    for cz in (-sz, sz):
                        points.append(xyz + R @ np.array([cx, cy, cz]))
                        reach.append(0.0)
        else:  # mesh: no cheap skeleton; the link origin
            points.append(np.zeros(3))
            reach.append(0.0)
    if not points:
        if shapes_only:
            return np.zeros((0, 3)), np.zeros(0)
        points.append(np.zeros(3))
        reach.append(0.0)
    return np.array(points), np.array(reach)
