"""Marker perception: a demonstrator's segment angles from Cartesian positions (Sec. VI-A).

The paper's "V" demonstrator is a human seen through three Polhemus sensors (waist and both
hands); the angles of each arm of the "V" come from the hand sensor's Cartesian coordinates
relative to the waist sensor, and the changing lengths are ignored (footnote 8). This module
generalises that to any paper body and any marker set: given, per frame, the world
**direction** (base -> tip, any length) of some movable segments, :func:`perceive` inverts the
forward kinematics of the run (DESIGN.md §4) and returns the relative state.

Inversion, one segment at a time from the root down, using the already recovered ancestors:

* ``fk="paper"`` (additive angles): the direction ``d`` gives the absolute angles
  ``Theta = atan2(d_y, d_x)``, ``Phi = atan2(d_z, hypot(d_x, d_y))``; the relative angles are
  those minus the parent's absolute angles (fixed angles included).
* ``fk="rigid"`` (the URDF chain): ``d`` is expressed in the parent's frame ``R_p``
  (:meth:`Body.frames_rigid` semantics, fixed segments' constant rotations included) and
  ``theta = atan2(d_y, d_x)``, ``phi = asin(d_z)``.

A direction has two angle pairs per 2π cell, ``(a, b)`` and ``(a + π, π - b)``, each defined up
to 2π. Only pairs inside the DOF ranges are taken, each 2π shift nearest the previous frame.
The two pairs point the segment the same way but not its children: under the paper FK a
child's relative phi changes sign, under the rigid chain the segment's frame rolls by π about
its axis. So the pair is chosen per frame for the whole subtree below the segment: first the
smallest total angular error of the perceived segments in it, then the smallest L1 distance
to the previous frame's angles (``initial`` for frame 0, default the rest state), so that a
limb swinging through a pole keeps its angles continuous. (Worst case 2^depth evaluations
per chain; a few dozen per frame for the built-in bodies.) At a pole (``Phi = ±90°``, or a zero
direction) theta is undefined and the previous frame's value is kept (reported in
``info.held``). A direction that no in-range pair reaches is replaced by the in-range pair
whose direction is nearest to it (it lies on the range boundary; the DOFs at their limits
are reported in ``info.clipped``, the remaining angle error in ``info.residual``); children
are then perceived relative to the parent as recovered, so they still reach their own
directions where they can. Nothing is silently wrong: every frame's angular error is kept.

Clips (:class:`~bodymap.motion.skeleton.MotionClip`) are perceived through a
:class:`MarkerMap`: which clip points give each segment's direction, and which two points
give the demonstrator's heading. Directions are expressed in the **pelvis heading frame**:
the world frame turned about z by the pelvis's yaw (the heading of the horizontal projection
of the right-hip -> left-hip line, rotated -90° to point forward), so gravity stays up but
walking along any heading, or turning, does not twist the body model: the paper bodies'
roots are fixed, and a yawed root would otherwise read as the torso and all limbs rotating.
The pelvis's pitch and roll are kept (they appear in the torso and legs).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bodymap.body import FK, Body, segment_rotation
from bodymap.errors import ConfigError, ShapeError, UnknownNameError
from bodymap.motion.scripted import Demonstration
from bodymap.motion.skeleton import MotionClip, Skeleton

__all__ = [
    "ClipPerception",
    "Marker",
    "MarkerMap",
    "Perception",
    "PerceptionInfo",
    "body_directions",
    "clip_to_demonstration",
    "deepmimic_humanoid_map",
    "deepmimic_v_map",
    "heading_yaw",
    "marker_directions",
    "perceive",
]

TWO_PI = 2.0 * math.pi
#: Below this horizontal component of a unit direction, theta is undefined (a pole).
POLE_EPS = 1e-12
#: An angle this far outside its range [rad] still counts as inside (then clamped).
RANGE_TOL = 1e-10

#: A clip point: a joint name, or a weighted mean of joints ``{joint: weight}``.
Marker = str | Mapping[str, float]


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class PerceptionInfo:
    """What perception had to give up, frame by frame.

    Attributes:
        body: Name of the perceived body.
        fk: The forward kinematics inverted (``"paper"`` or ``"rigid"``).
        dof_names: (n,) the body's DOF names (columns of ``clipped`` and ``held``).
        segments: (k,) the perceived segments (columns of ``residual``), in body order.
        clipped: (T, n) True where a segment's direction was out of reach within its ranges
            and this DOF ended at its range limit.
        held: (T, n) True where the angle was undefined (theta at a pole, or a zero-length
            direction) and the previous frame's value was kept.
        residual: (T, k) angle [rad] between each wanted direction and the direction the
            perceived state gives under ``fk`` (0 up to rounding where nothing was clipped).
    """

    body: str
    fk: str
    dof_names: tuple[str, ...]
    segments: tuple[str, ...]
    clipped: np.ndarray
    held: np.ndarray
    residual: np.ndarray

    @property
    def frames(self) -> int:
        return int(self.clipped.shape[0])

    @property
    def clipped_frames(self) -> int:
        """Number of frames in which at least one DOF was clipped."""
        return int(np.count_nonzero(self.clipped.any(axis=1)))

    @property
    def clipped_dof_frames(self) -> int:
        """Number of (frame, DOF) pairs clipped."""
        return int(np.count_nonzero(self.clipped))

    @property
    def clipped_dofs(self) -> dict[str, int]:
        """``{DOF name: frames clipped}`` for every DOF clipped at least once."""
        counts = np.count_nonzero(self.clipped, axis=0)
        return {n: int(c) for n, c in zip(self.dof_names, counts) if c}

    @property
    def clipped_segments(self) -> dict[str, int]:
        """``{segment: frames in which its direction was out of reach}``."""
        out: dict[str, int] = {}
        for seg in self.segments:
            cols = [j for j, n in enumerate(self.dof_names) if n.partition(".")[0] == seg]
            c = int(np.count_nonzero(self.clipped[:, cols].any(axis=1))) if cols else 0
            if c:
                out[seg] = c
        return out

    @property
    def max_residual(self) -> float:
        """Largest angle error [rad] over all frames and segments."""
        return float(self.residual.max()) if self.residual.size else 0.0

    def summary(self) -> str:
        """One human-readable paragraph (degrees)."""
        head = (
            f"perceived {self.body} ({self.fk} FK), {self.frames} frames, "
            f"{len(self.segments)} segments: {self.clipped_frames} frames clipped "
            f"({self.clipped_dof_frames} frame-DOFs), "
            f"{int(np.count_nonzero(self.held))} frame-DOFs held, "
            f"max residual {math.degrees(self.max_residual):.3g} deg"
        )
        lines = [head]
        if self.residual.size:
            worst = self.residual.max(axis=0)
            for seg, c in self.clipped_segments.items():
                k = self.segments.index(seg)
                lines.append(
                    f"  {seg}: out of reach in {c} frames, up to "
                    f"{math.degrees(worst[k]):.3g} deg off"
                )
        return "\n".join(lines)


class Perception(NamedTuple):
    """States (T, n) [rad] of the perceived body and what perception gave up."""

    states: np.ndarray
    info: PerceptionInfo


class ClipPerception(NamedTuple):
    """A clip seen as a paper body: the demonstration, the perception info and the
    directions that were perceived ({segment: (T, 3)}, in the heading frame)."""

    demonstration: Demonstration
    info: PerceptionInfo
    directions: dict[str, np.ndarray]


# --------------------------------------------------------------------------- angle picking


def _in_range(x: float, lo: float, hi: float, prev: float) -> float | None:
    """The 2π-equivalent of ``x`` inside ``[lo, hi]`` nearest ``prev``, or None."""
    k0 = math.ceil((lo - RANGE_TOL - x) / TWO_PI)
    k1 = math.floor((hi + RANGE_TOL - x) / TWO_PI)
    if k1 <= k0:  # one equivalent in range (the usual case), or none
        return min(max(x + k0 * TWO_PI, lo), hi) if k1 == k0 else None
    best = None
    for k in range(k0, k1 + 1):
        y = min(max(x + k * TWO_PI, lo), hi)
        if best is None or abs(y - prev) < abs(best - prev):
            best = y
    return best


def _circular_gap(x: float, y: float) -> float:
    return abs((x - y + math.pi) % TWO_PI - math.pi)


def _nearest_in_range(x: float, lo: float, hi: float, prev: float) -> tuple[float, bool]:
    """``x`` moved into ``[lo, hi]`` the shortest way round the circle; True if it had to move."""
    y = _in_range(x, lo, hi, prev)
    if y is not None:
        return y, False
    d_lo, d_hi = _circular_gap(x, lo), _circular_gap(x, hi)
    if abs(d_lo - d_hi) < 1e-15:
        return (lo if abs(lo - prev) <= abs(hi - prev) else hi), True
    return (lo if d_lo < d_hi else hi), True


def _rotation(theta: float, phi: float) -> np.ndarray:
    """:func:`bodymap.body.segment_rotation` ``Rz(theta) @ Ry(-phi)``, written out (3x faster)."""
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    return np.array([[ct * cp, -st, -ct * sp], [st * cp, ct, -st * sp], [sp, 0.0, cp]])


class _Seg(NamedTuple):
    """Per-segment constants of the inversion."""

    index: int
    parent: int
    kind: int  # 0 fixed, 1 movable and not perceived, 2 perceived
    column: int  # column in the direction array (kind 2)
    dof: tuple[int, int]  # state index of theta / phi, -1 if fixed
    const: tuple[float, float]  # fixed value (or rest value) of theta / phi
    lo: tuple[float, float]
    hi: tuple[float, float]
    fixed_rot: np.ndarray | None


Option = tuple[float, float, bool, bool, bool]  # theta, phi, held theta, clipped theta, phi


def _options(
    v: tuple[float, float, float], off: tuple[float, float], seg: _Seg, prev: tuple[float, float]
) -> list[Option]:
    """Candidate relative (theta, phi) of one segment whose direction, offset by ``off``,
    is (nearest) unit ``v``: the in-range angle pairs that reach it exactly (one per branch,
    each 2π shift chosen nearest ``prev``), else the one in-range pair nearest to it.

    Each option is ``(theta, phi, held_theta, clipped_theta, clipped_phi)``.
    """
    vx, vy, vz = v
    ot, op = off
    (tlo, plo), (thi, phi_hi) = seg.lo, seg.hi
    tp, pp = prev
    t_mov, p_mov = seg.dof[0] >= 0, seg.dof[1] >= 0
    if v == (0.0, 0.0, 0.0):  # zero-length direction: nothing to see, hold
        return [(tp, pp, True, False, False)]
    h = math.hypot(vx, vy)
    pole = h < POLE_EPS
    if t_mov and p_mov:
        b0 = math.atan2(vz, h)
        a0 = ot + tp if pole else math.atan2(vy, vx)
        out: list[Option] = []
        for a, b in ((a0, b0), (a0 + math.pi, math.pi - b0)):
            t = _in_range(a - ot, tlo, thi, tp)
            p = _in_range(b - op, plo, phi_hi, pp)
            if t is not None and p is not None:
                out.append((t, p, pole, False, False))
        if out:
            return out
        # Out of reach: the nearest in-range direction lies on the box's boundary, and on
        # each edge the best value of the free angle is the in-range point circularly
        # nearest to the edge's unconstrained optimum.
        cands: list[tuple[float, float]] = []
        for t in (tlo, thi):
            a = ot + t
            p, _ = _nearest_in_range(
                math.atan2(vz, vx * math.cos(a) + vy * math.sin(a)) - op, plo, phi_hi, pp
            )
            cands.append((t, p))
        for p in (plo, phi_hi):
            cb = math.cos(op + p)
            if abs(cb) < POLE_EPS:
                t = min(max(tp, tlo), thi)
            else:
                a = math.atan2(vy, vx) if cb > 0 else math.atan2(-vy, -vx)
                t, _ = _nearest_in_range(a - ot, tlo, thi, tp)
            cands.append((t, p))
        best_dot, t_best, p_best = -math.inf, tp, pp
        for t, p in cands:
            a, b = ot + t, op + p
            cb = math.cos(b)
            dot = cb * math.cos(a) * vx + cb * math.sin(a) * vy + math.sin(b) * vz
            if dot > best_dot + 1e-15 or (
                abs(dot - best_dot) <= 1e-15
                and abs(t - tp) + abs(p - pp) < abs(t_best - tp) + abs(p_best - pp)
            ):
                best_dot, t_best, p_best = dot, t, p
        at_t = t_best <= tlo or t_best >= thi
        at_p = p_best <= plo or p_best >= phi_hi
        return [(t_best, p_best, False, at_t, at_p)]
    if t_mov:  # phi fixed at seg.const[1]: the azimuth nearest the direction
        cb = math.cos(op + seg.const[1])
        if pole or abs(cb) < POLE_EPS:
            return [(tp, seg.const[1], True, False, False)]
        a = math.atan2(vy, vx) if cb > 0 else math.atan2(-vy, -vx)
        t, clipped = _nearest_in_range(a - ot, tlo, thi, tp)
        return [(t, seg.const[1], False, clipped, False)]
    # theta fixed at seg.const[0]: the elevation nearest the direction in that azimuth plane
    a = ot + seg.const[0]
    p, clipped = _nearest_in_range(
        math.atan2(vz, vx * math.cos(a) + vy * math.sin(a)) - op, plo, phi_hi, pp
    )
    return [(seg.const[0], p, False, False, clipped)]


# --------------------------------------------------------------------------- perceive


def _check_fk(fk: str) -> None:
    if fk not in ("paper", "rigid"):
        raise UnknownNameError("forward kinematics", str(fk), ("paper", "rigid"))


def _directions_array(
    body: Body, directions: Mapping[str, np.ndarray]
) -> tuple[tuple[int, ...], np.ndarray]:
    """Perceived segment indices in body order and unit directions (T, k, 3) (0 if zero)."""
    if not directions:
        raise ConfigError("perceive needs the direction of at least one segment")
    idx: dict[int, np.ndarray] = {}
    n_frames = None
    for name, d in directions.items():
        i = body.segment_index(name)
        seg = body.segments[i]
        if not (seg.is_movable("theta") or seg.is_movable("phi")):
            movable = [
                s.name for s in body.segments if s.is_movable("theta") or s.is_movable("phi")
            ]
            raise ConfigError(
                f"segment {name!r} of body {body.name!r} has no DOF and cannot be "
                f"perceived; segments with DOFs: {', '.join(movable)}"
            )
        a = np.asarray(d, dtype=float)
        if a.ndim == 1:
            a = a[None]
        if a.ndim != 2 or a.shape[1] != 3:
            raise ShapeError(
                f"direction of {name!r} has shape {np.shape(d)}; expected (T, 3) "
                "or (3,) [any length, base -> tip]"
            )
        if not np.all(np.isfinite(a)):
            raise ConfigError(f"direction of {name!r} has non-finite values")
        if n_frames is None:
            n_frames = a.shape[0]
        elif a.shape[0] != n_frames:
            raise ShapeError(
                f"direction of {name!r} has {a.shape[0]} frames; the others have {n_frames}"
            )
        idx[i] = a
    order = tuple(i for i in body.order if i in idx)
    stack = np.stack([idx[i] for i in order], axis=1)  # (T, k, 3)
    norm = np.linalg.norm(stack, axis=-1, keepdims=True)
    unit = np.divide(stack, norm, out=np.zeros_like(stack), where=norm > 0.0)
    return order, unit


def _segment_table(body: Body, perceived: Sequence[int], fk: str) -> list[_Seg]:
    rest = body.rest_state()
    column = {i: c for c, i in enumerate(perceived)}
    out = []
    for i in body.order:
        p = body.parent_index[i]
        if p < 0:
            continue
        s = body.segments[i]
        dof, const, lo, hi = [], [], [], []
        for a in ("theta", "phi"):
            r = s.range_of(a)
            lo.append(r[0])
            hi.append(r[1])
            if s.is_movable(a):
                j = body.dof_index(f"{s.name}.{a}")
                dof.append(j)
                const.append(float(rest[j]))
            else:
                dof.append(-1)
                const.append(r[0])
        movable = dof[0] >= 0 or dof[1] >= 0
        kind = 2 if i in column else (1 if movable else 0)
        fixed_rot = None
        if fk == "rigid":
            fixed_rot = body.fixed_rotation(s.name) if not movable else segment_rotation(*const)
        out.append(
            _Seg(
                i,
                p,
                kind,
                column.get(i, -1),
                (dof[0], dof[1]),
                (const[0], const[1]),
                (lo[0], lo[1]),
                (hi[0], hi[1]),
                fixed_rot,
            )
        )
    return out


def perceive(
    body: Body,
    directions: Mapping[str, np.ndarray],
    fk: FK = "paper",
    initial: np.ndarray | None = None,
) -> Perception:
    """Relative states of ``body`` whose segments point along ``directions`` (FK inverted).

    Args:
        body: The demonstrator's body.
        directions: ``{segment name: (T, 3) or (3,)}`` world direction of each perceived
            segment, base -> tip, any (varying) length; segments with DOFs only. Segments not
            given stay at their rest angles.
        fk: The run's forward kinematics, ``"paper"`` or ``"rigid"`` (DESIGN.md §4).
        initial: (n,) the state taken as "previous" for frame 0 (default: rest). Among
            equivalent in-range angles the one nearest the previous frame is chosen.

    Returns:
        :class:`Perception` ``(states (T, n) [rad], info)``. The states are always inside
        the body's ranges; ``info`` reports clipped DOFs, held angles and residuals.

    With ``fk="rigid"`` the frames and segments whose angles are forced (one in-range pair,
    no pole, no clipping) are computed for all frames at once and only the rest frame by
    frame (:func:`_perceive_rigid`); the result is the same.

    Raises:
        UnknownNameError: a segment or FK name that does not exist.
        ConfigError: a fixed segment given, non-finite values, no directions.
        ShapeError: directions of the wrong shape or differing frame counts.
    """
    _check_fk(fk)
    perceived, unit = _directions_array(body, directions)
    prev = body.rest_state() if initial is None else body.check_state(initial, "initial").copy()
    if prev.shape != (body.n_dofs,):
        raise ShapeError(f"initial has shape {prev.shape}; expected ({body.n_dofs},)")
    return _perceive_unit(body, perceived, unit, fk, prev)


def _perceive_unit(
    body: Body, perceived: tuple[int, ...], unit: np.ndarray, fk: str, prev: np.ndarray
) -> Perception:
    """:func:`perceive` of checked unit directions (T, k, 3) of the ``perceived`` segments
    (body order), from the state ``prev`` (n,) before frame 0."""
    if fk == "rigid":
        fast = _perceive_rigid(body, perceived, unit, prev)
        if fast is not None:
            return fast
    return _perceive_frames(body, perceived, unit, fk, prev)


def _perceive_frames(
    body: Body, perceived: tuple[int, ...], unit: np.ndarray, fk: str, prev: np.ndarray
) -> Perception:
    """:func:`perceive`, one frame at a time: ``perceived`` (k,) segment indices in body
    order, ``unit`` (T, k, 3) their unit directions, ``prev`` (n,) the state before frame 0."""
    table = _segment_table(body, perceived, fk)
    n_frames, k = unit.shape[0], unit.shape[1]
    states = np.empty((n_frames, body.n_dofs))
    clipped = np.zeros((n_frames, body.n_dofs), dtype=bool)
    held = np.zeros((n_frames, body.n_dofs), dtype=bool)
    achieved = np.zeros((n_frames, k, 3))
    paper = fk == "paper"
    # the directions as Python floats (the same values): far faster to read one by one than
    # numpy's elements; the rigid chain's matrix products still take unit's numpy rows
    unit_list = unit.tolist()
    # Only subtrees holding a perceived segment need visiting; the rest stay at rest.
    pos_of = {seg.index: q for q, seg in enumerate(table)}
    live = [False] * len(table)
    for q in range(len(table) - 1, -1, -1):  # table is in topological order
        if table[q].kind == 2:
            live[q] = True
        if live[q] and table[q].parent in pos_of:
            live[pos_of[table[q].parent]] = True
    children: dict[int, list[int]] = {-1: []}
    for q, seg in enumerate(table):
        children[q] = []
        if live[q]:
            children[pos_of.get(seg.parent, -1)].append(q)

    def visit(
        q: int, ctx: tuple[float, float] | np.ndarray, f: int, cur: np.ndarray
    ) -> tuple[float, float, list[tuple[int, Option, tuple[float, float, float]]]]:
        """Best (residual sum, L1 distance, picks) of the subtree at table entry ``q``
        given its parent's absolute angles (paper) or frame (rigid)."""
        seg = table[q]
        if seg.kind < 2:
            opts: list[Option] = [(seg.const[0], seg.const[1], False, False, False)]
            d = None
        else:
            jt, jp = seg.dof
            tp = cur[jt] if jt >= 0 else seg.const[0]
            pp = cur[jp] if jp >= 0 else seg.const[1]
            d = unit_list[f][seg.column]
            if paper:
                off = ctx  # type: ignore[assignment]
                v = tuple(d)
            else:
                off = (0.0, 0.0)
                v = tuple((ctx.T @ unit[f, seg.column]).tolist())  # type: ignore[union-attr]
            opts = _options(v, off, seg, (tp, pp))  # type: ignore[arg-type]
        best: tuple[float, float, list] | None = None
        for opt in opts:
            t, p = opt[0], opt[1]
            if paper:
                a, b = ctx[0] + t, ctx[1] + p  # type: ignore[index]
                cctx: tuple[float, float] | np.ndarray = (a, b)
                cb = math.cos(b)
                ach = (cb * math.cos(a), cb * math.sin(a), math.sin(b))
            else:
                rot = seg.fixed_rot if seg.kind < 2 else _rotation(t, p)
                cctx = ctx @ rot  # type: ignore[operator]
                ach = tuple(cctx[:, 0].tolist())
            if d is None:
                res, dist, picks = 0.0, 0.0, []
            else:
                dx, dy, dz = d
                cx = ach[1] * dz - ach[2] * dy
                cy = ach[2] * dx - ach[0] * dz
                cz = ach[0] * dy - ach[1] * dx
                res = math.atan2(
                    math.sqrt(cx * cx + cy * cy + cz * cz), ach[0] * dx + ach[1] * dy + ach[2] * dz
                )
                if dx == dy == dz == 0.0:
                    res = 0.0
                dist = abs(t - tp) + abs(p - pp)
                picks = [(q, opt, ach)]
            for c in children[q]:
                r, dd, pk = visit(c, cctx, f, cur)
                res += r
                dist += dd
                picks = picks + pk
            if (
                best is None
                or res < best[0] - 1e-9
                or (abs(res - best[0]) <= 1e-9 and dist < best[1])
            ):
                best = (res, dist, picks)
        assert best is not None
        return best

    root_ctx: tuple[float, float] | np.ndarray = (0.0, 0.0) if paper else np.eye(3)
    for f in range(n_frames):
        cur = prev.copy()
        for q in children[-1]:
            _, _, picks = visit(q, root_ctx, f, prev)
            for qq, (t, p, h_t, c_t, c_p), ach in picks:
                seg = table[qq]
                jt, jp = seg.dof
                if jt >= 0:
                    cur[jt], held[f, jt], clipped[f, jt] = t, h_t, c_t
                if jp >= 0:
                    cur[jp], clipped[f, jp] = p, c_p
                    held[f, jp] = not any(unit_list[f][seg.column])
                achieved[f, seg.column] = ach
        states[f] = cur
        prev = cur
    cross = np.linalg.norm(np.cross(achieved, unit), axis=-1)
    residual = np.arctan2(cross, np.einsum("tki,tki->tk", achieved, unit))
    residual[np.linalg.norm(unit, axis=-1) == 0.0] = 0.0
    info = PerceptionInfo(
        body=body.name,
        fk=fk,
        dof_names=body.dof_names,
        segments=tuple(body.segment_names[i] for i in perceived),
        clipped=clipped,
        held=held,
        residual=residual,
    )
    return Perception(states, info)


