"""Where a retargeting run starts: the standing pose, the feet, and the base on the ground.

:func:`run_start` decides, once per :class:`~bodymap.retarget.runner.Retargeter`, the pose
every run starts in (:func:`bodymap.standing.choose_standing`: a map's ``[robot]``
standing table, else its ``[offset]``, else the robot's own standing pose), the feet (a
map's ``[robot] feet``, else the named robot's, else the guess), and for a free-standing
robot the base on the ground (:func:`bodymap.standing.standing_base`, the same in both
worlds), with each foot's height at the start checked against the run's ``contact_tol``.
What it found and every doubt go to ``summary.json`` (``retarget.start``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bodymap.body import Body
from bodymap.retarget.robot_table import RobotTable
from bodymap.robot import Robot
from bodymap.robots import NAMED_ROBOTS, Imitator
from bodymap.standing import FOUND_SOURCE, choose_standing, foot_report, standing_base

__all__ = ["RunStart", "run_start"]


@dataclass(frozen=True)
class RunStart:
    """The start of every run of a retargeter.

    Attributes:
        pose: (m,) the standing pose [rad] (also the imitator's ``standing``).
        source: Where the pose came from.
        base: (7,) the root's start pose (xyz [m], quaternion xyzw); identity for a mount.
        feet: The foot links ((): a mounted robot or a paper body).
        feet_source: How the feet were chosen.
        feet_at_start: :func:`bodymap.standing.foot_report` of the start.
        tol: The tolerance [m] a foot may stand above the ground at the start.
        warnings: What the user should know (also printed by ``bodymap retarget``).
    """

    pose: np.ndarray
    source: str
    base: np.ndarray
    feet: tuple[str, ...] = ()
    feet_source: str = ""
    feet_at_start: dict[str, dict[str, Any]] = field(default_factory=dict)
    tol: float = 0.0
    warnings: tuple[str, ...] = ()

    @property
    def base_height(self) -> float:
        """The root's height above the ground at the start [m]."""
        return float(self.base[2])

    def summary(self) -> dict[str, Any]:
        return {"standing_source": self.source, "base_height_m": self.base_height,
                "feet": list(self.feet), "feet_source": self.feet_source,
                "feet_at_start": self.feet_at_start, "contact_tol_m": self.tol,
                "warnings": list(self.warnings)}


def _with_feet(im: Imitator, feet: tuple[str, ...]) -> Imitator:
    robot = Robot.from_urdf(im.model.path, floating_base=True, name=im.model.name, feet=feet)
    return dataclasses.replace(im, model=robot)


def _feet_source(im: Imitator, table: RobotTable) -> str:
    feet = ", ".join(im.model.feet)
    if table.feet is not None:
        return f"declared in the map's [robot] table: {feet}"
    if im.kind == "named" and NAMED_ROBOTS[im.name].feet:
        return f"declared by the named robot {im.name!r}: {feet}"
    return (f"feet found from collision shapes (the lowest leaf links at the zero pose; none "
            f"declared: give them as the map's [robot] feet): {feet}")


def run_start(im: Imitator, C: Any, demonstrator: Any, table: RobotTable, tol: float
              ) -> tuple[Imitator, RunStart]:
    """The imitator as the runs use it (its standing pose and feet set) and their start.

    Args:
        im: The imitator as loaded.
        C: The run's correspondence, conformed to the bodies.
        demonstrator: The demonstrator body.
        table: The map's ``[robot]`` table.
        tol: The balance's ``contact_tol`` [m].

    Raises:
        UnknownNameError: a declared foot or standing DOF the robot does not have.
    """
    warnings: list[str] = []
    is_robot = isinstance(im.model, Robot)
    if table.feet is not None and is_robot and im.floating_base:
        im = _with_feet(im, table.feet)
    elif table.feet is not None:
        warnings.append("the map's [robot] feet are ignored: the robot is not free-standing")
    own = {"named": f"the named robot {im.name!r}'s standing pose",
           "rig": "the rig's rest state", "urdf": "the zero pose within the limits"}[im.kind]
    find = im.kind == "urdf" and im.floating_base and is_robot and bool(im.model.feet)
    choice = choose_standing(im.model, im.standing, own, C, demonstrator, table.standing, find)
    if choice.clipped:
        warnings.append(f"the standing pose ({choice.source}) is outside the joint limits at "
                        f"{', '.join(choice.clipped)}: clipped into them")
    im = dataclasses.replace(im, standing=choice.pose)
    base = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    if not (im.floating_base and is_robot and im.model.feet) or isinstance(im.model, Body):
        return im, RunStart(choice.pose, choice.source, base, warnings=tuple(warnings))
    if choice.source == FOUND_SOURCE:
        warnings.append("no standing pose given (no [offset] or [robot] standing in the map): "
                        f"the run starts at a pose {FOUND_SOURCE}")
    elif choice.source == own and im.kind == "urdf":
        warnings.append("no standing pose given (no [offset] or [robot] standing in the map) "
                        "and none found: the run starts at the zero pose")
    base = standing_base(im.model, choice.pose)
    feet = foot_report(im.model, choice.pose, base, tol)
    high = {f: r["height_m"] for f, r in feet.items() if r["height_m"] > tol}
    if high:
        warnings.append("feet above the ground at the start by more than "
                        f"{tol * 1000:.0f} mm (taken as lifted): "
                        + ", ".join(f"{f} {h * 1000:.1f} mm" for f, h in high.items()))
    return im, RunStart(choice.pose, choice.source, base, tuple(im.model.feet),
                        _feet_source(im, table), feet, tol, tuple(warnings))
