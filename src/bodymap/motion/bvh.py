"""Biovision Hierarchy (BVH) files as :class:`MotionClip`.

A BVH file has a ``HIERARCHY`` (one ``ROOT``, nested ``JOINT`` and ``End Site`` blocks, each
with an ``OFFSET`` and, for joints, ``CHANNELS``) and a ``MOTION`` section (``Frames:``,
``Frame Time:``, then one row of channel values per frame). Rotations are in degrees and are
applied in the order the channels are listed: ``CHANNELS 3 Zrotation Xrotation Yrotation``
means the local rotation ``Rz @ Rx @ Ry``. A joint's world frame is its parent's, translated by
its offset, then rotated: ``p = p_parent + R_parent @ offset``, ``R = R_parent @ R_local``.
Position channels (usually only the root's) *replace* the matching offset component, as in
most readers.

Positions are scaled by ``scale`` (0.01 for a file in centimetres) and turned into bodymap's
frame (z up, x forward) by :func:`~bodymap.motion.skeleton.axes_matrix` from the file's
``up`` and ``forward`` axes.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bodymap.errors import ConfigError, MotionFileError
from bodymap.limits import (
    FRAME_TIME_RANGE,
    MAX_BVH_LENGTH,
    MAX_BVH_ROTATION,
    MAX_DURATION,
    MAX_FRAMES,
)
from bodymap.motion.skeleton import (
    MotionClip,
    Skeleton,
    _signed_axis,
    axes_matrix,
    quat_from_axis_angle,
    quat_multiply,
)

__all__ = ["BvhData", "BvhJoint", "load_bvh", "read_bvh"]

_CHANNELS = {
    "xposition": ("position", 0),
    "yposition": ("position", 1),
    "zposition": ("position", 2),
    "xrotation": ("rotation", 0),
    "yrotation": ("rotation", 1),
    "zrotation": ("rotation", 2),
}
_TOKEN = re.compile(r"[{}]|[^\s{}]+")
#: Words of the hierarchy that end a CHANNELS list early (a count larger than the names).
_KEYWORDS = {"JOINT", "END", "OFFSET", "CHANNELS", "ROOT", "MOTION", "{", "}"}


@dataclass(frozen=True)
class BvhJoint:
    """One ``ROOT``, ``JOINT`` or ``End Site`` of a BVH hierarchy.

    Attributes:
        name: joint name (an End Site is named after its parent: ``"<parent>_end"``).
        parent: index of the parent joint, -1 for the root.
        offset: (3,) offset from the parent, in the file's units and axes.
        channels: channel names as written (``"Xposition"``, ``"Zrotation"``, ...).
        first_column: index of this joint's first channel in a motion row.
        line: the line where the joint is declared.
        end_site: True for an ``End Site`` (no channels).
    """

    name: str
    parent: int
    offset: tuple[float, float, float]
    channels: tuple[str, ...]
    first_column: int
    line: int
    end_site: bool = False


@dataclass(frozen=True, eq=False)
class BvhData:
    """A parsed BVH file, in the file's own units and axes.

    Attributes:
        joints: the hierarchy in file order (parents before children).
        frame_time: ``Frame Time`` [s].
        motion: (T, C) channel values per frame, rotations in degrees.
        source: the file read.
    """

    joints: tuple[BvhJoint, ...]
    frame_time: float
    motion: np.ndarray
    source: str

    @property
    def frames(self) -> int:
        """Number of frames T."""
        return int(self.motion.shape[0])

    def skeleton(self) -> Skeleton:
        """The joint tree with the file's offsets."""
        return Skeleton(
            tuple(j.name for j in self.joints),
            tuple(j.parent for j in self.joints),
            np.array([j.offset for j in self.joints]),
        )

    def positions(self) -> np.ndarray:
        """(T, J, 3) joint world positions in the file's units and axes, by FK."""
        n_frames, joints = self.frames, self.joints
        rot = np.zeros((n_frames, len(joints), 4))
        rot[..., 0] = 1.0
        trans = np.broadcast_to(
            np.array([j.offset for j in joints]), (n_frames, len(joints), 3)
        ).copy()
        has_moving_offsets = False
        for j, joint in enumerate(joints):
            for k, channel in enumerate(joint.channels):
                kind, axis = _CHANNELS[channel.lower()]
                values = self.motion[:, joint.first_column + k]
                if kind == "position":
                    trans[:, j, axis] = values
                    has_moving_offsets |= j > 0
                else:
                    unit = np.zeros(3)
                    unit[axis] = 1.0
                    rot[:, j] = quat_multiply(
                        rot[:, j], quat_from_axis_angle(unit, np.radians(values))
                    )
        return self.skeleton().forward(trans[:, 0], rot, trans if has_moving_offsets else None)