# --------------------------------------------------------------------------- rigid, vectorised


def _perceived_children(body: Body, i: int, perceived: set[int]) -> list[tuple[int, np.ndarray]]:
    """The perceived segments whose nearest perceived ancestor is ``i``, each with the
    constant rotation (3, 3) of the unperceived segments between (fixed, or movable at rest)."""
    rest = body.rest_state()
    out = []
    for c in perceived:
        path, k = [], body.parent_index[c]
        while k >= 0 and k != i and k not in perceived:
            path.append(k)
            k = body.parent_index[k]
        if k != i:
            continue
        M = np.eye(3)
        for k in reversed(path):
            seg = body.segments[k]
            fixed = body.fixed_rotation(seg.name)
            if fixed is None:
                fixed = segment_rotation(
                    *[
                        rest[body.dof_index(f"{seg.name}.{a}")]
                        if seg.is_movable(a)
                        else seg.range_of(a)[0]
                        for a in ("theta", "phi")
                    ]
                )
            M = M @ fixed
        out.append((c, M))
    return out


def _miss_bound_params(body: Body, c: int) -> tuple[float, float] | None:
    """``(middle, half width)`` of segment ``c``'s theta range if :func:`_miss_bounds` can
    bound it (both angles movable, phi range inside (-90, 90) deg), else None."""
    seg = body.segments[c]
    (tlo, thi), (plo, phi_hi) = seg.range_of("theta"), seg.range_of("phi")
    if (
        seg.is_movable("theta")
        and seg.is_movable("phi")
        and -math.pi / 2 < plo
        and phi_hi < math.pi / 2
    ):
        return 0.5 * (tlo + thi), 0.5 * (thi - tlo)
    return None


