"""The figure of a clip comparison (``compare.png``): the effect points' paths, reactive
against memory against the demonstration, seen from the top and from the side, and where
impersistence happened (DOFs at their velocity bound, the subgoal's lag) over time."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.fileio import write_with

#: At most this many points get a row of path panels (the longest demonstrated paths).
MAX_POINTS = 4
_COLORS = {"reactive": "tab:red", "memory-every": "tab:blue", "memory-keypoints": "tab:green",
           "memory-end": "tab:purple"}


def _path_length(P: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0


def chosen_points(paths: Any, at_most: int = MAX_POINTS) -> list[int]:
    """Indices of the points drawn: the ``at_most`` longest demonstrated paths, in order."""
    lengths = [_path_length(paths.reference[:, i]) for i in range(len(paths.names))]
    best = sorted(np.argsort(lengths)[::-1][:at_most].tolist())
    return best


def write_clip_compare_png(cmp: Any, path: str | Path) -> None:
    """Draw ``cmp`` (a :class:`~bodymap.compare_motion.ClipComparison`) into ``path``.

    One row per effect point (at most :data:`MAX_POINTS`): left the top view (x, y), right
    the side view (x, z), the robot's root frame [m]; black dashed: the scaled demonstrator
    (the clip's frames of the reactive run), grey dotted: the frames under the mapped joint
    targets, one colour per run. Last row: left, the number
    of mapped DOFs at their velocity bound per step; right, the subgoal's lag behind the clip
    [rad]; the clip's end dotted.
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    runs = {k: p for k, p in cmp.paths.items() if p is not None}
    ref_name = "reactive" if "reactive" in runs else next(iter(runs))
    ref = runs[ref_name]
    T = cmp.summary["clip_steps"]
    points = chosen_points(ref)
    n = len(points)
    fig, axes = plt.subplots(n + 1, 2, figsize=(10, 3.1 * (n + 1)), squeeze=False)
    variants = cmp.summary["variants"]
    for row, i in enumerate(points):
        demo = ref.reference[1:T + 1, i]  # the clip's frames (row 0 is the robot's start)
        mapped = None if ref.mapped is None else ref.mapped[1:T + 1, i]
        for col, (a, b, view) in enumerate(((0, 1, "top"), (0, 2, "side"))):
            ax = axes[row, col]
            for name, p in runs.items():
                pf = variants[name]["path_fidelity_m"]
                pm = variants[name]["path_fidelity_to_mapped_m"]
                label = name
                if pf and pm:
                    label = (f"{name}: {pf['per_point'][p.names[i]]:.3f} | "
                             f"{pm['per_point'][p.names[i]]:.3f} m")
                ax.plot(p.robot[:, i, a], p.robot[:, i, b], color=_COLORS.get(name, "0.4"),
                        lw=1.2, label=label)
            ax.plot(demo[:, a], demo[:, b], color="k", ls="--", lw=1.2,
                    label="demonstration (scaled)")
            if mapped is not None:
                ax.plot(mapped[:, a], mapped[:, b], color="0.5", ls=":", lw=1.0,
                        label="mapped joint targets")
            ax.plot(*ref.robot[0, i, [a, b]], "o", color="0.3", ms=4)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]" if view == "top" else "z [m]")
            ax.set_title(f"{ref.names[i]}: {view} view", fontsize=9)
            if col == 0:
                ax.legend(fontsize=7, loc="best", title="Frechet: to demonstration | mapped",
                          title_fontsize=7)
    ax_sat, ax_lead = axes[n, 0], axes[n, 1]
    for name, r in cmp.runs.items():
        a = r.run.arrays
        eps = r.run.correspondence.eps
        t = a["t"]
        color = _COLORS.get(name, "0.4")
        ax_sat.step(t, a["velocity_saturated"][:, eps > 0].sum(axis=1), where="post",
                    color=color, lw=0.9, label=name)
        ax_lead.plot(t, a["subgoal_lead"], color=color, lw=0.9, label=name)
    clip_end = (T - 1) * cmp.summary["dt"]
    for ax, ylabel in ((ax_sat, "mapped DOFs at the velocity bound"),
                       (ax_lead, "subgoal lag behind the clip [rad]")):
        ax.axvline(clip_end, color="k", ls=":", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.legend(fontsize=7)
    ax_sat.set_title("where impersistence happens (dotted: the clip's end)", fontsize=9)
    fig.suptitle(f"{cmp.summary['motion']} -> {cmp.summary['robot']} "
                 f"({cmp.summary['world']}, {cmp.summary['controller']}): effect-point paths "
                 "in the root frame",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / (3.1 * (n + 1))))  # 0.35 in for the title
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_with(path, lambda fh: fh.write(buf.getvalue()))


__all__ = ["MAX_POINTS", "chosen_points", "write_clip_compare_png"]
