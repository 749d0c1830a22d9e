"""Where the imitator is heading: reactive subgoals (the paper) or a memory of subgoals.

Both sources see the same stream of induced targets ``S^a(t) @ C`` (one per demonstration
step) and answer, every control step, "which state should the imitator pursue now?".

* :class:`ReactiveSubgoals` -- the paper's Sec. VI-A: always the target of the
  demonstrator's *current* state. Under a severe rate cap the imitator never catches up and a
  demonstrated loop is cut short (impersistence, Sec. VII).
* :class:`SubgoalMemory` -- the paper's proposed fix: the targets are cut into a sequence of
  subgoals at a chosen granularity (every k steps, key points, or the end point only) and the
  imitator pursues the oldest unreached one until it is within ``reach_tol`` on the induced
  metric, then the next. Immediate (the memory fills while the demonstration goes on) or
  deferred (the imitator starts once the demonstration is over). The memory is bounded: when
  full, the interior subgoal whose removal changes the stored path least is dropped, and the
  drop is recorded.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import deque
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from bodymap.errors import ConfigError

Granularity = Literal["every", "keypoints", "end"]


def _distance(eps: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The induced L1 distance ``sum_j eps_j |a_j - b_j|`` (eq. 5)."""
    return float(np.dot(eps, np.abs(a - b)))


class SubgoalSource(ABC):
    """Turns the stream of induced targets into the subgoal pursued at each control step."""

    name: str = ""

    def __init__(self) -> None:
        self.eps = np.zeros(0)
        self.tol = 1e-3
        self.demonstration_over = False
        self.latest: np.ndarray | None = None

    def reset(self, eps: np.ndarray, tol: float) -> None:
        """Start a run: ``eps`` (m,) masks the imitator DOFs, ``tol`` is the final tolerance."""
        self.eps = np.asarray(eps, dtype=float)
        self.tol = float(tol)
        self.demonstration_over = False
        self.latest = None

    def observe(self, step: int, target: np.ndarray) -> None:
        """The induced target of the demonstrator's state at demonstration step ``step``."""
        self.latest = target

    def end_demonstration(self) -> None:
        """The demonstration has ended; its last observed target is the final subgoal."""
        self.demonstration_over = True

    @abstractmethod
    def current(self, state: np.ndarray) -> np.ndarray:
        """The subgoal (m,) to pursue from imitator state ``state``."""

    def finished(self, state: np.ndarray) -> bool:
        """True when the demonstration is over and the final subgoal is reached."""
        return (self.demonstration_over and self.latest is not None
                and _distance(self.eps, self.latest, state) <= self.tol)

    def summary(self) -> dict:
        return {"source": self.name}


class ReactiveSubgoals(SubgoalSource):
    """The paper's immediate, memoryless imitation: the latest target is the subgoal."""

    name = "reactive"

    def current(self, state: np.ndarray) -> np.ndarray:
        return state if self.latest is None else self.latest


@dataclass
class MemoryStats:
    stored: int = 0
    reached: int = 0
    dropped_steps: list[int] = field(default_factory=list)


