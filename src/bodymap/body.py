"""The paper's body model: a rooted tree of segments (Sec. II and Appendix).

A segment is the quintuple ``(i, l_i, p_i, theta_i, phi_i)``: index, length [m], parent,
azimuth and polar (elevation) angle [rad] relative to the end of its parent. Each angle has
a range; an angle whose range has zero width is *fixed* (a constant of the body, not a
degree of freedom). The root is a segment of length 0 whose angles are 0.

State vectors hold the DOFs in the paper's order ``[theta_1 phi_1 theta_2 phi_2 ...]``
(fixed angles skipped); DOF names are ``SEGMENT.theta`` / ``SEGMENT.phi``.

Two forward kinematics are provided (DESIGN.md §4):

* :meth:`Body.fk_paper`, the paper's Appendix: absolute angles are sums along the path to
  the root, and each tip is ``base + l (cos Phi cos Theta, cos Phi sin Theta, sin Phi)``.
* :meth:`Body.fk_rigid`, a rigid-body chain, which is what the exported URDF and PyBullet
  realise: a movable segment rotates its parent's frame by ``Rz(theta) @ Ry(-phi)`` and
  extends ``l`` along the new x axis. A *fixed* segment applies the constant rotation that
  makes its frame, at the rest pose, equal the paper's absolute frame
  ``Rz(Theta) @ Ry(-Phi)`` (it "re-levels" the chain). Where no ancestor at rest has a
  non-zero polar angle this is the same ``Rz(theta) @ Ry(-phi)``.

The two agree whenever every ancestor of a segment has a zero absolute polar angle and the
body has no fixed segments below a tilted ancestor, and for built-in bodies they agree at
the rest pose; they differ otherwise, because spherical angles do not compose additively
under rotation. Metrics live in joint space and are the same under both.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from bodymap.errors import BodyError, ShapeError, UnknownNameError

FK = Literal["paper", "rigid"]
ANGLES = ("theta", "phi")


@dataclass(frozen=True)
class Segment:
    """One segment of a body.

    Attributes:
        name: Unique segment name (e.g. ``"LS"``).
        length: Length in [m], >= 0.
        parent: Parent segment name; ``None`` for the root.
        theta_range: ``(low, high)`` azimuth range in [rad]; ``low == high`` fixes theta.
        phi_range: ``(low, high)`` polar (elevation) range in [rad]; ``low == high`` fixes phi.
        radius: Radius in [m] of the capsule drawn and simulated along the segment.
    """

    name: str
    length: float
    parent: str | None
    theta_range: tuple[float, float] = (0.0, 0.0)
    phi_range: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.03

    @staticmethod
    def fixed(name: str, length: float, parent: str, theta: float, phi: float,
              radius: float = 0.03) -> Segment:
        """A segment with both angles fixed at ``theta``, ``phi`` [rad]."""
        return Segment(name, length, parent, (theta, theta), (phi, phi), radius)

    def range_of(self, angle: str) -> tuple[float, float]:
        return self.theta_range if angle == "theta" else self.phi_range

    def is_movable(self, angle: str) -> bool:
        lo, hi = self.range_of(angle)
        return hi > lo


class SegmentPoints(NamedTuple):
    """Base and tip of every segment, in body order: arrays of shape (n_segments, 3) [m]."""

    base: np.ndarray
    tip: np.ndarray


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def segment_rotation(theta: float, phi: float) -> np.ndarray:
    """``Rz(theta) @ Ry(-phi)``: its x column is the paper's direction for (theta, phi)."""
    return rot_z(theta) @ rot_y(-phi)


def direction(theta: float, phi: float) -> np.ndarray:
    """Unit vector ``(cos phi cos theta, cos phi sin theta, sin phi)``."""
    return np.array([math.cos(phi) * math.cos(theta), math.cos(phi) * math.sin(theta), math.sin(phi)])