def _miss_bounds(params: np.ndarray, u: np.ndarray) -> np.ndarray:
    """(T, m) lower bounds [rad] on the angle between unit direction ``u[:, j]`` (T, m, 3),
    in a segment's parent frame, and any direction the segment can take within its ranges;
    ``params[j]`` (m, 2) its :func:`_miss_bound_params`.

    For a segment whose phi range lies inside (-90, 90) deg (then its azimuth is its
    theta): with ``delta`` the azimuth's angular distance to the theta range and ``e`` the
    direction's elevation, no reachable direction is nearer than
    ``atan2(cos e sin delta', sqrt(sin^2 e + cos^2 e cos^2 delta'))``, ``delta' = min(delta,
    90 deg)``; ``cos e = hypot(u_x, u_y)``, ``sin e = u_z``. (Other segments have no
    bound: 0.)
    """
    ce = np.hypot(u[..., 0], u[..., 1])
    az = np.arctan2(u[..., 1], u[..., 0])
    gap = np.abs((az - params[:, 0] + math.pi) % TWO_PI - math.pi) - params[:, 1]
    delta = np.minimum(np.maximum(gap, 0.0), math.pi / 2)
    se = u[..., 2]
    return np.arctan2(ce * np.sin(delta), np.sqrt(se * se + (ce * np.cos(delta)) ** 2))


