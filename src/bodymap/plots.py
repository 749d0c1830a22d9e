"""Figures of a run: metric panels (as Figs. 8-15) and 3-D traces (as Figs. 4-7).

Both figures mark what changed the run: the end of the demonstration (dashed), a fall (red:
the time the retarget summary gives, ``retarget.balance.fall_time_s``) and, when the trace
has the demonstrator's contact labels (``contact_names``/``contact_source``), each change of
a foot's contact (ticks along the top of the metric panels). The 3-D panels share one scale
(the same span on every axis of both), a URDF robot's links drawn in the world frame at the
base pose the run observed.
"""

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


def fall_step(result: Any) -> int | None:
    """The first row at or after the fall the run's summary reports, or None."""
    bal = (result.summary.get("retarget") or {}).get("balance") or {}
    if not bal.get("fell") or bal.get("fall_time_s") is None:
        return None
    t = np.asarray(result.arrays["t"], float)
    after = np.flatnonzero(t >= float(bal["fall_time_s"]) - 1e-9)
    return int(after[0]) if len(after) else len(t) - 1


def contact_changes(arrays: dict[str, np.ndarray]) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Per labelled demonstrator foot: (name, rows where it touches down, rows where it lifts
    off), from the trace's ``contact_names``/``contact_source``; [] without them."""
    if "contact_names" not in arrays or "contact_source" not in arrays:
        return []
    src = np.asarray(arrays["contact_source"]).astype(bool)
    src = src.reshape(len(src), -1)
    out = []
    for j, name in enumerate(np.asarray(arrays["contact_names"]).reshape(-1)):
        d = np.diff(src[:, j].astype(int))
        out.append((str(name), np.flatnonzero(d > 0) + 1, np.flatnonzero(d < 0) + 1))
    return out


def write_metrics_png(result: Any, path: str | Path) -> None:
    """Three stacked panels: absolute-state, relative-state and action metric per time step;
    the end of the demonstration, a fall and the contact changes marked."""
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
    marks = ["dashed: end of demonstration"]
    if T:
        for ax in axes:
            ax.axvline(T - 1, color="0.6", ls="--", lw=0.8)
    k_fall = fall_step(result)
    if k_fall is not None:
        for ax in axes:
            ax.axvspan(k_fall, steps[-1], color="#c0392b", alpha=0.12, lw=0)
            ax.axvline(k_fall, color="#c0392b", lw=1.0)
        axes[0].annotate("fell", (k_fall, 1.0), xycoords=("data", "axes fraction"),
                         color="#c0392b", fontsize=8, ha="left", va="top")
        marks.append("red: fallen")
    changes = contact_changes(a)
    for j, (name, down, up) in enumerate(changes):
        color = f"C{j}"
        for ax in axes:
            for rows, style in ((down, "v"), (up, "^")):
                if len(rows):
                    ax.plot(rows, np.full(len(rows), 1.0 - 0.05 * j), style, ms=3.5, color=color,
                            transform=ax.get_xaxis_transform(), clip_on=False)
        axes[-1].plot([], [], "v", color=color, ms=4, label=f"{name} down/up")
    if changes:
        axes[-1].legend(fontsize=7, loc="upper right", ncol=len(changes))
        marks.append("ticks: contact changes")
    axes[0].set_title(f"{result.summary.get('scenario') or result.correspondence.name}: "
                      f"induced metrics ({'; '.join(marks)})", fontsize=9)
    axes[-1].set_xlabel("time step")
    fig.tight_layout()
    _save(fig, path)


