"""Demonstration sources: motion-capture clips read into :class:`MotionClip` (joint world
positions over time, metres, z up, x forward), and marker perception turning them into a
paper body's states (:func:`perceive`, :func:`clip_to_demonstration`)."""

from bodymap.motion.bvh import read_bvh
from bodymap.motion.deepmimic import read_deepmimic
from bodymap.motion.perception import (
    ClipPerception,
    MarkerMap,
    Perception,
    PerceptionInfo,
    body_directions,
    clip_to_demonstration,
    deepmimic_humanoid_map,
    deepmimic_v_map,
    marker_directions,
    perceive,
)
from bodymap.motion.skeleton import MotionClip, Skeleton

__all__ = [
    "ClipPerception",
    "MarkerMap",
    "MotionClip",
    "Perception",
    "PerceptionInfo",
    "Skeleton",
    "body_directions",
    "clip_to_demonstration",
    "deepmimic_humanoid_map",
    "deepmimic_v_map",
    "marker_directions",
    "perceive",
    "read_bvh",
    "read_deepmimic",
]
