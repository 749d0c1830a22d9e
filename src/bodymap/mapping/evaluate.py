"""Maps compared on the same clips: every metric a run records, one table and one figure.

:func:`compare_maps` retargets each clip with each map onto one robot (one
:class:`~bodymap.retarget.Retargeter` per map, in memory) and reads each run's summary
**generically** (:func:`run_metrics`): every ``metrics.NAME.{final,max}`` (the induced
state and action metrics, and the effect metrics when the run has them), every number of a
``quality`` section when present (skating, floating, penetration, self-collision, limit
saturation: whatever the installed bodymap records), and the retargeting's tracking error,
joint-limit violations, tilt and fall. :func:`metrics_table` prints them, a metric per row
and a map per column (means over the clips); :func:`metrics_figure` draws them.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["MapRuns", "compare_maps", "load_clip", "metrics_figure", "metrics_table",
           "run_metrics", "short_clip"]

#: Metrics where higher is better (every other one: lower is better).
HIGHER_IS_BETTER = ("finished",)


def _flatten(prefix: str, d: Any, out: dict[str, float]) -> None:
    if isinstance(d, bool):
        out[prefix] = float(d)
    elif isinstance(d, (int, float)):
        if math.isfinite(float(d)):
            out[prefix] = float(d)
    elif isinstance(d, Mapping):
        for k, v in d.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)


def run_metrics(summary: Mapping[str, Any], arrays: Mapping[str, Any] | None = None
                ) -> dict[str, float]:
    """The numbers of one run's ``summary.json`` worth comparing (module doc), flat:
    ``metric.relative_state.final``, ``quality.skating...``, ``tracking.rms_error_rad``,
    ``limits.violations``, ``balance.max_tilt_deg``, ``balance.fell``, ``finished``; with
    the run's trace ``arrays``, also ``metric.NAME.mean`` of every ``metric_NAME`` series."""
    out: dict[str, float] = {}
    for name, v in (summary.get("metrics") or {}).items():
        _flatten(f"metric.{name}", v, out)
        series = None if arrays is None else arrays.get(f"metric_{name}")
        if series is not None and np.size(series):
            out[f"metric.{name}.mean"] = float(np.mean(series))
    if isinstance(summary.get("quality"), Mapping):
        _flatten("quality", summary["quality"], out)
    r = summary.get("retarget") or {}
    if isinstance(r.get("quality"), Mapping):
        _flatten("quality", r["quality"], out)
    tr = r.get("tracking") or {}
    for k in ("rms_error_rad", "max_error_rad"):
        if tr.get(k) is not None:
            out[f"tracking.{k}"] = float(tr[k])
    lim = r.get("joint_limits") or {}
    if "violations" in lim:
        out["limits.violations"] = float(lim["violations"])
    bal = r.get("balance") or {}
    for k in ("max_tilt_deg", "min_base_height_m"):
        if bal.get(k) is not None:
            out[f"balance.{k}"] = float(bal[k])
    if "fell" in bal:
        out["balance.fell"] = float(bool(bal["fell"]))
    if "finished_clip" in r:
        out["finished"] = float(bool(r["finished_clip"]))
    return out


def load_clip(spec: str | os.PathLike[str]) -> Any:
    """A motion clip by path or by the name of a clip shipped with pybullet_data."""
    from bodymap.retarget import read_motion

    return read_motion(spec)


def short_clip(clip: Any, seconds: float | None) -> Any:
    """The first ``seconds`` [s] of a clip (all of it when None or longer)."""
    if seconds is None:
        return clip
    t = np.asarray(clip.times)
    k = int(np.searchsorted(t, t[0] + seconds, side="right"))
    k = max(2, min(len(t), k))
    if k == len(t):
        return clip
    return dataclasses.replace(clip, positions=clip.positions[:k], times=clip.times[:k],
                               loop=False)


@dataclass(frozen=True)
class MapRuns:
    """One map's runs: its label and, per clip, the flat metrics (:func:`run_metrics`)."""

    label: str
    source: str
    runs: dict[str, dict[str, float]]

    def mean(self) -> dict[str, float]:
        """Each metric's mean over the clips that have it."""
        keys = dict.fromkeys(k for r in self.runs.values() for k in r)
        return {k: float(np.mean([r[k] for r in self.runs.values() if k in r])) for k in keys}


def _effects_of(spec: str) -> tuple[Any, ...]:
    from bodymap.retarget.maps import _map_file, _read_map_file

    return tuple(_read_map_file(_map_file(spec), None, None).effects)


