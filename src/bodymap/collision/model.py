"""A robot's self-collision and ground queries: signed distances of the link pairs that can
collide and the lowest point of every link, for any configuration.

:class:`CollisionModel` is built once per robot from its URDF's collision shapes
(:func:`~bodymap.collision.geometry.collision_geometry`: Pinocchio's geometry, meshes as
convex hulls) and its candidate pairs (:func:`~bodymap.collision.pairs.candidate_pairs`:
all link pairs minus the adjacent and the always-touching ones). Then, per configuration:

* :meth:`CollisionModel.distances`: per candidate link pair the signed distance (negative:
  penetration depth) and the witness points, the smallest over the pair's shape pairs
  (coal's GJK/EPA on the hulls: exact for the hulls, which contain the meshes). With a
  ``bound``, only the shape pairs whose bounding spheres are closer than it are evaluated.
* :meth:`CollisionModel.lowest_points`: per link with shapes its lowest world point (the
  points of :mod:`bodymap.collision.geometry`: analytic for spheres, capsules and boxes,
  hull vertices for meshes). With ``below``, only the shapes whose bounding sphere reaches
  below it are looked into.

A configuration is Pinocchio's ``q`` of the robot's model (:meth:`bodymap.robot.Robot.to_q`
from a state and a base pose); a caller that has already computed the joint placements (the
QP step) passes its ``pinocchio.Data`` to :meth:`CollisionModel.place` instead.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.collision import _kernels
from bodymap.collision.geometry import CollisionGeometry, collision_geometry
from bodymap.collision.pairs import PairSet, candidate_pairs, geometry_pairs
from bodymap.errors import ShapeError

__all__ = ["CollisionModel", "LowestPoints", "PairDistances"]


@dataclass(frozen=True)
class PairDistances:
    """Signed distances of the candidate link pairs in one configuration (P pairs).

    Attributes:
        pairs: (P,) ``(link_a, link_b)`` (:attr:`CollisionModel.pairs`).
        distance: (P,) signed distance [m]: > 0 apart, < 0 penetrating (minus the depth);
            ``inf`` for a pair the broad phase left out (farther than the bound).
        point_a, point_b: (P, 3) witness points on link a and on link b, in the world [m]
            (NaN for a pair left out).
        normal: (P, 3) unit vector from a to b along which the distance grows:
            ``point_b - point_a = distance * normal`` (NaN for a pair left out).
        joint_a, joint_b: (P,) the Pinocchio joints (bodies) the witness points move with.
        index: (P,) each pair's position in :attr:`CollisionModel.pairs` (all of them, in
            order, for :meth:`CollisionModel.distances`).
    """

    pairs: tuple[tuple[str, str], ...]
    distance: np.ndarray
    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    joint_a: np.ndarray
    joint_b: np.ndarray
    index: np.ndarray

    def closest(self) -> tuple[tuple[str, str] | None, float]:
        """The closest pair and its distance [m] (``(None, inf)`` without pairs)."""
        if not len(self.distance):
            return None, math.inf
        k = int(np.argmin(self.distance))
        return self.pairs[k], float(self.distance[k])

    def colliding(self, threshold: float = 0.0) -> tuple[tuple[str, str], ...]:
        """The pairs closer than ``threshold`` [m] (0: penetrating)."""
        return tuple(p for p, d in zip(self.pairs, self.distance) if d < threshold)


@dataclass(frozen=True)
class LowestPoints:
    """The lowest point of every link with collision shapes in one configuration (L links).

    Attributes:
        links: (L,) link names (:attr:`CollisionModel.links`).
        z: (L,) height of each link's lowest point in the world [m]; for a link the fast
            path left out (everything above ``below``), its bounding spheres' bottom.
        point: (L, 3) that point in the world [m].
        joint: (L,) the Pinocchio joint (body) the point moves with.
        exact: (L,) the value is the link's lowest point (False: the fast path's lower bound).
    """

    links: tuple[str, ...]
    z: np.ndarray
    point: np.ndarray
    joint: np.ndarray
    exact: np.ndarray

    def lowest(self) -> tuple[str, float]:
        """The lowest link and its height [m]."""
        k = int(np.argmin(self.z))
        return self.links[k], float(self.z[k])


class CollisionModel:
    """Self-collision distances and lowest points of one robot (module doc).

    Args:
        robot: The robot (:class:`bodymap.robot.Robot`): its URDF, its Pinocchio model
            (frames added to it later do not matter: only joints are used).
        standing: (m,) the standing pose in the robot's DOF order (default its
            :meth:`~bodymap.robot.Robot.rest_state`): the pose in which touching pairs are
            left out (:mod:`bodymap.collision.pairs`).
        pairs: The pair set to use instead of searching (e.g. another model's
            :attr:`pair_set`).
        cache: Keep the pair search's outcome on disk.

    Attributes:
        robot, model: The robot and its Pinocchio model.
        geometry: Its :class:`~bodymap.collision.geometry.CollisionGeometry` (shared).
        links: (L,) the links with collision shapes, in the order of their first shapes.
        pair_set: The :class:`~bodymap.collision.pairs.PairSet` (candidates, adjacent,
            touching).
        pairs: (P,) the candidate link pairs (``pair_set.candidates``).
        geometry_model, geometry_data: Pinocchio's geometry with one collision pair per
            shape pair of the candidates, and its data.

    Raises:
        RobotLoadError: the collision geometry cannot be read.
        ShapeError: a standing pose of the wrong shape.
    """

    def __init__(self, robot: Any, standing: np.ndarray | None = None, *,
                 pairs: PairSet | None = None, cache: bool = True) -> None:
        self.robot = robot
        self.model: pin.Model = robot.model
        self.data = self.model.createData()
        geo: CollisionGeometry = collision_geometry(robot.path, robot.floating_base)
        self.geometry = geo
        s = robot.rest_state() if standing is None else robot.check_state(standing, "standing")
        if s.shape != (robot.n_dofs,):
            raise ShapeError(f"standing has shape {s.shape}; expected ({robot.n_dofs},)")
        self.pair_set = pairs if pairs is not None else candidate_pairs(
            geo, self.model, robot.path, robot.to_q(s), cache=cache)
        self.pairs = self.pair_set.candidates
        self.links = tuple(dict.fromkeys(geo.link))
        link_index = {ln: i for i, ln in enumerate(self.links)}
        gpairs, owner = geometry_pairs(geo, list(self.pairs))
        gm = geo.model.copy()
        for a, b in gpairs:
            gm.addCollisionPair(pin.CollisionPair(a, b))
        self.geometry_model = gm
        self.geometry_data = pin.GeometryData(gm)
        for req in self.geometry_data.distanceRequests:
            req.enable_signed_distance = True
        self._ga = np.array([a for a, _ in gpairs], dtype=np.int64)
        self._gb = np.array([b for _, b in gpairs], dtype=np.int64)
        self._owner = np.array(owner, dtype=np.int64)  # link pair of each shape pair
        # the joints carrying shapes, and each shape's slot among them
        self._joints = np.unique(geo.joint)
        self._slot = np.searchsorted(self._joints, geo.joint).astype(np.int64)
        self._H = np.zeros((len(self._joints), 4, 4))
        self._C = np.zeros((len(geo.link), 3))
        self._S = np.zeros((len(geo.link), 2, 3))
        self._lb = np.zeros(len(gpairs))
        self._shape_link = np.array([link_index[ln] for ln in geo.link], dtype=np.int64)
        self._shape_z = np.zeros(len(geo.link))
        self._shape_p = np.zeros((len(geo.link), 3))
        self._shape_exact = np.zeros(len(geo.link), dtype=bool)
        self._placed = False
        self._results: list[Any] = []  # the last query's results, in the order of _todo
        self._todo = np.zeros(0, dtype=np.int64)
        m = len(geo.ground)
        self._gz, self._gp, self._gj = np.zeros(m), np.zeros((m, 3)), np.zeros(m, dtype=np.int64)

    @classmethod
    def from_urdf(cls, path: str | os.PathLike[str], floating_base: bool = False,
                  standing: np.ndarray | None = None, **kwargs: Any) -> CollisionModel:
        """The model of a URDF file (loaded as :meth:`bodymap.robot.Robot.from_urdf`)."""
        from bodymap.robot import Robot

        return cls(Robot.from_urdf(Path(path), floating_base=floating_base), standing,
                   **kwargs)

    # ------------------------------------------------------------------ placement
    def update(self, q: np.ndarray) -> None:
        """Place every shape for the configuration ``q`` (nq,) (forward kinematics on the
        model's own data)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise ShapeError(f"q has shape {q.shape}; expected ({self.model.nq},) "
                             "(Pinocchio's configuration; Robot.to_q makes one)")
        pin.forwardKinematics(self.model, self.data, q)
        self.place(self.data)

    def place(self, data: pin.Data) -> None:
        """Place every shape from ``data``'s joint placements (``oMi``, already computed for
        this model: e.g. after ``computeJointJacobians``)."""
        oMi = data.oMi
        H = self._H
        for s, j in enumerate(self._joints):
            H[s] = oMi[int(j)].homogeneous
        _kernels.place_bounds(H, self._slot, self.geometry.center, self.geometry.segment,
                              self._C, self._S)
        pin.updateGeometryPlacements(self.model, data, self.geometry_model, self.geometry_data)
        self._placed = True

    def _ensure(self, q: np.ndarray | None) -> None:
        if q is not None:
            self.update(q)
        elif not self._placed:
            raise ShapeError("no configuration yet: pass q (or call update / place first)")

    # ------------------------------------------------------------------ queries
    def shape_bounds(self, q: np.ndarray | None = None) -> np.ndarray:
        """(K,) the broad phase's lower bound of each shape pair's distance [m] (the larger
        of the bounding spheres' and the bounding capsules' gaps), in
        :attr:`geometry_model`'s collision pair order."""
        self._ensure(q)
        geo = self.geometry
        _kernels.pair_bounds(self._C, geo.bound, self._S, geo.capsule, self._ga, self._gb,
                             self._lb)
        return self._lb

    def distances(self, q: np.ndarray | None = None, *, bound: float = math.inf
                  ) -> PairDistances:
        """Signed distances of the candidate pairs (:class:`PairDistances`).

        Args:
            q: (nq,) the configuration; None: the last one placed.
            bound: Evaluate only the shape pairs whose bounding volumes are closer than this
                [m]; the pairs left out get ``inf``. ``inf`` (default): every pair.
        """
        dist, best = self._link_distances(q, bound)
        return self._witnessed(dist, best, np.arange(len(self.pairs)))

    def nearest(self, count: int, bound: float, q: np.ndarray | None = None
                ) -> PairDistances:
        """The at most ``count`` closest candidate pairs closer than ``bound`` [m], closest
        first (the broad phase as :meth:`distances`): a :class:`PairDistances` of those
        pairs only (its ``index`` says which of :attr:`pairs` they are)."""
        dist, best = self._link_distances(q, bound)
        close = np.flatnonzero(dist < bound)
        order = close[np.argsort(dist[close], kind="stable")][:count]
        return self._witnessed(dist, best, order)

    def _link_distances(self, q: np.ndarray | None, bound: float
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Per link pair its distance (inf: not evaluated) and the shape pair it comes from."""
        self._ensure(q)
        gm, gd = self.geometry_model, self.geometry_data
        if math.isinf(bound):
            pin.computeDistances(gm, gd)
            todo = np.arange(len(self._ga), dtype=np.int64)
            results = list(gd.distanceResults)
        else:
            todo = np.flatnonzero(self.shape_bounds() < bound)
            compute = pin.computeDistance
            results = [compute(gm, gd, k) for k in todo.tolist()]
        self._results = results
        d = np.array([r.min_distance for r in results])
        dist = np.empty(len(self.pairs))
        best = np.empty(len(self.pairs), dtype=np.int64)
        _kernels.link_minimum(todo, d, self._owner, dist, best)
        self._todo = todo
        return dist, best

    def _witnessed(self, dist: np.ndarray, best: np.ndarray, index: np.ndarray
                   ) -> PairDistances:
        """The :class:`PairDistances` of the link pairs ``index`` (their witness points)."""
        n = len(index)
        pa = np.full((n, 3), np.nan)
        pb = np.full((n, 3), np.nan)
        nrm = np.full((n, 3), np.nan)
        ja = np.zeros(n, dtype=np.int64)
        jb = np.zeros(n, dtype=np.int64)
        results, todo = self._results, self._todo
        joint = self.geometry.joint
        for i, p in enumerate(index.tolist()):
            b = int(best[p])
            if b < 0:
                continue
            r = results[b]
            k = todo[b]
            pa[i] = r.getNearestPoint1()
            pb[i] = r.getNearestPoint2()
            nrm[i] = r.normal
            ja[i] = joint[self._ga[k]]
            jb[i] = joint[self._gb[k]]
        pairs = self.pairs if n == len(self.pairs) else tuple(self.pairs[p] for p in index)
        return PairDistances(pairs, dist[index], pa, pb, nrm, ja, jb, index)

    def lowest_points(self, q: np.ndarray | None = None, *, below: float = math.inf
                      ) -> LowestPoints:
        """The lowest point of every link with shapes (:class:`LowestPoints`).

        Args:
            q: (nq,) the configuration; None: the last one placed.
            below: Look into the shapes whose bounding sphere reaches below this height [m]
                only (the others give their sphere's bottom, ``exact`` False); ``inf``
                (default): every shape.
        """
        self._ensure(q)
        geo = self.geometry
        z, p, ex = self._shape_z, self._shape_p, self._shape_exact
        _kernels.lowest_shapes(self._H, self._slot, geo.points, geo.radius, geo.start,
                               self._C, geo.bound, float(below), z, p, ex)
        L = len(self.links)
        lz, lp = np.empty(L), np.zeros((L, 3))
        lj, lex = np.zeros(L, dtype=np.int64), np.zeros(L, dtype=bool)
        _kernels.lowest_links(self._shape_link, geo.joint, z, p, ex, lz, lp, lj, lex)
        return LowestPoints(self.links, lz, lp, lj, lex)

    def ground_points(self, count: int, below: float, q: np.ndarray | None = None, *,
                      per_shape: int = 3, skip: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
        """The at most ``count`` lowest ground points (:mod:`bodymap.collision.geometry`:
        the points of each shape that may become its lowest when it turns, and its lowest
        point now), at most ``per_shape`` of each shape, of the shapes reaching below ``below`` [m], lowest
        first: ``(points (k, 3) in the world [m], joints (k,))``; ``skip`` (njoints,) bool:
        leave out the points moving with these joints."""
        self._ensure(q)
        geo = self.geometry
        n = _kernels.ground_candidates(self._H, self._slot, geo.joint, geo.points, geo.radius,
                                       geo.start, geo.ground, geo.ground_start, self._C, geo.bound,
                                       float(below), int(per_shape), self._gz, self._gp,
                                       self._gj)
        z = self._gz[:n]
        near = np.flatnonzero(z < below)
        if skip is not None:
            near = near[~skip[self._gj[near]]]
        if len(near) > count:
            near = near[np.argpartition(z[near], count - 1)[:count]]
        order = near[np.argsort(z[near], kind="stable")]
        return self._gp[order], self._gj[order]

    def __repr__(self) -> str:
        return (f"CollisionModel({self.robot.name!r}, {len(self.links)} links, "
                f"{len(self.pairs)} candidate pairs, {len(self.pair_set.adjacent)} adjacent, "
                f"{len(self.pair_set.touching)} touching)")
