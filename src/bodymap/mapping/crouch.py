"""A standing pose on bent legs for a quadruped given by its URDF.

:func:`bodymap.standing.find_standing` stays near the zero pose: for most quadruple files
that is four straight legs, a tall stance on which a trot rocks the robot over (its knees
have no room left to lift a foot, and its centre of mass is high). Every hand-written
quadruped map of bodymap stands its robot on bent knees instead (the a1: thighs 0.8, calves
-1.5 rad). :func:`crouched_reference` builds such a reference: on each leg the knee (the
last joint of the leg whose bend brings the foot nearer the joint before it) is bent until
the foot is :data:`CROUCH` of the leg's length from the hip, and the joint before it turned
so that the foot comes back under where it was (fore-aft; a rear foot :data:`REAR_BACK` of
its leg behind it: a longer support polygon); ``find_standing`` then levels the feet and
puts the CoM over them from there.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bodymap.mapping.chains import Chain

__all__ = ["KNEE_BEND", "crouched_reference"]

#: A leg is bent until its foot is this share of the thigh's and shank's length from its hip
#: (the a1's hand-written stance: 0.73).
CROUCH = 0.75

#: A rear foot is put this share of its leg's length behind where it was (the a1's
#: hand-written stance: its rear feet 7 cm behind their hips, its front ones under them).
REAR_BACK = 0.15

#: The knee is bent by at most this much [rad].
KNEE_BEND = 1.6

_STEP = 0.05


def _ratio(model: Any, q: np.ndarray, hip: str, knee: str, foot: str) -> float:
    model.update(q)
    h, k, f = (model.frame_position(n) for n in (hip, knee, foot))
    span = float(np.linalg.norm(k - h) + np.linalg.norm(f - k))
    return float(np.linalg.norm(f - h)) / span if span > 0 else 0.0


def crouched_reference(model: Any, pose: np.ndarray, chains: Sequence[Chain]) -> np.ndarray | None:
    """``pose`` with every leg of ``chains`` bent (module doc) until its foot is
    :data:`CROUCH` of its length from its hip, or None if no leg had to bend (or could)."""
    q = np.asarray(pose, dtype=float).copy()
    lower, upper = np.asarray(model.lower), np.asarray(model.upper)
    changed = False
    for c in chains:
        if not c.foot or len(c.dofs) < 2:
            continue
        # the knee: the last joint whose bend brings the foot nearer the joint before it
        best: tuple[float, int, float] | None = None
        for k in range(len(c.dofs) - 1, 0, -1):
            j = model.dof_index(c.dofs[k])
            r0 = _ratio(model, q, c.dofs[k - 1], c.dofs[k], c.end_frame)
            for s in (_STEP * 6, -_STEP * 6):
                if not lower[j] <= q[j] + s <= upper[j]:
                    continue
                t = q.copy()
                t[j] += s
                r = _ratio(model, t, c.dofs[k - 1], c.dofs[k], c.end_frame)
                if r < r0 - 0.01 and (best is None or r < best[0]):
                    best = (r, k, s)
            if best is not None:
                break
        if best is None:
            continue
        _, k, s = best
        names = (c.dofs[k - 1], c.dofs[k], c.end_frame)
        knee, hip = model.dof_index(c.dofs[k]), model.dof_index(c.dofs[k - 1])
        model.update(q)
        x0 = float(model.frame_position(c.end_frame)[0])
        if c.base[0] < 0:  # a rear foot behind its hip: a longer support polygon
            x0 -= REAR_BACK * c.length
        step = float(np.sign(s)) * _STEP
        bent = 0.0
        while (_ratio(model, q, *names) > CROUCH and abs(bent) < KNEE_BEND
               and lower[knee] <= q[knee] + step <= upper[knee]):
            q[knee] += step
            bent += step
        if not bent:
            continue
        turns = [a for a in np.linspace(-KNEE_BEND, KNEE_BEND, 65)
                 if lower[hip] <= q[hip] + a <= upper[hip]]

        def off(a: float, hip: int = hip, c: Chain = c, x0: float = x0) -> float:
            t = q.copy()
            t[hip] += a
            model.update(t)
            return abs(float(model.frame_position(c.end_frame)[0]) - x0)

        if turns:
            q[hip] += min(turns, key=off)
        changed = True
    return q if changed else None


#: The knee flexion of a human walk [rad] (78 degrees, the DeepMimic walk's largest).
WALK_KNEE = 1.36

#: The foot lift [share of the leg's length] a quadruped's knee weight aims at when the
#: human knee bends by :data:`WALK_KNEE`: the a1's hand-written 0.3 lifts its feet 15 % of
#: its 0.4 m leg (at 0.5 it rolls over on its diagonal support line in some runs).
KNEE_LIFT = 0.15


def knee_weight(model: Any, pose: np.ndarray, hip: str, knee: str, foot: str,
                folds_up: bool) -> float:
    """The |weight| of a quadruped knee (module doc): the share of :data:`WALK_KNEE` that,
    added in the folding direction (``folds_up``: a positive angle folds) from ``pose``,
    brings the foot :data:`KNEE_LIFT` of the leg's length nearer the hip; within 0.1..1."""
    q = np.asarray(pose, dtype=float).copy()
    j = model.dof_index(knee)
    lower, upper = float(model.lower[j]), float(model.upper[j])
    model.update(q)
    h, k, f = (model.frame_position(n) for n in (hip, knee, foot))
    span = float(np.linalg.norm(k - h) + np.linalg.norm(f - k))
    r0 = float(np.linalg.norm(f - h))
    sign = 1.0 if folds_up else -1.0
    for d in np.arange(0.02, WALK_KNEE + 1e-9, 0.02):
        t = q.copy()
        t[j] = q[j] + sign * d
        if not lower <= t[j] <= upper:
            return float(np.clip((d - 0.02) / WALK_KNEE, 0.1, 1.0))
        model.update(t)
        r = float(np.linalg.norm(model.frame_position(foot) - model.frame_position(hip)))
        if r0 - r >= KNEE_LIFT * span:
            return float(np.clip(d / WALK_KNEE, 0.1, 1.0))
    return 1.0
