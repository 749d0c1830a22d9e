"""A robot's collision geometry as Pinocchio builds it, with every mesh replaced by its
convex hull, and the points and bounding spheres bodymap's fast queries use.

:func:`collision_geometry` reads a URDF's ``<collision>`` elements with
``pinocchio.buildGeomFromUrdf`` (meshes found through the file's folder and its mesh
folders) and replaces each mesh's triangle BVH by its convex hull (``coal.Convex``, qhull):
a convex shape has a cheap signed distance (GJK, and EPA inside), a triangle soup has
neither a cheap distance nor an inside. Each shape also gets

* **points** in its parent joint's frame with a radius each, whose lowest one (z minus
  radius) is the shape's lowest point in the world: a sphere's centre (its radius), a
  capsule's two end centres (its radius), a box's 8 corners, a cylinder's two rims sampled
  at :data:`RIM_POINTS` angles each (below the true rim by at most ``r (1 - cos(pi /
  RIM_POINTS))``, 0.5 % of the radius), a convex hull's vertices; any other shape its local
  bounding box's 8 corners (a conservative point: never above the shape's lowest one);
* a **bounding sphere** (centre in the parent joint's frame, radius) and a **bounding
  capsule** (a segment along the points' principal axis and a radius), for the broad phase
  of distances and of the ground.

Each shape also has a few **ground points** (a subset of its points: a sphere's centre, a
capsule's ends, a box's corners, 8 points on each rim of a cylinder, the vertices of a hull
that are extreme along :data:`GROUND_DIRECTIONS` directions): the points that may become
the lowest when the shape turns, for the ground's linearised rows.

The result is computed once per version of the file (:func:`bodymap.fileio.parsed`) and
shared: callers do not modify it (each :class:`~bodymap.collision.CollisionModel` makes its
own ``GeometryData``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from bodymap.errors import RobotLoadError
from bodymap.native_output import quiet_native_output

__all__ = ["GROUND_DIRECTIONS", "RIM_POINTS", "CollisionGeometry", "collision_geometry",
           "shape_points"]

#: Points sampled on each rim of a cylinder, for its lowest point.
RIM_POINTS = 32
#: Directions along which a hull's extreme vertices are its ground points.
GROUND_DIRECTIONS = 48


@dataclass(frozen=True)
class CollisionGeometry:
    """The collision shapes of one URDF (module doc); G shapes, N points.

    Attributes:
        model: The ``pinocchio.GeometryModel`` (meshes as ``coal.Convex`` hulls; no
            collision pairs: those are the :class:`~bodymap.collision.CollisionModel`'s).
        link: (G,) the link each shape belongs to.
        joint: (G,) Pinocchio joint (body) each shape moves with.
        kind: (G,) ``"sphere" | "capsule" | "cylinder" | "box" | "convex" | "other"``.
        points: (N, 3) every shape's points in its joint's frame [m], shape after shape.
        radius: (N,) each point's radius [m] (0 for vertices and corners).
        start: (G + 1,) shape g's points are ``points[start[g]:start[g + 1]]``.
        center: (G, 3) bounding sphere centres in the joint frames [m].
        bound: (G,) bounding sphere radii [m] (every point's distance plus its radius).
        segment: (G, 2, 3) the bounding capsules' segment ends in the joint frames [m].
        capsule: (G,) the bounding capsules' radii [m].
        ground: (M,) indices into ``points`` of every shape's ground points, shape after
            shape (shape g's are ``ground[ground_start[g]:ground_start[g + 1]]``).
        ground_start: (G + 1,) offsets into ``ground``.
    """

    model: pin.GeometryModel
    link: tuple[str, ...]
    joint: np.ndarray
    kind: tuple[str, ...]
    points: np.ndarray
    radius: np.ndarray
    start: np.ndarray
    center: np.ndarray
    bound: np.ndarray
    segment: np.ndarray
    capsule: np.ndarray
    ground: np.ndarray
    ground_start: np.ndarray


def _directions(n: int) -> np.ndarray:
    """(n, 3) unit vectors spread over the sphere (a Fibonacci lattice)."""
    i = np.arange(n) + 0.5
    phi = np.arccos(1.0 - 2.0 * i / n)
    theta = math.pi * (1.0 + 5.0 ** 0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)],
                    axis=1)


def ground_subset(kind: str, points: np.ndarray) -> np.ndarray:
    """Indices of a shape's ground points among its points (module doc)."""
    if kind == "cylinder":
        step = max(1, RIM_POINTS // 8)
        return np.concatenate([np.arange(0, RIM_POINTS, step),
                               RIM_POINTS + np.arange(0, RIM_POINTS, step)])
    if kind in ("convex", "other") and len(points) > 8:
        return np.unique(np.argmax(points @ _directions(GROUND_DIRECTIONS).T, axis=0))
    return np.arange(len(points))


def bounding_capsule(points: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, float]:
    """A capsule holding every point's ball: ``(segment ends (2, 3), radius)`` [m], the
    segment along the points' principal axis over their extent along it."""
    c = points.mean(axis=0)
    X = points - c
    if len(points) < 2 or not np.any(X):
        return np.stack([c, c]), float(np.max(radius))
    axis = np.linalg.eigh(X.T @ X)[1][:, -1]
    t = X @ axis
    rho = float(np.max(np.linalg.norm(X - t[:, None] * axis, axis=1) + radius))
    return np.stack([c + t.min() * axis, c + t.max() * axis]), rho


def shape_points(geometry: object) -> tuple[str, np.ndarray, np.ndarray]:
    """``(kind, points (k, 3), radii (k,))`` of one coal shape in its own frame [m] (the
    rule of the module doc)."""
    import coal

    if isinstance(geometry, coal.Sphere):
        return "sphere", np.zeros((1, 3)), np.array([geometry.radius])
    if isinstance(geometry, coal.Capsule):
        h = geometry.halfLength
        return "capsule", np.array([[0.0, 0.0, h], [0.0, 0.0, -h]]), np.full(2, geometry.radius)
    if isinstance(geometry, coal.Cylinder):
        a = np.linspace(0.0, 2.0 * math.pi, RIM_POINTS, endpoint=False)
        rim = np.stack([geometry.radius * np.cos(a), geometry.radius * np.sin(a),
                        np.zeros(RIM_POINTS)], axis=1)
        top, bottom = rim.copy(), rim.copy()
        top[:, 2] = geometry.halfLength
        bottom[:, 2] = -geometry.halfLength
        return "cylinder", np.vstack([top, bottom]), np.zeros(2 * RIM_POINTS)
    if isinstance(geometry, coal.Box):
        s = np.asarray(geometry.halfSide, dtype=float)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
        return "box", corners, np.zeros(8)
    if isinstance(geometry, coal.ConvexBase):
        pts = np.array(geometry.points(), dtype=float).reshape(-1, 3)
        return "convex", pts, np.zeros(len(pts))
    geometry.computeLocalAABB()  # type: ignore[attr-defined]
    box = geometry.aabb_local  # type: ignore[attr-defined]
    lo, hi = np.asarray(box.min_), np.asarray(box.max_)
    corners = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    return "other", corners, np.zeros(8)


def _hulled(geom_model: pin.GeometryModel, path: Path) -> None:
    """Every mesh of ``geom_model`` replaced by its convex hull, in place."""
    import coal

    for obj in geom_model.geometryObjects:
        geo = obj.geometry
        if isinstance(geo, coal.BVHModelBase):
            if geo.num_vertices < 4:
                raise RobotLoadError(f"URDF {path}: collision mesh {obj.meshPath!r} of "
                                     f"{obj.name!r} has {geo.num_vertices} vertices; "
                                     "expected at least 4 (a solid)")
            geo.buildConvexHull(True, "Qt")
            obj.geometry = geo.convex


def _mesh_dirs(path: Path) -> list[str]:
    """The folders a ``package://`` mesh name may be relative to: the file's and its parents'."""
    return [str(d) for d in [path.parent, *path.parent.parents][:4]]


def _build(path: Path, model: pin.Model) -> CollisionGeometry:
    try:
        with quiet_native_output():
            geom_model = pin.buildGeomFromUrdf(model, str(path), pin.COLLISION,
                                               package_dirs=_mesh_dirs(path))
    except Exception as exc:  # Pinocchio raises ValueError / RuntimeError
        raise RobotLoadError(f"Pinocchio cannot read the collision geometry of URDF {path}: "
                             f"{exc}") from exc
    _hulled(geom_model, path)
    links, joints, kinds, pts, rads, start = [], [], [], [], [], [0]
    centers, bounds, segments, capsules = [], [], [], []
    ground, gstart = [], [0]
    for obj in geom_model.geometryObjects:
        links.append(model.frames[obj.parentFrame].name)
        joints.append(int(obj.parentJoint))
        kind, p, r = shape_points(obj.geometry)
        sub = ground_subset(kind, p) + start[-1]
        ground.append(sub)
        gstart.append(gstart[-1] + len(sub))
        M = obj.placement
        p = p @ np.asarray(M.rotation).T + np.asarray(M.translation)
        kinds.append(kind)
        pts.append(p)
        rads.append(r)
        start.append(start[-1] + len(p))
        c = 0.5 * (p.min(axis=0) + p.max(axis=0))
        centers.append(c)
        bounds.append(float(np.max(np.linalg.norm(p - c, axis=1) + r)))
        seg, rho = bounding_capsule(p, r)
        segments.append(seg)
        capsules.append(rho)
    n = len(links)
    points = np.concatenate(pts) if pts else np.zeros((0, 3))
    radius = np.concatenate(rads) if rads else np.zeros(0)
    for a in (points, radius):
        a.setflags(write=False)
    return CollisionGeometry(geom_model, tuple(links), np.array(joints, dtype=np.int64),
                             tuple(kinds), points, radius, np.array(start, dtype=np.int64),
                             np.array(centers).reshape(n, 3), np.array(bounds),
                             np.array(segments).reshape(n, 2, 3), np.array(capsules),
                             np.concatenate(ground).astype(np.int64) if ground
                             else np.zeros(0, dtype=np.int64),
                             np.array(gstart, dtype=np.int64))


def collision_geometry(path: str | Path, floating_base: bool) -> CollisionGeometry:
    """The collision geometry of a URDF file (module doc), once per file version.

    Args:
        path: The URDF file.
        floating_base: Built on the model with a free-flyer root (joint 1 is the root body)
            or a fixed one (the root body is the world, joint 0).

    Raises:
        RobotLoadError: the file, a mesh or the geometry cannot be read.
    """
    from bodymap.fileio import parsed

    return parsed(Path(path), _parse, bool(floating_base))


def _parse(path: Path, floating_base: bool) -> CollisionGeometry:
    from bodymap.fileio import parsed
    from bodymap.robot import _model_and_tree

    model, _ = parsed(path, _model_and_tree, floating_base)
    return _build(path, model)
