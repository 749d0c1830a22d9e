"""Where the imitator's frames were over a run, and the effect metrics of the run.

The positions come from the recorded motion alone (joint states and base poses, Pinocchio's
forward kinematics), so that any controller's run, or any motion, is measured the same way.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.effects.metric import effect_metric, relative_positions
from bodymap.effects.targets import EffectTargets, yaw_of

__all__ = ["effect_arrays", "frame_positions"]


def frame_positions(robot: Any, states: np.ndarray, bases: np.ndarray | None,
                    frames: tuple[str, ...], default_base: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World positions (T, P, 3) [m] of ``frames`` over a motion, and the root link's
    positions (T, 3) and heading yaws (T,) [rad].

    Args:
        robot: The imitator (:class:`bodymap.robot.Robot`).
        states: (T, m) joint states in the robot's DOF order.
        bases: (T, 7) base poses (a free-standing robot), or None.
        frames: The frames' names.
        default_base: (7,) the base pose of the rows ``bases`` has none for (NaN, or no
            ``bases``: a run whose world observed no base stands where it started); default
            the identity.
    """
    ids = [robot.frame_id(f) for f in frames]
    root = robot.frame_id(robot.root_link)
    model, data = robot.model, robot.model.createData()
    floating = bool(robot.floating_base)
    T = len(states)
    out = np.zeros((T, len(ids), 3))
    root_p = np.zeros((T, 3))
    yaw = np.zeros(T)
    identity = (np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]) if default_base is None
                else np.asarray(default_base, dtype=float))
    for t in range(T):
        base = None
        if floating:
            base = bases[t] if bases is not None and np.isfinite(bases[t]).all() else identity
        pin.framesForwardKinematics(model, data, robot.to_q(states[t], base))
        for k, f in enumerate(ids):
            out[t, k] = data.oMf[f].translation
        root_p[t] = data.oMf[root].translation
        yaw[t] = yaw_of(data.oMf[root].rotation)
    return out, root_p, yaw


def effect_arrays(targets: EffectTargets, robot: Any, states: np.ndarray,
                  bases: np.ndarray | None, idx: np.ndarray, p: float = 1.0
                  ) -> dict[str, np.ndarray]:
    """A run's effect arrays (the trace's keys: targets, positions, contact labels and the
    two metric series ``metric_effect`` (relative) and ``metric_effect_absolute``).

    Args:
        targets: The run's targets.
        robot, states, bases: The imitator and its recorded motion (:func:`frame_positions`).
        idx: (T,) the demonstration step of each recorded row.
        p: The L^p exponent of the metrics.
    """
    out = targets.arrays(idx)
    x, root, yaw = frame_positions(robot, states, bases, targets.frames, targets.base)
    out["effect_position"] = x
    out["effect_heading"] = yaw
    w = targets.weights
    out["metric_effect"] = effect_metric(relative_positions(x, root, yaw),
                                         targets.relative[idx], w, p)
    out["metric_effect_absolute"] = effect_metric(x, targets.absolute[idx], w, p)
    return out