class Body:
    """A rooted acyclic tree of segments with named DOFs and limits.

    Args:
        name: Body name.
        segments: The segments in the paper's index order; exactly one has ``parent=None``
            (the root, length 0, angles fixed at 0). Parents may appear in any order.
        mass: Total mass in [kg], used when the body is exported to URDF.
        feet: Segments whose tips touch the ground when the body stands free (their chains
            carry the body's weight; balance uses them as contacts).

    Raises:
        BodyError: duplicate name, unknown parent, cycle, negative or non-finite length,
            an inverted range, or a root that is not a fixed point.
    """

    def __init__(self, name: str, segments: Sequence[Segment], mass: float = 10.0,
                 feet: Sequence[str] = ()) -> None:
        self.name = name
        if not (math.isfinite(mass) and mass > 0):
            raise BodyError(f"body {name!r}: mass {mass!r} must be a positive number [kg]")
        self.mass = float(mass)
        self.segments: tuple[Segment, ...] = tuple(segments)
        self._validate()
        self.segment_names: tuple[str, ...] = tuple(s.name for s in self.segments)
        self._index = {n: i for i, n in enumerate(self.segment_names)}
        self.parent_index: tuple[int, ...] = tuple(
            -1 if s.parent is None else self._index[s.parent] for s in self.segments
        )
        self.root = next(i for i, p in enumerate(self.parent_index) if p < 0)
        self.order: tuple[int, ...] = self._topological_order()
        # DOFs: (segment index, angle index 0=theta 1=phi), root excluded.
        dofs: list[tuple[int, int]] = []
        for i, s in enumerate(self.segments):
            if i == self.root:
                continue
            for k, a in enumerate(ANGLES):
                if s.is_movable(a):
                    dofs.append((i, k))
        self._dofs = tuple(dofs)
        self.dof_names: tuple[str, ...] = tuple(
            f"{self.segments[i].name}.{ANGLES[k]}" for i, k in dofs
        )
        self._dof_index = {n: j for j, n in enumerate(self.dof_names)}
        self.lower = np.array([self.segments[i].range_of(ANGLES[k])[0] for i, k in dofs])
        self.upper = np.array([self.segments[i].range_of(ANGLES[k])[1] for i, k in dofs])
        # Full angle vector (n_segments, 2) = constant part + DOFs scattered in.
        self._const = np.zeros((len(self.segments), 2))
        for i, s in enumerate(self.segments):
            for k, a in enumerate(ANGLES):
                if not s.is_movable(a):
                    self._const[i, k] = s.range_of(a)[0]
        self._dof_seg = np.array([i for i, _ in dofs], dtype=int)
        self._dof_ang = np.array([k for _, k in dofs], dtype=int)
        self.absolute_matrix, self.absolute_offset = self._absolute_affine()
        self._lengths = np.array([s.length for s in self.segments])
        self._fixed_rot = self._relevelling()
        for f in feet:
            self.segment_index(f)
        self.feet: tuple[str, ...] = tuple(feet)

    # ------------------------------------------------------------------ validation
    def _validate(self) -> None:
        seen: set[str] = set()
        for s in self.segments:
            if s.name in seen:
                raise BodyError(f"body {self.name!r}: duplicate segment name {s.name!r}")
            seen.add(s.name)
            if not math.isfinite(s.length) or s.length < 0:
                raise BodyError(
                    f"body {self.name!r}: segment {s.name!r} has length {s.length!r}; "
                    "expected a finite length >= 0 [m]"
                )
            for a in ANGLES:
                lo, hi = s.range_of(a)
                if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                    raise BodyError(
                        f"body {self.name!r}: segment {s.name!r} {a} range ({lo!r}, {hi!r}) "
                        "must be finite with low <= high"
                    )
        roots = [s.name for s in self.segments if s.parent is None]
        if len(roots) != 1:
            raise BodyError(f"body {self.name!r}: expected exactly one root segment "
                            f"(parent=None), found {len(roots)}: {roots}")
        root = next(s for s in self.segments if s.parent is None)
        if root.length != 0 or root.theta_range != (0.0, 0.0) or root.phi_range != (0.0, 0.0):
            raise BodyError(f"body {self.name!r}: root {root.name!r} must have length 0 and "
                            "angles fixed at 0 (paper Sec. II)")
        for s in self.segments:
            if s.parent is not None and s.parent not in seen:
                raise BodyError(
                    f"body {self.name!r}: segment {s.name!r} has unknown parent {s.parent!r}; "
                    f"segments: {', '.join(x.name for x in self.segments)}"
                )
        parent = {s.name: s.parent for s in self.segments}
        for s in self.segments:
            path, cur = [s.name], s.parent
            while cur is not None:
                if cur in path:
                    cyc = " -> ".join(path[path.index(cur):] + [cur])
                    raise BodyError(f"body {self.name!r}: cycle in segment tree: {cyc}")
                path.append(cur)
                cur = parent[cur]

    def _topological_order(self) -> tuple[int, ...]:
        children: list[list[int]] = [[] for _ in self.segments]
        for i, p in enumerate(self.parent_index):
            if p >= 0:
                children[p].append(i)
        out, stack = [], [self.root]
        while stack:
            i = stack.pop()
            out.append(i)
            stack.extend(reversed(children[i]))
        return tuple(out)

    def _absolute_affine(self) -> tuple[np.ndarray, np.ndarray]:
        m = len(self._dofs)
        T = np.zeros((m, m))
        c = np.zeros(m)
        for r, (i, k) in enumerate(self._dofs):
            j = i
            while j >= 0:
                if self.segments[j].is_movable(ANGLES[k]):
                    T[r, self._dof_index[f"{self.segments[j].name}.{ANGLES[k]}"]] = 1.0
                else:
                    c[r] += self._const[j, k]
                j = self.parent_index[j]
        return T, c

    def _relevelling(self) -> dict[int, np.ndarray]:
        """Constant rotations of the fixed segments in the rigid chain (see module doc)."""
        rest = self.full_angles(self.rest_state())
        absolute = np.zeros_like(rest)
        R = [np.eye(3)] * len(self.segments)
        fixed: dict[int, np.ndarray] = {}
        for i in self.order:
            p = self.parent_index[i]
            if p < 0:
                continue
            absolute[i] = rest[i] + absolute[p]
            s = self.segments[i]
            if not (s.is_movable("theta") or s.is_movable("phi")):
                fixed[i] = R[p].T @ segment_rotation(*absolute[i])
                R[i] = R[p] @ fixed[i]
            else:
                R[i] = R[p] @ segment_rotation(*rest[i])
        return fixed

    # ------------------------------------------------------------------ names and vectors
    @property
    def n_dofs(self) -> int:
        return len(self.dof_names)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    def dof_index(self, name: str) -> int:
        """Index of DOF ``name`` in the state vector; :class:`UnknownNameError` lists valid ones."""
        try:
            return self._dof_index[name]
        except KeyError:
            raise UnknownNameError(f"DOF of body {self.name!r}", name, self.dof_names) from None

    def segment_index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise UnknownNameError(f"segment of body {self.name!r}", name,
                                   self.segment_names) from None

    def segment(self, name: str) -> Segment:
        return self.segments[self.segment_index(name)]

    def dof_segment(self, j: int) -> tuple[str, str]:
        """``(segment name, "theta" | "phi")`` of DOF ``j``."""
        i, k = self._dofs[j]
        return self.segments[i].name, ANGLES[k]

    def rest_state(self) -> np.ndarray:
        """The rest state, shape (n_dofs,): 0 clipped into each DOF's range."""
        return np.clip(np.zeros(self.n_dofs), self.lower, self.upper)

    def state(self, values: dict[str, float] | None = None, base: np.ndarray | None = None) -> np.ndarray:
        """A state vector from ``{dof name: value [rad]}`` on top of ``base`` (default rest)."""
        s = self.rest_state() if base is None else np.array(base, dtype=float)
        for name, v in (values or {}).items():
            s[self.dof_index(name)] = v
        return s

    def check_state(self, state: np.ndarray, what: str = "state") -> np.ndarray:
        s = np.asarray(state, dtype=float)
        if s.shape[-1:] != (self.n_dofs,):
            raise ShapeError(f"{what} for body {self.name!r} has shape {s.shape}; "
                             f"expected (..., {self.n_dofs}) (one value per DOF)")
        return s

    def full_angles(self, state: np.ndarray) -> np.ndarray:
        """All segment angles, shape (n_segments, 2) [rad]: the DOFs plus the fixed angles."""
        full = self._const.copy()
        full[self._dof_seg, self._dof_ang] = state
        return full

    def absolute(self, state: np.ndarray) -> np.ndarray:
        """Absolute state ``S_abs = T @ S_rel + c`` (Sec. II), for (m,) or (T, m) arrays.

        ``T`` (:attr:`absolute_matrix`) is the constant 0/1 matrix summing a DOF over the
        path to the root; ``c`` (:attr:`absolute_offset`) adds the body's fixed angles on
        that path (0 for a body without fixed segments).
        """
        s = self.check_state(state)
        return s @ self.absolute_matrix.T + self.absolute_offset

    @staticmethod
    def action(state: np.ndarray, next_state: np.ndarray) -> np.ndarray:
        """Action ``A = S' - S`` on relative states (Sec. II)."""
        return np.asarray(next_state, dtype=float) - np.asarray(state, dtype=float)

    def within_limits(self, state: np.ndarray, tol: float = 0.0) -> bool:
        s = self.check_state(state)
        return bool(np.all(s >= self.lower - tol) and np.all(s <= self.upper + tol))

    def clip(self, state: np.ndarray) -> np.ndarray:
        return np.clip(self.check_state(state), self.lower, self.upper)

    # ------------------------------------------------------------------ kinematics
    def fk_paper(self, state: np.ndarray, origin: Sequence[float] = (0.0, 0.0, 0.0)) -> SegmentPoints:
        """The paper's FK (Appendix): base and tip of every segment, (n_segments, 3) [m]."""
        ang = self.full_angles(self.check_state(state))
        n = len(self.segments)
        absolute = np.zeros((n, 2))
        base = np.zeros((n, 3))
        tip = np.zeros((n, 3))
        base[self.root] = tip[self.root] = origin
        for i in self.order:
            p = self.parent_index[i]
            if p < 0:
                continue
            absolute[i] = ang[i] + absolute[p]
            base[i] = tip[p]
            tip[i] = base[i] + self._lengths[i] * direction(*absolute[i])
        return SegmentPoints(base, tip)

    def frames_rigid(self, state: np.ndarray, origin: Sequence[float] = (0.0, 0.0, 0.0)
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Rigid-chain frames: rotations (n_segments, 3, 3) and bases (n_segments, 3) [m]."""
        ang = self.full_angles(self.check_state(state))
        n = len(self.segments)
        R = np.zeros((n, 3, 3))
        base = np.zeros((n, 3))
        tip = np.zeros((n, 3))
        R[self.root] = np.eye(3)
        base[self.root] = tip[self.root] = origin
        for i in self.order:
            p = self.parent_index[i]
            if p < 0:
                continue
            fixed = self._fixed_rot.get(i)
            R[i] = R[p] @ (fixed if fixed is not None else segment_rotation(*ang[i]))
            base[i] = tip[p]
            tip[i] = base[i] + self._lengths[i] * R[i][:, 0]
        return R, base

    def fk_rigid(self, state: np.ndarray, origin: Sequence[float] = (0.0, 0.0, 0.0)) -> SegmentPoints:
        """Rigid-chain FK (the URDF's): base and tip of every segment, (n_segments, 3) [m]."""
        R, base = self.frames_rigid(state, origin)
        return SegmentPoints(base, base + self._lengths[:, None] * R[:, :, 0])

    def tips_rigid(self, states: np.ndarray) -> np.ndarray:
        """The rigid-chain FK of many states at once: segment tips (T, n_segments, 3) [m] of
        states (T, n), the root at the origin (each frame equals ``fk_rigid(state).tip``;
        one pass over the segments for all frames, not one Python FK per frame)."""
        S = np.atleast_2d(self.check_state(states))
        T, n = len(S), len(self.segments)
        full = np.broadcast_to(self._const, (T, n, 2)).copy()
        full[:, self._dof_seg, self._dof_ang] = S
        c, s = np.cos(full), np.sin(full)
        R = np.empty((T, n, 3, 3))
        tip = np.zeros((T, n, 3))
        R[:, self.root] = np.eye(3)
        for i in self.order:
            p = self.parent_index[i]
            if p < 0:
                continue
            fixed = self._fixed_rot.get(i)
            if fixed is None:  # Rz(theta) @ Ry(-phi), column by column
                ct, st, cp, sp = c[:, i, 0], s[:, i, 0], c[:, i, 1], s[:, i, 1]
                local = np.empty((T, 3, 3))
                local[:, 0, 0], local[:, 0, 1], local[:, 0, 2] = ct * cp, -st, -ct * sp
                local[:, 1, 0], local[:, 1, 1], local[:, 1, 2] = st * cp, ct, -st * sp
                local[:, 2, 0], local[:, 2, 1], local[:, 2, 2] = sp, 0.0, cp
                R[:, i] = R[:, p] @ local
            else:
                R[:, i] = R[:, p] @ fixed
            tip[:, i] = tip[:, p] + self._lengths[i] * R[:, i, :, 0]
        return tip

    def fk(self, state: np.ndarray, mode: FK = "paper",
           origin: Sequence[float] = (0.0, 0.0, 0.0)) -> SegmentPoints:
        """Forward kinematics by name: ``"paper"`` (Appendix) or ``"rigid"`` (URDF chain)."""
        if mode == "paper":
            return self.fk_paper(state, origin)
        if mode == "rigid":
            return self.fk_rigid(state, origin)
        raise UnknownNameError("forward kinematics", str(mode), ("paper", "rigid"))

    def fixed_rotation(self, segment: str) -> np.ndarray | None:
        """The constant rigid-chain rotation of a fixed segment (``None`` if it moves)."""
        return self._fixed_rot.get(self.segment_index(segment))

    def supports(self, segment: str) -> bool:
        """True if ``segment`` is a foot or an ancestor of one (its joints carry the weight)."""
        i = self.segment_index(segment)
        for f in self.feet:
            j = self.segment_index(f)
            while j >= 0:
                if j == i:
                    return True
                j = self.parent_index[j]
        return False

    def children(self, segment: str) -> list[str]:
        i = self.segment_index(segment)
        return [self.segments[j].name for j, p in enumerate(self.parent_index) if p == i]

    def __repr__(self) -> str:
        return f"Body({self.name!r}, {self.n_segments} segments, {self.n_dofs} DOFs)"

    def describe(self) -> str:
        """A human-readable table of segments, lengths and ranges (degrees)."""
        lines = [f"{self.name}: {self.n_segments} segments, {self.n_dofs} DOFs"]
        def rng(s: Segment, a: str) -> str:
            lo, hi = s.range_of(a)
            if lo == hi:
                return f"{math.degrees(lo):7.1f} (fixed)"
            return f"[{math.degrees(lo):6.1f}, {math.degrees(hi):6.1f}]"

        for s in self.segments:
            lines.append(f"  {s.name:6s} l={s.length:5.3f} m parent={s.parent!s:6s} "
                         f"theta {rng(s, 'theta'):17s} phi {rng(s, 'phi')}")
        return "\n".join(lines)


def mirror_name(name: str, pairs: Iterable[tuple[str, str]] = (("L", "R"),)) -> str:
    """Swap a left/right prefix (``LS`` <-> ``RS``, ``FL1`` <-> ``FR1``) in a segment/DOF name."""
    seg, dot, rest = name.partition(".")
    for a, b in pairs:
        for x, y in ((a, b), (b, a)):
            if seg.startswith(x):
                return y + seg[len(x):] + dot + rest
            # quadruped style: front/back letter then side letter (FL1, BR2)
            if len(seg) >= 2 and seg[0] in "FB" and seg[1] == x:
                return seg[0] + y + seg[2:] + dot + rest
    return name


_deg = math.radians


def deg_range(lo: float, hi: float) -> tuple[float, float]:
    """A range given in degrees, as radians."""
    return (_deg(lo), _deg(hi))


__all__ = [
    "FK",
    "Body",
    "Segment",
    "SegmentPoints",
    "deg_range",
    "direction",
    "mirror_name",
    "rot_y",
    "rot_z",
    "segment_rotation",
]
