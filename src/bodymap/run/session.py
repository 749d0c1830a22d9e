"""The imitation loop: demonstrator -> correspondence -> subgoal -> controller -> world -> record.

One run, step by step (paper Sec. VI-A, immediate imitation):

1. the demonstrator is at state ``S^a(k)`` (its last state once the demonstration is over);
2. the subgoal source receives the induced target ``S^a(k) @ C`` and answers the subgoal;
3. the controller turns the imitator's state, the base pose the world observed and the
   subgoal into a command (and, a free base in a world without physics, the base pose its
   step reaches: ``base_command``);
4. the world applies the command (and adopts that base pose) and returns an
   :class:`~bodymap.sim.observation.Observation`: the imitator's new state ``S^b(k)``, its
   base pose, extras;
5. the recorder keeps row ``k`` (:class:`~bodymap.run.recorder.Recorder`); at the end,
   where the imitator could not keep up (``velocity_saturated``, ``subgoal_lead``:
   :func:`~bodymap.run.recorder.impersistence`);
6. the run ends by its :class:`Termination` policy: converged once the demonstration is over
   and the final subgoal is reached within ``tol``; settled when the imitator stops moving
   or (``patience``) stops coming closer; else at ``max_steps`` (not converged).

A free base in a world without physics has no observed pose at the start: row 0's is where
the controller placed it (``start_base``), the one pose that comes from the controller.

Row ``k`` of every recorded series is the situation after step ``k``; row 0 is the start.
The induced metrics are computed once at the end, vectorised, from the recorded states.
The loop times its own calls of the controller and the world (:attr:`RunResult.timing`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError
from bodymap.metrics import METRICS, InducedMetrics
from bodymap.motion.scripted import Demonstration
from bodymap.run.recorder import Recorder, RunResult, impersistence
from bodymap.sim.observation import Observation
from bodymap.subgoals import ReactiveSubgoals, SubgoalSource


class Controller(Protocol):
    """Turns (state, subgoal) into a command; ``info`` names what its last step reports (a
    mapping: a dict, or a frozen record such as the QP controller's ``StepRecord``)."""

    name: str
    info: Mapping[str, Any]

    def reset(self, dof_names: tuple[str, ...], eps: np.ndarray, **context: Any) -> None: ...

    def command(self, state: np.ndarray, subgoal: np.ndarray, target_action: np.ndarray,
                absolute_target: np.ndarray | None = None, *,
                base: np.ndarray | None = None) -> np.ndarray: ...

    def params(self) -> dict: ...


class World(Protocol):
    """Applies commands and reports observations; ``physics`` says whether it simulates
    them (a free base then moves by itself; without physics the world adopts the base pose
    ``base`` the controller's step reaches)."""

    name: str
    physics: bool

    def reset(self, state: np.ndarray) -> Observation: ...

    def apply(self, command: np.ndarray, base: np.ndarray | None = None) -> Observation: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class Termination:
    """When a run ends (module doc, step 6).

    Attributes:
        tol: Final tolerance on the induced relative-state L1 metric [rad].
        max_steps: Step cap; a run that hits it ends as not converged.
        settle_steps: After the demonstration, a run whose imitator has not moved (every DOF
            by at most ``1e-3 tol`` per step) for this many steps ends as settled.
        patience: After the demonstration, a run that has come no closer to the subgoal it
            pursues (the induced L1 distance, eq. 5, below its best by more than
            ``1e-3 tol``) for this many steps ends as settled too (None: never); e.g. a
            balance controller that would first shift its weight away from the final pose
            to lift a foot for it.
    """

    tol: float = 1e-3
    max_steps: int = 5000
    settle_steps: int = 50
    patience: int | None = None

    def __post_init__(self) -> None:
        if not (self.tol > 0 and math.isfinite(self.tol)):
            raise ConfigError(f"tol={self.tol!r}; expected a positive tolerance [rad]")
        if int(self.max_steps) < 1:
            raise ConfigError(f"max_steps={self.max_steps!r}; expected an integer >= 1")
        if self.patience is not None and int(self.patience) < 1:
            raise ConfigError(f"patience={self.patience!r}; expected an integer >= 1 or None")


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
    effects: Any = None,
) -> RunResult:
    """Run one imitation and return what it recorded.

    Args:
        demonstration: The demonstrator's motion (T states).
        correspondence: ``C`` (demonstrator DOFs x imitator DOFs).
        imitator: The imitator's model (a :class:`~bodymap.body.Body` or URDF robot).
        controller: Turns (state, subgoal) into a command.
        world: Applies commands and reports the imitator's state.
        subgoals: Reactive (default) or a memory.
        tol, max_steps, settle_steps, patience: When the run ends (:class:`Termination`).
        start: The imitator's initial state (default: its rest state).
        p: L^p exponent of the recorded metrics.
        reach_tol: Tolerance [rad] used to count steps at which the pursued subgoal was
            reached (the impersistence count).
        progress: Called as ``progress(step, max_steps)`` every 200 steps.
        on_step: Called as ``on_step(step, demonstrator_state, imitator_state)`` (video, ghost).
        effects: The run's effect targets (:class:`bodymap.effects.targets.EffectTargets`,
            the imitator a URDF robot), or None. A controller that takes them (its
            ``accepts_effects``) is given the targets and contact labels of the subgoal's
            demonstration step each step; every run records the effect metrics.
    """
    demonstrator = demonstration.body
    correspondence.check_bodies(demonstrator, imitator)
    stop = Termination(tol, max_steps, settle_steps, patience)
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
    rec = Recorder(K, m)

    physics = bool(world.physics)
    obs = world.reset(imitator.rest_state() if start is None else np.asarray(start, dtype=float))
    s = obs.state
    controller.reset(tuple(C.columns), eps, imitator=imitator, dt=demonstration.dt, start=s,
                     physics=physics)
    subgoals.reset(eps, tol)
    subgoals.observe(0, targets[0])
    if T == 1:
        subgoals.end_demonstration()
    rec.start(obs, subgoals.current(s))
    if on_step:
        on_step(0, S_a[0], s)
    converged = settled = False
    still = 0
    stale, best, pursued = 0, math.inf, -1
    settle_tol = 1e-3 * tol
    zero_action = np.zeros(m)
    k = 0
    # without physics the world adopts the base pose the controller's step reaches
    adopt = not physics and hasattr(controller, "base_command")
    steer = effects is not None and getattr(controller, "accepts_effects", False)
    if steer:
        effect_targets, contact_labels = effects.absolute, effects.contact
        headings = effects.heading.tolist()
    controller_s = world_s = 0.0
    # bound once: the loop below is the framework's own per-step cost beside the world's
    observe, current, finished = subgoals.observe, subgoals.current, subgoals.finished
    command, apply, record = controller.command, world.apply, rec.step
    clock = time.perf_counter
    previous = s
    t0 = clock()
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
        t1 = clock()
        j = subgoals.subgoal_step
        if steer:
            cmd = command(s, goal, action, absolute_target=absolute_targets[j], base=obs.base,
                          effect_target=effect_targets[j], contact=contact_labels[j],
                          heading=headings[j])
        else:
            cmd = command(s, goal, action, absolute_target=absolute_targets[j], base=obs.base)
        t2 = clock()
        obs = apply(cmd, controller.base_command) if adopt else apply(cmd)  # type: ignore[attr-defined]
        t3 = clock()
        controller_s += t2 - t1
        world_s += t3 - t2
        previous, s = s, obs.state
        record(k, goal, cmd, obs, controller.info)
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
            still = still + 1 if float(np.abs(s - previous).max()) <= settle_tol else 0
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
    wall = clock() - t0
    n = k + 1
    idx = np.minimum(np.arange(n), T - 1)
    if adopt:
        # a free base without physics: the world observed none at the start; the controller
        # placed it (on the ground) before its first step
        rec.place_start(getattr(controller, "start_base", None))
    recorded, base = rec.arrays(n)
    arrays: dict[str, np.ndarray] = {
        "t": np.arange(n) * demonstration.dt,
        "demonstrator_state": S_a[idx],
        "imitator_state": recorded.pop("imitator_state"),
        "target_state": targets[idx],
        "subgoal_state": recorded.pop("subgoal_state"),
        "command": recorded.pop("command"),
    }
    metrics = metrics.series(arrays["demonstrator_state"], arrays["imitator_state"],
                             absolute_targets[idx])
    for key in METRICS:
        arrays[f"metric_{key}"] = metrics[key]
    arrays.update(recorded)
    if effects is not None:
        from bodymap.effects.positions import effect_arrays

        arrays.update(effect_arrays(effects, imitator, arrays["imitator_state"], base, idx, p))
    arrays.update(impersistence(arrays["imitator_state"], arrays["command"],
                                arrays["subgoal_state"], arrays["target_state"], eps,
                                getattr(controller, "rate_caps", None)))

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
    if effects is not None:
        for key in ("effect", "effect_absolute"):
            series = arrays[f"metric_{key}"]
            summary["metrics"][key] = {"final": float(series[-1]), "max": _finite_max(series)}
        summary["effects"] = list(effects.names)
    summary["settled"] = settled
    summary.update(_note(converged, settled, stale, stop, float(metrics["relative_state"][-1])))
    return RunResult(arrays, summary, C, demonstrator, imitator, fk, base=base,
                     timing={"controller_s": controller_s, "world_s": world_s, "loop_s": wall})


def _finite_max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else 0.0


def _note(converged: bool, settled: bool, stale: int, stop: Termination,
          final: float) -> dict[str, str]:
    """Why a run that did not converge ended (the summary's ``note``)."""
    if settled and stale >= (stop.patience or 0) > 0:
        return {"note": f"not converged: the imitator came no closer to the final subgoal "
                        f"for {stop.patience} steps (patience) with the relative-state metric "
                        f"at {final:.4g}"}
    if settled:
        return {"note": f"not converged: the imitator came to rest {stop.settle_steps} steps "
                        "short of the final subgoal (the controller's objective or a "
                        f"constraint holds it) with the relative-state metric at {final:.4g}"}
    if not converged:
        return {"note": f"not converged: hit the step cap of {stop.max_steps} steps with the "
                        f"relative-state metric at {final:.4g}"}
    return {}


__all__ = ["Controller", "Termination", "World", "run_imitation"]
