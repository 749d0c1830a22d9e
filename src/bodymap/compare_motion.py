"""Memory versus reactive retargeting of one motion clip onto one robot
(``bodymap compare MOTION --robot ROBOT``).

The same clip, robot, map, controller and world, retargeted once reactively (the paper's
immediate imitation) and once with a :class:`~bodymap.subgoals.SubgoalMemory` per
granularity asked for (``every``, ``keypoints``, ``end``), each into its own run folder,
then measured the same way (``compare.json``):

* **Path fidelity** per effect point [m]: the discrete Frechet distance
  (:func:`bodymap.compare.discrete_frechet`) between the robot's point path and the scaled
  demonstrator's, in the root frame (:mod:`bodymap.point_paths`: the map's ``[[effects]]``
  pairs, else the robot's hands and feet paired with the demonstrator's hands and ankles),
  and beside it against the *mapped* path (the frames under the induced joint targets: what
  the map asks, without the map's own error). Both paths are resampled to at most 5 mm
  between samples first (:func:`bodymap.compare.resample`). The Frechet distance re-times
  freely, so a run that lags but traces the whole path scores near 0 and one that cuts a
  loop short scores about the size of the shortcut; ``mean_m`` over the points is the
  headline.
* **Subgoals reached**: every clip frame's induced target (the mapped DOFs clipped to the
  joint limits) counts as reached if the robot came within ``reach_tol`` of it (induced L1,
  eq. 5) at some row at or after that frame: during the clip (``during_clip``) and by the
  end of the run (``by_end``).
* **Time**: control steps, simulated seconds, seconds beyond the clip's end, wall time.
* **Metrics**: final and largest of every induced metric the run recorded; tracking, joint
  limits and balance (fell or not) from the run's ``retarget`` summary.
* **Impersistence**: the share of (step, mapped DOF) pairs of the clip at the velocity
  bound (``velocity_saturated``) and the subgoal's lag behind the clip (``subgoal_lead``).
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.compare import _json_safe, discrete_frechet, resample, subgoals_reached
from bodymap.errors import ConfigError
from bodymap.fileio import run_folder, write_json
from bodymap.point_paths import SOURCES, PointPaths, point_paths, with_default_pairs
from bodymap.run.options import GRANULARITIES, RunOptions, SubgoalOptions

#: Largest gap [m] between path samples before the Frechet distance is taken.
SPACING = 0.005
#: At most this many samples per path (the spacing grows for longer paths).
MAX_SAMPLES = 3000

DEFINITIONS = {
    "path_fidelity_m": "per effect point, the discrete Frechet distance [m] between the "
                       "robot's path and the scaled demonstrator's (effect_target), both in "
                       "the root frame, the demonstrator's prefixed with the robot's start, "
                       "both resampled to at most spacing_m between samples; mean_m and "
                       "max_m over the points",
    "path_fidelity_to_mapped_m": "the same against the mapped path: the robot's frames "
                                 "under the induced joint targets (mapped DOFs clipped to "
                                 "the joint limits), what the map asks of the joints",
    "subgoals": "each clip frame's induced target (mapped DOFs clipped to the joint limits) "
                "is reached if sum_j eps_j |S_b_j(k) - g_j| <= reach_tol at some row k at or "
                "after its frame: during_clip (k within the clip) and by_end",
    "time": "steps = control steps of the run, time_s = steps x dt (simulated), "
            "beyond_clip_s = time after the clip's last frame",
    "impersistence": "saturated_share: share of (step of the clip, mapped DOF) pairs whose "
                     "command moved the DOF by its per-step velocity bound "
                     "(trace velocity_saturated); subgoal_lead_rad: sum_j eps_j |target_j - "
                     "subgoal_j| (trace subgoal_lead), how far the clip ran ahead of the "
                     "subgoal pursued",
    "ratio": "reactive_over_memory: the reactive run's mean path fidelity over each memory "
             "run's (> 1: the memory follows the path more closely)",
}


def variant_names(granularities: Sequence[str]) -> tuple[str, ...]:
    """``("reactive", "memory-<g>", ...)`` for the granularities asked (each once)."""
    seen = tuple(dict.fromkeys(granularities))
    bad = [g for g in seen if g not in GRANULARITIES]
    if bad or not seen:
        raise ConfigError(f"--granularity {','.join(granularities)!r}: expected one or more of "
                          f"{', '.join(GRANULARITIES)}, comma-separated")
    return ("reactive", *(f"memory-{g}" for g in seen))


def frechet_per_point(paths: PointPaths, spacing: float = SPACING,
                      max_samples: int = MAX_SAMPLES, against: str = "reference"
                      ) -> dict[str, float]:
    """The discrete Frechet distance [m] of each point's robot path against its reference
    (``against="mapped"``: its mapped path), both resampled
    (:func:`bodymap.compare.resample`) to at most ``spacing`` between samples (more if a path
    would need more than ``max_samples``)."""
    ref = paths.reference if against == "reference" else paths.mapped
    out: dict[str, float] = {}
    if ref is None:
        return out
    for i, name in enumerate(paths.names):
        P, Q = paths.robot[:, i], ref[:, i]
        longest = max(float(np.linalg.norm(np.diff(X, axis=0), axis=1).sum()) for X in (P, Q))
        h = max(spacing, longest / max_samples)
        out[name] = discrete_frechet(resample(P, h), resample(Q, h))
    return out


def _stats(x: np.ndarray) -> dict[str, float | None]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return ({"mean": float(x.mean()), "max": float(x.max())} if x.size
            else {"mean": None, "max": None})


def _fidelity(frechet: dict[str, float] | None) -> dict[str, Any] | None:
    if not frechet:
        return None
    return {"per_point": frechet, "mean_m": float(np.mean(list(frechet.values()))),
            "max_m": float(np.max(list(frechet.values())))}


def measure(r: Any, reach_tol: float, frechet: dict[str, float] | None,
            to_mapped: dict[str, float] | None = None, note: str | None = None
            ) -> dict[str, Any]:
    """One run's entry of ``compare.json`` (module doc)."""
    s = r.summary
    rs = s["retarget"]
    a = r.run.arrays
    im = r.imitator
    eps = r.run.correspondence.eps
    T = s["demonstration_steps"]
    dt = s["dt"]
    K = len(a["t"])
    clip_rows = slice(1, min(T, K))
    goals = np.clip(np.where(eps > 0, a["target_state"][:min(T, K)], 0.0), im.lower, im.upper)
    frames = np.arange(len(goals))
    S = a["imitator_state"]
    during = subgoals_reached(S[:min(T, K)], frames, goals, eps, reach_tol)
    by_end = subgoals_reached(S, frames, goals, eps, reach_tol)
    mapped = eps > 0
    sat = a["velocity_saturated"][clip_rows][:, mapped]
    bal = rs.get("balance", {})
    entry: dict[str, Any] = {
        "converged": s["converged"],
        "finished_clip": rs["finished_clip"],
        "steps": s["steps"],
        "time_s": s["steps"] * dt,
        "beyond_clip_s": max(0, s["steps"] - (T - 1)) * dt,
        "wall_time_s": s["wall_time_s"],
        "subgoals": {"of": len(frames), "during_clip": int((during >= 0).sum()),
                     "by_end": int((by_end >= 0).sum())},
        "path_fidelity_m": _fidelity(frechet),
        "path_fidelity_to_mapped_m": _fidelity(to_mapped),
        "metrics": s["metrics"],
        "tracking_rms_rad": rs["tracking"]["rms_error_rad"],
        "joint_limits_held": rs["joint_limits"]["held"],
        "fell": bal.get("fell"),
        "max_tilt_deg": bal.get("max_tilt_deg"),
        "impersistence": {
            "saturated_share": float(sat.mean()) if sat.size else 0.0,
            "steps_with_a_saturated_dof": int(sat.any(axis=1).sum()),
            "subgoal_lead_rad": _stats(a["subgoal_lead"]),
        },
        "subgoal_source": s["subgoals"],
    }
    if note:
        entry["path_fidelity_note"] = note
    return entry


