"""Contact labels of the demonstrator's feet, from the motion alone (not the robot's).

A foot is in contact while it is low and slow: its height above its own lowest point in the
clip (the clip's ground under that marker: an ankle marker stands a few centimetres above the
sole) and its horizontal speed. Two thresholds each (hysteresis): a foot lands when both are
under ``height``/``speed`` and lifts when either exceeds ``height_off``/``speed_off``, so that
a foot rolling from heel to toe does not flicker on and off.
"""

from __future__ import annotations

import math

import numpy as np

from bodymap.errors import ConfigError, ShapeError

__all__ = ["CONTACT_DEFAULTS", "source_contacts"]

#: The thresholds: height [m] above the foot's lowest point, horizontal speed [m/s].
CONTACT_DEFAULTS = {"height": 0.03, "height_off": 0.06, "speed": 0.35, "speed_off": 0.7}


def source_contacts(points: np.ndarray, dt: float, *, height: float = 0.03,
                    height_off: float = 0.06, speed: float = 0.35,
                    speed_off: float = 0.7) -> np.ndarray:
    """(T, F) bool: each foot point (T, F, 3) [m, z up] in contact at each frame.

    Args:
        points: World positions of the feet, frame by frame.
        dt: Frame time [s] (> 0).
        height, height_off: Height above the foot's lowest point under which it may land,
            and over which it lifts [m] (``height <= height_off``).
        speed, speed_off: Horizontal speed under which it may land, over which it lifts
            [m/s] (``speed <= speed_off``).

    Raises:
        ShapeError: ``points`` is not (T, F, 3).
        ConfigError: a non-positive dt or thresholds out of order.
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 3 or p.shape[2] != 3:
        raise ShapeError(f"foot points have shape {p.shape}; expected (T, F, 3)")
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"dt={dt!r}; expected a positive frame time [s]")
    for lo, hi, what in ((height, height_off, "height"), (speed, speed_off, "speed")):
        if not (0 <= lo <= hi < math.inf):
            raise ConfigError(f"contact {what} thresholds {lo!r} (land) and {hi!r} (lift): "
                              "expected 0 <= land <= lift, finite")
    T, F = p.shape[:2]
    out = np.zeros((T, F), dtype=bool)
    if T == 0:
        return out
    h = p[:, :, 2] - p[:, :, 2].min(axis=0)
    v = np.zeros((T, F))
    if T > 1:
        v = np.linalg.norm(np.gradient(p[:, :, :2], dt, axis=0), axis=2)
    low_slow = (h <= height) & (v <= speed)
    high_fast = (h > height_off) | (v > speed_off)
    state = low_slow[0] | ~high_fast[0]  # a foot that starts on the ground is in contact
    for t in range(T):
        state = np.where(state, ~high_fast[t], low_slow[t])
        out[t] = state
    return out
