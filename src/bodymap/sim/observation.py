"""What a world reports after a reset or a step: the imitator's state, its base pose, extras."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True, slots=True)
class Observation:
    """One reading of a world.

    Attributes:
        state: (m,) the imitator's joint positions [rad] (prismatic joints [m]), in the run's
            DOF order.
        base: (7,) the root link's pose: position xyz [m], quaternion xyzw (world frame, z
            up); None when the world has no base pose to report (a kinematic world with a
            mounted imitator).
        extras: What else the world read back, per name (e.g. ``joint_velocity`` (m,)
            [rad/s]); recorded into the run's trace, one row per step; None if nothing.
    """

    state: np.ndarray
    base: np.ndarray | None = None
    extras: dict[str, Any] | None = None


__all__ = ["Observation"]
