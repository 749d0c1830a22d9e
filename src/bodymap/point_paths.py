"""The paths of a retargeting's effect points: where the robot's points went and where the
demonstration, mapped onto the robot, would have taken them.

Two sources, the first one present:

* **effects** -- a map with an ``[[effects]]`` table records ``effect_position`` (T, P, 3)
  (the robot frames' world positions) and ``effect_target`` (T, P, 3) (the scaled
  demonstrator's points, placed at the robot's root target) in the trace
  (:mod:`bodymap.effects`); the pair names are ``effect_names``.
* **frames** -- otherwise, the robot's hands and feet (links whose names end in ``hand``,
  and the feet of a free-standing robot) by forward kinematics of the trace: the robot's
  path is the FK of the recorded joint states at the recorded base poses; the
  demonstration's is the FK of the induced targets (the mapped DOFs' targets clipped to the
  joint limits, the others from the recorded state of the same row) at the same base poses,
  i.e. where the mapped demonstration puts the point relative to the robot's root.

Either way the demonstration's path is prefixed with the robot's own start (row 0 of its
path): the robot must first get from where it stands to the clip's first frame, and a
run is judged on how it follows the path from there, not on the distance of its start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bodymap.errors import ConfigError

SOURCES = {
    "effects": "the trace's effect_position (robot) and effect_target (scaled demonstrator), "
               "the map's [[effects]] pairs",
    "frames": "forward kinematics of the trace: robot hands (links named *hand) and feet at "
              "the recorded joint states and base poses, against the induced targets "
              "(mapped DOFs clipped to the joint limits, the others from the recorded state) "
              "at the same base poses",
}


@dataclass(frozen=True)
class PointPaths:
    """Per effect point, the robot's path and the demonstration's.

    Attributes:
        names: (P,) the points' names (``"point->frame"`` or the robot link's name).
        robot: (K, P, 3) the robot's points [m], world frame, one row per recorded step.
        reference: (K + 1, P, 3) the demonstration's points [m]: the robot's start, then one
            row per recorded step (the clip's last frame held after the clip).
        source: ``"effects"`` or ``"frames"`` (:data:`SOURCES`).
    """

    names: tuple[str, ...]
    robot: np.ndarray
    reference: np.ndarray
    source: str


def stand_in_frames(model: object, floating_base: bool) -> tuple[str, ...]:
    """The robot links standing for its hands and feet: links named ``*hand`` and, for a
    free-standing robot, its feet (``model.feet``)."""
    links = tuple(getattr(model, "link_names", ()))
    hands = tuple(n for n in links if n.lower().endswith("hand"))
    feet = tuple(getattr(model, "feet", ()) or ()) if floating_base else ()
    return hands + tuple(f for f in feet if f not in hands)


def _fk(model: object, frames: tuple[str, ...], states: np.ndarray,
        base_xyzw: np.ndarray | None) -> np.ndarray:
    ids = [model.frame_id(f) for f in frames]  # type: ignore[attr-defined]
    out = np.empty((len(states), len(frames), 3))
    for k, s in enumerate(states):
        model.update(s, None if base_xyzw is None else base_xyzw[k])  # type: ignore[attr-defined]
        for i, f in enumerate(ids):
            out[k, i] = model.frame_position(f)  # type: ignore[attr-defined]
    return out


def point_paths(retargeting: object) -> PointPaths:
    """The effect points' paths of a :class:`~bodymap.retarget.files.Retargeting` (module
    doc).

    Raises:
        ConfigError: the robot is not a URDF robot (no link frames) and the trace has no
            effect points, or it has neither hands nor feet.
    """
    r = retargeting
    a = r.run.arrays  # type: ignore[attr-defined]
    if "effect_position" in a and "effect_target" in a:
        pos = np.asarray(a["effect_position"], dtype=float)
        tgt = np.asarray(a["effect_target"], dtype=float)
        names = tuple(str(n) for n in a.get("effect_names", [f"p{i}" for i in range(pos.shape[1])]))
        return PointPaths(names, pos, np.concatenate([pos[:1], tgt]), "effects")
    im = r.imitator  # type: ignore[attr-defined]
    model = im.model
    if not hasattr(model, "frame_id"):
        raise ConfigError(f"robot {im.name!r} has no link frames and the map no [[effects]] "
                          "table: no effect points to follow")
    frames = stand_in_frames(model, im.floating_base)
    if not frames:
        raise ConfigError(f"robot {im.name!r} has no hands (links named *hand) or feet, and "
                          "the map no [[effects]] table: no effect points to follow")
    eps = r.run.correspondence.eps  # type: ignore[attr-defined]
    S = a["imitator_state"]
    goal = np.clip(np.where(eps > 0, a["target_state"], S), im.lower, im.upper)
    base = None
    if im.floating_base:
        wxyz = r.base  # type: ignore[attr-defined]  # (K, 7) position, quaternion w first
        base = np.column_stack([wxyz[:, :3], wxyz[:, 4:7], wxyz[:, 3:4]])
    robot = _fk(model, frames, S, base)
    reference = _fk(model, frames, goal, base)
    return PointPaths(frames, robot, np.concatenate([robot[:1], reference]), "frames")


__all__ = ["SOURCES", "PointPaths", "point_paths", "stand_in_frames"]
