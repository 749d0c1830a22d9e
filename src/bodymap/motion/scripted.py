"""Scripted demonstrations: keyframes of named DOFs, smoothly interpolated on a time grid."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from bodymap.body import Body
from bodymap.errors import ConfigError


@dataclass(frozen=True)
class Demonstration:
    """A demonstrator's motion sampled every ``dt`` seconds.

    Attributes:
        body: The demonstrator's body.
        states: Relative states, shape (T, n) [rad].
        dt: Time step [s].
        name: A label.
    """

    body: Body
    states: np.ndarray
    dt: float
    name: str = ""

    @property
    def t(self) -> np.ndarray:
        """Sample times, shape (T,) [s]."""
        return np.arange(len(self.states)) * self.dt

    @property
    def n_steps(self) -> int:
        return len(self.states)


def _min_jerk(s: np.ndarray) -> np.ndarray:
    """The minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5: 0 -> 1 with zero velocity and acceleration."""
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def keyframe_demonstration(
    body: Body,
    keyframes: Sequence[tuple[float, Mapping[str, float]]],
    dt: float = 0.05,
    degrees: bool = True,
    name: str = "",
) -> Demonstration:
    """Interpolate keyframes ``[(time [s], {DOF name: value}), ...]`` into a demonstration.

    Each keyframe sets the DOFs it names; the others keep their previous value (the rest state
    before the first keyframe). Between keyframes every DOF follows a minimum-jerk blend, so the
    motion starts and stops smoothly and never leaves the interval spanned by its keyframes
    (hence never leaves the body's ranges if the keyframes are inside them).

    Args:
        body: The demonstrator.
        keyframes: Strictly increasing times, the first at 0.
        dt: Sample time [s].
        degrees: Values are in degrees (the default, for hand-written files) or radians.

    Raises:
        ConfigError: bad times, a value outside the DOF's range, non-positive dt.
        UnknownNameError: a DOF name the body does not have.
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"dt={dt!r}; expected a positive time step [s]")
    if not keyframes:
        raise ConfigError("a demonstration needs at least one keyframe")
    times = [float(t) for t, _ in keyframes]
    if times[0] != 0.0 or any(b <= a for a, b in itertools.pairwise(times)):
        raise ConfigError(f"keyframe times {times} must start at 0 and strictly increase")
    scale = math.pi / 180.0 if degrees else 1.0
    poses = []
    cur = body.rest_state()
    for t, values in keyframes:
        cur = cur.copy()
        for dof, v in values.items():
            j = body.dof_index(dof)
            x = float(v) * scale
            if not (body.lower[j] - 1e-12 <= x <= body.upper[j] + 1e-12):
                raise ConfigError(
                    f"keyframe at t={t} s sets {dof} = {v} "
                    f"{'deg' if degrees else 'rad'}, outside its range "
                    f"[{body.lower[j] / scale:g}, {body.upper[j] / scale:g}]"
                )
            cur[j] = x
        poses.append(cur)
    P = np.array(poses)
    n = round(times[-1] / dt) + 1
    t = np.arange(n) * dt
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1)
    out = np.empty((n, body.n_dofs))
    for k in range(n):
        i = seg[k]
        if i >= len(times) - 1:
            out[k] = P[-1]
            continue
        s = (t[k] - times[i]) / (times[i + 1] - times[i])
        out[k] = P[i] + _min_jerk(np.array(s)) * (P[i + 1] - P[i])
    return Demonstration(body, out, dt, name)


def function_demonstration(
    body: Body, duration: float, dt: float, fn: Mapping[str, object], name: str = ""
) -> Demonstration:
    """A demonstration whose DOFs follow functions of time: ``{dof: f(t [s]) -> rad}``."""
    if not (dt > 0 and duration > 0):
        raise ConfigError(f"duration={duration!r} and dt={dt!r} must be positive [s]")
    t = np.arange(round(duration / dt) + 1) * dt
    S = np.tile(body.rest_state(), (len(t), 1))
    for dof, f in fn.items():
        S[:, body.dof_index(dof)] = np.asarray(f(t), dtype=float)  # type: ignore[operator]
    if not body.within_limits(S, tol=1e-9):
        raise ConfigError(f"demonstration {name!r} leaves the ranges of body {body.name!r}")
    return Demonstration(body, S, dt, name)


__all__ = ["Demonstration", "function_demonstration", "keyframe_demonstration"]
