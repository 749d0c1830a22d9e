"""The kinematic world: no physics; the imitator's commanded state is applied within its ranges."""

from __future__ import annotations

import numpy as np

from bodymap.limits import check_control_dt
from bodymap.sim.observation import Observation


class KinematicWorld:
    """Applies commanded joint states directly, clipped to the body's joint ranges.

    A free-standing imitator's base has no physics to move it: the world adopts the base pose
    the controller reaches with its step (``apply(command, base=...)``), starting from
    ``base`` (where the imitator stands at the start); a mounted imitator has no base pose
    (``base`` None).

    Args:
        lower, upper: Joint ranges (m,) [rad].
        dt: Control time step [s] (used only to report velocities), within
            :data:`~bodymap.limits.CONTROL_DT_RANGE` (a :class:`~bodymap.errors.ConfigError`
            otherwise).
        base: (7,) the free base's pose at a reset: position [m], quaternion xyzw; None for
            a mounted imitator.
    """

    name = "kinematic"
    physics = False

    def __init__(self, lower: np.ndarray, upper: np.ndarray, dt: float,
                 base: np.ndarray | None = None) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.dt = check_control_dt(dt, "dt")
        self.state = np.zeros(len(self.lower))
        self.start_base = None if base is None else np.array(base, dtype=float)
        self.base: np.ndarray | None = self.start_base
        self._previous: np.ndarray | None = None  # the state before the last apply; None: at rest

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities (m,) [rad/s] over the last step (0 after a reset), computed when asked."""
        if self._previous is None:
            return np.zeros_like(self.state)
        return (self.state - self._previous) / self.dt

    def reset(self, state: np.ndarray) -> Observation:
        self.state = np.clip(np.asarray(state, dtype=float), self.lower, self.upper)
        self._previous = None
        self.base = self.start_base
        return Observation(self.state, self.base)

    def apply(self, command: np.ndarray, base: np.ndarray | None = None) -> Observation:
        """Move to ``command`` (clipped to the ranges) and, given one, to the base pose
        ``base`` (7,) (a free base, integrated by the controller); return the new state."""
        new = np.maximum(command, self.lower)  # np.clip's wrappers cost more than the work
        np.minimum(new, self.upper, out=new)
        self._previous = self.state
        self.state = new
        if base is not None:
            self.base = base
        return Observation(new, self.base)

    def close(self) -> None:
        pass
