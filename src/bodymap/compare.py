"""Memory versus reactive imitation of one scenario: the same demonstration, mapping, controller
and world, once with :class:`~bodymap.subgoals.ReactiveSubgoals` (the paper) and once with a
:class:`~bodymap.subgoals.SubgoalMemory` (the paper's proposed cure for impersistence, Sec. VII).

What is compared (each run):

* **Subgoals reached**, counted post hoc and the same way for both runs: the memory's subgoals
  (every one it cut from the demonstration, dropped ones included) are checked against the
  run's recorded imitator states; subgoal ``i``, demonstrated at step ``s_i`` with induced
  target ``g_i``, is reached if ``sum_j eps_j |S^b_j(k) - g_ij| <= reach_tol`` for some recorded
  row ``k >= s_i`` (row ``k`` = the state after control step ``k``). The memory run also
  reports its own count (subgoals it popped in order; the final one within the run's ``tol``).
* **Time to finish**: control steps until the run ended converged (the final subgoal within
  ``tol``), in steps and in simulated seconds (steps x dt); wall-clock seconds beside it.
* **Final metrics**: the three induced metrics at the last row.
* **Path fidelity** [m]: the discrete Frechet distance (:func:`discrete_frechet`) between the
  path of the imitator's segment tips and the path they would follow under the induced
  targets -- forward kinematics of the imitator body (the run's FK) applied to the target
  states, DOFs with ``eps_j = 0`` taken from the imitator's own state at the same row. The
  ground distance between two time samples is the largest Euclidean distance between
  corresponding segment tips. The Frechet distance aligns the two paths in time (any monotone
  re-timing is free), so a memory imitator that lags but traces the whole path scores close
  to 0, while a reactive one that cuts a loop short scores about the size of the shortcut.
  Both paths are resampled by linear interpolation to at most 5 mm between samples first, so
  the figure approximates the continuous Frechet distance instead of growing with the gaps
  between recorded steps.
"""

from __future__ import annotations

import dataclasses
import io
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import ConfigError
from bodymap.fileio import run_folder, write_json, write_with
from bodymap.run.recorder import RunResult
from bodymap.subgoals import ReactiveSubgoals, SubgoalMemory

FIDELITY_MEASURE = ("discrete Frechet distance [m] between the imitator's segment-tip path and "
                    "the tip path of the induced targets (imitator FK of the target states, the "
                    "run's FK; DOFs with eps = 0 from the imitator's own state); ground distance "
                    "between two samples = the largest Euclidean distance between "
                    "corresponding segment tips; both paths first resampled by linear "
                    "interpolation to at most path_fidelity_spacing_m between samples")
REACHED_COUNT = ("post hoc, the same for both runs: each subgoal the memory cut from the "
                 "demonstration (dropped ones included), demonstrated at step s with induced "
                 "target g, counts as reached if the induced L1 distance sum_j eps_j "
                 "|S_b_j(k) - g_j| <= reach_tol at some recorded row k >= s of the run")


# ---------------------------------------------------------------------- Frechet distance
def _ground(P: np.ndarray, Q: np.ndarray, multi: bool) -> np.ndarray:
    """Distance of paired samples (broadcast over leading axes): Euclidean over the last axis;
    with ``multi`` the samples are sets of points (..., s, d) and the distance is the largest
    Euclidean distance over the ``s`` points."""
    diff = P - Q
    d = np.sqrt(np.einsum("...i,...i->...", diff, diff))
    return d.max(axis=-1) if multi else d


def _dedupe(P: np.ndarray) -> np.ndarray:
    """Drop samples equal to the one before (the discrete Frechet distance is unchanged)."""
    if len(P) < 2:
        return P
    keep = np.ones(len(P), dtype=bool)
    keep[1:] = np.any((P[1:] != P[:-1]).reshape(len(P) - 1, -1), axis=1)
    return P[keep]