class _Tokens:
    """Tokens of the HIERARCHY part with their line numbers."""

    def __init__(self, path: Path, lines: list[str]) -> None:
        self.path = path
        self.items: list[tuple[str, int]] = []
        self.pos = 0
        self.lines = lines

    def error(self, line: int, message: str) -> MotionFileError:
        return MotionFileError(f"{self.path}: line {line}: {message}")

    def peek(self) -> tuple[str, int]:
        if self.pos >= len(self.items):
            last = self.items[-1][1] if self.items else 1
            raise self.error(last, "file ends inside the HIERARCHY (truncated file?)")
        return self.items[self.pos]

    def next(self) -> tuple[str, int]:
        tok = self.peek()
        self.pos += 1
        return tok

    def expect(self, word: str, context: str) -> int:
        tok, line = self.next()
        if tok.lower() != word.lower():
            raise self.error(line, f"expected {word!r} {context}, found {tok!r}")
        return line

    def rest_of_line(self, line: int) -> list[str]:
        out = []
        while self.pos < len(self.items) and self.items[self.pos][1] == line:
            tok = self.items[self.pos][0]
            if tok in "{}":
                break
            out.append(tok)
            self.pos += 1
        return out

    def number(self, what: str, integer: bool = False) -> float:
        tok, line = self.next()
        try:
            value = int(tok) if integer else float(tok)
        except ValueError:
            raise self.error(
                line, f"{what}: {tok!r} is not {'an integer' if integer else 'a number'}"
            ) from None
        if not integer and not math.isfinite(value):  # an int is finite however long
            raise self.error(line, f"{what}: {tok!r} is not finite")
        if not integer and abs(value) > MAX_BVH_LENGTH:
            raise self.error(line, f"{what}: {tok} is out of range; expected "
                                   f"-{MAX_BVH_LENGTH:g}..{MAX_BVH_LENGTH:g} (file units)")
        return value


def _parse_hierarchy(tokens: _Tokens) -> list[BvhJoint]:
    joints: list[BvhJoint] = []
    columns = 0

    def offset(name: str) -> tuple[float, float, float]:
        line = tokens.expect("OFFSET", f"after the opening brace of {name!r}")
        xyz = tuple(tokens.number(f"OFFSET of {name!r} (line {line})") for _ in range(3))
        return xyz  # type: ignore[return-value]

    def joint_block(name: str, parent: int, line: int) -> None:
        nonlocal columns
        tokens.expect("{", f"after joint {name!r}")
        off = offset(name)
        channels: tuple[str, ...] = ()
        tok, tline = tokens.peek()
        if tok.upper() == "CHANNELS":
            tokens.next()
            count = int(tokens.number(f"CHANNELS count of {name!r}", integer=True))
            if not 0 <= count <= 6:
                raise tokens.error(tline, f"CHANNELS count of {name!r} is {count}; expected 0..6")
            names = []
            for _ in range(count):
                ch, cline = tokens.next()
                if ch.lower() not in _CHANNELS and (ch.upper() in _KEYWORDS or cline != tline):
                    listed = f" ({' '.join(names)})" if names else ""
                    raise tokens.error(
                        tline,
                        f"CHANNELS count of {name!r} is {count} but {len(names)} channel "
                        f"names follow{listed}",
                    )
                if ch.lower() not in _CHANNELS:
                    raise tokens.error(
                        cline,
                        f"unknown channel {ch!r} of {name!r}; valid: Xposition, Yposition, "
                        "Zposition, Xrotation, Yrotation, Zrotation",
                    )
                names.append(ch)
            if len({c.lower() for c in names}) != len(names):
                raise tokens.error(tline, f"repeated channel in {names} of {name!r}")
            channels = tuple(names)
        index = len(joints)
        joints.append(BvhJoint(name, parent, off, channels, columns, line))
        columns += len(channels)
        while True:
            tok, tline = tokens.next()
            key = tok.upper()
            if key == "}":
                return
            if key == "JOINT":
                child = " ".join(tokens.rest_of_line(tline))
                if not child:
                    raise tokens.error(tline, f"JOINT without a name (in {name!r})")
                joint_block(child, index, tline)
            elif key == "END":
                site = tokens.rest_of_line(tline)
                if [s.lower() for s in site] != ["site"]:
                    raise tokens.error(tline, f"expected 'End Site', found 'End {' '.join(site)}'")
                tokens.expect("{", "after End Site")
                end_off = offset(f"{name} End Site")
                tokens.expect("}", f"closing End Site of {name!r}")
                joints.append(BvhJoint(f"{name}_end", index, end_off, (), columns, tline, True))
            else:
                raise tokens.error(
                    tline,
                    f"unexpected {tok!r} in joint {name!r}; expected JOINT, End Site or '}}'",
                )

    tokens.expect("HIERARCHY", "at the start of the file")
    line = tokens.expect("ROOT", "after HIERARCHY")
    name = " ".join(tokens.rest_of_line(line))
    if not name:
        raise tokens.error(line, "ROOT without a name")
    joint_block(name, -1, line)
    tok, tline = tokens.items[tokens.pos] if tokens.pos < len(tokens.items) else ("", 0)
    if tok.upper() == "ROOT":
        raise tokens.error(tline, "a second ROOT: files with several hierarchies are not supported")
    seen: dict[str, int] = {}
    for j in joints:
        if j.name in seen:
            raise tokens.error(j.line, f"joint name {j.name!r} already used on line {seen[j.name]}")
        seen[j.name] = j.line
    return joints


