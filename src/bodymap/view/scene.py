"""What the HTML replay draws, as plain arrays: :class:`Scene` from a run's trace and models.

* the **demonstrator**: its segments (base and tip, (K, n, 3) [m]) by the run's FK;
* the **imitator**: a URDF robot's link poses per row ((K, L, 7): position [m], quaternion
  xyzw) by Pinocchio FK of ``imitator_state`` at the row's base pose, with its visual meshes
  (:mod:`bodymap.view.meshes`); a paper body's segments as for the demonstrator;
* the base pose of a row: the observed one (``base_position``/``base_orientation``, a NaN
  row takes the nearest observed one), else the one given (a retarget's ``motion.json``:
  the robot standing where it started), else the identity;
* the two side by side on one scale (metres): each lifted so that its lowest point of the
  first row is on the ground (z = 0) where no base pose was observed, the demonstrator
  moved sideways (+y) clear of the imitator;
* the demonstrator's contact labels (trace ``contact_names``/``contact_source``) and the
  effect targets and positions (``effect_target``/``effect_position``), when the trace
  has them (/work EFFECTS interface, issue 16), with the robot's feet's ground marks;
* the metric series (every ``metric_*``) and the quality series the run recorded
  (``com_margin``, ``qp_slack``), the fall time of a fallen robot.

Rows beyond :data:`MAX_FRAMES` are thinned to that many (evenly spaced, the last kept).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.plots import fill_nan_rows as _fill_nan_rows
from bodymap.plots import observed_base as _observed_base
from bodymap.plots import segment_points
from bodymap.view.meshes import VisualMeshes, visual_meshes

__all__ = ["MAX_FRAMES", "Scene", "build_scene"]

#: At most this many rows are replayed (longer runs are thinned evenly).
MAX_FRAMES = 3000
#: Gap [m] between the imitator's and the demonstrator's footprints, side by side.
SIDE_GAP = 0.4
#: A robot foot whose origin is this close to the ground [m] leaves a ground mark.
FOOT_MARK_HEIGHT = 0.06
#: The series drawn under the scene, in this order, when recorded.
SERIES_KEYS = ("metric_relative_state", "metric_absolute_state", "metric_action",
               "metric_effect", "metric_effect_absolute", "com_margin", "qp_slack")


@dataclass
class Scene:
    """The replay's data (module doc); arrays float32 unless said."""

    title: str
    dt: float
    rows: np.ndarray  # (K,) int: which trace rows the frames show
    demo_names: tuple[str, ...]
    demo_base: np.ndarray  # (K, n, 3)
    demo_tip: np.ndarray  # (K, n, 3)
    imitator_kind: str  # "mesh" (URDF robot) or "segments" (paper body)
    link_names: tuple[str, ...] = ()
    link_parents: np.ndarray | None = None  # (L,) int, -1 for the root
    link_poses: np.ndarray | None = None  # (K, L, 7)
    meshes: VisualMeshes | None = None
    feet: tuple[int, ...] = ()  # link indices of the robot's feet
    im_names: tuple[str, ...] = ()
    im_base: np.ndarray | None = None  # (K, n', 3) for a paper body
    im_tip: np.ndarray | None = None
    contact_names: tuple[str, ...] = ()
    contact_segments: tuple[int, ...] = ()  # demonstrator segment index of each label
    contact: np.ndarray | None = None  # (K, F) bool
    effect_names: tuple[str, ...] = ()
    effect_target: np.ndarray | None = None  # (K, P, 3)
    effect_position: np.ndarray | None = None
    series: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (K,) float
    fall_row: int | None = None  # the first frame index at or after the fall
    demonstration_steps: int | None = None
    notes: list[str] = field(default_factory=list)


def _rows(K: int) -> np.ndarray:
    if K <= MAX_FRAMES:
        return np.arange(K)
    return np.unique(np.round(np.linspace(0, K - 1, MAX_FRAMES)).astype(int))


def _segments(model: Any, states: np.ndarray, fk: str) -> tuple[np.ndarray, np.ndarray]:
    return segment_points(model, states, fk)