class _RigidAlt(NamedTuple):
    """The segments whose two angle pairs can both reach a direction (theta range of pi or
    more), and what deciding between the pairs needs (see :func:`_perceive_rigid`)."""

    slots: np.ndarray  # (a,) their slots
    kid_of: np.ndarray  # (P,) for each (segment, perceived child) pair: the segment (0..a-1)
    kid_cols: np.ndarray  # (P,) the child's column
    kid_turns: np.ndarray | None  # (P, 3, 3) rotation from the segment's frame to the
    # child's parent frame (None: all the identity)
    kid_params: np.ndarray  # (P, 2) the child's _miss_bound_params
    segments: tuple[tuple[int, list[int], list[int], list[int]], ...]  # per segment in
    # body order: its column, its pairs, the columns of its subtree and of the rest of it


class _RigidLevel(NamedTuple):
    """Perceived segments with the same number of perceived ancestors (a "level"); they sit
    side by side, in "slots" ``start:stop``, in :func:`_perceive_rigid`'s arrays."""

    start: int
    stop: int
    anc: np.ndarray | None  # (m,) slots of their nearest perceived ancestors; None: the root
    turn: np.ndarray  # (m, 3, 3) constant rotation from that ancestor's frame to the parent's
    turned: bool  # some turn is not the identity


class _RigidPlan(NamedTuple):
    """The constants :func:`_perceive_rigid` needs for one body and perceived set."""

    levels: tuple[_RigidLevel, ...]
    slots: np.ndarray  # (k,) column in each slot
    column_slots: np.ndarray  # (k,) slot of each column
    dofs: np.ndarray  # (2k,) state indices of the slots' thetas, then of their phis
    bounds: np.ndarray  # (4, 4, k) range low, high, low - RANGE_TOL, high + RANGE_TOL of
    # theta, phi, theta, phi: the angles (a0, b0, a0 + pi, pi - b0) of the two pairs
    ancestors: dict[int, list[int]]  # segment -> its perceived ancestors, top first
    below: dict[int, list[int]]  # segment -> itself and the perceived segments below it
    alt: _RigidAlt | None
    spread: dict[int, np.ndarray]  # T -> bounds spread to (4, 4, k, T)

    def level_bounds(self, T: int) -> np.ndarray:
        """``bounds`` for T frames, (4, 4, k, T) contiguous (numpy compares arrays of one
        shape several times faster than broadcast ones)."""
        if T not in self.spread:
            if len(self.spread) > 8:
                self.spread.clear()
            self.spread[T] = np.ascontiguousarray(
                np.broadcast_to(self.bounds[..., None], self.bounds.shape + (T,))
            )
        return self.spread[T]


#: The turn by pi about x: a frame's y and z axes reversed (``R @ diag(_ROLL)``).
_ROLL = np.array([1.0, -1.0, -1.0])

#: ``body -> {perceived segments: plan or None}`` (a Body does not change once built).
_RIGID_PLANS: weakref.WeakKeyDictionary[Body, dict[tuple[int, ...], _RigidPlan | None]] = (
    weakref.WeakKeyDictionary()
)


def _rigid_plan(body: Body, perceived: tuple[int, ...]) -> _RigidPlan | None:
    """The plan of :func:`_perceive_rigid` (None: a perceived root or one-angle segment)."""
    plans = _RIGID_PLANS.setdefault(body, {})
    if perceived not in plans:
        plans[perceived] = _build_rigid_plan(body, perceived)
    return plans[perceived]


