"""The kinematic world: no physics; the imitator's commanded state is applied within its ranges."""

from __future__ import annotations

import numpy as np


class KinematicWorld:
    """Applies commanded joint states directly, clipped to the body's joint ranges.

    Args:
        lower, upper: Joint ranges (m,) [rad].
        dt: Control time step [s] (used only to report velocities).
    """

    name = "kinematic"
    physics = False
    base = None  # no base pose of its own (a free base is the controller's)

    def __init__(self, lower: np.ndarray, upper: np.ndarray, dt: float) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.dt = float(dt)
        self.state = np.zeros(len(self.lower))
        self._previous: np.ndarray | None = None  # the state before the last apply; None: at rest

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities (m,) [rad/s] over the last step (0 after a reset), computed when asked."""
        if self._previous is None:
            return np.zeros_like(self.state)
        return (self.state - self._previous) / self.dt

    def reset(self, state: np.ndarray) -> np.ndarray:
        self.state = np.clip(np.asarray(state, dtype=float), self.lower, self.upper)
        self._previous = None
        return self.state

    def apply(self, command: np.ndarray) -> np.ndarray:
        """Move to ``command`` (clipped to the ranges); return the new state."""
        new = np.maximum(command, self.lower)  # np.clip's wrappers cost more than the work
        np.minimum(new, self.upper, out=new)
        self._previous = self.state
        self.state = new
        return new

    def close(self) -> None:
        pass
