"""Marker maps: which points of a motion clip give each body segment's direction.

A :class:`MarkerMap` says which clip points (joints, or weighted means of joints) give each
segment's direction, and which two points give the demonstrator's heading. Directions are
expressed in the **pelvis heading frame**: the world frame turned about z by the pelvis's
yaw (the heading of the horizontal projection of the right-hip -> left-hip line, rotated
-90° to point forward), so gravity stays up but walking along any heading, or turning, does
not twist the body model: the paper bodies' roots are fixed, and a yawed root would
otherwise read as the torso and all limbs rotating. The pelvis's pitch and roll are kept
(they appear in the torso and legs).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from bodymap.body import Body
from bodymap.errors import ConfigError
from bodymap.motion.skeleton import MotionClip, Skeleton

__all__ = [
    "Marker",
    "MarkerMap",
    "deepmimic_humanoid_map",
    "deepmimic_v_map",
    "heading_yaw",
    "marker_directions",
    "marker_points",
]

#: A clip point: a joint name, or a weighted mean of joints ``{joint: weight}``.
Marker = str | Mapping[str, float]


# --------------------------------------------------------------------------- maps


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


def marker_points(clip: MotionClip, marker: Marker) -> np.ndarray:
    """(T, 3) world positions of a marker (a joint, or a weighted mean of joints)."""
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


def marker_directions(clip: MotionClip, marker_map: MarkerMap) -> dict[str, np.ndarray]:
    """``{segment: (T, 3)}`` directions (not normalised) from ``marker_map`` on ``clip``,
    in the pelvis heading frame if the map has a heading (else the world frame).

    Raises:
        UnknownNameError: a marker joint the clip does not have.
        ConfigError: a weighted marker whose weights do not sum to 1.
    """
    # (T, k, 3): "to" marker - "from" marker, segments in map order
    dirs = np.zeros((clip.frames, 0, 3))
    if marker_map.segments:
        dirs = np.stack(
            [marker_points(clip, b) - marker_points(clip, a) for a, b in marker_map.segments.values()],
            axis=1,
        )
    if marker_map.heading is not None:
        yaw = heading_yaw(*(marker_points(clip, m) for m in marker_map.heading))
        c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        d0, d1 = dirs[..., 0], dirs[..., 1]
        dirs = np.stack((c * d0 + s * d1, -s * d0 + c * d1, dirs[..., 2]), axis=-1)  # Rz(-yaw) d
    return {name: dirs[:, m] for m, name in enumerate(marker_map.segments)}


def _sole_under_ankle(skeleton: Skeleton, side: str) -> dict[str, float]:
    """Weights of heel and toe for the sole point nearest the ankle (in the zero pose)."""
    heel, toe = _sole_weights(skeleton, side)
    return {f"{side}_heel": heel, f"{side}_toe": toe}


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
