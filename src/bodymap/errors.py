"""Exceptions raised by bodymap.

Every error the package raises derives from :class:`BodymapError`, so a caller can catch
one type. Subclasses carry the context a user needs to fix the input: the bad value and
what would have been valid.
"""

from __future__ import annotations

from collections.abc import Iterable


class BodymapError(Exception):
    """Root of every bodymap error."""


class BodyError(BodymapError):
    """A body (segment tree) is malformed: unknown parent, cycle, bad length, duplicate name."""


class CorrespondenceError(BodymapError):
    """A correspondence matrix or file is invalid (shape, weights, names, body mismatch)."""


class ShapeError(BodymapError, ValueError):
    """An array has the wrong shape; the message gives the expected one."""


class ConfigError(BodymapError, ValueError):
    """An option or parameter has a bad value; the message gives the valid range."""


class UnknownNameError(ConfigError, KeyError):
    """A DOF, segment, joint, body or scenario name that does not exist.

    The message lists the names that do exist. It is a :class:`ConfigError` (a bad input
    value) and a ``KeyError`` (a failed lookup).
    """

    def __init__(self, kind: str, name: str, valid: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.valid = list(valid)
        shown = ", ".join(self.valid[:60]) + (" ..." if len(self.valid) > 60 else "")
        super().__init__(f"unknown {kind} {name!r}; valid {kind}s: {shown}")

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0])


class RobotLoadError(BodymapError):
    """A URDF file could not be loaded; the message names the file and the reason."""


class MotionFileError(BodymapError):
    """A motion file (DeepMimic clip, BVH) is malformed; the message names file and place."""


class SolverError(BodymapError):
    """A QP solver is unknown, not installed, or failed in a way slack could not absorb."""
