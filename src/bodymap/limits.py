"""The ranges every number read from a file or a flag must lie in, stated once.

A value outside its range is refused where it is read, before anything is allocated from
it, with an error naming the file (or flag), the place and the value, and saying the range.
The ranges are wide enough for any real motion capture, robot or map, and narrow enough that
no accepted value can exhaust memory, hang a run or overflow an arithmetic step.

Clips (:mod:`bodymap.motion.deepmimic`, :mod:`bodymap.motion.bvh`):

* :data:`FRAME_TIME_RANGE`: a frame's duration (DeepMimic: 0 is allowed too, a repeated
  frame, as the last frame of most clips), BVH's ``Frame Time``;
* :data:`MAX_FRAMES`, :data:`MAX_DURATION`: the frames of a file and the time they span;
* :data:`MAX_SAMPLES`: the frames of a clip resampled to a control step
  (:meth:`bodymap.motion.skeleton.MotionClip.resample`);
* :data:`MAX_JOINT_ANGLE`, :data:`MAX_BVH_ROTATION`, :data:`MAX_POSITION`,
  :data:`MAX_BVH_LENGTH`: angles, Euler channels, root positions, BVH offsets.

Worlds and runs: :data:`CONTROL_DT_RANGE`, the control step of the kinematic and PyBullet
worlds; :data:`MAX_STEPS`, :data:`MAX_START_NOISE`, :data:`MAX_MARGIN`,
:data:`MAX_METRIC_WEIGHT` (``--max-steps``, ``--start-noise``, ``--margin``, ``--weights``).

Maps (:mod:`bodymap.correspondence`): :data:`MAX_WEIGHT`, :data:`MAX_OFFSET`.
"""

from __future__ import annotations

import math

from bodymap.errors import ConfigError

__all__ = [
    "CONTROL_DT_RANGE",
    "FRAME_TIME_RANGE",
    "MAX_BVH_LENGTH",
    "MAX_BVH_ROTATION",
    "MAX_DURATION",
    "MAX_FRAMES",
    "MAX_JOINT_ANGLE",
    "MAX_MARGIN",
    "MAX_METRIC_WEIGHT",
    "MAX_OFFSET",
    "MAX_POSITION",
    "MAX_SAMPLES",
    "MAX_START_NOISE",
    "MAX_STEPS",
    "MAX_WEIGHT",
    "check_control_dt",
    "within",
]

#: A frame's duration [s]: 10 kHz to 1 Hz capture.
FRAME_TIME_RANGE = (1e-4, 1.0)
#: Frames in one motion file (a 10 min clip at 120 Hz has 72,000).
MAX_FRAMES = 100_000
#: The time a clip spans, first frame to last [s] (10 min).
MAX_DURATION = 600.0
#: Frames of a clip resampled to the control step (10 min at 100 Hz is 60,000).
MAX_SAMPLES = 100_000
#: A revolute joint angle of a clip [rad], either sign (two turns).
MAX_JOINT_ANGLE = 4.0 * math.pi
#: A BVH rotation channel [deg], either sign: 100 turns (a root yaw unwrapped over a
#: long turning clip keeps growing).
MAX_BVH_ROTATION = 36_000.0
#: A clip's root position [m], each coordinate, either sign.
MAX_POSITION = 1_000.0
#: A BVH offset or position channel in the file's units, either sign (1 km in cm).
MAX_BVH_LENGTH = 100_000.0
#: The control step of a world [s] (the frame times a clip may give it).
CONTROL_DT_RANGE = FRAME_TIME_RANGE
#: Steps of one run (its rows are allocated up front): 10 min at 600 Hz, or a long soak.
MAX_STEPS = 1_000_000
#: The std-dev of a random start perturbation [rad] (half a turn).
MAX_START_NOISE = math.pi
#: The balance margin: how far the support polygon is shrunk [m] (``--margin``).
MAX_MARGIN = 1.0
#: A weight of the QP's induced metrics (``--weights``).
MAX_METRIC_WEIGHT = 1e6
#: A map's weight, either sign (a joint moving 100 times as far as the one it follows).
MAX_WEIGHT = 100.0
#: A map's offset [rad] (or [m] for a prismatic joint), either sign (two turns).
MAX_OFFSET = 4.0 * math.pi


def within(value: float, bound: float) -> bool:
    """True if ``value`` is finite and ``|value| <= bound``."""
    return math.isfinite(value) and abs(value) <= bound


def check_control_dt(dt: float, what: str = "dt") -> float:
    """``dt`` as a float if it is within :data:`CONTROL_DT_RANGE`.

    Raises:
        ConfigError: ``dt`` is not a number in the range (names ``what`` and the range).
    """
    lo, hi = CONTROL_DT_RANGE
    try:
        value = float(dt)
    except (TypeError, ValueError, OverflowError):
        value = math.nan
    if not lo <= value <= hi:
        raise ConfigError(f"{what}={dt!r}; expected a control step in {lo:g}..{hi:g} s")
    return value
