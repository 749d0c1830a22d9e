"""The quality of a run from what it recorded: the source's contact labels and the effect
targets from the trace's keys (EFFECTS.md), the drive of each robot foot from the map's
effect pairs; :func:`run_quality` for a retarget's ``summary.json``."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from bodymap.quality.motion import (
    EffectData,
    MotionQuality,
    QualityOptions,
    SourceContacts,
    motion_quality,
)

__all__ = ["effects_from_trace", "foot_drives", "run_quality", "source_contacts_from_trace"]


def _pairs(arrays: Mapping[str, np.ndarray], pairs: Sequence[Any] | None
           ) -> list[tuple[str, str, str | None]]:
    """``(point, frame, contact label or None)`` per effect pair: the map's pairs, else the
    trace's ``effect_names`` (``"point->frame"``, contact by the default rule)."""
    if pairs:
        return [(p.point, p.frame, getattr(p, "contact", None)) for p in pairs]
    names = arrays.get("effect_names")
    if names is None:
        return []
    return [(str(n).partition("->")[0], str(n).rpartition("->")[2], None) for n in names]


def foot_drives(robot: Any, feet: Sequence[str], labels: Sequence[str],
                pairs: Sequence[tuple[str, str, str | None]]) -> dict[str, str]:
    """``{robot foot: label}``: the label a pair's ``contact`` names, or its point when that
    point is labelled (EFFECTS.md's default), for the pair's frame or the foot on the same
    rigid body as that frame."""
    model = robot.model
    body_of = {f: model.frames[robot.frame_id(f)].parentJoint for f in feet}
    out: dict[str, str] = {}
    for point, frame, contact in pairs:
        label = contact if contact is not None else (point if point in labels else None)
        if label is None or label not in labels:
            continue
        if frame not in robot.link_names:  # a frame the robot lacks drives nothing
            continue
        joint = model.frames[robot.frame_id(frame)].parentJoint
        for f in feet:
            if f == frame or body_of[f] == joint:
                out.setdefault(f, label)
    return out


def source_contacts_from_trace(robot: Any, feet: Sequence[str],
                               arrays: Mapping[str, np.ndarray],
                               pairs: Sequence[Any] | None = None) -> SourceContacts | None:
    """The trace's ``contact_source`` labels and the feet they drive (None without them or
    when no pair drives a foot)."""
    if "contact_source" not in arrays or "contact_names" not in arrays:
        return None
    names = tuple(str(n) for n in arrays["contact_names"])
    drives = foot_drives(robot, feet, names, _pairs(arrays, pairs))
    if not drives:
        return None
    return SourceContacts(names, np.asarray(arrays["contact_source"], dtype=bool), drives)


def effects_from_trace(arrays: Mapping[str, np.ndarray]) -> EffectData | None:
    """The trace's effect targets and positions (None without them)."""
    if "effect_target" not in arrays or "effect_names" not in arrays:
        return None
    pos = arrays.get("effect_position")
    return EffectData(tuple(str(n) for n in arrays["effect_names"]),
                      np.asarray(arrays["effect_target"], dtype=float),
                      None if pos is None else np.asarray(pos, dtype=float))


def _rows(a: np.ndarray | None, T: int) -> np.ndarray | None:
    """A per-step series with row 0 NaN (the set-up row) filled from row 1."""
    if a is None or len(a) != T:
        return a
    a = np.array(a)
    if T > 1 and a.dtype.kind == "f" and not np.isfinite(a[0]).all():
        a[0] = a[1]
    return a


def run_quality(robot: Any, root: np.ndarray | None, joints: np.ndarray, dt: float,
                arrays: Mapping[str, np.ndarray], pairs: Sequence[Any] | None = None,
                feet: Sequence[str] | None = None, standing: np.ndarray | None = None,
                options: QualityOptions | None = None) -> tuple[MotionQuality, float]:
    """The quality of a run (root poses (T, 7) xyzw, joints (T, m) in the robot's DOF
    order, its standing pose (m,)) with the labels and targets its trace holds; also the
    time it took [s]."""
    t0 = time.perf_counter()
    feet_t = tuple(robot.feet if feet is None else feet)
    T = len(joints)
    rows = {k: _rows(arrays.get(k), T) for k in ("contact_source", "effect_target",
                                                  "effect_position")}
    rec = {**arrays, **{k: v for k, v in rows.items() if v is not None}}
    if "contact_source" in rec:
        rec["contact_source"] = np.asarray(rec["contact_source"]).astype(bool)
    q = motion_quality(robot, root, joints, dt, feet=feet_t,
                       contacts=source_contacts_from_trace(robot, feet_t, rec, pairs),
                       effects=effects_from_trace(rec), standing=standing, options=options)
    return q, time.perf_counter() - t0