@dataclass
class ClipComparison:
    """The runs of one clip (``"reactive"``, ``"memory-<granularity>"``) and their measures.

    Attributes:
        runs: Each variant's :class:`~bodymap.retarget.files.Retargeting`.
        paths: Each variant's effect-point paths (None where there are none).
        summary: What ``compare.json`` holds.
    """

    runs: dict[str, Any]
    paths: dict[str, PointPaths | None]
    summary: dict[str, Any]

    def headline(self) -> str:
        s = self.summary
        parts = []
        for name, e in s["variants"].items():
            pf = e["path_fidelity_m"]
            f = "n/a" if pf is None else f"{pf['mean_m']:.3f} m"
            fell = " FELL" if e["fell"] else ""
            parts.append(f"{name} {f} ({e['steps']} steps{fell})")
        return f"{s['motion']} -> {s['robot']}: path fidelity (Frechet, mean) " + ", ".join(parts)

    @property
    def ok(self) -> bool:
        """Every run finished the clip without a fall."""
        return all(e["finished_clip"] and not e["fell"] for e in self.summary["variants"].values())

    def write(self, out: str | os.PathLike[str], figures: bool = True) -> Path:
        """``out/<variant>/`` (each a retargeting's run folder), ``out/compare.json`` and
        ``out/compare.png``, the folder as a whole (:func:`bodymap.fileio.run_folder`)."""
        with run_folder(out) as tmp:
            for name, r in self.runs.items():
                r.write_into(tmp / name, figures=figures)
            if figures and any(p is not None for p in self.paths.values()):
                from bodymap.compare_figure import write_clip_compare_png

                write_clip_compare_png(self, tmp / "compare.png")
            write_json(tmp / "compare.json", self.summary)
        return Path(out)


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr)


