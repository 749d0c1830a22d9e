"""A map's ``[robot]`` table: what the map declares about the robot it drives.

.. code-block:: toml

    [robot]
    feet = ["toe_fr", "toe_fl", "toe_hr", "toe_hl"]   # the contact links

    [robot.standing]                                  # the start pose [rad]
    abduct_fr_to_thigh_fr_j = -0.8

Both keys are optional. ``feet`` replaces the guess (the lowest leaf links at the zero pose);
``standing`` the start pose (over the map's ``[offset]``; DOFs it does not name keep the
robot's own standing value). The table is read here, checked against the robot in
:class:`~bodymap.retarget.runner.Retargeter`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

from bodymap.correspondence import Correspondence
from bodymap.errors import CorrespondenceError

__all__ = ["RobotTable", "robot_table"]

_KEYS = ("feet", "standing")


@dataclass(frozen=True)
class RobotTable:
    """A map's ``[robot]`` table.

    Attributes:
        feet: Contact link names, or None (not declared).
        standing: ``{DOF name: value [rad]}``, or None (not declared).
    """

    feet: tuple[str, ...] | None = None
    standing: dict[str, float] | None = None


def robot_table(spec: str | os.PathLike[str] | Correspondence) -> RobotTable:
    """The ``[robot]`` table of the map file ``spec`` (empty for a Correspondence object or a
    file without one).

    Raises:
        CorrespondenceError: a table that is not one, unknown keys, ``feet`` not a list of
            names, ``standing`` not a table of finite numbers (the message names the file).
    """
    if isinstance(spec, Correspondence):
        return RobotTable()
    from bodymap.retarget.maps import _map_file, _toml

    path = _map_file(spec)
    d: Any = _toml(path).get("robot")
    if d is None:
        return RobotTable()
    where = f"{path}: [robot]"
    if not isinstance(d, dict):
        raise CorrespondenceError(f"{where} must be a table, got {type(d).__name__}")
    unknown = [k for k in d if k not in _KEYS]
    if unknown:
        raise CorrespondenceError(f"{where}: unknown key {unknown[0]!r}; expected "
                                  f"{' or '.join(_KEYS)}")
    feet = d.get("feet")
    if feet is not None and not (isinstance(feet, list) and feet
                                 and all(isinstance(f, str) for f in feet)):
        raise CorrespondenceError(f"{where}: feet must be a list of link names, got {feet!r}")
    standing = d.get("standing")
    if standing is not None:
        if not isinstance(standing, dict):
            raise CorrespondenceError(f"{where}: standing must be a table {{DOF = value [rad]}}, "
                                      f"got {standing!r}")
        for k, v in standing.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise CorrespondenceError(f"{where}.standing: {k} = {v!r}; expected a finite "
                                          "angle [rad]")
        standing = {k: float(v) for k, v in standing.items()}
    return RobotTable(None if feet is None else tuple(feet), standing)