def load_bvh(path: str | os.PathLike[str]) -> BvhData:
    """Parse a BVH file (no unit or axis change).

    Raises:
        MotionFileError: with the file and line for a malformed hierarchy (missing brace,
            OFFSET or name, unknown channel, truncated file), a bad ``Frames:`` or
            ``Frame Time:``, a motion row with the wrong number of values or a non-number,
            NaN or infinity (line, frame, column), or fewer/more rows than ``Frames:`` says;
            values outside the ranges of :mod:`bodymap.limits`: more than ``MAX_FRAMES``
            frames, a ``Frame Time`` outside ``FRAME_TIME_RANGE``, a clip spanning more
            than ``MAX_DURATION``, an offset or position beyond ``MAX_BVH_LENGTH``, a
            rotation beyond ``MAX_BVH_ROTATION`` (line, frame, column, value, range).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise MotionFileError(f"{path}: cannot read BVH file: {exc}") from exc
    lines = text.splitlines()
    motion_line = next((i for i, ln in enumerate(lines) if ln.strip().upper() == "MOTION"), None)
    tokens = _Tokens(path, lines)
    head = lines if motion_line is None else lines[:motion_line]
    for number, ln in enumerate(head, start=1):
        tokens.items.extend((tok, number) for tok in _TOKEN.findall(ln))
    joints = _parse_hierarchy(tokens)
    if tokens.pos < len(tokens.items):
        tok, line = tokens.items[tokens.pos]
        raise tokens.error(line, f"unexpected {tok!r} after the hierarchy; expected MOTION")
    if motion_line is None:
        raise tokens.error(len(lines), "no MOTION section (truncated file?)")
    n_columns = sum(len(j.channels) for j in joints)

    def header(index: int, label: str) -> str:
        if index >= len(lines):
            raise tokens.error(len(lines), f"file ends before {label!r} (truncated file?)")
        ln = lines[index].strip()
        if not ln.lower().startswith(label.lower()):
            raise tokens.error(index + 1, f"expected {label!r}, found {ln!r}")
        return ln[len(label) :].strip()

    value = header(motion_line + 1, "Frames:")
    try:
        n_frames = int(value)
    except ValueError:
        raise tokens.error(motion_line + 2, f"Frames: {value!r} is not an integer") from None
    if n_frames < 1:
        raise tokens.error(motion_line + 2, f"Frames: {n_frames}; a clip needs at least 1 frame")
    if n_frames > MAX_FRAMES:
        raise tokens.error(motion_line + 2, f"Frames: {n_frames}; at most {MAX_FRAMES} are read")
    value = header(motion_line + 2, "Frame Time:")
    try:
        frame_time = float(value)
    except ValueError:
        raise tokens.error(motion_line + 3, f"Frame Time: {value!r} is not a number") from None
    lo, hi = FRAME_TIME_RANGE
    if not lo <= frame_time <= hi:
        raise tokens.error(motion_line + 3, f"Frame Time: {value} s is out of range; expected "
                                            f"{lo:g}..{hi:g} s")
    if (n_frames - 1) * frame_time > MAX_DURATION:
        raise tokens.error(motion_line + 2, f"Frames: {n_frames} at {frame_time:g} s span "
                                            f"{(n_frames - 1) * frame_time:.6g} s; a clip may "
                                            f"span at most {MAX_DURATION:g} s")
    bound = np.array([MAX_BVH_LENGTH if _CHANNELS[c.lower()][0] == "position"
                      else MAX_BVH_ROTATION for j in joints for c in j.channels])

    motion = np.empty((n_frames, n_columns))
    frame = 0
    for index in range(motion_line + 3, len(lines)):
        fields = lines[index].split()
        if not fields:
            continue
        where = f"frame {frame}" if frame < n_frames else "after the last frame"
        if frame >= n_frames:
            raise tokens.error(index + 1, f"more motion rows than 'Frames: {n_frames}' ({where})")
        if len(fields) != n_columns:
            raise tokens.error(
                index + 1,
                f"frame {frame} has {len(fields)} values, expected {n_columns} (one per channel)",
            )
        try:
            motion[frame] = np.array(fields, dtype=float)
        except ValueError:
            for k, f in enumerate(fields):
                try:
                    float(f)
                except ValueError:
                    place = f"frame {frame}, value {k + 1} ({_column_name(joints, k)})"
                    raise tokens.error(index + 1, f"{place}: {f!r} is not a number") from None
        bad = np.flatnonzero(~(np.abs(motion[frame]) <= bound))
        if bad.size:
            k = int(bad[0])
            place = f"frame {frame}, value {k + 1} ({_column_name(joints, k)})"
            if not math.isfinite(motion[frame, k]):
                raise tokens.error(index + 1, f"{place}: {fields[k]!r} is not finite")
            unit = "file units" if bound[k] == MAX_BVH_LENGTH else "deg"
            raise tokens.error(index + 1, f"{place}: {fields[k]} is out of range; expected "
                                          f"-{bound[k]:g}..{bound[k]:g} {unit}")
        frame += 1
    if frame < n_frames:
        raise tokens.error(
            len(lines), f"file ends after {frame} of {n_frames} frames (truncated file?)"
        )
    motion.setflags(write=False)
    return BvhData(tuple(joints), frame_time, motion, str(path))


def _column_name(joints: list[BvhJoint], column: int) -> str:
    for j in joints:
        if j.first_column <= column < j.first_column + len(j.channels):
            return f"{j.name}.{j.channels[column - j.first_column]}"
    return "?"


def read_bvh(
    path: str | os.PathLike[str],
    *,
    scale: float = 1.0,
    up: str = "y",
    forward: str | None = None,
    end_sites: bool = True,
) -> MotionClip:
    """A BVH file as a :class:`MotionClip` in bodymap's frame (z up, x forward) [m].

    Args:
        path: the ``.bvh`` file.
        scale: metres per file unit (0.01 for centimetres, 0.0254 for inches).
        up: the file's up axis (``"y"``, the usual BVH convention, or ``"z"``; signs allowed).
        forward: the way the file's character faces; default ``"z"`` for a y-up file (the
            common convention) and ``"x"`` for a z-up one.
        end_sites: keep End Sites as joints named ``"<parent>_end"`` (fingertips, head top,
            toes); drop them with False.
    """
    if not (math.isfinite(scale) and scale > 0.0):
        raise ConfigError(f"scale must be > 0 (metres per file unit), got {scale}")
    _signed_axis(up, "up")  # names the up axis if it is not one
    if forward is None:
        letter = up.strip().lstrip("+-").lower()
        defaults = {"y": "z", "z": "x"}
        if letter not in defaults:
            raise ConfigError(f"give forward= for up axis {up!r} (no default)")
        forward = defaults[letter]
    rotation = axes_matrix(up, forward)
    data = load_bvh(path)
    pos = data.positions() * scale @ rotation.T
    names = [j.name for j in data.joints]
    parents = [j.parent for j in data.joints]
    if not end_sites:
        keep = [i for i, j in enumerate(data.joints) if not j.end_site]
        remap = {old: new for new, old in enumerate(keep)}
        pos = pos[:, keep]
        names = [names[i] for i in keep]
        parents = [remap[parents[i]] if parents[i] >= 0 else -1 for i in keep]
    return MotionClip(
        joint_names=tuple(names),
        parents=tuple(parents),
        positions=pos,
        times=data.frame_time * np.arange(data.frames),
        frame_time=data.frame_time,
        source=str(path),
        loop=False,
    )
