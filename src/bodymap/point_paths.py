"""The paths of a retargeting's effect points: where the robot's points went and where the
scaled demonstrator's went (:mod:`bodymap.effects`).

The points are the map's ``[[effects]]`` pairs; a map without the table gets the robot's
hands and feet (:func:`default_pairs`: links named ``*hand`` and a free-standing robot's feet,
each paired with the demonstrator's hand or ankle whose limb moves it most through the map).
The run then records ``effect_position`` (the robot frames, world) and ``effect_target`` (the
scaled demonstrator's points, placed at the robot's root target) in its trace; with the QP's
effect weight at 0 (the default) the pairs change nothing of the motion.

Both paths are compared in the robot's root frame (``Rz(yaw)^T (x - root)``, the relative
effect metric's frame): the robot's frames about its root link, the targets about the root
target (``effect_root_target``, ``effect_heading_target``), so that a robot whose world does
not move its base (a kinematic world without a floating-base controller) is judged on its
limbs, not on not walking. Beside them, the *mapped* path: the same frames by forward
kinematics of the induced targets (the mapped DOFs' targets clipped to the joint limits, the
others from the recorded state), what the map itself asks of the joints.

Each reference path is prefixed with the robot's own start (row 0 of its path): the robot
must first get from where it stands to the clip's first frame, and a run is judged on how
it follows the path from there, not on where it started.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.effects.metric import relative_positions
from bodymap.effects.pairs import EffectPair
from bodymap.errors import ConfigError

#: Demonstrator points a default pair may follow, with the segments of their limbs
#: (the humanoid: hands are the forearms' tips, ankles the shanks'; the "V": its arms' tips).
LIMB_POINTS = {"humanoid": (("LE", ("LS", "LE")), ("RE", ("RS", "RE")),
                            ("LK", ("LH", "LK")), ("RK", ("RH", "RK"))),
               "v": (("LA", ("LA",)), ("RA", ("RA",)))}

#: A limb moves a frame if turning each of its DOFs by this much [rad] moves it this far [m].
_PROBE_RAD, _MOVES_M = 0.1, 1e-3

SOURCES = {
    "effects": "the map's [[effects]] pairs: the trace's effect_position against effect_target "
               "(the scaled demonstrator), both in the root frame",
    "default": "the robot's hands (links named *hand) and feet, each paired with the "
               "demonstrator hand or ankle whose limb moves it most through the map: the "
               "trace's effect_position against effect_target, both in the root frame",
}


@dataclass(frozen=True)
class PointPaths:
    """Per effect point, the robot's path and the demonstration's.

    Attributes:
        names: (P,) the pairs' names (``"point->frame"``).
        robot: (K, P, 3) the robot's points [m] in its root frame, one row per recorded step.
        reference: (K + 1, P, 3) the scaled demonstrator's points [m] in the root target's
            frame: the robot's start, then one row per recorded step (the clip's last frame
            held after the clip).
        mapped: (K + 1, P, 3) or None: the frames under the induced targets [m], root frame,
            the robot's start first.
        source: ``"effects"`` or ``"default"`` (:data:`SOURCES`).
    """

    names: tuple[str, ...]
    robot: np.ndarray
    reference: np.ndarray
    mapped: np.ndarray | None
    source: str


def stand_in_frames(model: Any, floating_base: bool) -> tuple[str, ...]:
    """The robot links standing for its hands and feet: links named ``*hand`` and, for a
    free-standing robot, its feet (``model.feet``)."""
    links = tuple(getattr(model, "link_names", ()))
    hands = tuple(n for n in links if n.lower().endswith("hand"))
    feet = tuple(getattr(model, "feet", ()) or ()) if floating_base else ()
    return hands + tuple(f for f in feet if f not in hands)


def default_pairs(C: Any, demonstrator: Any, model: Any, standing: np.ndarray,
                  floating_base: bool) -> tuple[EffectPair, ...]:
    """Effect pairs for the robot's hands and feet (:func:`stand_in_frames`).

    Each frame follows the demonstrator point of :data:`LIMB_POINTS` whose limb moves it
    most: each limb's DOFs are turned by 0.1 rad from the demonstrator's rest, mapped
    through ``C`` and the frame's displacement measured by forward kinematics from the
    standing pose; a frame no limb moves by 1 mm is left out. Scales: the default (the
    chains' length ratio).
    """
    limbs = LIMB_POINTS.get(getattr(demonstrator, "name", ""), ())
    frames = stand_in_frames(model, floating_base)
    if not limbs or not frames or not hasattr(model, "frame_id"):
        return ()
    rows = list(C.rows)
    rest = np.zeros((1, len(rows)))
    base = C.target_state(rest)[0]

    def where(target: np.ndarray) -> np.ndarray:
        state = np.where(C.eps > 0, target, standing)
        model.update(state)
        return np.array([model.frame_position(f) for f in frames])

    at_rest = where(base)
    moves = np.zeros((len(limbs), len(frames)))
    for i, (_, segs) in enumerate(limbs):
        probe = rest.copy()
        for j, r in enumerate(rows):
            if r.split(".", 1)[0] in segs:
                probe[0, j] = _PROBE_RAD
        moves[i] = np.linalg.norm(where(C.target_state(probe)[0]) - at_rest, axis=1)
    model.update(standing)
    pairs = []
    for k, f in enumerate(frames):
        i = int(np.argmax(moves[:, k]))
        if moves[i, k] >= _MOVES_M:
            pairs.append(EffectPair(limbs[i][0], f))
    return tuple(pairs)


def with_default_pairs(C: Any, demonstrator: Any, imitator: Any) -> Any:
    """``C`` itself if it has effect pairs, else ``C`` with :func:`default_pairs`."""
    if C.effects:
        return C
    pairs = default_pairs(C, demonstrator, imitator.model, imitator.standing,
                          imitator.floating_base)
    return dataclasses.replace(C, effects=pairs) if pairs else C


def _rows_xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.column_stack([wxyz[:, :3], wxyz[:, 4:7], wxyz[:, 3:4]])


def point_paths(retargeting: Any, source: str = "effects") -> PointPaths:
    """The effect points' paths of a :class:`~bodymap.retarget.files.Retargeting` (module
    doc); ``source`` says where its pairs came from (:data:`SOURCES`).

    Raises:
        ConfigError: the trace has no effect points (a map without pairs on a robot with
            neither hands nor feet, or a built-in rig).
    """
    from bodymap.effects.positions import frame_positions

    r = retargeting
    a = r.run.arrays
    if "effect_position" not in a or "effect_target" not in a:
        raise ConfigError(f"the run of {r.imitator.name!r} recorded no effect points (its map "
                          "has no [[effects]] table and the robot no hands (links named "
                          "*hand) or feet)")
    names = tuple(str(n) for n in a["effect_names"])
    frames = tuple(n.split("->", 1)[1] for n in names)
    im = r.imitator
    bases = _rows_xyzw(r.base) if im.floating_base else None
    S = a["imitator_state"]
    x, root, yaw = frame_positions(im.model, S, bases, frames)
    robot = relative_positions(x, root, yaw)
    target = relative_positions(a["effect_target"], a["effect_root_target"],
                                a["effect_heading_target"])
    eps = r.run.correspondence.eps
    goal = np.clip(np.where(eps > 0, a["target_state"], S), im.lower, im.upper)
    gx, groot, gyaw = frame_positions(im.model, goal, bases, frames)
    mapped = relative_positions(gx, groot, gyaw)
    if source not in SOURCES:
        raise ConfigError(f"source={source!r}; expected one of {', '.join(SOURCES)}")
    return PointPaths(names, robot, np.concatenate([robot[:1], target]),
                      np.concatenate([robot[:1], mapped]), source)


__all__ = ["LIMB_POINTS", "SOURCES", "PointPaths", "default_pairs", "point_paths",
           "stand_in_frames", "with_default_pairs"]
