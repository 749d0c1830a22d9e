"""The rigid-chain inversion vectorised over frames: every segment-frame whose angle pair is
forced computed for all frames at once, the others left to the frame-by-frame search.

The search of :mod:`~bodymap.motion.perception.frames` visits a few dozen subtree choices
per frame in Python; on a clip, most segment-frames have one in-range pair only (no pole, no
zero direction, no clipping), which does not depend on the previous frame. Those are
computed here with numpy, a level of the tree (segments with as many perceived ancestors)
at a time; the runs of frames where some choice is open go to the search, for the subtree
below the topmost open segment. The result equals the search's (tests/test_perception.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from bodymap.body import Body, segment_rotation
from bodymap.motion.perception.frames import POLE_EPS, RANGE_TOL, TWO_PI, _perceive_frames
from bodymap.motion.perception.results import Perception, PerceptionInfo


def _perceived_parents(body: Body, perceived: set[int]) -> dict[int, tuple[int, np.ndarray]]:
    """``{segment: (ancestor, turn)}`` for each perceived segment: its nearest perceived
    ancestor (the root if none) and the constant rotation (3, 3) of the unperceived segments
    between (fixed, or movable at rest)."""
    rest = body.rest_state()
    out = {}
    for c in perceived:
        path, k = [], body.parent_index[c]
        while k >= 0 and k != body.root and k not in perceived:
            path.append(k)
            k = body.parent_index[k]
        M = np.eye(3)
        for k2 in reversed(path):
            seg = body.segments[k2]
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
        out[c] = (k, M)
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


#: The turn by pi about x: a frame's y and z axes reversed (``R @ diag(_ROLL)``).
_ROLL = np.array([1.0, -1.0, -1.0])

def _rigid_plan(body: Body, perceived: tuple[int, ...]) -> _RigidPlan | None:
    """The plan of :func:`_perceive_rigid` (None: a perceived root or one-angle segment)."""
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
    up = _perceived_parents(body, set(perceived))
    kids = {i: [(c, M) for c, (k, M) in up.items() if k == i] for i in perceived}
    turn_of = {c: M for c, (_, M) in up.items()}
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
        tuple(levels), slots, np.argsort(slots), dofs, bounds, ancestors, below, alt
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
    # the bounds spread to (4, 4, k, T), contiguous: numpy compares arrays of one shape
    # several times faster than broadcast ones
    bounds = np.ascontiguousarray(np.broadcast_to(plan.bounds[..., None], plan.bounds.shape + (T,)))
    lo, hi, lo_tol, hi_tol = bounds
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
