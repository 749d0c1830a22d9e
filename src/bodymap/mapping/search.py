"""Improving a map by search: CMA-ES over its weights and offsets, each candidate scored by
short kinematic retargets with the QP.

The paper's own suggestion (Sec. VIII): mappings "derived, e.g., by a genetic algorithm" and
"compared and evaluated for a particular task". :func:`search_map` runs CMA-ES (the ``cma``
package) on a vector of

* every non-zero weight of the start map (a weight may cross zero: a sign flip), and
* a change of the offset of every joint the map drives (the standing pose about which the
  targets move), in units of :data:`OFFSET_UNIT` [rad];

(the effect scales join them once the map loader reads ``[[effects]]``). Each candidate is
scored (:func:`score`, lower is better) by retargeting the first seconds of each calibration
clip in the kinematic world with the QP and balance: the effect error when the run records
one, the numbers of a ``quality`` section when it has one, the tracking error of its own
targets, a pull back to the start map (without an effect metric, nothing else tells a map
that moves the robot from one that holds it still), a balance term (the largest tilt, the
CoM outside the support polygon) and penalties for a fall (by how early) and for targets
and joints outside the limits. ``world="pybullet"`` scores in physics, where a fall is one.

Effect scales are not searched: the effect error is measured against targets the scale
itself sets, so a smaller scale would always score better.

The robot, the clips' perception and the controller are set up once per worker process
(:class:`_Evaluator`); candidates go to ``jobs`` processes (``concurrent.futures``) in a
fixed order, and the run is deterministic for a ``seed``: CMA-ES draws from its own seeded
generator and every retarget is deterministic.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.correspondence import Correspondence
from bodymap.errors import BodymapError, ConfigError

__all__ = ["OFFSET_UNIT", "SearchResult", "SearchSpace", "score", "search_map"]

#: One unit of an offset's search coordinate [rad].
OFFSET_UNIT = 0.2

#: Largest |weight| a candidate may have.
MAX_SEARCH_WEIGHT = 2.0

#: The score's terms (module doc).
FALL_PENALTY = 10.0
LIMIT_PENALTY = 5.0
PULL = 0.5
#: The quality section's figures the score adds (skating [m/s], penetration [m], shares).
QUALITY_FIGURES = (("skating", "median_mps"), ("penetration", "max_depth_m"),
                   ("floating", "frames_share"), ("self_collision", "frames_share"),
                   ("joint_limits", "saturation_share"))

#: Weight of the balance term: the largest tilt over 60 deg, plus how far the CoM left the
#: support polygon (its least margin below 0) over 5 cm.
BALANCE = 2.0


@dataclass(frozen=True)
class SearchSpace:
    """The searched coordinates of a start map.

    Attributes:
        start: The start map (conformed to the bodies).
        entries: ``(row index, column index)`` of each searched weight.
        columns: Column indices whose offset is searched.
        lower, upper: (m,) the robot's joint limits [rad] (offsets are kept within).
    """

    start: Correspondence
    entries: tuple[tuple[int, int], ...]
    columns: tuple[int, ...]
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def of(cls, C: Correspondence, lower: np.ndarray, upper: np.ndarray) -> SearchSpace:
        idx = tuple((int(i), int(j)) for i, j in zip(*np.nonzero(C.matrix)))
        cols = tuple(sorted({j for _, j in idx}))
        return cls(C, idx, cols, np.asarray(lower, dtype=float), np.asarray(upper, dtype=float))

    @property
    def size(self) -> int:
        return len(self.entries) + len(self.columns)

    def x0(self) -> np.ndarray:
        """The start map's coordinates."""
        return np.concatenate([[self.start.matrix[i, j] for i, j in self.entries],
                               np.zeros(len(self.columns))])

    def correspondence(self, x: np.ndarray, name: str | None = None) -> Correspondence:
        """The map at coordinates ``x``."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.size,):
            raise ConfigError(f"search coordinates of shape {x.shape}; expected ({self.size},)")
        C = self.start
        m = np.zeros_like(C.matrix)
        n = len(self.entries)
        for (i, j), w in zip(self.entries, x[:n]):
            m[i, j] = float(np.clip(w, -MAX_SEARCH_WEIGHT, MAX_SEARCH_WEIGHT))
        b = C.offset.copy()
        for j, d in zip(self.columns, x[n:]):
            b[j] = float(np.clip(b[j] + OFFSET_UNIT * d, self.lower[j], self.upper[j]))
        return Correspondence(m, C.rows, C.columns, C.demonstrator, C.imitator,
                              name or C.name, b, C.effects)


@dataclass(frozen=True)
class SearchResult:
    """What a search found.

    Attributes:
        best: The best map found.
        best_score, start_score: Their scores (lower is better).
        best_terms, start_terms: The scores' terms, per clip averaged.
        evaluations: Candidates scored.
        seconds: Wall time [s].
        history: (generation, best score so far) per generation.
    """

    best: Correspondence
    best_score: float
    start_score: float
    best_terms: dict[str, float]
    start_terms: dict[str, float]
    evaluations: int
    seconds: float
    history: tuple[tuple[int, float], ...]


# ---------------------------------------------------------------------------- scoring
def score(summary: dict[str, Any], arrays: dict[str, np.ndarray], frames: int,
          limit_frames: int, pull: float) -> dict[str, float]:
    """The terms of one run's score (module doc); their sum is the score.

    Args:
        summary: The run's summary.
        arrays: The run's trace arrays (``metric_effect`` is used when present).
        frames: The clip's frames.
        limit_frames: Joint-frames whose target is outside the limits.
        pull: The pull term (already weighted).
    """
    r = summary.get("retarget", {})
    t: dict[str, float] = {}
    if "metric_effect" in arrays:
        t["effect"] = float(np.mean(arrays["metric_effect"]))
    q = summary.get("quality", r.get("quality"))
    if isinstance(q, dict):  # the figures: skating, floating, penetration, ...
        total = 0.0
        for section, key in QUALITY_FIGURES:
            v = (q.get(section) or {}).get(key) if isinstance(q.get(section), dict) else None
            if isinstance(v, (int, float)) and math.isfinite(v):
                total += abs(float(v))
        t["quality"] = total
    rms = r.get("tracking", {}).get("rms_error_rad")
    t["tracking"] = float(rms) if rms is not None else 0.0
    t["pull"] = pull
    bal = r.get("balance", {})
    margin = (bal.get("com_margin_m") or {}).get("min")
    if "max_tilt_deg" in bal or margin is not None:
        t["balance"] = BALANCE * (float(bal.get("max_tilt_deg") or 0.0) / 60.0
                                  + max(0.0, -float(margin or 0.0)) / 0.05)
    if bal.get("fell"):
        end = max(float(arrays["t"][-1]), 1e-9)
        t["fall"] = FALL_PENALTY * (2.0 - float(bal.get("fall_time_s") or 0.0) / end)
    lim = r.get("joint_limits", {})
    m = max(1, len(summary.get("retarget", {}).get("robot", {}).get("joint_names", [])) or 1)
    t["limits"] = LIMIT_PENALTY * (limit_frames / max(1, frames * m)
                                   + float(lim.get("violations", 0)) / max(1, len(arrays["t"]) * m))
    return t


class _Evaluator:
    """One robot, one start map, the clips perceived and the controller built: once."""

    def __init__(self, robot: str, start: str, motions: Sequence[str], seconds: float,
                 options: Any, settle: float = 0.5) -> None:
        from bodymap.mapping.evaluate import load_clip, short_clip
        from bodymap.retarget import Retargeter

        opt = dataclasses.replace(options, allow_limit_targets=True)
        self.rt = Retargeter(robot, start, opt)
        self.jobs = [self.rt.prepare(short_clip(load_clip(m), seconds)) for m in motions]
        im = self.rt.imitator
        self.space = SearchSpace.of(self.rt.correspondence, im.lower, im.upper)
        self.x0 = self.space.x0()
        self.settle = float(settle)

    def __call__(self, x: np.ndarray) -> tuple[float, dict[str, float]]:
        from bodymap.retarget import run_prepared
        from bodymap.retarget.checks import target_limit_counts

        C = self.space.correspondence(x)
        pull = PULL * float(np.mean((np.asarray(x) - self.x0) ** 2)) if len(x) else 0.0
        terms: dict[str, float] = {}
        for job in self.jobs:
            targets = C.target_state(job.seen.demonstration.states)
            im = job.imitator
            counts = target_limit_counts(C, targets, im.lower, im.upper)
            j = _with_map(job, C)
            try:
                r = run_prepared(j, settle=self.settle,
                                 controller=self.rt.controller(job.seen.demonstration.dt))
            except BodymapError:
                t = {"failed": FALL_PENALTY * 3}
            else:
                t = score(r.summary, r.run.arrays, len(targets), sum(counts.values()), pull)
            for k, v in t.items():
                terms[k] = terms.get(k, 0.0) + v / len(self.jobs)
        return float(sum(terms.values())), terms


def _with_map(job: Any, C: Correspondence) -> Any:
    import copy

    j = copy.copy(job)
    j.C = C
    return j


_WORKER: _Evaluator | None = None


def _init(*args: Any) -> None:
    global _WORKER
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    _WORKER = _Evaluator(*args)


def _evaluate(x: np.ndarray) -> tuple[float, dict[str, float]]:
    assert _WORKER is not None
    return _WORKER(x)


# ---------------------------------------------------------------------------- the search
def search_map(robot: str, start: str, motions: Sequence[str], *, seconds: float = 1.0,
               settle: float = 0.5, budget: int = 64, popsize: int | None = None,
               sigma: float = 0.3,
               seed: int = 1, jobs: int | None = None, options: Any = None,
               progress: Callable[[str], None] | None = None) -> SearchResult:
    """Improve the map ``start`` for ``robot`` on calibration ``motions`` (module doc).

    Args:
        robot: A robot name or URDF path.
        start: The start map (a file or a ready-made map's name).
        motions: Calibration clips (files or names of clips shipped with pybullet_data).
        seconds: The first this many seconds of each clip are retargeted [s].
        settle: How long [s] each run goes on after its clip (with physics, a robot that
            tips over once the clip has ended is seen to fall).
        budget: Candidates to score at most (the start map not counted).
        popsize: CMA-ES population (default ``cma``'s, 4 + 3 ln n).
        sigma: CMA-ES initial step (weights: absolute; offsets: units of
            :data:`OFFSET_UNIT`).
        seed: CMA-ES seed (>= 1): the same seed, the same result.
        jobs: Worker processes (default: the cores, at most the population); 1 runs in this
            process.
        options: :class:`~bodymap.run.options.RunOptions` (default: kinematic world, QP).
        progress: Called with a line per generation.

    Raises:
        ConfigError: a bad budget, seed or sigma; the ``cma`` package missing.
    """
    try:
        import cma
    except ImportError:  # pragma: no cover
        raise ConfigError("bodymap map search needs the cma package: pip install 'cma>=4.5'"
                          ) from None
    if not (isinstance(budget, int) and budget >= 1):
        raise ConfigError(f"budget={budget!r}; expected a number of candidates >= 1")
    if not (isinstance(seed, int) and seed >= 1):
        raise ConfigError(f"seed={seed!r}; expected an integer >= 1")
    if not (math.isfinite(sigma) and sigma > 0):
        raise ConfigError(f"sigma={sigma!r}; expected a step > 0")
    if not (math.isfinite(seconds) and seconds > 0):
        raise ConfigError(f"seconds={seconds!r}; expected a duration > 0 [s]")
    from bodymap.mapping.evaluate import default_options

    opt = options if options is not None else default_options()
    if not (math.isfinite(settle) and settle >= 0):
        raise ConfigError(f"settle={settle!r}; expected a time >= 0 [s]")
    args = (str(robot), str(start), [str(m) for m in motions], float(seconds), opt,
            float(settle))
    t0 = time.perf_counter()
    local = _Evaluator(*args)
    x0 = local.x0
    start_score, start_terms = local(x0)
    say = progress or (lambda _s: None)
    say(f"start map: score {start_score:.4f} ({_terms(start_terms)}); {local.space.size} "
        f"coordinates, {len(local.jobs)} clip(s) of <= {seconds:g} s")
    es_opts: dict[str, Any] = {"seed": seed, "verbose": -9, "maxfevals": budget}
    if popsize is not None:
        es_opts["popsize"] = int(popsize)
    es = cma.CMAEvolutionStrategy(x0, sigma, es_opts)
    n_jobs = max(1, min(jobs or (os.cpu_count() or 1), es.popsize))
    best_x, best, best_terms = x0, start_score, start_terms
    history: list[tuple[int, float]] = []
    evals = 0
    pool = (concurrent.futures.ProcessPoolExecutor(n_jobs, initializer=_init, initargs=args)
            if n_jobs > 1 else None)
    try:
        while not es.stop() and evals < budget:
            xs = es.ask()
            xs = xs[:budget - evals]
            results = list(pool.map(_evaluate, xs)) if pool is not None else [local(x)
                                                                               for x in xs]
            evals += len(xs)
            scores = [s for s, _ in results]
            if len(xs) == es.popsize:
                es.tell(xs, scores)
            k = int(np.argmin(scores))
            if scores[k] < best:
                best_x, best, best_terms = np.asarray(xs[k]), scores[k], results[k][1]
            history.append((len(history) + 1, best))
            say(f"generation {len(history)}: {evals}/{budget} candidates, best {best:.4f} "
                f"({_terms(best_terms)}), {time.perf_counter() - t0:.0f} s")
    finally:
        if pool is not None:
            pool.shutdown()
    name = f"{local.space.start.name}-searched"
    return SearchResult(local.space.correspondence(best_x, name), best, start_score, best_terms,
                        start_terms, evals, time.perf_counter() - t0, tuple(history))


def _terms(t: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in t.items())
