"""``quality.png``: the quality figures of a motion over time (:class:`MotionQuality`'s
series), with the contact changes and a fall marked."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from bodymap.plots import _pyplot, _save

__all__ = ["write_quality_png"]


def _changes(contact: np.ndarray) -> list[int]:
    """Frames where any foot's contact flag changes."""
    if len(contact) < 2 or not contact.size:
        return []
    return [int(k) + 1 for k in np.flatnonzero((contact[1:] != contact[:-1]).any(axis=1))]


def write_quality_png(quality: Any, path: str | Path, fall_time: float | None = None) -> None:
    """Five stacked panels over time [s]: the feet's lowest points (shaded in contact) and
    the lowest point of any link; the feet's horizontal speeds in contact; the CoM margin;
    the joints' excess past their limits and their jitter; the effect error and the
    self-collision depth when measured. Thin grey lines: a foot's contact changes; red: the
    fall (``fall_time`` [s])."""
    plt = _pyplot()
    s = quality.series
    t = s.times
    fig, axes = plt.subplots(5, 1, figsize=(7.0, 9.0), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    ax = axes[0]
    for i, foot in enumerate(s.feet):
        c = colors[i % len(colors)]
        ax.plot(t, s.foot_bottom[:, i] * 1000, color=c, lw=1.0, label=foot)
        top = -8.0 - 4.0 * i  # one band per foot under the ground line
        ax.fill_between(t, top - 3.0, top, where=s.contact[:, i], color=c, alpha=0.6,
                        step="mid", lw=0)
    ax.plot(t, s.lowest * 1000, color="k", lw=0.8, ls=":", label="lowest link point")
    ax.axhline(quality.options.contact_height * 1000, color="0.6", lw=0.6, ls="--")
    ax.axhline(-quality.options.penetration_tol * 1000, color="r", lw=0.6, ls="--")
    ax.set_ylabel("height [mm]\n(bars: contact)")
    if s.feet:
        ax.legend(fontsize=6, ncol=3, loc="upper right")
    ax = axes[1]
    for i, _foot in enumerate(s.feet):
        v = np.where(s.contact[:, i], s.foot_speed[:, i], np.nan)
        ax.plot(t, v, color=colors[i % len(colors)], lw=1.0, marker=".", ms=2)
    ax.set_ylabel("stance foot\nspeed [m/s]")
    ax = axes[2]
    ax.plot(t, s.com_margin * 1000, color="k", lw=1.0)
    ax.axhline(0, color="r", lw=0.6, ls="--")
    ax.set_ylabel("CoM margin [mm]")
    ax = axes[3]
    ax.plot(t, s.limit_excess, color="r", lw=1.0, label="limit excess [rad]")
    ax.plot(t, s.jitter, color="k", lw=0.8, label="jitter [rad/step^2]")
    ax.legend(fontsize=6, loc="upper right")
    ax.set_ylabel("joints")
    ax = axes[4]
    if s.effect_error is not None:
        ax.plot(t, s.effect_error, color="k", lw=1.0, label="effect error [m]")
    if s.collision_depth is not None:
        ax.plot(t, s.collision_depth, color="r", lw=1.0, label="self-collision depth [m]")
    if s.effect_error is not None or s.collision_depth is not None:
        ax.legend(fontsize=6, loc="upper right")
    ax.set_ylabel("effects,\ncollisions")
    ax.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        for k in _changes(s.contact):
            ax.axvline(t[k], color="0.75", lw=0.5)
        if fall_time is not None:
            ax.axvline(fall_time, color="r", lw=1.2)
    title = f"{quality.robot}: quality over {quality.frames} frames"
    if fall_time is not None:
        title += f" (fell at {fall_time:.2f} s)"
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    _save(fig, path)