def _build_rigid_plan(body: Body, perceived: tuple[int, ...]) -> _RigidPlan | None:
    column = {i: c for c, i in enumerate(perceived)}
    if body.root in column:
        return None
    parent = body.parent_index
    ancestors: dict[int, list[int]] = {}
    for i in perceived:
        seg = body.segments[i]
        if not (seg.is_movable("theta") and seg.is_movable("phi")):
            return None
        out, j = [], parent[i]
        while j >= 0:
            if j in column:
                out.append(j)
            j = parent[j]
        ancestors[i] = out[::-1]
    below = {i: [j for j in perceived if j == i or i in ancestors[j]] for i in perceived}
    kids = {i: _perceived_children(body, i, set(perceived)) for i in perceived}
    turn_of = {c: M for i in perceived for c, M in kids[i]}
    turn_of.update(_perceived_children(body, body.root, set(perceived)))  # the top ones
    # Both pairs can reach a direction only if the theta range holds two angles pi apart.
    two = []
    for i in perceived:
        lo, hi = body.segments[i].range_of("theta")
        if hi - lo + 2 * RANGE_TOL > math.pi - 1e-6:
            two.append(i)
    depth = {i: len(ancestors[i]) for i in perceived}
    by_slot = sorted(perceived, key=lambda i: depth[i])  # stable: body order within a level
    slot = {i: s for s, i in enumerate(by_slot)}
    levels = []
    start = 0
    for level in range(max(depth.values()) + 1):
        segs = [i for i in by_slot if depth[i] == level]
        if not segs:
            continue
        turn = np.array([turn_of[i] for i in segs])
        levels.append(
            _RigidLevel(
                start=start,
                stop=start + len(segs),
                anc=None if level == 0 else np.array([slot[ancestors[i][-1]] for i in segs]),
                turn=turn,
                turned=not all(np.array_equal(m, np.eye(3)) for m in turn),
            )
        )
        start += len(segs)
    slots = np.array([column[i] for i in by_slot])
    names = [body.segment_names[i] for i in by_slot]
    dofs = np.array(
        [body.dof_index(f"{n}.theta") for n in names] + [body.dof_index(f"{n}.phi") for n in names]
    )
    ranges = np.array(
        [[body.segments[i].range_of(a) for i in by_slot] for a in ("theta", "phi") * 2]
    )  # (4, k, 2)
    lo, hi = ranges[..., 0], ranges[..., 1]
    bounds = np.array([lo, hi, lo - RANGE_TOL, hi + RANGE_TOL])
    alt = None
    if two:
        pairs = [
            (n, c, M, _miss_bound_params(body, c)) for n, i in enumerate(two) for c, M in kids[i]
        ]
        pairs = [pair for pair in pairs if pair[3] is not None]
        turns = np.array([M for _, _, M, _ in pairs]).reshape(-1, 3, 3)
        segments = []
        for n, i in enumerate(two):
            sub = [column[j] for j in below[i]]
            mine = [q for q, pair in enumerate(pairs) if pair[0] == n]
            segments.append((column[i], mine, sub, [c for c in sub if c != column[i]]))
        alt = _RigidAlt(
            slots=np.array([slot[i] for i in two]),
            kid_of=np.array([n for n, _, _, _ in pairs], dtype=int),
            kid_cols=np.array([column[c] for _, c, _, _ in pairs], dtype=int),
            kid_turns=None if all(np.array_equal(M, np.eye(3)) for M in turns) else turns,
            kid_params=np.array([par for _, _, _, par in pairs]).reshape(-1, 2),
            segments=tuple(segments),
        )
    return _RigidPlan(
        tuple(levels), slots, np.argsort(slots), dofs, bounds, ancestors, below, alt, {}
    )


def _segment_rotations(trig: np.ndarray) -> np.ndarray:
    """(T, m, 3, 3) ``Rz(t) @ Ry(-p)`` (:func:`bodymap.body.segment_rotation`, written out as
    :func:`_rotation` does) from ``trig = (cos t, cos p, sin t, sin p)`` (4, m, T)."""
    entries = np.empty((9,) + trig.shape[1:])  # row by row
    neg = np.negative(trig[0::2])  # -cos t, -sin t
    np.multiply(trig[0::2], trig[1], out=entries[0:4:3])  # cos t cos p, sin t cos p
    np.multiply(neg, trig[3], out=entries[2:6:3])  # -cos t sin p, -sin t sin p
    entries[1] = neg[1]
    entries[4] = trig[0]
    entries[6:9:2] = trig[3::-2]  # sin p, cos p
    entries[7] = 0.0
    m, T = trig.shape[1:]
    return np.ascontiguousarray(entries.transpose(2, 1, 0)).reshape(T, m, 3, 3)


