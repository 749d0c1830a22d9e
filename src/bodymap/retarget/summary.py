"""The ``retarget`` section of a retargeting's ``summary.json``: perception, robot, map,
tracking, joint limits, balance (fall or not) and timing."""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from bodymap.retarget.checks import LIMIT_TARGET_SHARE
from bodymap.retarget.files import MOTION_LAYOUT, Retargeting

#: A free-standing robot whose root tilts more than this [rad] has fallen (60 degrees).
FALL_TILT = math.radians(60.0)

#: ... or whose root is lower above the ground than this share of its standing height: a
#: quadruped lying on its belly or side has its root at 0.2-0.3 of it, while the a1 following
#: ``humanoid3d_getup_facedown`` crouches, feet held and trunk level, down to 0.49.
FALL_HEIGHT = 0.4


def fall(times: np.ndarray, tilt: np.ndarray, z: np.ndarray, standing_z: float
         ) -> float | None:
    """The time [s] a free-standing robot fell, or None: the first row whose root tilts more
    than :data:`FALL_TILT` or is below :data:`FALL_HEIGHT` of ``standing_z`` (the root's
    height [m] above the ground, z = 0, in the standing pose the run started in). The same
    rule in every world (both stand the robot at ``standing_z``)."""
    down = (tilt > FALL_TILT) | (z < FALL_HEIGHT * standing_z)
    if not down.any():
        return None
    return float(times[int(np.argmax(down))])


def _tilt(quat_xyzw: np.ndarray) -> np.ndarray:
    """(K,) angle [rad] between the root's z axis and the world's z axis."""
    x, y = quat_xyzw[:, 0], quat_xyzw[:, 1]
    zz = 1.0 - 2.0 * (x * x + y * y)
    return np.arccos(np.clip(zz, -1.0, 1.0))


def _stats(x: np.ndarray) -> dict[str, float | None]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if not x.size:
        return {"min": None, "max": None, "mean": None}
    return {"min": float(x.min()), "max": float(x.max()), "mean": float(x.mean())}


def _errors(err: np.ndarray, mapped: int) -> dict[str, Any]:
    """RMS and largest joint error over the clip's steps (``err``: (steps, mapped DOFs)
    [rad]); null with the reason where there is no step to measure (a one-frame clip)."""
    if not mapped:
        return {"rms_error_rad": 0.0, "max_error_rad": 0.0}
    if not err.size:
        return {"rms_error_rad": None, "max_error_rad": None,
                "error_note": "no step during the clip (a one-frame clip): nothing tracked"}
    return {"rms_error_rad": float(np.sqrt(np.mean(err ** 2))),
            "max_error_rad": float(np.abs(err).max())}


