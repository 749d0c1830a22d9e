"""The FK inversion frame by frame: each segment's candidate angle pairs, and the choice
among them for a whole subtree.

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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from bodymap.body import Body, segment_rotation
from bodymap.motion.perception.results import Perception, PerceptionInfo

TWO_PI = 2.0 * math.pi
#: Below this horizontal component of a unit direction, theta is undefined (a pole).
POLE_EPS = 1e-12
#: An angle this far outside its range [rad] still counts as inside (then clamped).
RANGE_TOL = 1e-10

# --------------------------------------------------------------------------- one segment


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


# --------------------------------------------------------------------------- a body, frame by frame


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
