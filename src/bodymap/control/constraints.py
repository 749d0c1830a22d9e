r"""The constraints of one control step: joint limits with velocity bounds, stance feet, and
the centre of mass over the support polygon.

Every constraint is a :class:`bodymap.control.qp.QPConstraint` (one interface, Pink's
``compute_qp_inequalities`` shape): it has a fixed number of rows, returns QP-ready pieces
from ``compute_qp_*`` for inspection, and writes the same numbers in place with ``fill``
for the hot path. Both read this step's kinematics from a :class:`StepKinematics` (filled
once per step by :class:`bodymap.control.step_kinematics.RigKinematics` and, for the feet,
:class:`bodymap.control.balance_step.BalanceStep`; the constraints never call Pinocchio
themselves).

The decision vector ``x`` is the motion of one step in Pinocchio's velocity order: for a
free-standing rig first the base's 6 free-flyer coordinates (linear then angular, in the
base frame; [m], [rad]), then one displacement per joint [rad] (or [m]); for a mounted rig
the joints only.

=====================  ==========================================================  ========
constraint             rows                                                        kind
=====================  ==========================================================  ========
:class:`JointBox`      ``clip(lower - q, -c, c) <= dq <= clip(upper - q, -c, c)``   box
:class:`StanceFeet`    ``J_foot x = b`` (3 rows a point foot, 6 a flat one)          equality
:class:`CoMPolygon`    ``N J_xy x <= max(b - margin - N c, -com_step)``              soft ineq.
:class:`GroundClearance`  ``-J_z x <= z - ground`` for each contact point in the air        ineq.
:class:`SelfCollision`  ``-n^T (J_b - J_a) x <= d - margin`` for the K closest link pairs   soft ineq.
:class:`AboveGround`   ``-J_z x <= z - ground`` for the K lowest links' lowest points      soft ineq.
=====================  ==========================================================  ========

``c`` is the per-step cap ``min(rate_limit, v_max dt)``. The box is never empty: a joint
outside its limits (a start outside them) gets a box that moves it back at full speed
(both bounds equal to the cap towards the inside), which is what a slack on the limit with
an unbounded penalty would do; the excess that remains is reported by the controller.
The polygon rows let a CoM that is outside the shrunk polygon (after a push, or when a foot
is being unloaded) come back at ``com_step`` per step instead of all at once; their slack
(soft rows, large penalty) is used only when even that is impossible.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bodymap.balance.geometry import SupportPolygon
from bodymap.control import _kernels
from bodymap.control.qp import (
    Box,
    BoxConstraint,
    Constraint,
    Equality,
    EqualityConstraint,
    InequalityConstraint,
)
from bodymap.errors import ConfigError, ShapeError

__all__ = ["AboveGround", "CoMPolygon", "GroundClearance", "JointBox", "SelfCollision",
           "StanceFeet", "StepKinematics"]

@dataclass
class StepKinematics:
    """What the constraints read in one step (filled by the step's parts, views where possible).

    Attributes:
        n: number of step variables (Pinocchio's nv).
        joint_q: (n_joint,) joint positions in velocity order [rad] / [m] (the entries of
            ``x`` after the base's).
        com: (3,) centre of mass in the world [m].
        com_jacobian: (3, n) d com / d x.
        foot_jacobians: (n_feet, 6, n) per foot the LOCAL_WORLD_ALIGNED Jacobian of its
            contact frame (linear rows first).
        foot_targets: (n_feet, 6) per foot the motion its held rows ask for (a drift
            correction towards where the foot is held; zeros, or an empty (0, 6), keep it
            exactly where it is).
        contact_jacobians: (k, 6, n) per contact point (its index in the feet's contact
            frames, :attr:`bodymap.balance.contacts.FootContacts.frames`) the
            LOCAL_WORLD_ALIGNED Jacobian; filled for the points of feet in the air
            only.
        contact_z: (k,) height of every contact point [m].
        ground: height of the ground at the contact points [m].
        polygon: the support polygon the CoM must stay in (stance feet only).
        polygon_depth: (edges,) ``b - N c``, how far the CoM is inside each edge's line [m]
            (None: computed by the constraint).
        margin: the polygon is shrunk by this much [m].
        com_step: the fastest the CoM is asked to come back into the polygon [m/step].
        tasks: what the cost terms read (a :class:`bodymap.control.tasks.TaskContext`).
        collision_G, collision_h: (K, n), (K,) the self-collision rows ``G x <= h`` of the
            step (:class:`bodymap.control.collision_step.CollisionStep`; unused rows 0 and
            ``inf``); (0, n) without self-collision.
        ground_G, ground_h: (K, n), (K,) the ground rows of the links' lowest points, the
            same way.
    """

    n: int
    joint_q: np.ndarray
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_jacobian: np.ndarray | None = None
    foot_jacobians: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 0)))
    foot_targets: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    contact_jacobians: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 0)))
    contact_z: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ground: float = 0.0
    polygon: SupportPolygon = field(default_factory=SupportPolygon)
    polygon_depth: np.ndarray | None = None
    margin: float = 0.0
    com_step: float = np.inf
    tasks: Any = None
    collision_G: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    collision_h: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ground_G: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    ground_h: np.ndarray = field(default_factory=lambda: np.zeros(0))


class JointBox(BoxConstraint):
    """Joint position limits and per-step velocity bounds on the joint part of ``x``.

    Args:
        n: number of step variables.
        lower, upper: (n_joint,) position limits [rad] / [m] (``±inf`` for none), in the
            order of the joint entries of ``x``.
        cap: (n_joint,) largest ``|dq|`` per step [rad/step] (> 0).
        first: index of the first joint entry of ``x`` (6 for a free-flyer base, else 0);
            the entries before it (the base) are unbounded.
    """

    def __init__(self, n: int, lower: np.ndarray, upper: np.ndarray, cap: np.ndarray,
                 first: int = 0, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self.lower = np.array(lower, dtype=float)
        self.upper = np.array(upper, dtype=float)
        self.cap = np.array(cap, dtype=float)
        k = n - first
        for name, a in (("lower", self.lower), ("upper", self.upper), ("cap", self.cap)):
            if a.shape != (k,):
                raise ShapeError(f"{name} has shape {a.shape}; expected ({k},) (joints)")
        if np.any(self.lower > self.upper):
            raise ConfigError("lower limits must not exceed upper limits")
        if not np.all(self.cap > 0):
            raise ConfigError(f"velocity caps must be > 0 [rad/step], got {self.cap}")
        self.first = int(first)
        self._view_cache: tuple[np.ndarray, ...] | None = None

    def compute_qp_box(self, context: StepKinematics) -> Box:
        lb, ub = np.empty(self.size), np.empty(self.size)
        self.fill(lb, ub, context)
        return Box(lb, ub)

    def fill(self, lb_out: np.ndarray, ub_out: np.ndarray, context: StepKinematics) -> None:
        f = self.first
        if f and lb_out[0] != -np.inf:  # the base's entries stay unbounded once written
            lb_out[:f] = -np.inf
            ub_out[:f] = np.inf
        lo, hi = self._views(lb_out, ub_out)
        _kernels.joint_box(self.lower, self.upper, self.cap, context.joint_q, lo, hi)

    def _views(self, lb_out: np.ndarray, ub_out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joint parts of the output arrays (cached: the same arrays come every step)."""
        c = self._view_cache
        if c is None or c[0] is not lb_out or c[1] is not ub_out:
            f = self.first
            c = self._view_cache = (lb_out, ub_out, lb_out[f:], ub_out[f:])
        return c[2], c[3]

    def excess(self, joint_q: np.ndarray) -> float:
        """How far (max over joints) positions (n_joint,) are outside the limits [rad] / [m]."""
        return max(0.0, _kernels.limit_excess(self.lower, self.upper, joint_q))


class StanceFeet(EqualityConstraint):
    """Stance feet do not move: ``J_foot x = b`` for each foot held on the ground (``b``
    from :attr:`StepKinematics.foot_targets`: zero, or a small correction of drift).

    Args:
        feet: indices (into ``StepKinematics.foot_jacobians``) of the feet held.
        rows: per held foot, 3 (a point foot: its contact point stays, it may pivot) or 6
            (a flat foot: its frame keeps position and orientation).
    """

    def __init__(self, feet: tuple[int, ...], rows: tuple[int, ...], **kwargs: Any) -> None:
        if len(feet) != len(rows) or not feet:
            raise ConfigError("StanceFeet needs one row count (3 or 6) per held foot")
        if any(r not in (3, 6) for r in rows):
            raise ConfigError(f"rows per foot must be 3 or 6, got {rows}")
        super().__init__(int(sum(rows)), **kwargs)
        self.feet = tuple(int(f) for f in feet)
        self.rows = tuple(int(r) for r in rows)
        self._feet = np.array(self.feet, dtype=np.int64)
        self._rows = np.array(self.rows, dtype=np.int64)

    def compute_qp_equalities(self, context: StepKinematics) -> Equality:
        A, b = np.empty((self.size, context.n)), np.empty(self.size)
        self.fill(A, b, context)
        return Equality(A, b)

    def fill(self, A_out: np.ndarray, b_out: np.ndarray, context: StepKinematics) -> None:
        _kernels.stance_rows(context.foot_jacobians, self._feet, self._rows,
                             context.foot_targets, A_out, b_out)


class CoMPolygon(InequalityConstraint):
    """The horizontal CoM stays inside the support polygon shrunk by ``margin``.

    Rows ``N_i J_xy x <= max(b_i - margin - N_i c, -com_step)`` for the polygon's edges
    (``N_i`` outward unit normal, ``b_i`` offset, ``c`` the CoM's xy, ``J_xy`` the first two
    rows of the CoM Jacobian). Rows beyond the polygon's edge count are disabled (``h = inf``).
    Soft by default (one slack per row).

    Args:
        size: the most edges a polygon can have (the number of contact points).
        penalty: cost per metre of violation (default the problem's default penalty).
    """

    def __init__(self, size: int, *, soft: bool = True, **kwargs: Any) -> None:
        super().__init__(size, soft=soft, **kwargs)
        self._tail: tuple[np.ndarray, int] | None = None  # the rows last disabled

    def compute_qp_inequalities(self, context: StepKinematics) -> Constraint:
        G, h = np.empty((self.size, context.n)), np.empty(self.size)
        self.fill(G, h, context)
        return Constraint(G, h)

    def fill(self, G_out: np.ndarray, h_out: np.ndarray, context: StepKinematics) -> None:
        poly = context.polygon
        k = poly.n_edges
        if k > self.size:
            raise ShapeError(f"{self.name}: polygon has {k} edges, room for {self.size}")
        N = poly.normals
        assert context.com_jacobian is not None
        depth = context.polygon_depth
        if depth is None:
            depth = poly.offsets - N @ context.com[:2]
        _kernels.polygon_rows(N, context.com_jacobian, depth, context.margin,
                              context.com_step, G_out, h_out)
        tail = self._tail
        if k < self.size and (tail is None or tail[0] is not G_out or tail[1] != k):
            # the unused rows stay disabled until the edge count or the arrays change
            G_out[k:] = 0.0
            h_out[k:] = np.inf
            self._tail = (G_out, k)
        elif k == self.size:
            self._tail = None


class GroundClearance(InequalityConstraint):
    """Feet in the air stay above the ground: ``z_c + J_z,c x >= ground`` per contact point.

    Args:
        points: indices of the contact points (into ``StepKinematics.contact_jacobians``
            and ``contact_z``) of the feet in the air in this layout.
    """

    def __init__(self, points: tuple[int, ...], **kwargs: Any) -> None:
        if not points:
            raise ConfigError("GroundClearance needs at least one contact point")
        super().__init__(len(points), **kwargs)
        self.points = tuple(int(i) for i in points)
        self._points = np.array(self.points, dtype=np.int64)

    def compute_qp_inequalities(self, context: StepKinematics) -> Constraint:
        G, h = np.empty((self.size, context.n)), np.empty(self.size)
        self.fill(G, h, context)
        return Constraint(G, h)

    def fill(self, G_out: np.ndarray, h_out: np.ndarray, context: StepKinematics) -> None:
        _kernels.ground_rows(context.contact_jacobians, self._points, context.contact_z,
                             context.ground, G_out, h_out)


class _StepRows(InequalityConstraint):
    """Rows the step wrote into :class:`StepKinematics` (``G x <= h``), copied in place."""

    _G = _h = ""  # the StepKinematics attributes

    def compute_qp_inequalities(self, context: StepKinematics) -> Constraint:
        G, h = np.empty((self.size, context.n)), np.empty(self.size)
        self.fill(G, h, context)
        return Constraint(G, h)

    def fill(self, G_out: np.ndarray, h_out: np.ndarray, context: StepKinematics) -> None:
        G, h = getattr(context, self._G), getattr(context, self._h)
        if G.shape != G_out.shape:
            raise ShapeError(f"{self.name}: the step wrote {G.shape} rows, room for "
                             f"{G_out.shape}")
        G_out[...] = G
        h_out[...] = h


class SelfCollision(_StepRows):
    """Link pairs stay ``margin`` apart, linearised: for each of the K closest candidate
    pairs within the activation distance, ``n^T (J_b(p_b) - J_a(p_a)) x >= margin - d``
    (``d`` the signed distance, ``p_a, p_b`` the witness points, ``n`` the unit normal from
    a to b, ``J`` the point Jacobians of the links there); unused rows ``0 <= inf``. Soft by
    default (a pair deeper than one step can undo is brought out as fast as the bounds
    allow, not made infeasible). The rows are the step's
    (:attr:`StepKinematics.collision_G`, ``collision_h``).

    Args:
        size: K, the number of rows.
    """

    _G, _h = "collision_G", "collision_h"

    def __init__(self, size: int, *, soft: bool = True, **kwargs: Any) -> None:
        super().__init__(size, soft=soft, **kwargs)


class AboveGround(_StepRows):
    """The lowest point of every link stays at or above the ground, linearised: for each of
    the K lowest links within the activation height, ``z + J_z(p) x >= ground`` at the
    link's lowest point ``p``; unused rows ``0 <= inf``. Soft by default (a held foot a
    hair below the ground is not a conflict with its stance rows). The rows are the step's
    (:attr:`StepKinematics.ground_G`, ``ground_h``).

    Args:
        size: K, the number of rows.
    """

    _G, _h = "ground_G", "ground_h"

    def __init__(self, size: int, *, soft: bool = True, **kwargs: Any) -> None:
        super().__init__(size, soft=soft, **kwargs)