def _summary(job: Any, r: Retargeting, loop_time: float, T: int) -> dict[str, Any]:
    im, res = job.imitator, r.run
    a = res.arrays
    C = job.C
    eps = C.eps > 0
    n = len(a["t"])
    demo_rows = slice(1, min(T, n))
    err = (a["imitator_state"] - a["target_state"])[:, eps]
    tol = 0.0
    if job.options.world.kind == "pybullet":
        from bodymap.sim.rig import LIMIT_TOL

        tol = LIMIT_TOL
    S = a["imitator_state"]
    over = np.maximum(S - im.upper, im.lower - S)
    viol = over > tol
    info = job.seen.info
    out: dict[str, Any] = {
        "motion": job.clip.source,
        "clip_frames": job.clip.frames,
        "demonstration_steps": T,
        "finished_clip": n >= T,
        "demonstrator": job.seen.demonstration.body.name,
        "perception": {"fk": info.fk, "clipped_frames": info.clipped_frames,
                       "held_frame_dofs": int(np.count_nonzero(info.held)),
                       "max_residual_deg": math.degrees(info.max_residual),
                       "max_residual_deg_by_segment": {
                           seg: math.degrees(float(r)) for seg, r in
                           zip(info.segments, info.residual.max(axis=0, initial=0.0))}},
        "robot": {"name": im.name, "kind": im.kind, "urdf": None if im.urdf is None
                  else str(im.urdf), "floating_base": im.floating_base,
                  "joint_names": list(im.joint_names),
                  "standing": dict(zip(im.joint_names, map(float, im.standing)))},
        "map": {"name": C.name, "file": job.map_source, "affine": C.has_offset,
                "mapped_dofs": [c for c, e in zip(C.columns, eps) if e],
                "targets_outside_limits": {
                    "frames": T, "refused_above_share": LIMIT_TARGET_SHARE,
                    "allowed": job.options.allow_limit_targets,
                    "per_dof": dict(job.limit_targets)}},
        "start": job.start.summary(),
        "warnings": list(job.warnings),
        "tracking": {
            "metric": "induced relative-state metric (eq. 5, L1 over the mapped DOFs) [rad]",
            "during_clip": _stats(a["metric_relative_state"][demo_rows]),
            "final": float(a["metric_relative_state"][-1]),
            **_errors(err[demo_rows], err.size),
        },
        "joint_limits": {"tol_rad": tol, "violations": int(np.count_nonzero(viol)),
                         "max_excess_rad": float(max(0.0, over.max())) if over.size else 0.0,
                         "held": not bool(viol.any())},
        "timing": {"run_s": loop_time, "loop_s": float(res.summary["wall_time_s"]),
                   "world_s": res.timing["world_s"], "steps": n - 1,
                   "controller_s": res.timing["controller_s"]},
        "files": {"joints_csv": "joints.csv", "motion": "motion.json",
                  "motion_layout": list(MOTION_LAYOUT)},
    }
    for key, what in (("com_margin", "com_margin_m"), ("qp_slack", "slack")):
        if key in a:
            out.setdefault("balance", {})[what] = _stats(a[key][1:])
    if "qp_status" in a:
        # per status code, in increasing order (as np.unique's counts, without its set-up)
        counts = Counter(np.asarray(a["qp_status"][1:]).ravel().tolist())
        out.setdefault("balance", {})["qp_status_counts"] = {
            str(int(k)): counts[k] for k in sorted(counts)}
    if im.floating_base:
        quat = r.base[:, [4, 5, 6, 3]]  # back to xyzw
        tilt = _tilt(quat)
        z = r.base[:, 2]
        bal = out.setdefault("balance", {})
        bal["max_tilt_deg"] = math.degrees(float(tilt.max()))
        bal["min_base_height_m"] = float(z.min())
        bal["start_base_height_m"] = float(z[0])
        standing_z = job.start.base_height if job.start.feet else float(z[0])
        bal["standing_base_height_m"] = standing_z
        t_fall = fall(r.times, tilt, z, standing_z)
        bal["fell"] = t_fall is not None
        bal["fall_time_s"] = t_fall
        bal["fall_rule"] = (f"tilt > {math.degrees(FALL_TILT):.0f} deg or the root below "
                            f"{FALL_HEIGHT:g} of its standing height above the ground "
                            f"({FALL_HEIGHT * standing_z:.3f} m)")
        if "zmp_margin" in a:  # balance model "zmp": the kinematic world's prediction
            from bodymap.control.zmp import would_stand

            bal["zmp_margin_m"] = _stats(a["zmp_margin"][1:])
            out["prediction"] = would_stand(a["zmp_margin"][1:], float(tilt.max()),
                                            t_fall is not None)
    out["quality"], out["timing"]["quality_s"] = _quality(job, r)
    return out


def _quality(job: Any, r: Retargeting) -> tuple[dict[str, Any], float]:
    """The run's :mod:`bodymap.quality` figures (``bodymap evaluate`` gives the same from
    the run folder) and the time they took [s]."""
    from bodymap.quality.trace import run_quality
    from bodymap.robot import Robot

    im = job.imitator
    if not isinstance(im.model, Robot):
        return {"skipped": "a built-in paper body: no URDF robot model to measure"}, 0.0
    root = r.base[:, [0, 1, 2, 4, 5, 6, 3]] if im.floating_base else None  # xyzw
    q, took = run_quality(im.model, root, r.joints, float(r.run.summary["dt"]), r.run.arrays,
                          getattr(job.C, "effects", None), job.start.feet or None,
                          im.standing)
    return q.to_dict(), took


__all__ = ["FALL_HEIGHT", "FALL_TILT", "fall"]