def _quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate points v (..., 3) by unit quaternions q (..., 4) xyzw (broadcast)."""
    u, w = q[..., :3], q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _robot_poses(robot: Any, states: np.ndarray, base: np.ndarray | None) -> np.ndarray:
    import pinocchio as pin

    fids = [robot.frame_id(n) for n in robot.link_names]
    out = np.empty((len(states), len(fids), 7))
    for k, s in enumerate(states):
        robot.update(s, None if base is None or not robot.floating_base else base[k])
        for j, f in enumerate(fids):
            M = robot.data.oMf[f]
            out[k, j, :3] = M.translation
            out[k, j, 3:] = pin.Quaternion(M.rotation).coeffs()  # xyzw
    return out


def build_scene(arrays: dict[str, np.ndarray], summary: dict[str, Any], demonstrator: Any,
                imitator: Any, fk: str = "paper", base: np.ndarray | None = None,
                meshes: VisualMeshes | None = None) -> Scene:
    """The replay's data of one run (module doc).

    Args:
        arrays: The trace (``trace.npz``'s arrays).
        summary: The run's summary (title, dt, fall).
        demonstrator: The demonstrator's model (a paper body), or None (not drawn).
        imitator: The imitator's model: a :class:`~bodymap.robot.Robot` or a paper body.
        fk: The run's FK for the paper bodies.
        base: (K, 7) base pose per row (position, quaternion xyzw) to use where the trace
            observed none.
        meshes: The robot's visual meshes (default: read from its URDF).
    """
    K = len(arrays["imitator_state"])
    rows = _rows(K)
    title = str(summary.get("scenario") or summary.get("mapping") or "run")
    dt = float(summary.get("dt") or 1.0)
    notes: list[str] = []
    if len(rows) < K:
        notes.append(f"{K} rows thinned to {len(rows)} frames")
    obs = _observed_base(arrays)
    if obs is None and base is not None and len(base) == K:
        obs = _fill_nan_rows(np.asarray(base, float))
    placed = obs is not None

    # the imitator
    S = np.asarray(arrays["imitator_state"], float)[rows]
    B = obs[rows] if obs is not None else None
    scene_kw: dict[str, Any] = {}
    if hasattr(imitator, "link_names") and hasattr(imitator, "data"):
        poses = _robot_poses(imitator, S, B)
        lowest = poses[0, :, 2].min()
        if not placed:
            poses[:, :, 2] -= lowest
        im_pts = poses[:, :, :3]
        scene_kw.update(
            imitator_kind="mesh", link_names=tuple(imitator.link_names),
            link_parents=np.asarray(imitator.link_parents, dtype=int),
            link_poses=poses.astype(np.float32),
            meshes=meshes if meshes is not None else visual_meshes(imitator.path),
            feet=tuple(imitator.link_names.index(f) for f in getattr(imitator, "feet", ())
                       if f in imitator.link_names))
        if scene_kw["meshes"].skipped:
            notes.append("visuals not read (drawn as lines): "
                         + ", ".join(scene_kw["meshes"].skipped[:6]))
    else:
        b, t = _segments(imitator, S, fk)
        if B is not None:
            # a paper body with an observed base: its segments moved by the base pose
            q = B[:, None, 3:7]
            b = _quat_rotate(q, b) + B[:, None, :3]
            t = _quat_rotate(q, t) + B[:, None, :3]
        else:
            low = min(b[0, :, 2].min(), t[0, :, 2].min())
            b[:, :, 2] -= low
            t[:, :, 2] -= low
        im_pts = np.concatenate([b, t], axis=1)
        scene_kw.update(imitator_kind="segments", im_names=tuple(imitator.segment_names),
                        im_base=b.astype(np.float32), im_tip=t.astype(np.float32))

    # the demonstrator, beside the imitator (to its left, +y)
    demo_names: tuple[str, ...] = ()
    db = dt_ = np.zeros((len(rows), 0, 3))
    if demonstrator is not None and "demonstrator_state" in arrays:
        D = np.asarray(arrays["demonstrator_state"], float)[rows]
        db, dt_ = _segments(demonstrator, D, fk)
        pts0 = np.concatenate([db[0], dt_[0]])
        shift = np.array([0.0, 0.0, -pts0[:, 2].min()])
        im_y = im_pts[0, :, 1]
        shift[1] = (im_y.max() - pts0[:, 1].min()) + SIDE_GAP
        shift[0] = float(np.median(im_pts[0, :, 0]) - np.median(pts0[:, 0]))
        db = db + shift
        dt_ = dt_ + shift
        demo_names = tuple(demonstrator.segment_names)

    # contact labels of the demonstrator's feet (issue 16's trace keys)
    if "contact_names" in arrays and "contact_source" in arrays and demo_names:
        names = [str(n) for n in np.asarray(arrays["contact_names"]).reshape(-1)]
        src = np.asarray(arrays["contact_source"]).astype(bool)
        src = src.reshape(len(src), -1)
        full = np.zeros((K, len(names)), dtype=bool)
        n = min(K, len(src))
        full[:n] = src[:n]
        if 0 < n < K:
            full[n:] = src[n - 1]  # the settle after the clip: the last label held
        keep = [i for i, nm in enumerate(names) if nm in demo_names]
        if len(keep) < len(names):
            notes.append("contact labels of no demonstrator segment left out: "
                         + ", ".join(nm for i, nm in enumerate(names) if i not in keep))
        scene_kw.update(contact_names=tuple(names[i] for i in keep),
                        contact_segments=tuple(demo_names.index(names[i]) for i in keep),
                        contact=full[rows][:, keep])
    if "effect_target" in arrays and "effect_position" in arrays:
        tgt = np.asarray(arrays["effect_target"], float)
        pos = np.asarray(arrays["effect_position"], float)
        if tgt.ndim == 3 and pos.shape == tgt.shape and len(tgt) == K:
            names = (tuple(str(n) for n in np.asarray(arrays["effect_names"]).reshape(-1))
                     if "effect_names" in arrays else tuple(f"effect {i}" for i in range(
                         tgt.shape[1])))
            scene_kw.update(effect_names=names, effect_target=tgt[rows].astype(np.float32),
                            effect_position=pos[rows].astype(np.float32))
            off = _effect_mismatch(names, pos[rows], scene_kw)
            if off is not None:
                notes.append(f"the recorded effect positions are up to {off[1]:.3f} m from "
                             f"the replayed robot's frames ({off[0]}): they were computed at "
                             "another base pose than the one drawn")
        else:
            notes.append(f"effect arrays of shape {tgt.shape} / {pos.shape} not drawn "
                         f"(expected ({K}, P, 3) each)")

    series: dict[str, np.ndarray] = {}
    for key in SERIES_KEYS:
        if key in arrays:
            a = np.asarray(arrays[key])
            if a.ndim == 1 and len(a) == K and a.dtype.kind == "f":
                series[key] = a[rows].astype(np.float32)
    fall_row = None
    bal = (summary.get("retarget") or {}).get("balance") or {}
    if bal.get("fell") and bal.get("fall_time_s") is not None and "t" in arrays:
        t = np.asarray(arrays["t"], float)[rows]
        after = np.flatnonzero(t >= float(bal["fall_time_s"]) - 1e-9)
        fall_row = int(after[0]) if len(after) else len(rows) - 1
    return Scene(title=title, dt=dt, rows=rows, demo_names=demo_names,
                 demo_base=np.asarray(db, np.float32), demo_tip=np.asarray(dt_, np.float32),
                 series=series, fall_row=fall_row,
                 demonstration_steps=summary.get("demonstration_steps"), notes=notes,
                 **scene_kw)


def _effect_mismatch(names: tuple[str, ...], pos: np.ndarray, scene_kw: dict[str, Any]
                     ) -> tuple[str, float] | None:
    """(frame, distance [m]) of the recorded effect position farthest (> 1 cm) from the
    replayed robot's frame of that name (``point->frame``), or None."""
    links, poses = scene_kw.get("link_names", ()), scene_kw.get("link_poses")
    worst: tuple[str, float] | None = None
    for k, name in enumerate(names):
        frame = name.split("->")[-1]
        if poses is None or frame not in links:
            continue
        d = np.linalg.norm(pos[:, k] - poses[:, links.index(frame), :3], axis=1)
        d = d[np.isfinite(d)]
        if len(d) and d.max() > 0.01 and (worst is None or d.max() > worst[1]):
            worst = (frame, float(d.max()))
    return worst


def base_from_motion(folder: Path) -> np.ndarray | None:
    """(K, 7) base poses (position, quaternion xyzw) of a retarget's ``motion.json``."""
    import json

    p = folder / "motion.json"
    if not p.exists():
        return None
    frames = np.asarray(json.loads(p.read_text())["Frames"], dtype=float)
    if frames.ndim != 2 or frames.shape[1] < 8:
        return None
    # layout: duration, position xyz, quaternion wxyz, joints
    return np.column_stack([frames[:, 1:4], frames[:, 5:8], frames[:, 4:5]])