def segment_points(model: Any, states: np.ndarray, fk: str = "paper",
                   base: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Bases and tips of every segment/link for each state: two (K, n, 3) arrays [m].

    ``base``: (K, 7) base poses (position, quaternion xyzw) of a floating-base URDF robot,
    its links then in the world frame (default: at the identity pose).
    """
    states = np.atleast_2d(states)
    if hasattr(model, "fk"):  # a paper Body
        pts = [model.fk(s, fk) for s in states]
        return np.array([p.base for p in pts]), np.array([p.tip for p in pts])
    bases, tips = [], []
    floating = bool(getattr(model, "floating_base", False)) and base is not None
    for k, s in enumerate(states):  # a URDF robot: link origins, drawn from parent to child
        model.update(s, base[k] if floating else None)
        pos = model.link_positions()
        par = model.link_parents
        bases.append(pos[np.maximum(par, 0)])
        tips.append(pos)
    return np.array(bases), np.array(tips)


def _draw(ax: Any, base: np.ndarray, tip: np.ndarray, color: str, lw: float, alpha: float) -> None:
    for b, t in zip(base, tip):
        if np.any(b != t):
            ax.plot(*zip(b, t), color=color, lw=lw, alpha=alpha, solid_capstyle="round")


def fill_nan_rows(a: np.ndarray) -> np.ndarray:
    """Each NaN row replaced by the nearest finite row before it, else after it."""
    a = np.array(a, dtype=float)
    ok = np.isfinite(a).all(axis=1)
    if not ok.any():
        return a
    idx = np.where(ok, np.arange(len(a)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.flatnonzero(ok)[0])
    idx[idx < 0] = first
    return a[idx]


def observed_base(arrays: dict[str, np.ndarray]) -> np.ndarray | None:
    """(K, 7) base poses (position, quaternion xyzw) of a trace's ``base_position`` and
    ``base_orientation`` (NaN rows filled, :func:`fill_nan_rows`), or None without them."""
    pos, quat = arrays.get("base_position"), arrays.get("base_orientation")
    if pos is None or quat is None or len(pos) != len(quat):
        return None
    b = np.column_stack([np.asarray(pos, float).reshape(len(pos), -1)[:, :3],
                         np.asarray(quat, float).reshape(len(quat), -1)[:, :4]])
    if not np.isfinite(b).all(axis=1).any():
        return None
    return fill_nan_rows(b)


def _four_legged(model: Any) -> bool:
    """A paper body with four legs (FL, FR, BL, BR), or a URDF robot with four feet."""
    names = getattr(model, "segment_names", None)
    if names is not None:
        return {"FL1", "FR1", "BL1", "BR1"} <= set(names)
    return len(getattr(model, "feet", ()) or ()) >= 4


def _world_base(result: Any, base: np.ndarray | None = None) -> np.ndarray | None:
    """(K, 7) base poses (xyzw) the run observed, NaN rows from the nearest observed one;
    else ``base`` (a retarget's robot standing where it started)."""
    obs = observed_base(result.arrays)
    if obs is None and getattr(result, "base", None) is not None:
        obs = fill_nan_rows(np.asarray(result.base, float))
    if obs is None and base is not None and np.isfinite(base).all():
        obs = np.asarray(base, float)
    return obs


def write_traces_png(result: Any, path: str | Path, max_traces: int = 400,
                     base: np.ndarray | None = None) -> None:
    """Demonstrator and imitator side by side in 3-D on one scale, grey traces of the segment
    tips; the start (light), the end (black) and a fall (red) drawn. ``base``: (K, 7) base
    poses (xyzw) of the robot where the run observed none."""
    plt = _pyplot()
    a = result.arrays
    K = len(a["t"])
    sel = np.unique(np.linspace(0, K - 1, min(K, max_traces)).astype(int))
    k_fall = fall_step(result)
    if k_fall is not None:
        sel = np.union1d(sel, [k_fall])
    base_pose = _world_base(result, base)
    fig = plt.figure(figsize=(10, 5))
    agents = (("demonstrator", result.demonstrator, a["demonstrator_state"], None),
              ("imitator", result.imitator, a["imitator_state"],
               None if base_pose is None else base_pose[sel]))
    drawn = []
    for role, model, S, B in agents:
        base, tip = segment_points(model, S[sel], result.fk, B)
        pts = np.concatenate([base.reshape(-1, 3), tip.reshape(-1, 3)])
        pts = pts[np.isfinite(pts).all(axis=1)]
        drawn.append((role, model, base, tip, pts.min(0), pts.max(0)))
    # one scale for both panels: the larger half-span, each panel centred on its own body
    r = max(max((hi - lo).max() / 2 for *_, lo, hi in drawn), 1e-3)
    for n, (role, model, base, tip, lo, hi) in enumerate(drawn):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        for j in range(tip.shape[1]):
            if np.ptp(tip[:, j], axis=0).max() > 1e-6:
                ax.plot(*tip[:, j].T, color="0.6", lw=0.8)
        _draw(ax, base[0], tip[0], "0.75", 2.0, 0.8)
        _draw(ax, base[-1], tip[-1], "k", 2.5, 1.0)
        if k_fall is not None:
            i = int(np.searchsorted(sel, k_fall))
            _draw(ax, base[i], tip[i], "#c0392b", 2.0, 0.9)
        c = (lo + hi) / 2
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.set_box_aspect((1, 1, 1))
        # seen from the front a little to its left; a quadruped (x forward) from its side,
        # where its legs do not hide each other
        ax.view_init(elev=15, azim=-60 if _four_legged(model) else 25)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"{role}: {getattr(model, 'name', '')}", fontsize=9)
    frame = "world frame" if base_pose is not None else "base at the origin"
    fig.suptitle(f"{result.summary.get('scenario') or ''}  ({result.fk} FK, {frame}, one "
                 f"scale; grey: tip traces, light: start, black: end"
                 f"{', red: fall' if k_fall is not None else ''})", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def path_length(points: np.ndarray) -> float:
    """Length of a polyline (K, 3) [m]."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) if len(points) > 1 else 0.0


__all__ = ["contact_changes", "fall_step", "fill_nan_rows", "observed_base", "path_length", "segment_points", "write_metrics_png",
           "write_traces_png"]
