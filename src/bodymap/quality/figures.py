"""The quality figures of a robot motion, each from arrays over its T frames (ground z = 0).

Each function takes what it needs (heights, speeds, contact flags, joint positions) and
returns a small frozen record; :mod:`bodymap.quality.motion` feeds them from the motion.
The definitions (also in the records' docstrings):

* **skating**: the horizontal speed [m/s] of a foot's sole centre over one step, counted
  when the foot is in contact at both ends of the step; median and max over all feet.
* **penetration**: the depth [m] of the lowest point of any link below the ground (0 when
  nothing is below), and the share of frames with a point below ``-tol`` (5 mm).
* **floating**: the share of frames in which no foot's lowest point is within the contact
  height (1 cm) of the ground while the source has a foot in contact (without source
  labels: every frame counts as one that should touch).
* **joint limits**: the largest excess [rad] (or [m]) of a joint past its range and the
  share of frames with any; **saturation**: the share of joint-frames within a band
  (1 % of the range) of a limit or past it (bounded joints only).
* **self-collision**: the share of frames in which a candidate pair of links (adjacent and
  always-touching ones left out) penetrates by more than ``tol`` (1 mm), and the deepest
  penetration [m].
* **jitter**: the mean absolute second difference of the joint positions [rad/step^2], of
  the root position (the norm, [m/step^2]) and of the root's rotation (the norm of the
  change of the per-step rotation vector, [rad/step^2]).
* **effect error**: the mean (and max) distance [m] of the mapped robot points from their
  effect targets.
* **CoM margin**: the signed horizontal distance [m] of the centre of mass from the edge
  of the support polygon (the hull of the sole points of the feet in contact; positive
  inside); min and median over the frames with a foot in contact.
* **steps**: per foot, the number of lift-offs (the foot's lowest point rising from within
  the contact height to above the lift height); the root's horizontal path length and
  net displacement [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bodymap.balance.geometry import convex_hull, signed_distance

__all__ = [
    "ComMargin",
    "EffectError",
    "Floating",
    "Jitter",
    "JointLimits",
    "Penetration",
    "SelfCollision",
    "Skating",
    "Steps",
    "com_margin",
    "effect_error",
    "floating",
    "jitter",
    "joint_limits",
    "lift_offs",
    "penetration",
    "rotation_increments",
    "self_collision",
    "skating",
    "steps",
]


def _f(x: float | np.floating[Any]) -> float | None:
    """A float for JSON (None for NaN)."""
    v = float(x)
    return None if math.isnan(v) else v


@dataclass(frozen=True)
class Skating:
    """Stance-foot skating: horizontal speed [m/s] of a foot in contact over a step.

    Attributes:
        median_mps, max_mps: Over every (foot, step) in contact at both ends; None if none.
        steps_in_contact: How many (foot, step) samples there were.
        per_foot: ``{foot: {"median_mps", "max_mps", "steps"}}``.
        contact: ``"source labels"`` or ``"geometry"`` (how contact was decided).
    """

    median_mps: float | None
    max_mps: float | None
    steps_in_contact: int
    per_foot: dict[str, dict[str, Any]]
    contact: str


def skating(centre: np.ndarray, contact: np.ndarray, dt: float, feet: tuple[str, ...],
            source: str) -> Skating:
    """Skating from the sole centres ``centre`` (T, F, 2) [m] and ``contact`` (T, F) bool.

    Returns also the per-step speeds through :func:`foot_speeds`."""
    speed = foot_speeds(centre, dt)  # (T, F), row 0 NaN
    both = contact[1:] & contact[:-1]
    per: dict[str, dict[str, Any]] = {}
    for i, foot in enumerate(feet):
        v = speed[1:, i][both[:, i]]
        per[foot] = {"median_mps": _f(np.median(v)) if v.size else None,
                     "max_mps": float(v.max()) if v.size else None, "steps": int(v.size)}
    v = speed[1:][both]
    return Skating(_f(np.median(v)) if v.size else None, float(v.max()) if v.size else None,
                   int(v.size), per, source)


def foot_speeds(centre: np.ndarray, dt: float) -> np.ndarray:
    """(T, F) horizontal speed [m/s] of each foot over the step ending at each frame
    (row 0: NaN)."""
    speed = np.full(centre.shape[:2], np.nan)
    if len(centre) > 1:
        speed[1:] = np.linalg.norm(np.diff(centre, axis=0), axis=-1) / dt
    return speed


@dataclass(frozen=True)
class Penetration:
    """Ground penetration: the lowest point of any link.

    Attributes:
        max_depth_m: Depth of the lowest point below z = 0 over the motion (0 if none).
        frames_share: Share of frames with a point below ``-tol_m``.
        lowest_link: The link that reached lowest (None without links).
        tol_m: The depth that counts a frame.
    """

    max_depth_m: float
    frames_share: float
    lowest_link: str | None
    tol_m: float


def penetration(lowest: np.ndarray, links: tuple[str, ...], tol: float) -> Penetration:
    """From the lowest point (T, L) [m] of each link over the frames."""
    if not lowest.size:
        return Penetration(0.0, 0.0, None, tol)
    per_frame = lowest.min(axis=1)
    _t, k = np.unravel_index(int(np.argmin(lowest)), lowest.shape)
    return Penetration(max(0.0, -float(per_frame.min())), float(np.mean(per_frame < -tol)),
                       links[int(k)], tol)


@dataclass(frozen=True)
class Floating:
    """Floating: share of frames with no foot within ``height_m`` of the ground while the
    source has a foot in contact (``rule`` says which frames count)."""

    frames_share: float
    frames: int
    height_m: float
    rule: str


def floating(bottom: np.ndarray, should_touch: np.ndarray, height: float, rule: str
             ) -> tuple[Floating, np.ndarray]:
    """From the feet's lowest points ``bottom`` (T, F) [m] and ``should_touch`` (T,) bool;
    also the (T,) floating flags."""
    T = len(bottom)
    if bottom.shape[1] == 0:
        flags = np.zeros(T, dtype=bool)
    else:
        flags = should_touch & ~(bottom <= height).any(axis=1)
    return Floating(float(flags.mean()) if T else 0.0, int(flags.sum()), height, rule), flags


@dataclass(frozen=True)
class JointLimits:
    """Joint-limit violations and saturation.

    Attributes:
        max_excess: Largest distance past a limit [rad] (or [m]); 0 if none.
        frames_share: Share of frames with a joint past a limit by more than ``tol``.
        worst_joint: The joint of ``max_excess`` (None if none is past).
        saturation_share: Share of joint-frames (bounded joints) within ``band`` of their
            range from a limit, or past it.
        band: The saturation band as a share of the range.
        tol: The excess that counts a frame.
    """

    max_excess: float
    frames_share: float
    worst_joint: str | None
    saturation_share: float
    band: float
    tol: float


def joint_limits(state: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 names: tuple[str, ...], band: float, tol: float
                 ) -> tuple[JointLimits, np.ndarray]:
    """From joint positions (T, m) and the limits (m,); also the (T,) largest excess."""
    over = np.maximum(state - upper, lower - state)  # (T, m), -inf..inf
    over = np.where(np.isfinite(over), over, -np.inf)
    per_frame = over.max(axis=1, initial=-np.inf) if over.size else np.zeros(len(state))
    worst = None
    max_excess = 0.0
    if over.size and over.max() > 0:
        max_excess = float(over.max())
        worst = names[int(np.unravel_index(int(np.argmax(over)), over.shape)[1])]
    bounded = np.isfinite(lower) & np.isfinite(upper)
    sat = 0.0
    if bounded.any() and len(state):
        lo, hi = lower[bounded], upper[bounded]
        w = band * (hi - lo)
        s = state[:, bounded]
        sat = float(np.mean((s <= lo + w) | (s >= hi - w)))
    frames = float(np.mean(per_frame > tol)) if len(state) else 0.0
    return (JointLimits(max_excess, frames, worst, sat, band, tol),
            np.maximum(per_frame, 0.0))


def rotation_increments(quat_xyzw: np.ndarray) -> np.ndarray:
    """(T-1, 3) rotation vectors [rad] of ``R_{t-1}^T R_t`` (the root's turn per step, in
    its own frame) from quaternions (T, 4) xyzw."""
    q = np.asarray(quat_xyzw, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    a, b = q[:-1], q[1:]
    # conj(a) * b, quaternions (x, y, z, w)
    av, aw = -a[:, :3], a[:, 3:]
    bv, bw = b[:, :3], b[:, 3:]
    w = aw * bw - np.sum(av * bv, axis=1, keepdims=True)
    v = aw * bv + bw * av + np.cross(av, bv)
    sign = np.where(w < 0, -1.0, 1.0)
    w, v = w * sign, v * sign
    n = np.linalg.norm(v, axis=1, keepdims=True)
    angle = 2.0 * np.arctan2(n, w)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(n > 1e-12, angle / n, 2.0)
    return v * k


@dataclass(frozen=True)
class Jitter:
    """Mean absolute second differences (per step^2; ``None`` below three frames).

    Attributes:
        joints_rad: Over every joint and frame [rad/step^2].
        root_position_m: Of the root position, the norm [m/step^2].
        root_rotation_rad: Of the root's per-step rotation vector, the norm [rad/step^2].
    """

    joints_rad: float | None
    root_position_m: float | None
    root_rotation_rad: float | None


def jitter(state: np.ndarray, root: np.ndarray | None) -> tuple[Jitter, np.ndarray]:
    """From joint positions (T, m) and root poses (T, 7) (or None); also the (T,) mean
    |second difference| of the joints per frame (NaN at both ends)."""
    T = len(state)
    per = np.full(T, np.nan)
    if T < 3:
        return Jitter(None, None, None), per
    d2 = np.abs(np.diff(state, n=2, axis=0))
    per[1:-1] = d2.mean(axis=1) if d2.shape[1] else 0.0
    jp = jr = None
    if root is not None:
        jp = float(np.linalg.norm(np.diff(root[:, :3], n=2, axis=0), axis=1).mean())
        jr = float(np.linalg.norm(np.diff(rotation_increments(root[:, 3:]), axis=0),
                                  axis=1).mean())
    return Jitter(float(d2.mean()) if d2.size else 0.0, jp, jr), per


@dataclass(frozen=True)
class SelfCollision:
    """Self-collision: frames in which a candidate link pair penetrates.

    Attributes:
        frames_share: Share of frames with a pair closer than ``-tol_m`` (penetrating).
        frames: How many.
        max_depth_m: The deepest penetration [m] of a colliding pair (0 if none).
        worst_pair: The pair of ``max_depth_m`` (None if none penetrates).
        candidate_pairs: How many link pairs were checked (adjacent and always-touching
            ones left out).
        tol_m: The depth that counts a frame.
    """

    frames_share: float
    frames: int
    max_depth_m: float
    worst_pair: list[str] | None
    candidate_pairs: int
    tol_m: float


def self_collision(distance: np.ndarray, pair: np.ndarray,
                   pairs: tuple[tuple[str, str], ...], tol: float
                   ) -> tuple[SelfCollision, np.ndarray]:
    """From the smallest signed distance (T,) [m] of each frame and its pair (T,) (an
    index into ``pairs``); also the (T,) penetration depth (0 where apart)."""
    depth = np.maximum(0.0, -distance)
    hit = distance < -tol
    worst = None
    if len(distance) and depth.max() > 0:
        k = int(pair[int(np.argmax(depth))])
        worst = list(pairs[k]) if k >= 0 else None
    T = len(distance)
    return (SelfCollision(float(hit.mean()) if T else 0.0, int(hit.sum()),
                          float(depth.max()) if T else 0.0, worst, len(pairs), tol), depth)


@dataclass(frozen=True)
class EffectError:
    """Distance [m] of the mapped robot points from their effect targets.

    Attributes:
        mean_m, max_m: Over every frame and pair.
        per_pair: ``{"point->frame": mean distance [m]}``.
    """

    mean_m: float
    max_m: float
    per_pair: dict[str, float]


def effect_error(position: np.ndarray, target: np.ndarray, names: tuple[str, ...]
                 ) -> tuple[EffectError, np.ndarray]:
    """From positions and targets (T, P, 3) [m]; also the (T,) mean distance per frame."""
    d = np.linalg.norm(position - target, axis=-1)  # (T, P)
    per = d.mean(axis=1) if d.shape[1] else np.zeros(len(d))
    return (EffectError(float(d.mean()) if d.size else 0.0, float(d.max()) if d.size else 0.0,
                        {n: float(d[:, k].mean()) for k, n in enumerate(names)}), per)


@dataclass(frozen=True)
class ComMargin:
    """CoM margin: signed distance [m] of the CoM's ground projection from the edge of the
    support polygon of the feet in contact (positive inside).

    Attributes:
        min_m, median_m: Over the frames with a foot in contact (None if none).
        frames_without_support: Frames with no foot in contact (not counted).
    """

    min_m: float | None
    median_m: float | None
    frames_without_support: int


def com_margin(com: np.ndarray, points: np.ndarray, owner: np.ndarray, contact: np.ndarray,
               sole: float) -> tuple[ComMargin, np.ndarray]:
    """From the CoM (T, 3), the feet's sole points (T, K, 3) of the feet ``owner`` (K,)
    and ``contact`` (T, F): per frame the hull of the points of each foot in contact that
    lie within ``sole`` [m] of that foot's lowest one. Also the (T,) margins (NaN without
    support)."""
    T = len(com)
    out = np.full(T, np.nan)
    if points.shape[1] == 0:
        return ComMargin(None, None, T), out
    z = points[..., 2]  # (T, K); a foot's points are contiguous (owner sorted)
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    foot_low = np.minimum.reduceat(z, starts, axis=1)  # (T, F)
    keep = contact[:, owner] & (z <= foot_low[:, owner] + sole)
    for t in np.flatnonzero(keep.any(axis=1)):
        xy = points[t, keep[t], :2]
        hull = xy[convex_hull(xy, tol=1e-12)] if len(xy) > 1 else xy
        out[t] = signed_distance(com[t, :2], hull)
    ok = out[np.isfinite(out)]
    return (ComMargin(float(ok.min()) if ok.size else None,
                      float(np.median(ok)) if ok.size else None, int(T - ok.size)), out)


def lift_offs(bottom: np.ndarray, down: float, up: float) -> np.ndarray:
    """(F,) lift-offs per foot: rises of the lowest point ``bottom`` (T, F) [m] from at or
    below ``down`` to above ``up`` (a Schmitt trigger: hovering at one height counts none)."""
    T, F = bottom.shape
    count = np.zeros(F, dtype=int)
    for i in range(F):
        on = bool(bottom[0, i] <= down) if T else False
        for z in bottom[:, i]:
            if on and z > up:
                count[i] += 1
                on = False
            elif not on and z <= down:
                on = True
    return count


def label_lift_offs(labels: np.ndarray) -> np.ndarray:
    """(F,) lift-offs in contact labels (T, F) bool: True followed by False."""
    if len(labels) < 2:
        return np.zeros(labels.shape[1], dtype=int)
    return np.count_nonzero(labels[:-1] & ~labels[1:], axis=0)


@dataclass(frozen=True)
class Steps:
    """Foot steps and the root's travel.

    Attributes:
        lift_offs: ``{foot: count}`` of the robot's feet (:func:`lift_offs`).
        source_lift_offs: ``{label: count}`` of the source's contact labels (None without).
        root_path_m: Horizontal path length of the root [m] (sum of its per-step moves).
        root_displacement_m: Horizontal distance from the first frame's root to the last's.
        lift_height_m: The height a foot must rise above to count as lifted.
    """

    lift_offs: dict[str, int]
    root_path_m: float
    root_displacement_m: float
    lift_height_m: float
    source_lift_offs: dict[str, int] | None = field(default=None)


def steps(bottom: np.ndarray, feet: tuple[str, ...], root_xy: np.ndarray, down: float,
          up: float, labels: np.ndarray | None = None,
          label_names: tuple[str, ...] = ()) -> Steps:
    """From the feet's lowest points (T, F) [m] and the root's horizontal track (T, 2)."""
    counts = lift_offs(bottom, down, up)
    path = float(np.linalg.norm(np.diff(root_xy, axis=0), axis=1).sum()) if len(root_xy) > 1 \
        else 0.0
    disp = float(np.linalg.norm(root_xy[-1] - root_xy[0])) if len(root_xy) else 0.0
    source = None
    if labels is not None:
        source = {n: int(c) for n, c in zip(label_names, label_lift_offs(labels))}
    return Steps({f: int(c) for f, c in zip(feet, counts)}, path, disp, up, source)
