"""The imitation loop: demonstrator -> correspondence -> subgoal -> controller -> world -> record.

One run, step by step (paper Sec. VI-A, immediate imitation):

1. the demonstrator is at state ``S^a(k)`` (its last state once the demonstration is over);
2. the subgoal source receives the induced target ``S^a(k) @ C`` and answers the subgoal;
3. the controller turns the imitator's state and the subgoal into a command;
4. the world applies it and reports the imitator's new state ``S^b(k)``;
5. the run ends once the demonstration is over and the final subgoal is reached within
   ``tol`` (converged), or at ``max_steps`` (not converged).

Row ``k`` of every recorded series is the situation after step ``k``; row 0 is the start.
The induced metrics are computed once at the end, vectorised, from the recorded states.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError
from bodymap.fileio import make_folder, write_json, write_with
from bodymap.metrics import METRICS, InducedMetrics
from bodymap.motion.scripted import Demonstration
from bodymap.subgoals import ReactiveSubgoals, SubgoalSource


class Controller(Protocol):
    name: str
    info: dict[str, Any]

    def reset(self, dof_names: tuple[str, ...], eps: np.ndarray, **context: Any) -> None: ...

    def command(self, state: np.ndarray, subgoal: np.ndarray, target_action: np.ndarray,
                absolute_target: np.ndarray | None = None, *,
                base: np.ndarray | None = None) -> np.ndarray: ...

    def params(self) -> dict: ...


class World(Protocol):
    """Applies commands; ``physics`` says whether it simulates them (a free base then moves
    by itself), ``base`` is the base pose (7,) it observed last (position [m], quaternion
    xyzw), or None when it has none to report."""

    name: str
    physics: bool
    base: np.ndarray | None

    def reset(self, state: np.ndarray) -> np.ndarray: ...

    def apply(self, command: np.ndarray) -> np.ndarray: ...

    def close(self) -> None: ...


@dataclass
class RunResult:
    """Everything a run recorded.

    Attributes:
        arrays: Named time series: ``t`` (K,), ``demonstrator_state`` (K, n),
            ``imitator_state`` (K, m), ``target_state`` (K, m), ``subgoal_state`` (K, m),
            ``command`` (K, m), the three ``metric_*`` (K,), and any world/controller extras.
        summary: The machine-readable summary (what ``summary.json`` holds).
        correspondence: The mapping used.
    """

    arrays: dict[str, np.ndarray]
    summary: dict[str, Any]
    correspondence: Correspondence
    demonstrator: Any = None
    imitator: Any = None
    fk: str = "paper"
    extras: dict[str, Any] = field(default_factory=dict)

    def write(self, out: str | Path, figures: bool = True) -> Path:
        """Write the run folder (every file atomically); return its path."""
        out = make_folder(out)
        arrays = dict(self.arrays)
        arrays["demonstrator_dofs"] = np.array(self.correspondence.rows)
        arrays["imitator_dofs"] = np.array(self.correspondence.columns)

        def save_npz(fh: Any) -> None:
            np.savez_compressed(fh, **arrays)

        try:
            write_with(out / "trace.npz", save_npz)
            self.correspondence.save(out / "correspondence.toml")
            if figures:
                from bodymap import plots

                plots.write_metrics_png(self, out / "metrics.png")
                plots.write_traces_png(self, out / "traces.png")
            write_json(out / "summary.json", self.summary)
        except PermissionError as e:
            raise ConfigError(f"cannot write to output folder {str(out)!r}: {e.strerror}") from None
        return out


def _finite_max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else 0.0


def _same_keys(dicts: list[dict[str, Any] | None]) -> bool:
    """True if every entry is None, or every entry is a dict with the keys of the first."""
    if not dicts or dicts[0] is None:
        return all(d is None for d in dicts)
    keys = dicts[0].keys()
    return all(d is not None and d.keys() == keys for d in dicts)


def _extra_series(steps: list[tuple[dict[str, Any] | None, dict[str, Any] | None]]
                  ) -> dict[str, list[Any]]:
    """Per key, the values of the steps that reported it, in step order (the controller's
    before the world's within a step), from the per-step copies the loop kept."""
    infos = [info for info, _ in steps]
    extras = [world_extra for _, world_extra in steps]
    first_info, first_extra = (infos[0], extras[0]) if steps else (None, None)
    if (_same_keys(infos) and _same_keys(extras)
            and not (first_info and first_extra and first_info.keys() & first_extra.keys())):
        # the usual case: the controller and the world each report the same keys at every
        # step (none of them both): one list per key, in the first step's order
        return {key: [d[key] for d in ds] for ds, first in ((infos, first_info),
                                                            (extras, first_extra))
                if first for key in first}
    series: dict[str, list[Any]] = {}
    for info, world_extra in steps:
        for d in (info, world_extra):
            if d:
                for key, v in d.items():
                    series.setdefault(key, []).append(v)
    return series


def run_imitation(
    demonstration: Demonstration,
    correspondence: Correspondence,
    imitator: Any,
    controller: Controller,
    world: World,
    subgoals: SubgoalSource | None = None,
    *,
    tol: float = 1e-3,
    max_steps: int = 5000,
    start: np.ndarray | None = None,
    p: float = 1.0,
    name: str = "",
    fk: str = "paper",
    reach_tol: float = 0.1,
    settle_steps: int = 50,
    patience: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_step: Callable[[int, np.ndarray, np.ndarray], None] | None = None,
) -> RunResult:
    """Run one imitation and return what it recorded.

    Args:
        demonstration: The demonstrator's motion (T states).
        correspondence: ``C`` (demonstrator DOFs x imitator DOFs).
        imitator: The imitator's model (a :class:`~bodymap.body.Body` or URDF robot).
        controller: Turns (state, subgoal) into a command.
        world: Applies commands and reports the imitator's state.
        subgoals: Reactive (default) or a memory.
        tol: Final tolerance on the induced relative-state L1 metric [rad].
        max_steps: Step cap; a run that hits it ends as not converged.
        start: The imitator's initial state (default: its rest state).
        p: L^p exponent of the recorded metrics.
        reach_tol: Tolerance [rad] used to count steps at which the pursued subgoal was
            reached (the impersistence count).
        settle_steps: After the demonstration, a run whose imitator has not moved (every DOF
            by at most ``1e-3 tol`` per step) for this many steps ends as settled, not
            converged, instead of running on to ``max_steps``.
        patience: After the demonstration, a run that has come no closer to the subgoal it
            pursues (the induced L1 distance, eq. 5, below its best by more than
            ``1e-3 tol``) for this many steps ends as settled too (default None: never);
            e.g. a balance controller that would first shift its weight away from the final
            pose to lift a foot for it.
        progress: Called as ``progress(step, max_steps)`` every 200 steps.
        on_step: Called as ``on_step(step, demonstrator_state, imitator_state)`` (video, ghost).
    """
    demonstrator = demonstration.body
    correspondence.check_bodies(demonstrator, imitator)
    if not (tol > 0 and math.isfinite(tol)):
        raise ConfigError(f"tol={tol!r}; expected a positive tolerance [rad]")
    if int(max_steps) < 1:
        raise ConfigError(f"max_steps={max_steps!r}; expected an integer >= 1")
    subgoals = subgoals or ReactiveSubgoals()
    C = correspondence
    eps = C.eps
    S_a = demonstration.states
    T = len(S_a)
    targets = C.target_state(S_a)  # (T, m): the stream the subgoal source will see
    metrics = InducedMetrics(C, demonstrator, imitator, p)
    absolute_targets = metrics.absolute_target(S_a)  # (T, m): the paper's absolute targets
    A_a = np.zeros_like(S_a)
    A_a[1:] = S_a[1:] - S_a[:-1]
    target_actions = C.target_action(A_a)
    m = len(C.columns)
    K = int(max_steps) + 1
    rec_b = np.empty((K, m))
    rec_goal = np.empty((K, m))
    rec_cmd = np.empty((K, m))
    # per step, a copy of the controller's info and of the world's extras (or None): two
    # dict copies in the loop; the per-key series are sorted out after it (_extra_series)
    step_extras: list[tuple[dict[str, Any] | None, dict[str, Any] | None]] = []

    s = world.reset(imitator.rest_state() if start is None else np.asarray(start, dtype=float))
    controller.reset(tuple(C.columns), eps, imitator=imitator, dt=demonstration.dt, start=s,
                     physics=bool(getattr(world, "physics", False)))
    subgoals.reset(eps, tol)
    rec_b[0] = s
    subgoals.observe(0, targets[0])
    if T == 1:
        subgoals.end_demonstration()
    rec_goal[0] = subgoals.current(s)
    rec_cmd[0] = s
    if on_step:
        on_step(0, S_a[0], s)
    if patience is not None and int(patience) < 1:
        raise ConfigError(f"patience={patience!r}; expected an integer >= 1 or None")
    converged = settled = False
    still = 0
    stale, best, pursued = 0, math.inf, -1
    settle_tol = 1e-3 * tol
    zero_action = np.zeros(m)
    k = 0
    # bound once: the loop below is the framework's own per-step cost beside the world's
    observe, current, finished = subgoals.observe, subgoals.current, subgoals.finished
    command, apply, keep = controller.command, world.apply, step_extras.append
    t0 = time.perf_counter()
    for k in range(1, K):
        if k < T:
            i = k
            observe(k, targets[k])
            if k == T - 1:
                subgoals.end_demonstration()
            action = target_actions[k]
        else:
            i = T - 1
            action = zero_action
        goal = current(s)
        cmd = command(s, goal, action, absolute_target=absolute_targets[subgoals.subgoal_step],
                      base=getattr(world, "base", None))
        s = apply(cmd)
        rec_b[k] = s
        rec_goal[k] = goal
        rec_cmd[k] = cmd
        info = controller.info
        world_extra = getattr(world, "last_extras", None)
        if info or world_extra:
            keep((dict(info) if info else None, dict(world_extra) if world_extra else None))
        if on_step:
            on_step(k, S_a[i], s)
        if progress and k % 200 == 0:
            progress(k, K - 1)
        if k >= T - 1:
            if finished(s):
                converged = True
                break
            # settled elsewhere: the controller's own objective (e.g. a weighted relative and
            # absolute metric, or a limit) holds the imitator still short of the final subgoal
            still = still + 1 if float(np.abs(s - rec_b[k - 1]).max()) <= settle_tol else 0
            if still >= settle_steps:
                settled = True
                break
            if patience is not None:
                d = float(np.dot(eps, np.abs(goal - s)))
                if subgoals.subgoal_step != pursued or d < best - settle_tol:
                    pursued, best, stale = subgoals.subgoal_step, d, 0
                else:
                    stale += 1
                    if stale >= patience:
                        settled = True
                        break
    wall = time.perf_counter() - t0
    n = k + 1
    idx = np.minimum(np.arange(n), T - 1)
    arrays: dict[str, np.ndarray] = {
        "t": np.arange(n) * demonstration.dt,
        "demonstrator_state": S_a[idx],
        "imitator_state": rec_b[:n].copy(),
        "target_state": targets[idx],
        "subgoal_state": rec_goal[:n].copy(),
        "command": rec_cmd[:n].copy(),
    }
    metrics = metrics.series(arrays["demonstrator_state"], arrays["imitator_state"],
                             absolute_targets[idx])
    for key in METRICS:
        arrays[f"metric_{key}"] = metrics[key]
    for key, vals in _extra_series(step_extras).items():
        a = np.asarray(vals)
        pad = np.full((1, *a.shape[1:]), np.nan) if a.dtype.kind == "f" else np.zeros(
            (1, *a.shape[1:]), dtype=a.dtype)
        arrays[key] = np.concatenate([pad, a]) if len(a) == n - 1 else a

    # Impersistence count: steps of the demonstration at which the pursued subgoal was reached.
    demo_rows = slice(1, min(T, n))
    dist = (np.abs(arrays["subgoal_state"] - arrays["imitator_state"]) * eps).sum(axis=1)
    reached = dist[demo_rows] <= reach_tol
    summary: dict[str, Any] = {
        "scenario": name,
        "demonstrator": getattr(demonstrator, "name", None),
        "imitator": getattr(imitator, "name", None),
        "mapping": C.name,
        "controller": controller.params(),
        "world": getattr(world, "name", type(world).__name__),
        "subgoals": subgoals.summary(),
        "fk": fk,
        "dt": demonstration.dt,
        "demonstration_steps": T,
        "steps": n - 1,
        "max_steps": int(max_steps),
        "converged": converged,
        "tol": tol,
        "metric_norm_p": p if math.isfinite(p) else "inf",
        "metrics": {key: {"final": float(metrics[key][-1]), "max": _finite_max(metrics[key])}
                    for key in METRICS},
        "subgoal_reached_during_demonstration": {
            "reach_tol": reach_tol,
            "steps": int(reached.sum()),
            "of": int(reached.size),
        },
        "wall_time_s": wall,
    }
    summary["settled"] = settled
    if settled and stale >= (patience or 0) > 0:
        summary["note"] = (f"not converged: the imitator came no closer to the final subgoal "
                           f"for {patience} steps (patience) with the relative-state metric at "
                           f"{float(metrics['relative_state'][-1]):.4g}")
    elif settled:
        summary["note"] = (f"not converged: the imitator came to rest {settle_steps} steps "
                           "short of the final subgoal (the controller's objective or a "
                           "constraint holds it) with the relative-state metric at "
                           f"{float(metrics['relative_state'][-1]):.4g}")
    elif not converged:
        summary["note"] = (f"not converged: hit the step cap of {max_steps} steps with the "
                           f"relative-state metric at {float(metrics['relative_state'][-1]):.4g}")
    return RunResult(arrays, summary, C, demonstrator, imitator, fk)


def load_trace(path: str | Path) -> dict[str, np.ndarray]:
    """Read a ``trace.npz`` back into a dict of arrays."""
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def read_summary(path: str | Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text())


__all__ = ["Controller", "RunResult", "World", "load_trace", "read_summary", "run_imitation"]