class SubgoalMemory(SubgoalSource):
    """A bounded memory holding the sequence of subgoals (paper Sec. VII).

    Args:
        granularity: ``"every"`` (every ``every`` demonstration steps), ``"keypoints"``
            (where the target path turns by more than ``turn_deg`` or has moved more than
            ``threshold`` on the induced metric since the last subgoal) or ``"end"`` (the
            end point only). The final target is always stored.
        every: Step interval for ``"every"`` (1 = every step).
        threshold: Distance [rad, induced L1] for ``"keypoints"``.
        turn_deg: Turning angle [deg] for ``"keypoints"``.
        reach_tol: A subgoal counts as reached within this induced L1 distance [rad]; the
            final one needs the run's tolerance.
        max_size: Most subgoals held at once (>= 2). When full, the interior subgoal whose
            removal changes the stored path least is dropped and recorded.
        deferred: Deferred imitation: hold still until the demonstration is over.
    """

    name = "memory"

    def __init__(self, granularity: Granularity = "every", every: int = 1,
                 threshold: float = 0.1, turn_deg: float = 30.0, reach_tol: float = 0.02,
                 max_size: int = 10_000, deferred: bool = False) -> None:
        super().__init__()
        if granularity not in ("every", "keypoints", "end"):
            raise ConfigError(f"granularity {granularity!r}; expected 'every', 'keypoints' or 'end'")
        if int(every) < 1:
            raise ConfigError(f"every={every!r}; expected an integer >= 1 (demonstration steps)")
        if not (threshold > 0 and reach_tol > 0 and 0 < turn_deg < 180):
            raise ConfigError(f"threshold={threshold!r}, reach_tol={reach_tol!r} must be > 0 and "
                              f"turn_deg={turn_deg!r} in (0, 180)")
        if int(max_size) < 2:
            raise ConfigError(f"max_size={max_size!r}; expected an integer >= 2")
        self.granularity = granularity
        self.every = int(every)
        self.threshold = float(threshold)
        self.cos_turn = math.cos(math.radians(turn_deg))
        self.reach_tol = float(reach_tol)
        self.max_size = int(max_size)
        self.deferred = bool(deferred)
        self._queue: deque[tuple[int, np.ndarray]] = deque()
        self.stats = MemoryStats()
        self._last_kept: np.ndarray | None = None
        self._prev: tuple[int, np.ndarray] | None = None

    def reset(self, eps: np.ndarray, tol: float) -> None:
        super().reset(eps, tol)
        self._queue.clear()
        self.stats = MemoryStats()
        self._last_kept = None
        self._prev = None
        self.reached_steps: list[int] = []

    # -- filling
    def _store(self, step: int, target: np.ndarray) -> None:
        self._queue.append((step, target))
        self._last_kept = target
        self.stats.stored += 1
        if len(self._queue) > self.max_size:
            self._drop_one()

    def _drop_one(self) -> None:
        """Drop the interior subgoal closest to the chord between its neighbours."""
        q = list(self._queue)
        best, best_i = math.inf, 1
        for i in range(1, len(q) - 1):
            a, b, c = q[i - 1][1], q[i][1], q[i + 1][1]
            # deviation of b from the midpoint-weighted chord a..c (induced L1)
            ab, bc = _distance(self.eps, a, b), _distance(self.eps, b, c)
            w = ab / (ab + bc) if ab + bc > 0 else 0.5
            dev = _distance(self.eps, b, a + w * (c - a))
            if dev < best:
                best, best_i = dev, i
        step, _ = q[best_i]
        del self._queue[best_i]
        self.stats.dropped_steps.append(step)

    def observe(self, step: int, target: np.ndarray) -> None:
        super().observe(step, target)
        if self.granularity == "every":
            if step % self.every == 0:
                self._store(step, target)
        elif self.granularity == "keypoints":
            if self._last_kept is None:
                self._store(step, target)
            elif self._prev is not None:
                ps, pt = self._prev
                d_last = _distance(self.eps, pt, self._last_kept)
                u = (pt - self._last_kept) * self.eps
                v = (target - pt) * self.eps
                nu, nv = np.linalg.norm(u), np.linalg.norm(v)
                turned = nu > 0 and nv > 0 and float(u @ v) < self.cos_turn * nu * nv
                if turned or d_last > self.threshold:
                    self._store(ps, pt)
        self._prev = (step, target)

    def end_demonstration(self) -> None:
        if self.latest is not None and (not self._queue or self._queue[-1][1] is not self.latest):
            step = self._prev[0] if self._prev else 0
            self._store(step, self.latest)
        super().end_demonstration()

    # -- pursuing
    def current(self, state: np.ndarray) -> np.ndarray:
        if self.deferred and not self.demonstration_over:
            return state
        while len(self._queue) > 1 or (self._queue and self.demonstration_over):
            step, goal = self._queue[0]
            last = self.demonstration_over and len(self._queue) == 1
            if last:
                return goal
            if _distance(self.eps, goal, state) <= self.reach_tol:
                self._queue.popleft()
                self.stats.reached += 1
                self.reached_steps.append(step)
                continue
            return goal
        if self._queue:
            return self._queue[0][1]
        return state if self.latest is None else self.latest

    def finished(self, state: np.ndarray) -> bool:
        done = super().finished(state) and len(self._queue) <= 1
        if done and self._queue:
            step, _ = self._queue.popleft()
            self.stats.reached += 1
            self.reached_steps.append(step)
        return done

    @property
    def pending(self) -> int:
        return len(self._queue)

    def summary(self) -> dict:
        return {
            "source": self.name,
            "granularity": self.granularity,
            "every": self.every,
            "threshold": self.threshold,
            "reach_tol": self.reach_tol,
            "max_size": self.max_size,
            "deferred": self.deferred,
            "subgoals_stored": self.stats.stored,
            "subgoals_reached": self.stats.reached,
            "subgoals_dropped": len(self.stats.dropped_steps),
            "dropped_at_steps": self.stats.dropped_steps[:1000],
        }


__all__ = ["Granularity", "ReactiveSubgoals", "SubgoalMemory", "SubgoalSource"]