def _perceive_rigid(
    body: Body, perceived: tuple[int, ...], unit: np.ndarray, initial: np.ndarray
) -> Perception | None:
    """:func:`_perceive_frames` with the rigid FK, vectorised over frames where it can be.

    Frame by frame, :func:`_perceive_frames` picks among the in-range angle pairs of each
    segment (two per direction) by the residual of the subtree below it, then by the
    distance to the previous frame. Where a segment has exactly one in-range pair, with no
    pole, no zero direction and no clipping, that pair is the only choice and does not
    depend on the previous frame: such segment-frames are computed here for all frames at
    once (numpy), and for all segments with as many perceived ancestors at once. The others
    are handed to :func:`_perceive_frames`, a run of frames at a time (continuing from the
    frame before, or ``initial``) and only for the subtree below the topmost such segment,
    with the (forced) ancestors that give its parent frame. The result equals
    :func:`_perceive_frames`' (tests/test_perception.py checks it on every shipped clip).
    Returns None for bodies with one-angle perceived segments, or a perceived root (left to
    :func:`_perceive_frames`).

    Args:
        perceived: (k,) perceived segment indices in body order.
        unit: (T, k, 3) their unit directions (0 where zero), as :func:`_directions_array`.
        initial: (n,) the "previous" state of frame 0.
    """
    plan = _rigid_plan(body, perceived)
    if plan is None:
        return None
    names = body.segment_names
    order = list(perceived)
    column = {i: c for c, i in enumerate(order)}
    T, k = unit.shape[0], unit.shape[1]
    states = np.empty((T, len(initial)))
    states[:] = initial
    # Per slot (levels side by side, see _RigidLevel): direction and whether it is non-zero,
    # (T, k); the segment's frame R (rigid chain), (T, k, 3, 3); the angles of the two
    # pairs that reach the direction, (a0, b0) and (a0 + pi, pi - b0) (X), their
    # 2pi-equivalents in range as _in_range finds them (Y, not clamped yet), the horizontal
    # part of the direction in the parent's frame (H) and the angles taken (clamped), all
    # (..., k, T).
    u = unit[:, plan.slots]
    seen = u.any(axis=-1)
    frames = np.empty((T, k, 3, 3))
    X = np.empty((4, k, T))
    Y = np.empty((4, k, T))
    H = np.empty((k, T))
    angles = np.empty((2, k, T))
    lo, hi, lo_tol, hi_tol = plan.level_bounds(T)
    # The first pair a level at a time (the frames of the next level depend on it).
    for level in plan.levels:
        here = slice(level.start, level.stop)
        d = u[:, here]  # (T, m, 3)
        if level.anc is None:  # parent frame: the constant turn from the root's frame
            R_p = level.turn
            v = np.einsum("kji,tkj->ikt", R_p, d)  # R_p^T d, (3, m, T)
        else:
            R_p = frames[:, level.anc]
            if level.turned:
                R_p = R_p @ level.turn
            v = np.einsum("tkji,tkj->ikt", R_p, d)
        h = np.hypot(v[0], v[1], out=H[here])
        np.arctan2(v[1], v[0], out=X[0, here])
        np.arctan2(v[2], h, out=X[1, here])
        x, y, a = X[:2, here], Y[:2, here], angles[:, here]
        np.subtract(lo_tol[:2, here], x, out=y)
        y /= TWO_PI
        np.ceil(y, out=y)
        y *= TWO_PI
        y += x
        np.maximum(y, lo[:2, here], out=a)
        np.minimum(a, hi[:2, here], out=a)
        trig = np.empty((4,) + a.shape[1:])
        np.cos(a, out=trig[:2])
        np.sin(a, out=trig[2:])
        np.matmul(R_p, _segment_rotations(trig), out=frames[:, here])
    states[:, plan.dofs] = angles.transpose(2, 0, 1).reshape(T, 2 * k)
    # The other pair, and which choices are forced, for all slots at once.
    np.add(X[0], math.pi, out=X[2])
    np.subtract(math.pi, X[1], out=X[3])
    x, y = X[2:], Y[2:]
    np.subtract(lo_tol[2:], x, out=y)
    y /= TWO_PI
    np.ceil(y, out=y)
    y *= TWO_PI
    y += x
    valid = Y <= hi_tol  # there is an equivalent in range
    unique = np.add(Y, TWO_PI, out=X) > hi_tol  # and only one (X is not needed any more)
    forced = valid[:2] & unique[:2]
    ok_m = forced[0] & forced[1]
    ok_m &= seen.T
    ok_m &= H >= POLE_EPS
    both = valid[2] & valid[3]  # the other pair reaches it too: decided below
    ok = (ok_m & ~both).T[:, plan.column_slots]  # (T, k), columns
    if plan.alt is not None:
        alt_unique = ((ok_m & both) & (unique[2] & unique[3]))[plan.alt.slots].T
    # residual: the angle between the achieved direction (the frame's x axis) and the wanted
    # one; the cross product and its norm written out as np.cross and np.linalg.norm compute
    # them (the same numbers, without their set-up cost)
    a0, a1, a2 = frames[..., 0, 0], frames[..., 1, 0], frames[..., 2, 0]
    b0, b1, b2 = u[..., 0], u[..., 1], u[..., 2]
    c0 = a1 * b2
    c0 -= a2 * b1
    c1 = a2 * b0
    c1 -= a0 * b2
    c2 = a0 * b1
    c2 -= a1 * b0
    c0 *= c0
    c1 *= c1
    c2 *= c2
    c0 += c1
    c0 += c2
    residual = np.arctan2(np.sqrt(c0, out=c0), np.einsum("tki,tki->tk", frames[..., 0], u))
    residual[~seen] = 0.0
    residual = residual[:, plan.column_slots]  # slots -> columns
    # Both pairs of a segment reach its direction: the pair whose subtree has the smaller
    # residual is taken (ties: the one nearer the previous frame). Where the other pair's
    # subtree provably misses by more than the chosen one's (plus a margin), the choice is
    # forced after all: a child's residual under that pair is at least the angle from its
    # direction to the nearest direction its ranges allow (:func:`_miss_bounds`).
    alt = plan.alt
    if alt is not None:
        # The other pair's frame is the chosen one's turned by pi about its x axis (its y
        # and z axes reversed); the children's directions in it, and how near they can get.
        R_alt = frames[:, alt.slots] * _ROLL
        R_kid = R_alt[:, alt.kid_of]
        if alt.kid_turns is not None:
            R_kid = R_kid @ alt.kid_turns
        miss = _miss_bounds(
            alt.kid_params, np.einsum("tkji,tkj->tki", R_kid, unit[:, alt.kid_cols])
        )
        for n, (col, mine, sub, rest) in enumerate(alt.segments):  # in body order
            if not mine:  # no bound: nothing forces the choice
                continue
            bound = miss[:, mine[0]] if len(mine) == 1 else miss[:, mine].max(axis=1)
            res_here = residual[:, sub].sum(axis=1)
            sub_ok = ok[:, rest].all(axis=1) if rest else True
            ok[:, col] |= alt_unique[:, n] & sub_ok & (bound > res_here + 1e-8)
    clipped = np.zeros((T, body.n_dofs), dtype=bool)
    held = np.zeros((T, body.n_dofs), dtype=bool)
    always = ok.all(axis=0)
    ancestors, below = plan.ancestors, plan.below
    tops = [
        i for i in order if not always[column[i]] and all(always[column[a]] for a in ancestors[i])
    ]
    if tops:  # disjoint subtrees whose ancestors' choices are forced in every frame
        segs = sorted(
            {j for top in tops for j in ancestors[top] + below[top]}, key=body.order.index
        )
        mine_segs = [j for top in tops for j in below[top]]
        dofs = [body.dof_index(f"{names[j]}.{a}") for j in mine_segs for a in ("theta", "phi")]
        cols = [column[j] for j in mine_segs]
        seg_cols = [column[j] for j in segs]
        bad = ~ok[:, cols].all(axis=1)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], bad.view(np.int8), [0]))))
        for a, b in zip(edges[::2], edges[1::2]):
            start = initial if a == 0 else states[a - 1]
            part = _perceive_frames(
                body, tuple(segs), unit[a:b][:, seg_cols], "rigid", start.copy()
            )
            states[a:b, dofs] = part.states[:, dofs]
            clipped[a:b, dofs] = part.info.clipped[:, dofs]
            held[a:b, dofs] = part.info.held[:, dofs]
            mine = [part.info.segments.index(names[j]) for j in mine_segs]
            residual[a:b, cols] = part.info.residual[:, mine]
    info = PerceptionInfo(
        body.name, "rigid", body.dof_names, tuple(names[i] for i in order), clipped, held, residual
    )
    return Perception(states, info)


def body_directions(
    body: Body, states: np.ndarray, fk: FK = "paper", segments: Iterable[str] | None = None
) -> dict[str, np.ndarray]:
    """``{segment: (T, 3)}`` unit directions base -> tip of ``body``'s segments under ``fk``.

    The inverse of :func:`perceive` (for segments with a DOF and a non-zero length, or the
    ``segments`` named). ``states`` is (T, n) or (n,).
    """
    _check_fk(fk)
    s = np.atleast_2d(body.check_state(states))
    if segments is None:
        names = [
            x.name
            for x in body.segments
            if x.length > 0 and (x.is_movable("theta") or x.is_movable("phi"))
        ]
    else:
        names = list(segments)
    idx = [body.segment_index(n) for n in names]
    out = np.empty((len(s), len(idx), 3))
    for f, st in enumerate(s):
        if fk == "paper":
            base, tip = body.fk_paper(st)
            d = tip[idx] - base[idx]
            out[f] = d / np.linalg.norm(d, axis=-1, keepdims=True)
        else:
            R, _ = body.frames_rigid(st)
            out[f] = R[idx, :, 0]
    return {n: out[:, c] for c, n in enumerate(names)}


# --------------------------------------------------------------------------- marker maps