def compare_maps(robot: str, maps: Sequence[str], motions: Sequence[str], options: Any = None,
                 *, seconds: float | None = None, effects_from: str | None = None,
                 progress: Callable[[str], None] | None = None) -> list[MapRuns]:
    """Retarget every clip with every map onto ``robot`` (module doc).

    Args:
        robot: A robot name or URDF path (:func:`bodymap.robots.load_imitator`).
        maps: Map files or ready-made map names.
        motions: Motion files or the names of clips shipped with pybullet_data.
        options: :class:`~bodymap.run.options.RunOptions` (default: the kinematic world, the
            QP, balance on for a free robot).
        seconds: Use only the first ``seconds`` of each clip.
        effects_from: A map whose ``[[effects]]`` table every map without one is measured
            with, so that their effect errors compare (default: the first map that has one;
            ``""``: none lent).
        progress: Called with a line per finished run.
    """
    from bodymap.retarget import Retargeter

    opt = options if options is not None else default_options()
    clips = [(Path(str(m)).name, short_clip(load_clip(m), seconds)) for m in motions]
    out = []
    labels = _labels(maps)
    lent: tuple[Any, ...] = ()
    if effects_from is None:
        lent = next((e for e in map(_effects_of, maps) if e), ())
    elif effects_from:
        lent = _effects_of(effects_from)
    for spec, label in zip(maps, labels):
        mapping: Any = spec
        if lent and not _effects_of(spec):
            mapping = _lend(robot, spec, lent, opt)
            if progress is not None:
                progress(f"{label}: measured with the effect pairs of another map (it has none)")
        rt = Retargeter(robot, mapping, opt)
        runs = {}
        for name, clip in clips:
            r = rt.run(clip)
            runs[name] = run_metrics(r.summary, r.run.arrays)
            if progress is not None:
                progress(f"{label} on {name}: " + _brief(runs[name]))
        out.append(MapRuns(label, str(rt.map_source), runs))
    return out


def _lend(robot: str, spec: str, effects: tuple[Any, ...], opt: Any) -> Any:
    """Map ``spec`` with ``effects`` (its own ``[robot]`` table then does not apply)."""
    from bodymap.correspondence import Correspondence
    from bodymap.retarget.maps import _map_file, _read_map_file

    C = _read_map_file(_map_file(spec), None, None)
    return Correspondence(C.matrix, C.rows, C.columns, C.demonstrator, C.imitator, C.name,
                          C.offset, effects)


def default_options(world: str = "kinematic", free_base: bool | None = None) -> Any:
    """The QP with balance (on for a free robot) in ``world``; ``free_base`` stands the robot
    free (default: a named robot's own; a robot given by its URDF path is fixed)."""
    from bodymap.run.options import RunOptions, WorldOptions

    return RunOptions(world=WorldOptions(world, free_base=free_base), controller="qp")


def _labels(maps: Sequence[str]) -> list[str]:
    labels = [Path(str(m)).stem for m in maps]
    seen: dict[str, int] = {}
    out = []
    for lb in labels:
        seen[lb] = seen.get(lb, 0) + 1
        out.append(lb if seen[lb] == 1 else f"{lb}#{seen[lb]}")
    return out


def _brief(m: Mapping[str, float]) -> str:
    parts = []
    for k, what in (("metric.relative_state.final", "rel"), ("metric.effect.final", "effect"),
                    ("tracking.rms_error_rad", "rms"), ("balance.max_tilt_deg", "tilt")):
        if k in m:
            parts.append(f"{what} {m[k]:.3g}")
    if m.get("balance.fell"):
        parts.append("FELL")
    return ", ".join(parts)


def metrics_table(results: Sequence[MapRuns]) -> str:
    """A text table: a metric per row, a map per column (means over the clips), the best
    value of each row marked ``*`` (lower is better but for ``finished``)."""
    means = [r.mean() for r in results]
    keys = list(dict.fromkeys(k for m in means for k in m))
    head = ["metric", *[r.label for r in results]]
    rows = []
    for k in keys:
        vals = [m.get(k) for m in means]
        have = [v for v in vals if v is not None]
        best = (max(have) if k in HIGHER_IS_BETTER else min(have)) if have else None
        cells = [("-" if v is None else f"{v:.4g}") + ("*" if v is not None and len(have) > 1
                                                      and v == best else "") for v in vals]
        rows.append([k, *cells])
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    line = "  ".join(h.ljust(w) for h, w in zip(head, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    clips = sorted({c for r in results for c in r.runs})
    out.append(f"(means over {len(clips)} clip{'s' if len(clips) != 1 else ''}: "
               f"{', '.join(clips)}; * best)")
    return "\n".join(out)


def metrics_figure(results: Sequence[MapRuns], path: str | os.PathLike[str]) -> Path:
    """A bar chart per metric (a bar per map, the clips' mean) into ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bodymap.fileio import write_with

    means = [r.mean() for r in results]
    keys = list(dict.fromkeys(k for m in means for k in m))
    n = max(1, len(keys))
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), squeeze=False)
    for ax, k in zip(axes.ravel(), keys):
        vals = [m.get(k, np.nan) for m in means]
        ax.bar(range(len(vals)), vals, color=[f"C{i}" for i in range(len(vals))])
        ax.set_title(k, fontsize=8)
        ax.set_xticks(range(len(vals)))
        ax.set_xticklabels([r.label for r in results], rotation=30, ha="right", fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
    for ax in axes.ravel()[len(keys):]:
        ax.axis("off")
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    p = Path(path)
    data = buf.getvalue()
    write_with(p, lambda f: f.write(data))
    return p
