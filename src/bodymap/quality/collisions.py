"""A motion's self-collisions and the lowest point of every link, frame by frame, from the
robot's collision geometry (:class:`bodymap.collision.CollisionModel`: the URDF's shapes,
meshes as convex hulls; the candidate link pairs, adjacent and always-touching ones left
out).

The broad phase runs on all frames at once, from the joint placements of
:class:`bodymap.quality.kinematics.MotionKinematics`: each shape's bounding sphere
(:attr:`bodymap.collision.geometry.CollisionGeometry.center`, ``bound``). Only where it
cannot rule a case out does the exact geometry come in:

* **lowest points** (T, L): a link's lowest point is exact (its shapes' points, as
  :meth:`CollisionModel.lowest_points`) in the frames where one of its bounding spheres
  reaches below :data:`EXACT_BELOW`; above it, the spheres' bottom (a lower bound, itself
  above :data:`EXACT_BELOW`);
* **self-collision** (T,): the smallest signed distance [m] over the candidate pairs that
  penetrate deeper than a tolerance in that frame (``inf`` in a frame without any): the
  pairs whose bounding spheres overlap by more than it are tested (coal's collision test
  on the hulls, through Pinocchio's ``computeCollision``; the signed distance of those that
  collide with ``computeDistance``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

__all__ = ["EXACT_BELOW", "MotionCollisions", "SelfCollisions", "motion_collisions"]

#: Height [m] under which a link's lowest point is computed exactly (module doc).
EXACT_BELOW = 0.05

_MODELS: dict[tuple[Any, ...], Any] = {}  # MotionCollisions per URDF version and standing pose


class SelfCollisions(NamedTuple):
    """Self-collision over T frames.

    Attributes:
        distance: (T,) the smallest signed distance of a candidate pair [m] (inf: none near).
        pair: (T,) index into ``pairs`` of that pair (-1: none near).
        pairs: The candidate link pairs.
    """

    distance: np.ndarray
    pair: np.ndarray
    pairs: tuple[tuple[str, str], ...]


def motion_collisions(robot: Any, standing: np.ndarray | None = None) -> MotionCollisions:
    """The :class:`MotionCollisions` of a robot (its URDF version, base and standing pose),
    built once and kept (eight at most)."""
    s = robot.rest_state() if standing is None else np.asarray(standing, dtype=float)
    st = robot.path.stat()
    key = (str(robot.path.resolve()), st.st_mtime_ns, st.st_size, robot.floating_base,
           s.tobytes())
    mc = _MODELS.get(key)
    if mc is None:
        if len(_MODELS) >= 8:
            _MODELS.pop(next(iter(_MODELS)))
        mc = _MODELS[key] = MotionCollisions(robot, s)
    return mc


class MotionCollisions:
    """The collision queries of one robot over whole motions (module doc).

    Args:
        robot: A :class:`bodymap.robot.Robot`.
        standing: (m,) its standing pose (the pose the always-touching pairs are found
            in); default its rest state.

    Raises:
        RobotLoadError: the collision geometry cannot be read.
    """

    def __init__(self, robot: Any, standing: np.ndarray | None = None) -> None:
        from bodymap.collision import CollisionModel

        self.robot = robot
        s = robot.rest_state() if standing is None else np.asarray(standing, dtype=float)
        self.cm = CollisionModel(robot, s)
        geo = self.cm.geometry
        self.links: tuple[str, ...] = self.cm.links
        self._joint = np.asarray(geo.joint, dtype=np.intp)
        self._center = np.asarray(geo.center, dtype=float)
        self._bound = np.asarray(geo.bound, dtype=float)
        self._start = np.asarray(geo.start, dtype=np.intp)
        link_index = {ln: i for i, ln in enumerate(self.links)}
        self._shape_link = np.array([link_index[ln] for ln in geo.link], dtype=np.intp)
        pairs = self.cm.geometry_model.collisionPairs
        self._ga = np.array([p.first for p in pairs], dtype=np.intp)
        self._gb = np.array([p.second for p in pairs], dtype=np.intp)
        pair_index = {p: k for k, p in enumerate(self.cm.pairs)}
        self._owner = np.array([pair_index.get((geo.link[a], geo.link[b]),
                                               pair_index.get((geo.link[b], geo.link[a]), -1))
                                for a, b in zip(self._ga, self._gb)], dtype=np.intp)
        self.pairs: tuple[tuple[str, str], ...] = tuple(self.cm.pairs)
        self._margin = math.nan
        self._data = self.cm.model.createData()
        self._active = np.ones(len(self._ga), dtype=bool)  # the pairs Pinocchio tests

    def centres(self, Rj: np.ndarray, pj: np.ndarray) -> np.ndarray:
        """(T, G, 3) the shapes' bounding sphere centres in the world."""
        return pj[:, self._joint] + np.einsum("tgij,gj->tgi", Rj[:, self._joint], self._center)

    def lowest(self, Rj: np.ndarray, pj: np.ndarray, centres: np.ndarray | None = None
               ) -> np.ndarray:
        """(T, L) each link's lowest point [m] (module doc), from the joint placements
        ``Rj`` (T, nj, 3, 3), ``pj`` (T, nj, 3) of :meth:`MotionKinematics.joint_poses`."""
        geo = self.cm.geometry
        c = self.centres(Rj, pj) if centres is None else centres
        z = c[..., 2] - self._bound  # (T, G) the spheres' bottoms
        for g in range(len(self._bound)):
            rows = np.flatnonzero(z[:, g] < EXACT_BELOW)
            if not rows.size:
                continue
            a, b = self._start[g], self._start[g + 1]
            pts, rad = geo.points[a:b], geo.radius[a:b]
            j = self._joint[g]
            zz = pts @ Rj[rows, j, 2].T + pj[rows, j, 2][None] - rad[:, None]  # (n, rows)
            z[rows, g] = zz.min(axis=0)
        out = np.full((len(z), len(self.links)), math.inf)
        for g, link in enumerate(self._shape_link):
            np.minimum(out[:, link], z[:, g], out=out[:, link])
        return out

    def self_collisions(self, q_of: Callable[[int], np.ndarray], Rj: np.ndarray,
                        pj: np.ndarray, centres: np.ndarray | None = None, tol: float = 0.0
                        ) -> SelfCollisions:
        """The smallest signed distance per frame of the pairs penetrating deeper than
        ``tol`` [m] (module doc; ``inf`` in a frame without any); ``q_of(t)`` Pinocchio's
        configuration (nq,) of frame t, ``Rj``, ``pj`` the joint placements."""
        c = self.centres(Rj, pj) if centres is None else centres
        T = len(c)
        dist = np.full(T, math.inf)
        which = np.full(T, -1, dtype=np.intp)
        if not len(self._ga):
            return SelfCollisions(dist, which, self.pairs)
        # the spheres overlap by more than tol: |c_a - c_b| < r_a + r_b - tol (squared)
        reach = self._bound[self._ga] + self._bound[self._gb] - tol
        d = c[:, self._ga] - c[:, self._gb]
        near = (np.einsum("tki,tki->tk", d, d) < np.where(reach > 0, reach * reach, -1.0))
        cm = self.cm
        gm, gd = cm.geometry_model, cm.geometry_data
        if self._margin != -tol:  # coal reports a collision only when deeper than tol
            for req in gd.collisionRequests:
                req.security_margin = -tol
                req.enable_contact = False
            self._margin = -tol
        # only the pairs near in some frame are tested (Pinocchio's loop over active pairs)
        active = np.flatnonzero(near.any(axis=0))
        want = np.zeros(len(self._ga), dtype=bool)
        want[active] = True
        for k in np.flatnonzero(want != self._active).tolist():
            (gd.activateCollisionPair if want[k] else gd.deactivateCollisionPair)(k)
        self._active = want
        hits, results = gd.collisionResults, gd.distanceResults
        model, data = cm.model, self._data
        collide_all, distance = pin.computeCollisions, pin.computeDistance
        for t in np.flatnonzero(near.any(axis=1)).tolist():
            if not collide_all(model, data, gm, gd, q_of(t), False):
                continue
            for k in np.flatnonzero(near[t]).tolist():
                if not hits[k].isCollision():
                    continue
                distance(gm, gd, k)
                d = results[k].min_distance
                if d < dist[t]:
                    dist[t] = d
                    which[t] = self._owner[k]
        return SelfCollisions(dist, which, self.pairs)