@dataclass(frozen=True, eq=False)
class MarkerMap:
    """Which points of a motion clip give each body segment's direction.

    Attributes:
        name: A label, e.g. ``"deepmimic->humanoid"``.
        segments: ``{segment: (from marker, to marker)}``; the segment points from the first
            marker to the second. A marker is a joint name or a weighted mean of joints
            ``{joint: weight}`` (weights summing to 1).
        heading: ``(right marker, left marker)`` on the pelvis: directions are expressed in
            the frame turned by the yaw of this line (see the module docstring); ``None``
            keeps the world frame.
        notes: Free text: choices a reader should know (segments left at rest, ...).
    """

    name: str
    segments: Mapping[str, tuple[Marker, Marker]]
    heading: tuple[Marker, Marker] | None = ("right_hip", "left_hip")
    notes: str = ""

    def only(self, segments: Iterable[str]) -> MarkerMap:
        """The map restricted to ``segments`` (e.g. the segments another body has)."""
        keep = set(segments)
        return MarkerMap(
            self.name,
            {s: m for s, m in self.segments.items() if s in keep},
            self.heading,
            self.notes,
        )

    def for_body(self, body: Body) -> MarkerMap:
        """The map restricted to the segments ``body`` has (upper-torso humanoid, ...)."""
        return self.only(body.segment_names)

    def joints(self) -> tuple[str, ...]:
        """Every clip joint the map reads."""
        out: dict[str, None] = {}  # insertion-ordered set
        pairs = list(self.segments.values()) + ([self.heading] if self.heading else [])
        for pair in pairs:
            for m in pair:
                if isinstance(m, str):
                    out[m] = None
                else:
                    out.update(dict.fromkeys(m))
        return tuple(out)


def _marker_points(clip: MotionClip, marker: Marker) -> np.ndarray:
    if isinstance(marker, str):
        return clip.joint(marker)
    weights = dict(marker)
    total = sum(weights.values())
    if not weights or abs(total - 1.0) > 1e-9:
        raise ConfigError(f"marker weights {weights} must sum to 1 (got {total})")
    return sum(w * clip.joint(j) for j, w in weights.items())  # type: ignore[return-value]


def heading_yaw(right: np.ndarray, left: np.ndarray) -> np.ndarray:
    """(T,) yaw [rad] of the frame facing forward of the ``right -> left`` line (T, 3).

    Forward is the horizontal projection of ``left - right`` turned by -90° about z (a body
    whose left is +y faces +x, yaw 0). Where the line is vertical the previous yaw is kept.
    """
    d = np.asarray(left, dtype=float) - np.asarray(right, dtype=float)
    fx, fy = d[:, 1], -d[:, 0]
    yaw = np.arctan2(fy, fx)
    bad = np.hypot(fx, fy) < 1e-9
    if bad.any():  # each bad frame takes the yaw of the last good one before it (or 0)
        last_good = np.maximum.accumulate(np.where(bad, -1, np.arange(len(yaw))))
        yaw = np.where(last_good >= 0, yaw[np.maximum(last_good, 0)], 0.0)
    return yaw


class _MarkerPlan(NamedTuple):
    """Which rows of a clip's positions :func:`_marker_array` reads, for one marker map and
    one clip joint tree: joints by index; a weighted marker becomes an extra row
    ``n + e`` (``n`` joints), the mean of its ``(joint, weight)`` pairs."""

    weighted: tuple[tuple[tuple[int, float], ...], ...]  # per extra row: its pairs, in order
    tips: list[int]  # (k,) row of each segment's "to" marker, in marker map order
    bases: list[int]  # (k,) row of its "from" marker
    heading: tuple[int, int] | None  # rows of the right and left heading markers


def _build_marker_plan(clip: MotionClip, marker_map: MarkerMap) -> _MarkerPlan:
    """The :class:`_MarkerPlan`, checking the markers in the order :func:`_marker_array`
    always has (each segment's "to" marker, then its "from" marker; then the heading), so
    that a bad map raises the same error."""
    n = len(clip.joint_names)
    slot: dict[str, int] = {}  # joint -> its index
    weighted: list[tuple[tuple[int, float], ...]] = []

    def index(marker: Marker) -> int:
        if isinstance(marker, str):
            if marker not in slot:
                slot[marker] = clip.joint_index(marker)
            return slot[marker]
        weights = dict(marker)
        total = sum(weights.values())
        if not weights or abs(total - 1.0) > 1e-9:
            raise ConfigError(f"marker weights {weights} must sum to 1 (got {total})")
        weighted.append(tuple((clip.joint_index(j), w) for j, w in weights.items()))
        return n + len(weighted) - 1

    ends = [(index(b), index(a)) for a, b in marker_map.segments.values()]  # b first, as b - a
    heading = None
    if marker_map.heading is not None:
        right, left = (index(m) for m in marker_map.heading)
        heading = (right, left)
    return _MarkerPlan(tuple(weighted), [b for b, _ in ends], [a for _, a in ends], heading)


def _marker_array(
    clip: MotionClip,
    marker_map: MarkerMap,
    plan: _MarkerPlan | None = None,
    columns: Sequence[int] | None = None,
) -> np.ndarray:
    """(T, k, 3) :func:`marker_directions`, segments in ``marker_map`` order, or the map's
    segments ``columns`` (indices in map order) in that order; ``plan``: the map's
    :class:`_MarkerPlan` for this clip, if known."""
    if plan is None:
        plan = _build_marker_plan(clip, marker_map)
    pos = clip.positions
    if plan.weighted:
        # sum(w * joint for each pair), as _marker_points computes it (from 0, pair by pair),
        # for all weighted markers at once when they have as many pairs each
        if len({len(pairs) for pairs in plan.weighted}) == 1:
            extra = 0
            for pairs in zip(*plan.weighted):  # the k-th pair of every weighted marker
                weights = np.array([w for _, w in pairs])[:, None]
                extra = extra + weights * pos[:, [j for j, _ in pairs]]
        else:
            extra = np.array(
                [sum(w * pos[:, j] for j, w in pairs) for pairs in plan.weighted]
            ).transpose(1, 0, 2)
        pos = np.concatenate((pos, extra), axis=1)
    tips, bases = plan.tips, plan.bases
    if columns is not None:
        tips, bases = [tips[c] for c in columns], [bases[c] for c in columns]
    dirs = pos[:, tips] - pos[:, bases]  # (T, k, 3)
    if plan.heading is not None:
        yaw = heading_yaw(pos[:, plan.heading[0]], pos[:, plan.heading[1]])
        c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        d0, d1 = dirs[..., 0], dirs[..., 1]
        out = np.empty_like(dirs)  # Rz(-yaw) @ d
        np.add(c * d0, s * d1, out=out[..., 0])
        np.add(-s * d0, c * d1, out=out[..., 1])
        out[..., 2] = dirs[..., 2]
        dirs = out
    return dirs


def marker_directions(clip: MotionClip, marker_map: MarkerMap) -> dict[str, np.ndarray]:
    """``{segment: (T, 3)}`` directions (not normalised) from ``marker_map`` on ``clip``,
    in the pelvis heading frame if the map has a heading (else the world frame)."""
    dirs = _marker_array(clip, marker_map)
    return {name: dirs[:, m] for m, name in enumerate(marker_map.segments)}


def _sole_under_ankle(skeleton: Skeleton, side: str) -> dict[str, float]:
    """Weights of heel and toe for the sole point nearest the ankle (in the zero pose)."""
    heel, toe = _sole_weights(skeleton, side)
    return {f"{side}_heel": heel, f"{side}_toe": toe}


@lru_cache(maxsize=16)
def _sole_weights(skeleton: Skeleton, side: str) -> tuple[float, float]:
    names = skeleton.joint_names
    heel = skeleton.offsets[names.index(f"{side}_heel")]
    toe = skeleton.offsets[names.index(f"{side}_toe")]
    # both offsets are from the ankle: the nearest point of heel + s (toe - heel) to 0
    line = toe - heel
    s = float(-heel @ line / (line @ line))
    return 1.0 - s, s


