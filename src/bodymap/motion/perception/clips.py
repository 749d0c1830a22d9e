"""A motion clip seen as a paper body: marker directions, heading frame, FK inversion.

The paper's "V" demonstrator is a human seen through three Polhemus sensors (Sec. VI-A);
:func:`clip_to_demonstration` does the same for any clip, body and :class:`MarkerMap`: the
clip's marker directions (:func:`marker_directions`, in the pelvis heading frame) inverted
through the run's FK (:func:`~bodymap.motion.perception.inversion.perceive`) into the
demonstration the imitation follows.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from bodymap.body import FK, Body
from bodymap.motion.perception.inversion import _check_fk, _directions_array, _perceive_unit
from bodymap.motion.perception.markers import (
    MarkerMap,
    heading_yaw,
    marker_directions,
    marker_points,
)
from bodymap.motion.perception.results import PerceptionInfo
from bodymap.motion.scripted import Demonstration
from bodymap.motion.skeleton import MotionClip

__all__ = ["ClipPerception", "ClipPlacement", "clip_to_demonstration"]


class ClipPlacement(NamedTuple):
    """Where the clip's demonstrator is in the world, frame by frame (the demonstration's
    frames, z up) [m]: the root marker's position (T, 3), the heading yaw (T,) [rad] of the
    pelvis heading frame (0 where the map has no heading) and the world position (T, 3) of
    each segment's tip a marker gives, by segment: the marker each perceived segment points
    to, and the marker it starts from as the tip of the segment it is mounted on (a hip
    marker: the pelvis segment's tip)."""

    root: np.ndarray
    heading: np.ndarray
    tips: dict[str, np.ndarray]


class ClipPerception(NamedTuple):
    """A clip seen as a paper body: the demonstration, the perception info, the
    directions that were perceived ({segment: (T, 3)}, in the heading frame) and where the
    demonstrator was (:class:`ClipPlacement`)."""

    demonstration: Demonstration
    info: PerceptionInfo
    directions: dict[str, np.ndarray]
    placement: ClipPlacement | None = None


def _placement(clip: MotionClip, body: Body, marker_map: MarkerMap) -> ClipPlacement:
    """The clip's root, heading and segment tips; the root marker is the one a segment based
    at the body's root starts from (the humanoid's torso, the V's arms: DeepMimic's
    ``root``, a BVH's hips)."""
    tips = {seg: marker_points(clip, b) for seg, (_, b) in marker_map.segments.items()}
    # a segment's start marker is also the tip of the segment it hangs from through
    # zero-length mounts (the hips' markers: the pelvis segments' tips; the shoulders': the
    # clavicles')
    for seg, (a, _) in marker_map.segments.items():
        i = body.parent_index[body.segment_index(seg)]
        while i >= 0 and body.segments[i].length == 0.0 and i != body.root:
            i = body.parent_index[i]
        if i >= 0 and i != body.root:
            tips.setdefault(body.segment_names[i], marker_points(clip, a))
    bases = body.fk_rigid(body.rest_state()).base
    starts = [a for seg, (a, _) in marker_map.segments.items()
              if not np.any(bases[body.segment_index(seg)])]
    root = marker_points(clip, starts[0]) if starts else np.zeros((clip.frames, 3))
    yaw = (heading_yaw(*(marker_points(clip, m) for m in marker_map.heading))
           if marker_map.heading is not None else np.zeros(clip.frames))
    return ClipPlacement(root, yaw, tips)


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
    for segment in marker_map.segments:  # an unknown segment before an unknown joint
        body.segment_index(segment)
    step = clip.frame_time if dt is None else float(dt)
    times = clip.times
    even = clip.frames < 2 or bool((np.abs((times[1:] - times[:-1]) - step) <= 1e-9).all())
    if dt is not None or not even:
        clip = clip.resample(step)
    dirs = marker_directions(clip, marker_map)
    perceived, unit = _directions_array(body, dirs)
    states, info = _perceive_unit(body, perceived, unit, fk, body.rest_state())
    label = name if name is not None else (Path(clip.source).stem if clip.source else "clip")
    return ClipPerception(Demonstration(body, states, step, label), info, dirs,
                          _placement(clip, body, marker_map))
