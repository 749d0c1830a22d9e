"""Limb directions: the angle between each limb of the demonstrator and of the imitator.

A limb is a segment of the demonstrator from its base point (the tip of the segment it hangs
from, through zero-length mounts; the root for the torso) to its tip, and on the imitator the
line between the frames that follow those two points (the map's effect pairs). Both are seen
in their own heading frames (yaw only), so that a robot walking another way, or facing
another way, is measured by its posture alone. The thigh, the shank, the upper arm, the
forearm and the spine are the limbs that users of retargeters look at.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from bodymap.body import Body
from bodymap.effects.metric import relative_positions
from bodymap.effects.pairs import ROOT

__all__ = ["LIMBS", "limb_angles", "limb_base"]

#: The limbs measured by default: {label: segment of the paper humanoid}.
LIMBS = {"left thigh": "LH", "left shank": "LK", "left upper arm": "LS",
         "left forearm": "LE", "right thigh": "RH", "right shank": "RK",
         "right upper arm": "RS", "right forearm": "RE", "spine": "torso"}


def limb_base(body: Body, segment: str) -> str:
    """The point a segment starts from: the tip of the nearest ancestor of non-zero length
    (through zero-length mounts), or :data:`ROOT`."""
    i = body.parent_index[body.segment_index(segment)]
    while i >= 0 and i != body.root and body.segments[i].length == 0.0:
        i = body.parent_index[i]
    return ROOT if i < 0 or i == body.root else body.segment_names[i]


def limb_angles(body: Body, names: Sequence[str], source: np.ndarray,
                source_heading: np.ndarray, position: np.ndarray, heading: np.ndarray,
                limbs: Mapping[str, str] | None = None) -> dict[str, np.ndarray]:
    """``{limb: (T,) angle [deg]}`` between the demonstrator's and the imitator's limb
    directions, for every limb whose two points are both paired.

    Args:
        body: The demonstrator's body (its segment tree names the limbs' points).
        names: (P,) the pairs' names ``"point->frame"`` (the trace's ``effect_names``).
        source: (T, P, 3) the demonstrator's points (``effect_source``).
        source_heading: (T,) its heading yaw [rad].
        position: (T, P, 3) the imitator's frames (``effect_position``).
        heading: (T,) its root's heading yaw [rad] (``effect_heading``).
        limbs: ``{label: segment}``; default :data:`LIMBS`.
    """
    index = {str(n).split("->")[0]: k for k, n in enumerate(names)}
    zero = np.zeros((len(source), 3))
    a = relative_positions(source, zero, np.asarray(source_heading, dtype=float))
    b = relative_positions(position, zero, np.asarray(heading, dtype=float))
    out: dict[str, np.ndarray] = {}
    for label, seg in (LIMBS if limbs is None else limbs).items():
        if seg not in body.segment_names:
            continue
        start = limb_base(body, seg)
        if seg not in index or start not in index:
            continue
        i, j = index[start], index[seg]
        u, v = a[:, j] - a[:, i], b[:, j] - b[:, i]
        cos = np.sum(u * v, axis=1) / np.maximum(
            np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-12)
        out[label] = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return out