def deepmimic_humanoid_map(skeleton: Skeleton | None = None) -> MarkerMap:
    """DeepMimic skeleton -> the paper humanoid (:func:`bodymap.bodies.humanoid`).

    ``torso`` root -> neck (pelvis to the base of the neck: the whole spine), ``head``
    neck -> head; arms shoulder -> elbow (``LS``), elbow -> wrist (``LE``); legs hip -> knee
    (``LH``), knee -> ankle (``LK``), and ``LAn`` ankle -> the sole point under the ankle
    (the heel/toe mix nearest the ankle, so that the ankle segment is perpendicular to the
    foot and continues the shank in the zero pose, as the paper humanoid's does at rest);
    the R side alike. ``LW``/``RW`` are not perceived (the clip has no hand end): they stay
    at rest, which in both FKs is exactly "the hand extends the forearm". Heading from the
    hips.

    Args:
        skeleton: the DeepMimic skeleton (default :func:`~bodymap.motion.deepmimic.humanoid_skeleton`),
            used only for the ankle's heel/toe weights.
    """
    if skeleton is None:
        from bodymap.motion.deepmimic import humanoid_skeleton

        skeleton = humanoid_skeleton()
    segs: dict[str, tuple[Marker, Marker]] = {"torso": ("root", "neck"), "head": ("neck", "head")}
    for s, side in (("L", "left"), ("R", "right")):
        segs[f"{s}S"] = (f"{side}_shoulder", f"{side}_elbow")
        segs[f"{s}E"] = (f"{side}_elbow", f"{side}_wrist")
        segs[f"{s}H"] = (f"{side}_hip", f"{side}_knee")
        segs[f"{s}K"] = (f"{side}_knee", f"{side}_ankle")
        segs[f"{s}An"] = (f"{side}_ankle", _sole_under_ankle(skeleton, side))
    return MarkerMap(
        "deepmimic->humanoid",
        segs,
        ("right_hip", "left_hip"),
        "LW/RW at rest (= extending the forearm); LAn points to the sole under "
        "the ankle; directions in the pelvis heading frame",
    )


def deepmimic_v_map() -> MarkerMap:
    """DeepMimic skeleton -> the paper's "V" (:func:`bodymap.bodies.v_body`): the Polhemus
    perception of Sec. VI-A, markers on the waist (``root``) and the hands (wrists):
    ``LA`` = root -> left_wrist, ``RA`` = root -> right_wrist; lengths ignored; heading from
    the hips."""
    return MarkerMap(
        "deepmimic->v",
        {"LA": ("root", "left_wrist"), "RA": ("root", "right_wrist")},
        ("right_hip", "left_hip"),
        "waist and hand markers (footnote 8); directions in the pelvis heading frame",
    )


# --------------------------------------------------------------------------- clips


class _SeePlan(NamedTuple):
    """What :func:`clip_to_demonstration` needs of a marker map, a body and a clip's joint
    tree, none of which depends on the clip's motion."""

    markers: _MarkerPlan | None  # None: a weighted marker's weights do not sum to 1
    perceived: tuple[int, ...]  # the map's segments in body order (their body indices)
    columns: list[int]  # their places in the map (the order _marker_array reads them in)
    dirs: tuple[tuple[str, int], ...]  # (segment, column of the array) in map order
    movable: bool  # every perceived segment has a DOF


#: ``body -> {(clip joint names, marker map contents): plan}``; keyed by the map's contents,
#: not the map (a new map is made for every clip, and a map's ``segments`` is a dict).
_SEE_PLANS: weakref.WeakKeyDictionary[Body, dict[tuple, _SeePlan]] = weakref.WeakKeyDictionary()


def _frozen(marker: Marker) -> str | tuple:
    return marker if isinstance(marker, str) else tuple(marker.items())


def _see_plan(clip: MotionClip, body: Body, marker_map: MarkerMap) -> _SeePlan:
    """The :class:`_SeePlan` (checked once: unknown segments or joints raise as they would
    in :func:`clip_to_demonstration`)."""
    try:
        key: tuple | None = (
            clip.joint_names,
            tuple((s, _frozen(a), _frozen(b)) for s, (a, b) in marker_map.segments.items()),
            None if marker_map.heading is None else tuple(map(_frozen, marker_map.heading)),
        )
        plans = _SEE_PLANS.setdefault(body, {})
        plan = plans.get(key)  # type: ignore[arg-type]
    except TypeError:  # an unhashable weight: no cache
        key, plans, plan = None, {}, None
    if plan is not None:
        return plan
    for s in marker_map.segments:
        body.segment_index(s)
    joints = marker_map.joints()
    if not set(joints) <= set(clip.joint_names):
        for j in joints:
            clip.joint_index(j)  # raises for the first the clip does not have
    try:
        markers: _MarkerPlan | None = _build_marker_plan(clip, marker_map)
    except ConfigError:  # raised by _marker_array, after the clip is resampled, as always
        markers, key = None, None
    index = {body.segment_index(s): m for m, s in enumerate(marker_map.segments)}
    perceived = tuple(i for i in body.order if i in index)
    columns = [index[i] for i in perceived]
    where = {m: c for c, m in enumerate(columns)}
    plan = _SeePlan(
        markers=markers,
        perceived=perceived,
        columns=columns,
        dirs=tuple((s, where[m]) for m, s in enumerate(marker_map.segments)),
        movable=bool(perceived)
        and all(
            body.segments[i].is_movable("theta") or body.segments[i].is_movable("phi")
            for i in perceived
        ),
    )
    if key is not None:
        if len(plans) > 32:
            plans.clear()
        plans[key] = plan
    return plan



def clip_to_demonstration(
    clip: MotionClip,
    body: Body,
    marker_map: MarkerMap,
    fk: FK = "paper",
    dt: float | None = None,
    name: str | None = None,
) -> ClipPerception:
    """A motion clip seen as ``body``: marker directions, heading frame, FK inversion.

    Args:
        clip: The motion (joint world positions).
        body: The paper body the demonstrator is modelled as.
        marker_map: Clip points per segment (:func:`deepmimic_humanoid_map`, ...).
        fk: The run's forward kinematics (``"paper"`` or ``"rigid"``).
        dt: Sample time [s] of the demonstration; the clip is resampled (positions,
            linearly) when given or when its frames are not evenly spaced. Default: the
            clip's frame time.
        name: Demonstration label (default: the clip file's stem).

    Returns:
        :class:`ClipPerception` ``(demonstration, info, directions)``.
    """
    _check_fk(fk)
    plan = _see_plan(clip, body, marker_map)
    step = clip.frame_time if dt is None else float(dt)
    times = clip.times
    even = clip.frames < 2 or bool((np.abs((times[1:] - times[:-1]) - step) <= 1e-9).all())
    if dt is not None or not even:
        clip = clip.resample(step)
    # the directions in perceived order (body order), read straight in that order
    array = _marker_array(clip, marker_map, plan.markers, plan.columns)  # (T, k, 3)
    dirs = {s: array[:, c] for s, c in plan.dirs}  # in marker map order
    perceived = plan.perceived
    if not (plan.movable and np.isfinite(array).all()):
        perceived, unit = _directions_array(body, dirs)  # raises the error that explains it
    else:  # _directions_array's result, without its checks of each direction
        norm = np.sqrt(np.add.reduce(array * array, axis=-1, keepdims=True))  # np.linalg.norm
        if (norm > 0.0).all():
            unit = array / norm
        else:
            unit = np.divide(array, norm, out=np.zeros_like(array), where=norm > 0.0)
    states, info = _perceive_unit(body, perceived, unit, fk, body.rest_state())
    label = name if name is not None else (_stem(clip.source) if clip.source else "clip")
    return ClipPerception(Demonstration(body, states, step, label), info, dirs)


@lru_cache(maxsize=64)
def _stem(source: str) -> str:
    return Path(source).stem
