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
  full, the pending subgoal whose removal strays least from the demonstrated path (an error
  bound that accumulates over earlier drops) is dropped, and the drop is recorded.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from bodymap.errors import ConfigError

Granularity = Literal["every", "keypoints", "end"]

DROP_POLICY = ("when full, drop the pending subgoal whose removal leaves the smallest bound on "
               "how far the stored path strays from the demonstrated targets it replaces "
               "[rad, induced L1]: dropping b between a and c bounds the new stretch a-c by "
               "max(bound a-b, bound b-c) + the distance from b to the point at the same "
               "fraction of the chord a-c; the pursued (oldest) and the newest subgoals are "
               "never dropped")


def _distance(eps: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The induced L1 distance ``sum_j eps_j |a_j - b_j|`` (eq. 5)."""
    return float(np.dot(eps, np.abs(a - b)))


def chord_deviation(eps: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray
                    ) -> np.ndarray:
    """How much removing ``b`` from the path ``a -> b -> c`` changes it [rad, induced L1].

    ``b`` is compared with the point of the chord ``a -> c`` at the same fraction of the way,
    ``w = |ab| / (|ab| + |bc|)`` (0.5 if both are 0). Vectorised: ``a, b, c`` are (m,) or (N, m);
    returns a float or (N,).
    """
    ab = np.abs(a - b) @ eps
    bc = np.abs(b - c) @ eps
    s = ab + bc
    w = np.divide(ab, s, out=np.full_like(s, 0.5, dtype=float), where=s > 0)
    return np.abs(b - (a + np.asarray(w)[..., None] * (c - a))) @ eps


class SubgoalSource(ABC):
    """Turns the stream of induced targets into the subgoal pursued at each control step."""

    name: str = ""

    def __init__(self) -> None:
        self.eps = np.zeros(0)
        self.tol = 1e-3
        self.demonstration_over = False
        self.latest: np.ndarray | None = None
        self.latest_step = 0
        self.subgoal_step = 0

    def reset(self, eps: np.ndarray, tol: float) -> None:
        """Start a run: ``eps`` (m,) masks the imitator DOFs, ``tol`` is the final tolerance."""
        self.eps = np.asarray(eps, dtype=float)
        self.tol = float(tol)
        self.demonstration_over = False
        self.latest = None
        self.latest_step = 0
        self.subgoal_step = 0

    def observe(self, step: int, target: np.ndarray) -> None:
        """The induced target (m,) of the demonstrator's state at demonstration step ``step``."""
        self.latest = target
        self.latest_step = step

    def end_demonstration(self) -> None:
        """The demonstration has ended; its last observed target is the final subgoal."""
        self.demonstration_over = True

    @abstractmethod
    def current(self, state: np.ndarray) -> np.ndarray:
        """The subgoal (m,) to pursue from imitator state ``state`` (m,).

        Sets :attr:`subgoal_step`, the demonstration step the subgoal comes from (so that a
        controller can be given that step's other targets, e.g. the absolute-state one).
        """

    def finished(self, state: np.ndarray) -> bool:
        """True when the demonstration is over and the final subgoal is reached within tol."""
        return (self.demonstration_over and self.latest is not None
                and _distance(self.eps, self.latest, state) <= self.tol)

    def summary(self) -> dict:
        return {"source": self.name}


class ReactiveSubgoals(SubgoalSource):
    """The paper's immediate, memoryless imitation: the latest target is the subgoal."""

    name = "reactive"

    def current(self, state: np.ndarray) -> np.ndarray:
        self.subgoal_step = self.latest_step
        return state if self.latest is None else self.latest


@dataclass
class MemoryStats:
    """What a memory did in one run (demonstration steps of the subgoals involved).

    Attributes:
        stored_steps: Every subgoal cut from the demonstration, in order (dropped ones too).
        reached_steps: Subgoals the imitator reached, in the order reached.
        dropped_steps: Subgoals dropped because the memory was full, in the order dropped.
        dropped_deviation: For each drop, the bound it left on how far the stored path strays
            from the demonstrated targets between the dropped subgoal's neighbours
            [rad, induced L1].
        peak_pending: Most subgoals held at once.
        given_up_steps: Subgoals given up (``patience``), in the order given up.
    """

    stored_steps: list[int] = field(default_factory=list)
    reached_steps: list[int] = field(default_factory=list)
    dropped_steps: list[int] = field(default_factory=list)
    dropped_deviation: list[float] = field(default_factory=list)
    peak_pending: int = 0
    given_up_steps: list[int] = field(default_factory=list)

    @property
    def stored(self) -> int:
        return len(self.stored_steps)

    @property
    def reached(self) -> int:
        return len(self.reached_steps)


class SubgoalMemory(SubgoalSource):
    """A bounded memory holding the sequence of subgoals (paper Sec. VII).

    The imitator pursues the oldest pending subgoal; once its state is within ``reach_tol`` of
    it (induced L1, eq. 5) the subgoal is popped and the next one pursued, several in one step
    if they are all within reach. The newest subgoal stays pursued while the demonstration goes
    on; the final one (always stored) needs the run's tolerance. While the memory holds nothing
    -- deferred imitation before the demonstration ends, or granularity ``"end"`` under
    immediate imitation, whose only subgoal is not known before the end -- the imitator holds
    still.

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
        max_size: Most pending subgoals held at once (>= 2). When full, the pending subgoal
            whose removal leaves the smallest bound on how far the stored path then strays from
            the demonstrated one is dropped (see :data:`DROP_POLICY`) and recorded in
            :attr:`stats`.
        deferred: Deferred imitation: hold still until the demonstration is over.
        patience: Give a pursued subgoal up (pop it as not reached, recorded in
            :attr:`stats`) once the imitator has come no closer to it, by a tenth of
            ``reach_tol``, for this many steps: a subgoal the controller cannot reach (a
            balance that holds the feet, physics that never settles within ``reach_tol``)
            then does not stop the memory. None (default): never; the newest subgoal and
            the final one are never given up.
    """

    name = "memory"

    def __init__(self, granularity: Granularity = "every", every: int = 1,
                 threshold: float = 0.1, turn_deg: float = 30.0, reach_tol: float = 0.02,
                 max_size: int = 10_000, deferred: bool = False,
                 patience: int | None = None) -> None:
        super().__init__()
        if granularity not in ("every", "keypoints", "end"):
            raise ConfigError(f"granularity {granularity!r}; expected 'every', 'keypoints' or 'end'")
        if int(every) < 1:
            raise ConfigError(f"every={every!r}; expected an integer >= 1 (demonstration steps)")
        if not (threshold > 0 and reach_tol > 0 and 0 < turn_deg < 180):
            raise ConfigError(f"threshold={threshold!r}, reach_tol={reach_tol!r} must be > 0 and "
                              f"turn_deg={turn_deg!r} in (0, 180)")
        if not (math.isfinite(threshold) and math.isfinite(reach_tol)):
            raise ConfigError(f"threshold={threshold!r}, reach_tol={reach_tol!r} must be finite")
        if int(max_size) < 2:
            raise ConfigError(f"max_size={max_size!r}; expected an integer >= 2 (the pursued "
                              "subgoal and the newest are always kept)")
        if patience is not None and (isinstance(patience, bool) or int(patience) < 1):
            raise ConfigError(f"patience={patience!r}; expected an integer >= 1 (steps) or None")
        self.patience = None if patience is None else int(patience)
        self.granularity = granularity
        self.every = int(every)
        self.threshold = float(threshold)
        self.turn_deg = float(turn_deg)
        self.cos_turn = math.cos(math.radians(turn_deg))
        self.reach_tol = float(reach_tol)
        self.max_size = int(max_size)
        self.deferred = bool(deferred)
        self.stats = MemoryStats()
        self._alloc(0)

    # -- storage: pending subgoals live in rows head .. head+n-1 of fixed buffers
    def _alloc(self, m: int) -> None:
        cap = min(self.max_size + 1, 1024)
        self._goals = np.empty((cap, m))
        self._steps = np.empty(cap, dtype=np.int64)
        self._cost = np.empty(cap)  # bound left by dropping each pending subgoal (inf at ends)
        self._err = np.zeros(cap)  # bound on the stretch from the previous pending subgoal
        self._head = 0
        self._n = 0

    def reset(self, eps: np.ndarray, tol: float) -> None:
        super().reset(eps, tol)
        self._alloc(len(self.eps))
        self.stats = MemoryStats()
        self._last_kept: np.ndarray | None = None
        self._prev: tuple[int, np.ndarray] | None = None
        self._last_stored_step = -1
        self._watch, self._best, self._stale = -1, math.inf, 0

    def _update_cost(self, i: int) -> None:
        """Recompute the drop cost of pending row ``i`` (relative to the head)."""
        h, n = self._head, self._n
        if i <= 0 or i >= n - 1:
            if 0 <= i < n:
                self._cost[h + i] = math.inf
            return
        g = self._goals
        dev = float(chord_deviation(self.eps, g[h + i - 1], g[h + i], g[h + i + 1]))
        self._cost[h + i] = dev + max(self._err[h + i], self._err[h + i + 1])

    def _store(self, step: int, target: np.ndarray) -> None:
        h, n = self._head, self._n
        if h + n == len(self._goals):  # no room at the end: compact, or grow up to the bound
            if h > 0:
                self._goals[:n] = self._goals[h:h + n]
                self._steps[:n] = self._steps[h:h + n]
                self._cost[:n] = self._cost[h:h + n]
                self._err[:n] = self._err[h:h + n]
                self._head = h = 0
            if n == len(self._goals):
                cap = min(2 * n, self.max_size + 1)
                self._goals = np.concatenate([self._goals, np.empty((cap - n, self._goals.shape[1]))])
                self._steps = np.concatenate([self._steps, np.empty(cap - n, dtype=np.int64)])
                self._cost = np.concatenate([self._cost, np.empty(cap - n)])
                self._err = np.concatenate([self._err, np.zeros(cap - n)])
        self._goals[h + n] = target
        self._steps[h + n] = step
        self._err[h + n] = 0.0  # nothing dropped yet between the previous one and this
        self._n = n + 1
        self._update_cost(n)
        self._update_cost(n - 1)  # the previous newest is now interior
        self._last_kept = target
        self._last_stored_step = step
        self.stats.stored_steps.append(int(step))
        if self._n > self.max_size:
            self._drop_one()
        self.stats.peak_pending = max(self.stats.peak_pending, self._n)

    def _drop_one(self) -> None:
        """Drop the pending interior subgoal whose removal leaves the smallest error bound."""
        h, n = self._head, self._n
        i = 1 + int(np.argmin(self._cost[h + 1:h + n - 1]))
        bound = float(self._cost[h + i])
        self.stats.dropped_steps.append(int(self._steps[h + i]))
        self.stats.dropped_deviation.append(bound)
        self._err[h + i + 1] = bound  # the merged stretch from i - 1 to i + 1
        a, b = h + i, h + n
        self._goals[a:b - 1] = self._goals[a + 1:b].copy()
        self._steps[a:b - 1] = self._steps[a + 1:b].copy()
        self._cost[a:b - 1] = self._cost[a + 1:b].copy()
        self._err[a:b - 1] = self._err[a + 1:b].copy()
        self._n = n - 1
        self._update_cost(i - 1)
        self._update_cost(i)

    def _popleft(self, reached: bool = True) -> None:
        (self.stats.reached_steps if reached else self.stats.given_up_steps).append(
            int(self._steps[self._head]))
        self._head += 1
        self._n -= 1
        if self._n:
            self._cost[self._head] = math.inf  # the new head is pursued, never dropped

    # -- filling
    def observe(self, step: int, target: np.ndarray) -> None:
        target = np.array(target, dtype=float)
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
        if self.latest is not None and not self.demonstration_over:
            step = self._prev[0] if self._prev else 0
            if step != self._last_stored_step:
                self._store(step, self.latest)
        super().end_demonstration()

    # -- pursuing
    def current(self, state: np.ndarray) -> np.ndarray:
        self.subgoal_step = self.latest_step
        if self.deferred and not self.demonstration_over:
            return state
        g = self._goals
        while self._n > 1:
            goal = g[self._head]
            d = _distance(self.eps, goal, state)
            if d > self.reach_tol:
                if self.patience is not None and self._stalled(d):
                    self._popleft(reached=False)
                    continue
                self.subgoal_step = int(self._steps[self._head])
                return goal.copy()
            self._popleft()
        if self._n == 1:  # the newest, held while the demonstration goes on, or the final
            self.subgoal_step = int(self._steps[self._head])
            return g[self._head].copy()
        if self.demonstration_over and self.latest is not None:
            return self.latest  # the final subgoal, already reached
        return state  # nothing stored yet: hold still

    def _stalled(self, d: float) -> bool:
        """One more step at distance ``d`` from the pursued subgoal: True once it has come no
        closer (by ``reach_tol / 10``) for ``patience`` steps."""
        step = int(self._steps[self._head])
        if step != self._watch or d < self._best - 0.1 * self.reach_tol:
            self._watch, self._best, self._stale = step, d, 0
            return False
        self._stale += 1
        return self._stale >= self.patience  # type: ignore[operator]

    def finished(self, state: np.ndarray) -> bool:
        done = super().finished(state) and self._n <= 1
        if done and self._n:
            self._popleft()
        return done

    @property
    def pending(self) -> int:
        """Subgoals stored and not yet reached."""
        return self._n

    def pending_steps(self) -> np.ndarray:
        """Demonstration steps of the pending subgoals, oldest first."""
        return self._steps[self._head:self._head + self._n].copy()

    def subgoal_steps(self) -> list[int]:
        """Demonstration steps of the subgoals kept (stored and not dropped), in order."""
        dropped = set(self.stats.dropped_steps)
        return [s for s in self.stats.stored_steps if s not in dropped]

    def summary(self) -> dict:
        st = self.stats
        return {
            "source": self.name,
            "granularity": self.granularity,
            "every": self.every,
            "threshold": self.threshold,
            "turn_deg": self.turn_deg,
            "reach_tol": self.reach_tol,
            "max_size": self.max_size,
            "deferred": self.deferred,
            "patience": self.patience,
            "subgoals_stored": st.stored,
            "subgoals_reached": st.reached,
            "subgoals_dropped": len(st.dropped_steps),
            "subgoals_given_up": len(st.given_up_steps),
            "subgoals_pending": self._n,
            "peak_pending": st.peak_pending,
            "drop_policy": DROP_POLICY,
            "dropped_at_steps": st.dropped_steps[:1000],
            "dropped_max_error_bound_rad": max(st.dropped_deviation, default=0.0),
        }


__all__ = ["DROP_POLICY", "Granularity", "MemoryStats", "ReactiveSubgoals", "SubgoalMemory",
           "SubgoalSource", "chord_deviation"]
