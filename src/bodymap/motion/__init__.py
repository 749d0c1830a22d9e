"""Demonstration sources: motion-capture clips read into :class:`MotionClip` (joint world
positions over time, metres, z up, x forward)."""

from bodymap.motion.bvh import read_bvh
from bodymap.motion.deepmimic import read_deepmimic
from bodymap.motion.skeleton import MotionClip, Skeleton

__all__ = ["MotionClip", "Skeleton", "read_bvh", "read_deepmimic"]