def _with_video(opt: RunOptions, role: str) -> RunOptions:
    if not opt.world.video:
        return opt
    v = Path(opt.world.video)
    return dataclasses.replace(opt, world=dataclasses.replace(
        opt.world, video=str(v.with_name(f"{v.stem}-{role}{v.suffix}"))))


def compare_motion(motion: str | os.PathLike[str], robot: Any, mapping: Any = None,
                   options: RunOptions | None = None, memory: SubgoalOptions | None = None,
                   granularities: Sequence[str] = ("every",), *, settle: float | None = None,
                   progress: Callable[[int, int], None] | None = None,
                   log: Callable[[str], None] | None = _stderr) -> ClipComparison:
    """Retarget ``motion`` onto ``robot`` reactively and with a memory per granularity, and
    compare the runs (module doc).

    Args:
        motion: A motion file or the name of a clip shipped with pybullet_data (or a
            :class:`~bodymap.motion.skeleton.MotionClip`).
        robot, mapping, options: As :class:`~bodymap.retarget.Retargeter`'s.
        memory: The memory's options (``every``, ``threshold``, ``reach_tol``,
            ``memory_size``, ``deferred``); its ``kind`` and ``granularity`` are ignored.
        granularities: One memory run per granularity (``every``, ``keypoints``, ``end``).
        settle: As :class:`~bodymap.retarget.Retargeter`'s (default: 1 s reactive, until done
            with a memory).
        log: Called with one line per run (default stderr; None: silent).
    """
    from bodymap.retarget import Retargeter
    from bodymap.run.factory import make_subgoals

    opt = options or RunOptions()
    mem = memory or SubgoalOptions()
    names = variant_names(granularities)
    rt = Retargeter(robot, mapping, opt, settle=settle)
    # the hands and feet as effect pairs where the map has none (recorded; with the QP's
    # effect weight at 0, the default, they change nothing of the motion)
    source = "effects" if rt.correspondence.effects else "default"
    rt.correspondence = with_default_pairs(rt.correspondence, rt.demonstrator, rt.imitator)
    runs: dict[str, Any] = {}
    for k, name in enumerate(names, 1):
        t0 = time.perf_counter()
        subgoals = None if name == "reactive" else make_subgoals(dataclasses.replace(
            mem, kind="memory", granularity=name.split("-", 1)[1]))
        if _with_video(opt, name) is not opt:
            rt.options = _with_video(opt, name)
        runs[name] = r = rt.run(motion, subgoals, progress=progress)
        rt.options = opt
        if log:
            log(f"[{k}/{len(names)}] {name}: {r.summary['steps']} steps, converged="
                f"{r.summary['converged']} ({time.perf_counter() - t0:.1f} s)")
    return measure_runs(runs, motion, mem.reach_tol, opt, source)


