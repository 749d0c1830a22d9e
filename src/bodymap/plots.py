"""Figures of a run: metric panels (as Figs. 8-15) and 3-D traces (as Figs. 4-7)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.fileio import write_with


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str | Path, dpi: int = 110) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    _pyplot().close(fig)
    write_with(path, lambda fh: fh.write(buf.getvalue()))


def write_metrics_png(result: Any, path: str | Path) -> None:
    """Three stacked panels: absolute-state, relative-state and action metric per time step."""
    plt = _pyplot()
    a = result.arrays
    steps = np.arange(len(a["t"]))
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 6.4), sharex=True)
    for ax, key, label in zip(axes, ("absolute_state", "relative_state", "action"),
                              ("absolute state", "relative state", "action")):
        ax.plot(steps, a[f"metric_{key}"], color="k", lw=1.2)
        ax.set_ylabel(f"{label}\nmetric [rad]")
        ax.grid(alpha=0.3)
    T = result.summary.get("demonstration_steps")
    if T:
        for ax in axes:
            ax.axvline(T - 1, color="0.6", ls="--", lw=0.8)
    axes[0].set_title(f"{result.summary.get('scenario') or result.correspondence.name}: "
                      "induced metrics (dashed: end of demonstration)", fontsize=9)
    axes[-1].set_xlabel("time step")
    fig.tight_layout()
    _save(fig, path)


def segment_points(model: Any, states: np.ndarray, fk: str = "paper") -> tuple[np.ndarray, np.ndarray]:
    """Bases and tips of every segment/link for each state: two (K, n, 3) arrays [m]."""
    states = np.atleast_2d(states)
    if hasattr(model, "fk"):  # a paper Body
        pts = [model.fk(s, fk) for s in states]
        return np.array([p.base for p in pts]), np.array([p.tip for p in pts])
    bases, tips = [], []
    for s in states:  # a URDF robot: link origins, drawn from parent to child
        model.update(s)
        pos = model.link_positions()
        par = model.link_parents
        bases.append(pos[np.maximum(par, 0)])
        tips.append(pos)
    return np.array(bases), np.array(tips)


def _draw(ax: Any, base: np.ndarray, tip: np.ndarray, color: str, lw: float, alpha: float) -> None:
    for b, t in zip(base, tip):
        if np.any(b != t):
            ax.plot(*zip(b, t), color=color, lw=lw, alpha=alpha, solid_capstyle="round")


def write_traces_png(result: Any, path: str | Path, max_traces: int = 400) -> None:
    """Demonstrator and imitator side by side in 3-D, grey traces of the segment tips."""
    plt = _pyplot()
    a = result.arrays
    K = len(a["t"])
    sel = np.unique(np.linspace(0, K - 1, min(K, max_traces)).astype(int))
    fig = plt.figure(figsize=(10, 5))
    agents = (("demonstrator", result.demonstrator, a["demonstrator_state"]),
              ("imitator", result.imitator, a["imitator_state"]))
    for n, (role, model, S) in enumerate(agents):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        base, tip = segment_points(model, S[sel], result.fk)
        for j in range(tip.shape[1]):
            if np.ptp(tip[:, j], axis=0).max() > 1e-6:
                ax.plot(*tip[:, j].T, color="0.6", lw=0.8)
        _draw(ax, base[0], tip[0], "0.75", 2.0, 0.8)
        _draw(ax, base[-1], tip[-1], "k", 2.5, 1.0)
        pts = np.concatenate([base.reshape(-1, 3), tip.reshape(-1, 3)])
        lo, hi = pts.min(0), pts.max(0)
        c, r = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-3)
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=15, azim=25)  # seen from the front, a little to its left
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"{role}: {getattr(model, 'name', '')}", fontsize=9)
    fig.suptitle(f"{result.summary.get('scenario') or ''}  ({result.fk} FK; grey: tip traces, "
                 "light: start, black: end)", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def path_length(points: np.ndarray) -> float:
    """Length of a polyline (K, 3) [m]."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) if len(points) > 1 else 0.0


__all__ = ["path_length", "segment_points", "write_metrics_png", "write_traces_png"]
