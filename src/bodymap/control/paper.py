"""The paper's controller (Sec. VI-A): half the componentwise error, rate-limited."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from bodymap.errors import ConfigError


class PaperController:
    """Move every DOF with ``eps_j != 0`` by ``gain`` times its error to the subgoal.

    Each DOF's change per step is capped at its rate limit [rad/step]; DOFs with
    ``eps_j = 0`` stay where they are.

    Args:
        gain: Fraction of the error removed per step (the paper's "half": 0.5), in (0, 1].
        rate_limit: Cap on ``|change|`` per step [rad/step]: one number for every DOF, or a
            mapping ``{dof name: cap}`` (others get ``default_rate``), or ``inf`` for none.
        default_rate: Cap for DOFs a mapping does not name [rad/step].
    """

    name = "paper"

    def __init__(self, gain: float = 0.5, rate_limit: float | Mapping[str, float] = 0.05,
                 default_rate: float = 0.05) -> None:
        if not (0 < gain <= 1):
            raise ConfigError(f"gain={gain!r}; expected a fraction in (0, 1]")
        rates = list(rate_limit.values()) if isinstance(rate_limit, Mapping) else [rate_limit]
        for r in [*rates, default_rate]:
            if not (r > 0):
                raise ConfigError(f"rate limit {r!r}; expected a positive cap [rad/step] or inf")
        self.gain = float(gain)
        self.rate_limit = rate_limit
        self.default_rate = float(default_rate)
        self._cap = np.zeros(0)
        self._eps = np.zeros(0)
        self.info: dict[str, float] = {}

    def reset(self, dof_names: tuple[str, ...], eps: np.ndarray,
              start: np.ndarray | None = None, **_: object) -> None:
        """Prepare per-DOF caps once for a run; DOFs with ``eps_j = 0`` hold ``start``."""
        if isinstance(self.rate_limit, Mapping):
            unknown = set(self.rate_limit) - set(dof_names)
            if unknown:
                from bodymap.errors import UnknownNameError

                raise UnknownNameError("imitator DOF (rate limit)", min(unknown), dof_names)
            self._cap = np.array([self.rate_limit.get(n, self.default_rate) for n in dof_names])
        else:
            self._cap = np.full(len(dof_names), float(self.rate_limit))
        self._eps = np.asarray(eps, dtype=float)
        self._delta = np.zeros(len(dof_names))
        self._free = self._eps == 0
        self._hold = None if start is None else np.asarray(start, dtype=float)[self._free]

    def command(self, state: np.ndarray, subgoal: np.ndarray, target_action: np.ndarray,
                absolute_target: np.ndarray | None = None, *,
                base: np.ndarray | None = None) -> np.ndarray:
        """The next joint state: ``state + clip(gain * eps * (subgoal - state), +-cap)``.

        DOFs with ``eps_j = 0`` are commanded to stay at their start (in a physics world
        they would otherwise drift wherever gravity or contacts push them).
        """
        d = self._delta
        np.subtract(subgoal, state, out=d)
        d *= self._eps
        d *= self.gain
        np.clip(d, -self._cap, self._cap, out=d)
        out = state + d
        if self._hold is not None:
            out[self._free] = self._hold
        return out

    @property
    def rate_caps(self) -> np.ndarray:
        """Each DOF's cap on its change per step (m,) [rad/step] of the run (after ``reset``)."""
        return self._cap

    def params(self) -> dict:
        rl = (dict(self.rate_limit) if isinstance(self.rate_limit, Mapping)
              else (None if math.isinf(self.rate_limit) else float(self.rate_limit)))
        return {"controller": self.name, "gain": self.gain, "rate_limit": rl,
                "rate_limit_units": "rad/step"}