def measure_runs(runs: dict[str, Any], motion: Any, reach_tol: float,
                 options: RunOptions, source: str = "effects") -> ClipComparison:
    """Measure finished runs of one clip (``runs``: variant name -> Retargeting; ``source``:
    where the effect pairs came from, :data:`bodymap.point_paths.SOURCES`)."""
    paths: dict[str, PointPaths | None] = {}
    variants: dict[str, Any] = {}
    for name, r in runs.items():
        note = to_mapped = None
        try:
            paths[name] = p = point_paths(r, source)
            frechet = frechet_per_point(p)
            to_mapped = frechet_per_point(p, against="mapped")
        except ConfigError as e:
            paths[name], frechet, note = None, None, str(e)
        variants[name] = measure(r, reach_tol, frechet, to_mapped, note)
    first = next(iter(runs.values()))
    if all(p is None for p in paths.values()):
        source = None
    ratios = _ratios(variants, "path_fidelity_m")
    ratios_mapped = _ratios(variants, "path_fidelity_to_mapped_m")
    s = first.summary
    summary = {
        "format": "bodymap-compare-motion/1",
        "motion": str(getattr(motion, "source", None) or Path(os.fspath(motion)).name),
        "robot": first.imitator.name,
        "map": first.map_source,
        "controller": s["controller"]["controller"],
        "world": s["world"],
        "dt": s["dt"],
        "clip_steps": s["demonstration_steps"],
        "clip_s": (s["demonstration_steps"] - 1) * s["dt"],
        "reach_tol": reach_tol,
        "points": None if source is None else list(next(
            p for p in paths.values() if p is not None).names),
        "points_source": None if source is None else {"source": source,
                                                      "definition": SOURCES[source]},
        "spacing_m": SPACING,
        "definitions": DEFINITIONS,
        "options": _json_safe(dataclasses.asdict(options)),
        "variants": variants,
        "path_fidelity_ratio_reactive_over_memory": ratios,
        "path_fidelity_to_mapped_ratio_reactive_over_memory": ratios_mapped,
    }
    return ClipComparison(runs, paths, _json_safe(summary))


def _ratios(variants: dict[str, Any], key: str) -> dict[str, float | None]:
    """The reactive run's mean ``key`` over each memory run's."""
    out: dict[str, float | None] = {}
    react = variants.get("reactive", {}).get(key)
    for name, e in variants.items():
        if name != "reactive" and react is not None and e[key] is not None:
            m = e[key]["mean_m"]
            out[name] = react["mean_m"] / m if m > 0 else (math.inf if react["mean_m"] > 0
                                                          else None)
    return out


__all__ = ["DEFINITIONS", "MAX_SAMPLES", "SPACING", "ClipComparison", "compare_motion",
           "frechet_per_point", "measure", "measure_runs", "variant_names"]