def resample(P: np.ndarray, spacing: float) -> np.ndarray:
    """Insert linearly interpolated samples so consecutive samples are at most ``spacing`` apart.

    Args:
        P: (N, d) points or (N, s, d) samples of ``s`` points (spacing then measured by the
            largest distance over the ``s`` points, and all points interpolated together).
        spacing: Largest gap between consecutive samples, in the units of the points (> 0).

    Returns:
        (N', ...) with the original samples kept (repeated consecutive ones dropped).
    """
    if not spacing > 0:
        raise ConfigError(f"spacing={spacing!r}; expected a positive distance")
    P = _dedupe(np.asarray(P, dtype=float))
    if len(P) < 2:
        return P
    gap = _ground(P[1:], P[:-1], P.ndim == 3)  # (N-1,)
    k = np.maximum(1, np.ceil(gap / spacing - 1e-9)).astype(int)  # sub-intervals per interval
    idx = np.repeat(np.arange(len(P) - 1), k)
    start = np.repeat(np.cumsum(k) - k, k)
    frac = ((np.arange(len(idx)) - start) / np.repeat(k, k)).reshape(-1, *(1,) * (P.ndim - 1))
    return np.concatenate([P[idx] + frac * (P[idx + 1] - P[idx]), P[-1:]])


def discrete_frechet(P: np.ndarray, Q: np.ndarray) -> float:
    """Discrete Frechet distance between two sampled paths (Eiter and Mannila, 1994).

    ``F(P, Q) = min over monotone couplings of max d(P_i, Q_j)``: a coupling walks both paths
    from their first to their last samples, each step advancing one path or both, never
    back. Computed by the recurrence ``c(i, j) = max(d(i, j), min(c(i-1, j), c(i-1, j-1),
    c(i, j-1)))``, vectorised over anti-diagonals (``i + j`` constant), in O(len P + len Q)
    memory. Repeated consecutive samples are dropped first (they do not change the value).

    Args:
        P: (N, d) points, or (N, s, d) samples of ``s`` points each (then the distance of two
            samples is the largest Euclidean distance between corresponding points).
        Q: (M, d) or (M, s, d), the same trailing shape as ``P``.

    Returns:
        The distance, in the units of the points.
    """
    P = np.asarray(P, dtype=float)
    Q = np.asarray(Q, dtype=float)
    if P.ndim not in (2, 3) or P.shape[1:] != Q.shape[1:] or Q.ndim != P.ndim:
        raise ConfigError(f"paths of shapes {P.shape} and {Q.shape}; expected (N, d) and (M, d) "
                          "or (N, s, d) and (M, s, d)")
    if len(P) == 0 or len(Q) == 0:
        raise ConfigError("discrete Frechet distance of an empty path")
    floor = 0.0
    if P.ndim == 3:
        # a point fixed in both paths adds the same distance c to every pair of samples, and
        # max(c, .) commutes with the recurrence: F = max(c, F of the other points)
        fixed = np.all(P == P[:1], axis=(0, 2)) & np.all(Q == Q[:1], axis=(0, 2))
        if fixed.any():
            floor = float(_ground(P[:1, fixed], Q[:1, fixed], True)[0])
            if fixed.all():
                return floor
            P, Q = P[:, ~fixed], Q[:, ~fixed]
    P, Q = _dedupe(P), _dedupe(Q)
    n, m = len(P), len(Q)
    multi = P.ndim == 3
    if n == 1 or m == 1:  # one path is a single sample: every coupling pairs it with all
        return max(floor, float(_ground(P, Q, multi).max()))
    D = None
    if n * m <= 4_000_000:  # the whole ground-distance matrix at once (<= 32 MB)
        D = np.empty((n, m))
        rows = max(1, 4_000_000 // (m * int(np.prod(P.shape[1:]))))
        for r in range(0, n, rows):
            D[r:r + rows] = _ground(P[r:r + rows, None], Q[None, :], multi)
        flat = D.ravel()  # cell (i, s - i) is flat[i (m - 1) + s]
    # Three rotating diagonals: buf[i + 1] holds c(i, s - i); index 0 is the border i = -1.
    # Diagonals s + 1 and s + 2 read diagonal s only at cells lo - 1 .. hi + 1, so the two
    # cells just outside [lo, hi] are set to inf instead of refilling the whole buffer.
    bufs = [np.full(n + 2, np.inf) for _ in range(3)]
    for s in range(n + m - 1):
        lo, hi = max(0, s - m + 1), min(n - 1, s)
        if D is not None:
            d = flat[lo * (m - 1) + s:hi * (m - 1) + s + 1:m - 1]
        else:
            d = _ground(P[lo:hi + 1], Q[s - hi:s - lo + 1][::-1], multi)
        cur, prev1, prev2 = bufs[s % 3], bufs[(s - 1) % 3], bufs[(s - 2) % 3]
        if s == 0:
            cur[1] = d[0]
        else:
            best = np.minimum(prev1[lo:hi + 1], prev1[lo + 1:hi + 2])
            np.minimum(best, prev2[lo:hi + 1], out=best)
            np.maximum(d, best, out=cur[lo + 1:hi + 2])
        cur[lo] = np.inf
        cur[hi + 2] = np.inf
    prev1 = bufs[(n + m - 2) % 3]
    return max(floor, float(prev1[n]))


# ---------------------------------------------------------------------- measures of a run
def _segment_names(model: Any) -> tuple[str, ...]:
    return tuple(getattr(model, "segment_names", None) or getattr(model, "link_names", ()))


def tip_paths(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    """The imitator's segment-tip path (K, s, 3) and that of its induced targets (K', s, 3) [m].

    The target states are the recorded ``target_state`` rows with the DOFs of ``eps_j = 0``
    taken from the recorded imitator state of the same row, repeated consecutive rows dropped
    (``K' <= K``); both go through the imitator's FK of the run (``result.fk``).
    """
    from bodymap.plots import segment_points

    a = result.arrays
    eps = result.correspondence.eps
    S_b = a["imitator_state"]
    goal = _dedupe(np.where(eps > 0, a["target_state"], S_b))
    _, tips_b = segment_points(result.imitator, S_b, result.fk)
    _, tips_t = segment_points(result.imitator, goal, result.fk)
    return tips_b, tips_t


def _path_length(P: np.ndarray) -> float:
    return float(_ground(P[1:], P[:-1], P.ndim == 3).sum()) if len(P) > 1 else 0.0


def path_fidelity(result: RunResult, segments: tuple[str, ...] = (), spacing: float = 0.005,
                  max_samples: int = 4000) -> dict[str, Any]:
    """Discrete Frechet distances [m] between the imitator's tip path and the targets'.

    Both paths are first resampled (:func:`resample`) so consecutive samples are at most
    ``spacing`` [m] apart (larger if a path would need more than ``max_samples`` samples): the
    discrete Frechet distance then approximates the continuous one to within about one spacing,
    instead of growing with the gaps between recorded steps.

    Returns:
        ``{"all": F over every segment tip [m], "per_segment": {SEG: F of that tip alone},
        "spacing_m": the spacing used}`` (``per_segment`` for the named ``segments`` that exist
        on the imitator).
    """
    tips_b, tips_t = tip_paths(result)
    longest = max(_path_length(_dedupe(tips_b)), _path_length(_dedupe(tips_t)))
    h = max(spacing, longest / max_samples)

    def frechet(P: np.ndarray, Q: np.ndarray) -> float:
        return discrete_frechet(resample(P, h), resample(Q, h))

    names = _segment_names(result.imitator)
    return {"all": frechet(tips_b, tips_t),
            "per_segment": {seg: frechet(tips_b[:, names.index(seg)], tips_t[:, names.index(seg)])
                            for seg in segments if seg in names},
            "spacing_m": h}


def subgoals_reached(imitator_states: np.ndarray, steps: np.ndarray, goals: np.ndarray,
                     eps: np.ndarray, reach_tol: float) -> np.ndarray:
    """Row at which each subgoal was first reached after it was demonstrated, or -1.

    Subgoal ``i`` (demonstrated at step ``steps[i]``, target ``goals[i]`` (m,)) is reached at
    the first row ``k >= steps[i]`` of ``imitator_states`` (K, m) with
    ``sum_j eps_j |imitator_states[k, j] - goals[i, j]| <= reach_tol`` [rad].

    Returns:
        (N,) int array of first rows, -1 where never reached.
    """
    S = np.asarray(imitator_states, dtype=float)
    steps = np.asarray(steps, dtype=int)
    goals = np.asarray(goals, dtype=float).reshape(len(steps), S.shape[1])
    K = len(S)
    first = np.full(len(steps), -1, dtype=int)
    rows = np.arange(K)
    chunk = max(1, 2_000_000 // max(1, K * S.shape[1]))
    for c in range(0, len(steps), chunk):
        g = goals[c:c + chunk]
        d = np.abs(S[None, :, :] - g[:, None, :]) @ eps  # (chunk, K)
        ok = (d <= reach_tol) & (rows[None, :] >= steps[c:c + chunk, None])
        hit = ok.any(axis=1)
        first[c:c + chunk] = np.where(hit, ok.argmax(axis=1), -1)
    return first


# ---------------------------------------------------------------------- the comparison
@dataclass
class Comparison:
    """Two runs of one scenario (reactive and memory) and what compares them.

    Attributes:
        reactive: The reactive run.
        memory: The memory run.
        summary: What ``summary.json`` holds.
    """

    reactive: RunResult
    memory: RunResult
    summary: dict[str, Any]

    @property
    def converged(self) -> bool:
        return bool(self.reactive.summary["converged"] and self.memory.summary["converged"])

    def headline(self) -> str:
        s = self.summary
        r, m = s["reactive"], s["memory"]
        x = s["memory_minus_reactive"]
        return (f"{s['scenario']}: path fidelity (Frechet) reactive {r['path_fidelity_m']:.3f} m, "
                f"memory {m['path_fidelity_m']:.3f} m; subgoals reached reactive "
                f"{r['subgoals']['reached']}/{r['subgoals']['of']}, memory "
                f"{m['subgoals']['reached']}/{m['subgoals']['of']}; steps {r['steps']} vs "
                f"{m['steps']} (memory {x['steps']:+d} steps, {x['time_s']:+.2f} s simulated, "
                f"{x['wall_time_s']:+.2f} s wall)")

    def write(self, out: str | Path, figures: bool = True) -> Path:
        """Write ``out/summary.json``, ``out/compare.png`` and ``out/reactive/``, ``out/memory/``,
        the folder as a whole (:func:`bodymap.fileio.run_folder`)."""
        with run_folder(out) as tmp:
            self.reactive.write_into(tmp / "reactive", figures=figures)
            self.memory.write_into(tmp / "memory", figures=figures)
            if figures:
                write_compare_png(self, tmp / "compare.png")
                from bodymap.view.index import write_index

                write_index(tmp, f"bodymap compare: {self.summary.get('scenario', '')}", [
                    (role, role, (f"{r.summary['steps']} steps, converged "
                                 f"{r.summary['converged']}"))
                    for role, r in (("reactive", self.reactive), ("memory", self.memory))],
                    self.headline())
            write_json(tmp / "summary.json", self.summary)
        return Path(out)


def _run_entry(res: RunResult, fidelity: dict[str, Any], first: np.ndarray,
               steps: np.ndarray) -> dict[str, Any]:
    s = res.summary
    reached = first >= 0
    lag = first[reached] - steps[reached]
    return {
        "converged": s["converged"],
        "steps": s["steps"],
        "time_s": s["steps"] * s["dt"],
        "wall_time_s": s["wall_time_s"],
        "final_metrics": {k: v["final"] for k, v in s["metrics"].items()},
        "subgoals": {
            "reached": int(reached.sum()),
            "of": len(first),
            "never_reached_steps": steps[~reached].tolist()[:1000],
            "lag_steps": {"mean": float(lag.mean()) if lag.size else None,
                          "max": int(lag.max()) if lag.size else None},
        },
        "path_fidelity_m": fidelity["all"],
        "path_fidelity_per_segment_m": fidelity["per_segment"],
        "path_fidelity_spacing_m": fidelity["spacing_m"],
        "tip_path_length_m": s.get("tip_path_length_m", {}),
    }


def compare_runs(reactive: RunResult, memory: RunResult, source: SubgoalMemory,
                 tracked: tuple[str, ...] = (), name: str = "",
                 options: dict[str, Any] | None = None) -> Comparison:
    """Measure two finished runs of one demonstration (``source`` is the memory of the second)."""
    steps = np.array(source.stats.stored_steps, dtype=int)
    targets = memory.arrays["target_state"]
    goals = targets[steps] if len(steps) else np.zeros((0, targets.shape[1]))
    eps = memory.correspondence.eps
    entries = {}
    for role, res in (("reactive", reactive), ("memory", memory)):
        first = subgoals_reached(res.arrays["imitator_state"], steps, goals, eps, source.reach_tol)
        entries[role] = _run_entry(res, path_fidelity(res, tracked), first, steps)
    st = source.stats
    entries["memory"]["memory_own_count"] = {
        "reached": st.reached, "of": st.stored - len(st.dropped_steps),
        "dropped": len(st.dropped_steps),
        "counted": "subgoals the memory popped in order (within reach_tol; the final one "
                   "within the run's tol), out of those it kept",
    }
    r, m = entries["reactive"], entries["memory"]
    summary: dict[str, Any] = {
        "scenario": name,
        "options": options or {},
        "controller": memory.summary["controller"],
        "world": memory.summary["world"],
        "mapping": memory.summary["mapping"],
        "fk": memory.fk,
        "dt": memory.summary["dt"],
        "demonstration_steps": memory.summary["demonstration_steps"],
        "memory_settings": source.summary(),
        "reach_tol": source.reach_tol,
        "definitions": {
            "subgoals_reached": REACHED_COUNT,
            "path_fidelity_m": FIDELITY_MEASURE,
            "steps": "control steps until the run ended (converged: the final subgoal within "
                     "tol; else the step cap); time_s = steps x dt (simulated)",
        },
        "reactive": r,
        "memory": m,
        "memory_minus_reactive": {
            "steps": m["steps"] - r["steps"],
            "time_s": m["time_s"] - r["time_s"],
            "wall_time_s": m["wall_time_s"] - r["wall_time_s"],
        },
        "path_fidelity_ratio_memory_over_reactive": (
            m["path_fidelity_m"] / r["path_fidelity_m"] if r["path_fidelity_m"] > 0 else None),
    }
    return Comparison(reactive, memory, summary)


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr)


def _json_safe(v: Any) -> Any:
    """``v`` with infinite floats as ``"inf"`` (JSON has none), nested dicts and lists too."""
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def compare_scenario(name: str, options: Any = None, memory: SubgoalMemory | None = None,
                     progress: Callable[[int, int], None] | None = None,
                     log: Callable[[str], None] | None = _stderr) -> Comparison:
    """Run scenario ``name`` reactively and with a subgoal memory, and compare the two.

    Both runs go through :func:`bodymap.report.run_scenario` with the same options, so any
    controller and world it supports (``RunOptions(controller=..., world=...)``) is compared
    the same way. A video path (``options.world.video``) gets the run's role appended to its
    stem (``run-reactive.mp4``, ``run-memory.mp4``).

    Args:
        name: Scenario name.
        options: A :class:`~bodymap.run.options.RunOptions` (default: the scenario's defaults).
        memory: The memory of the second run (default ``SubgoalMemory()``: every step).
        progress: Passed to each run (``progress(step, max_steps)``).
        log: Called with one line per run on the way (default: stderr; ``None``: silent).
    """
    from bodymap.report import run_scenario
    from bodymap.run.options import RunOptions
    from bodymap.scenarios import get_scenario

    sc = get_scenario(name)
    opt = options or RunOptions()
    memory = memory if memory is not None else SubgoalMemory()
    if not isinstance(memory, SubgoalMemory):
        raise ConfigError(f"memory={memory!r}; expected a SubgoalMemory")
    runs = {}
    for k, (role, source) in enumerate((("reactive", ReactiveSubgoals()), ("memory", memory)), 1):
        t0 = time.perf_counter()
        run_opt = opt
        if opt.world.video:  # one video per run: NAME-reactive.mp4, NAME-memory.mp4
            v = Path(opt.world.video)
            run_opt = dataclasses.replace(opt, world=dataclasses.replace(
                opt.world, video=str(v.with_name(f"{v.stem}-{role}{v.suffix}"))))
        runs[role] = res = run_scenario(name, run_opt, subgoals=source, progress=progress)
        if log:
            log(f"[{k}/2] {name} {role}: {res.summary['steps']} steps, converged="
                f"{res.summary['converged']} ({time.perf_counter() - t0:.1f} s)")
    t0 = time.perf_counter()
    options_used = _json_safe(dataclasses.asdict(opt))
    cmp = compare_runs(runs["reactive"], runs["memory"], memory, sc.tracked, name, options_used)
    if log:
        log(f"measures: {time.perf_counter() - t0:.1f} s")
    return cmp


# ---------------------------------------------------------------------- the figure
def write_compare_png(cmp: Comparison, path: str | Path, max_samples: int = 400) -> None:
    """Reactive and memory imitator side by side in 3-D, each with its induced-target tip path.

    Solid: the imitator's tip traces; dashed blue: the tips under the induced targets (the same
    in both panels); light/black: the start and end poses. Both panels share their axes.
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from bodymap.plots import segment_points

    panels = []
    for role, res in (("reactive", cmp.reactive), ("memory", cmp.memory)):
        K = len(res.arrays["t"])
        sel = np.unique(np.linspace(0, K - 1, min(K, max_samples)).astype(int))
        tips_b, tips_t = tip_paths(res)
        ends = segment_points(res.imitator, res.arrays["imitator_state"][[0, -1]], res.fk)
        panels.append((role, res, tips_b[sel], tips_t, ends))
    pts = np.concatenate([np.concatenate([b.reshape(-1, 3), t.reshape(-1, 3)])
                          for _, _, b, t, _ in panels])
    lo, hi = pts.min(0), pts.max(0)
    c, r = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-3)
    fig = plt.figure(figsize=(10, 5))
    for n, (role, res, tb, tt, (base, tips_end)) in enumerate(panels):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        moving = [j for j in range(tb.shape[1])
                  if max(np.ptp(tb[:, j], axis=0).max(), np.ptp(tt[:, j], axis=0).max()) > 1e-6]
        for j in moving:
            ax.plot(*tt[:, j].T, color="tab:blue", lw=1.0, ls="--", alpha=0.8)
            ax.plot(*tb[:, j].T, color="0.35", lw=1.0)
        for pose, color, lw in ((0, "0.75", 2.0), (1, "k", 2.5)):
            for b, t in zip(base[pose], tips_end[pose]):
                if np.any(b != t):
                    ax.plot(*zip(b, t), color=color, lw=lw, solid_capstyle="round")
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=15, azim=25)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        e = cmp.summary[role]
        ax.set_title(f"{role}: Frechet {e['path_fidelity_m']:.3f} m, {e['steps']} steps, "
                     f"subgoals {e['subgoals']['reached']}/{e['subgoals']['of']}", fontsize=9)
    fig.suptitle(f"{cmp.summary['scenario']}: imitator tip traces (solid) vs induced-target tip "
                 f"paths (dashed), {cmp.reactive.fk} FK", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_with(path, lambda fh: fh.write(buf.getvalue()))


__all__ = [
    "FIDELITY_MEASURE",
    "REACHED_COUNT",
    "Comparison",
    "compare_runs",
    "compare_scenario",
    "discrete_frechet",
    "path_fidelity",
    "resample",
    "subgoals_reached",
    "tip_paths",
    "write_compare_png",
]
