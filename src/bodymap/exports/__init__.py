"""Retargeted motions for training: :class:`RobotMotion` (root pose, joint positions by
name, optional link positions) and its files (``bodymap`` run folder, ``csv``, ``npz``, the
GMR-layout ``pkl``), :func:`read_robot_motion` reading any of them by suffix."""

from bodymap.exports.formats import (
    EXPORT_FILES,
    FORMATS,
    parse_formats,
    read_robot_motion,
    write_exports,
    write_robot_motion,
)
from bodymap.exports.motion import MOTION_FORMAT, RobotMotion

__all__ = ["EXPORT_FILES", "FORMATS", "MOTION_FORMAT", "RobotMotion", "parse_formats",
           "read_robot_motion", "write_exports", "write_robot_motion"]
