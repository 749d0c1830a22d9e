"""Marker perception: a demonstrator's segment angles from Cartesian positions (Sec. VI-A).

The paper's "V" demonstrator is a human seen through three Polhemus sensors (waist and both
hands); the angles of each arm of the "V" come from the hand sensor's Cartesian coordinates
relative to the waist sensor, and the changing lengths are ignored (footnote 8). This package
generalises that to any paper body and any marker set, in four steps, one module each:

* :mod:`~bodymap.motion.perception.markers`: :class:`MarkerMap` (which clip points give each
  segment's direction) and :func:`marker_directions` (in the pelvis heading frame);
* :mod:`~bodymap.motion.perception.inversion`: :func:`perceive`, the run's FK (paper or rigid
  chain) inverted from segment directions, and :func:`body_directions`, the other way round;
  the search it runs frame by frame is in :mod:`~bodymap.motion.perception.frames`, its
  vectorised form for the rigid chain in :mod:`~bodymap.motion.perception.rigid`;
* :mod:`~bodymap.motion.perception.results`: :class:`Perception`, :class:`PerceptionInfo`
  (what perception had to give up: clipped DOFs, held angles, residuals);
* :mod:`~bodymap.motion.perception.clips`: :func:`clip_to_demonstration`, a motion clip seen
  as a paper body.
"""

from bodymap.motion.perception.clips import ClipPerception, clip_to_demonstration
from bodymap.motion.perception.inversion import body_directions, perceive
from bodymap.motion.perception.markers import (
    Marker,
    MarkerMap,
    deepmimic_humanoid_map,
    deepmimic_v_map,
    heading_yaw,
    marker_directions,
)
from bodymap.motion.perception.results import Perception, PerceptionInfo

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
