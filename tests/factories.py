"""Small bodies and mappings shared by the tests (hand-checkable numbers)."""

from __future__ import annotations

import math

from bodymap.body import Body, Segment

FULL = (-math.pi, math.pi)
HALF = (-math.pi / 2, math.pi / 2)


def chain3() -> Body:
    """root -> a -> b -> c, lengths 1, 2, 3, every angle free: a 3-level chain."""
    return Body("chain3", [
        Segment("root", 0.0, None),
        Segment("a", 1.0, "root", FULL, HALF),
        Segment("b", 2.0, "a", FULL, HALF),
        Segment("c", 3.0, "b", FULL, HALF),
    ])


def fork() -> Body:
    """root -> a, root -> b (b's theta fixed at 0.5 rad), a -> c."""
    return Body("fork", [
        Segment("root", 0.0, None),
        Segment("a", 1.0, "root", FULL, HALF),
        Segment("b", 1.0, "root", (0.5, 0.5), HALF),
        Segment("c", 1.0, "a", FULL, HALF),
    ])


#: A two-joint BVH file of two frames (hips and spine), for the readers' tests.
TINY_BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333
0 90 0 0 0 0 0 0 0
0 90 0 0 0 0 10 0 0
"""
