"""Support geometry in the ground plane (x, y) [m]: where the feet touch, the polygon they
span, and how far a point (the centre of mass) is from its edge.

* **The support polygon** (:class:`SupportPolygon`) is the convex hull of the stance feet's
  contact points, stored as counter-clockwise vertices. Its half-planes ``N p <= b`` (one per
  edge, outward unit normals ``N``) shrunk by a margin ``m`` are ``N p <= b - m``; the signed
  distance of a point to the edge (:meth:`SupportPolygon.signed_distance`) is positive inside.
* **Hulls and distances** of loose points: :func:`convex_hull`, :func:`signed_distance`;
  the touching points of a foot in a pose: :func:`lowest_points`.

The QP constraint built on the polygon is :class:`bodymap.control.constraints.CoMPolygon`;
the arithmetic runs in the compiled kernels of :mod:`bodymap.balance._geometry_kernels`.

Note on line feet: a cylinder lying on the ground (the feet of bodymap's exported humanoid)
touches along a line, so one such foot spans a polygon of zero area; balancing on it is
impossible in statics, and :meth:`SupportPolygon.area` says so (the controller then never
lifts the other foot).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bodymap.balance import _geometry_kernels as _gk
from bodymap.errors import ConfigError, ShapeError

__all__ = [
    "SupportPolygon",
    "convex_hull",
    "lowest_points",
    "signed_distance",
]


def convex_hull(points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Indices of the convex hull of 2-D points, counter-clockwise (Andrew's monotone chain).

    Args:
        points: (k, 2) [m].
        tol: cross products below this [m^2] count as collinear (those points are dropped).

    Returns:
        (h,) int indices into ``points``; h = 1 for coincident points, 2 for collinear ones.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ShapeError(f"points have shape {pts.shape}; expected (k, 2)")
    # on a grid of 1 nm: points a rounding error apart in x (the corners of a sole along one
    # edge) then tie and are ordered by y, as the monotone chain needs; otherwise an order
    # decided by those errors can drop a true corner as "collinear"
    return _gk.convex_hull(np.ascontiguousarray(pts.round(9)), float(tol))


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    L2 = float(ab @ ab)
    t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / L2))
    return float(np.hypot(*(p - (a + t * ab))))


def signed_distance(point: np.ndarray, vertices: np.ndarray) -> float:
    """Signed distance [m] of a 2-D point to the boundary of a convex polygon, positive inside.

    Args:
        point: (2,) [m].
        vertices: (h, 2) counter-clockwise vertices [m] (a point or a segment for h = 1, 2:
            then the distance is never positive).
    """
    p = np.asarray(point, dtype=float)[:2]
    V = np.asarray(vertices, dtype=float)
    h = len(V)
    if h == 0:
        return -math.inf
    if h == 1:
        return -float(np.hypot(*(p - V[0])))
    if h == 2:
        return -_segment_distance(p, V[0], V[1])
    V = np.ascontiguousarray(V)
    normals, offsets = np.empty((h, 2)), np.empty(h)
    _gk.polygon_edges(V, normals, offsets)
    return _gk.polygon_distance(V, normals, offsets, float(p[0]), float(p[1]))


def _point_rows(points: np.ndarray, rows: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """``(points (K, >= 2) float, rows (k,) intp)`` checked: ``points`` (k, 2) and every row
    without ``rows``; else integer rows within ``points`` (the kernels do not check)."""
    if rows is None:
        pts = np.asarray(points, dtype=float)
        if pts.size % 2:
            raise ShapeError(f"points have shape {pts.shape}; expected (k, 2)")
        pts = pts.reshape(-1, 2)
        return pts, np.arange(len(pts))
    pts = np.asarray(points, dtype=float)
    idx = np.asarray(rows)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise ShapeError(f"points have shape {pts.shape}; expected (K, >= 2) with rows")
    if idx.ndim != 1 or (idx.size and idx.dtype.kind not in "iu"):
        raise ShapeError(f"rows {idx!r}: expected a 1-D array of integer indices")
    idx = idx.astype(np.intp, copy=False)
    if idx.size and not (0 <= idx.min() and idx.max() < len(pts)):
        raise ShapeError(f"rows {idx.tolist()} go outside the {len(pts)} points")
    return pts, idx


_NEXT: dict[int, np.ndarray] = {}


def _next(h: int) -> np.ndarray:
    """Index of the next vertex of each of h (cached; np.roll costs ~10 us a call)."""
    a = _NEXT.get(h)
    if a is None:
        a = _NEXT[h] = (np.arange(h) + 1) % h
    return a


class SupportPolygon:
    """The convex hull of stance contact points, with its half-planes and distances.

    With ``line_width`` > 0, a hull that is a segment (points on one line: two point feet,
    a trot's diagonal) stands for the band of that half-width around it (a rectangle; the
    segment's ends extended by the same amount): the region within which a CoM counts as
    supported by the line (see ``line_margin`` of
    the balance options). Default 0: a segment has no area.

    The vertex order is decided once (:meth:`set_points`, a convex hull), and the vertices'
    positions can then be refreshed every step (:meth:`move_points`) without re-sorting:
    the cyclic order of a convex polygon does not change while its points slide a little.

    Attributes:
        vertices: (h, 2) counter-clockwise vertices [m].
        normals: (h, 2) outward unit normals of the edges (edge i runs from vertex i to i+1);
            empty for h < 3.
        offsets: (h,) ``b`` with ``normals @ p <= b`` inside [m].
        index: (h,) which of the given points each vertex is.
    """

    def __init__(self, points: np.ndarray | None = None, line_width: float = 0.0) -> None:
        self.vertices = np.zeros((0, 2))
        self.normals = np.zeros((0, 2))
        self.offsets = np.zeros(0)
        self.depth = np.zeros(0)
        self.index = np.zeros(0, dtype=np.int64)
        self.line_width = float(line_width)
        self._rows = np.zeros(0, dtype=np.intp)  # the point rows of set-up
        self._rows_end = 0  # the points given must have more rows than the largest of them
        self._line = self.line_width
        if points is not None:
            self.set_points(points)

    def set_points(self, points: np.ndarray, rows: np.ndarray | None = None) -> None:
        """New points: ``points`` (k, 2) [m], or the rows ``rows`` (k,) of ``points``
        (K, >= 2) (their first two columns); the hull is recomputed (new arrays)."""
        points, rows = _point_rows(points, rows)
        # depth: a point's depth inside each edge (the controller's buffer)
        (self.index, self.vertices, self.normals, self.offsets,
         self.depth) = _gk.polygon_setup(points, rows, 1e-9, self.line_width)
        self._rows = rows
        self._rows_end = int(rows.max()) + 1 if len(rows) else 0
        self._line = self.line_width

    def move_points(self, points: np.ndarray, rows: np.ndarray | None = None) -> None:
        """Same points as the last :meth:`set_points`, moved: ``points`` (k, 2) [m], or the
        rows ``rows`` (k,) of ``points`` (K, >= 2) (their first two columns). The order is
        kept and the arrays are written in place (their shapes do not change)."""
        if not (rows is self._rows and isinstance(points, np.ndarray) and points.ndim == 2
                and points.shape[0] >= self._rows_end and points.shape[1] >= 2):
            points, rows = _point_rows(points, rows)  # (the rows of set-up need no check)
        if len(rows) != len(self._rows):
            raise ShapeError(f"{len(rows)} points; the polygon was set up with "
                             f"{len(self._rows)} (set_points for new ones)")
        if self.line_width != self._line:  # the band's shape is that of set-up
            self.set_points(points, rows)
            return
        _gk.polygon_move(points, rows, self.index, self.line_width, self.vertices,
                              self.normals, self.offsets)

    @property
    def n_edges(self) -> int:
        """Number of half-planes (0 for a point or a segment)."""
        return len(self.normals)

    def area(self) -> float:
        """Area [m^2] (0 for fewer than 3 vertices)."""
        V = self.vertices
        if len(V) < 3:
            return 0.0
        x, y = V[:, 0], V[:, 1]
        nxt = _next(len(V))
        return 0.5 * float(np.dot(x, y[nxt]) - np.dot(y, x[nxt]))

    def inradius(self) -> float:
        """Largest margin [m] any point can keep from every edge (0 without area)."""
        return _gk.inradius(self.normals, self.offsets) if self.n_edges else 0.0

    def signed_distance(self, point: np.ndarray) -> float:
        """Signed distance [m] of ``point`` (2,) to the polygon's edge, positive inside."""
        if self.n_edges:
            return _gk.polygon_distance(self.vertices, self.normals, self.offsets,
                                             float(point[0]), float(point[1]))
        return signed_distance(point, self.vertices)

    def __repr__(self) -> str:
        return f"SupportPolygon({len(self.vertices)} vertices, area {self.area():.4g} m^2)"


def lowest_points(points_world: np.ndarray, tol: float = 0.01,
                  up: Sequence[float] = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Indices of the points within ``tol`` [m] of the lowest one along ``up``.

    Args:
        points_world: (k, 3) points in the world [m].
        tol: height band [m].
        up: the world's up direction.
    """
    if not (tol >= 0):
        raise ConfigError(f"tol={tol!r}; expected >= 0 [m]")
    h = np.asarray(points_world, dtype=float) @ np.asarray(up, dtype=float)
    return np.flatnonzero(h <= h.min() + tol)
