"""DeepMimic motion clips (``pybullet_data/data/motions/humanoid3d_*.txt``) as :class:`MotionClip`.

A clip is JSON ``{"Loop": "wrap" | "none", "Frames": [[...44 numbers...], ...]}``; each frame is

    duration [s], root position xyz [m], root orientation (w, x, y, z),
    chest, neck, right hip (quaternions), right knee [rad], right ankle, right shoulder
    (quaternions), right elbow [rad], left hip, left knee, left ankle, left shoulder, left elbow

and animates PyBullet's DeepMimic humanoid (``pybullet_data/humanoid/humanoid.urdf``, loaded
with ``globalScaling=0.25`` by PyBullet's DeepMimic environment). Clips are **y up**, and the
humanoid faces **+x** (the walk's root moves 1.24 m along +x, ~0 along z; the right hip sits
at local +z = forward x up). Positions are converted with ``(x, y, z) -> (x, -z, y)``, i.e. a
+90° rotation about x, to bodymap's z up, x forward, right side -y.

The skeleton's joint offsets are read from the URDF; the head, heel and toe points are taken
from the URDF's collision geometry (neck sphere centre, sole corners of the foot box).
"""

from __future__ import annotations

import json
import os
import statistics
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from bodymap.errors import ConfigError, MotionFileError, RobotLoadError
from bodymap.limits import (
    FRAME_TIME_RANGE,
    MAX_DURATION,
    MAX_FRAMES,
    MAX_JOINT_ANGLE,
    MAX_POSITION,
)
from bodymap.motion.skeleton import MotionClip, Skeleton, axes_matrix
from bodymap.urdf_reader import UrdfShape, read_urdf

__all__ = [
    "DEEPMIMIC_FIELDS",
    "DEEPMIMIC_SCALE",
    "FRAME_LENGTH",
    "Y_UP_TO_Z_UP",
    "DeepMimicPoses",
    "deepmimic_positions",
    "humanoid_skeleton",
    "humanoid_urdf_path",
    "load_deepmimic",
    "read_deepmimic",
]

#: The scale PyBullet's DeepMimic environment loads ``humanoid.urdf`` with (a 1.6 m human).
DEEPMIMIC_SCALE = 0.25

#: Clip (y up, facing +x) to bodymap (z up, facing +x): ``p_bodymap = Y_UP_TO_Z_UP @ p_clip``.
Y_UP_TO_Z_UP = axes_matrix(up="y", forward="x")

#: ``(field, first index, width)`` of each part of a frame, in file order.
DEEPMIMIC_FIELDS: tuple[tuple[str, int, int], ...] = (
    ("duration", 0, 1),
    ("root_position", 1, 3),
    ("root", 4, 4),
    ("chest", 8, 4),
    ("neck", 12, 4),
    ("right_hip", 16, 4),
    ("right_knee", 20, 1),
    ("right_ankle", 21, 4),
    ("right_shoulder", 25, 4),
    ("right_elbow", 29, 1),
    ("left_hip", 30, 4),
    ("left_knee", 34, 1),
    ("left_ankle", 35, 4),
    ("left_shoulder", 39, 4),
    ("left_elbow", 43, 1),
)
#: Numbers in one frame.
FRAME_LENGTH = 44

_QUAT_FIELDS = tuple((n, i) for n, i, w in DEEPMIMIC_FIELDS if w == 4)
_ANGLE_FIELDS = tuple((n, i) for n, i, w in DEEPMIMIC_FIELDS if w == 1 and n != "duration")
#: (9, 4) frame columns of the quaternions, in ``_QUAT_FIELDS`` order.
_QUAT_COLUMNS = np.array([[i, i + 1, i + 2, i + 3] for _, i in _QUAT_FIELDS])


def _field_of(index: int) -> str:
    for name, start, width in DEEPMIMIC_FIELDS:
        if start <= index < start + width:
            if width == 1:
                return name
            part = "xyz"[index - start] if name == "root_position" else "wxyz"[index - start]
            return f"{name}.{part}"
    return "?"


def _numbers(frames: list) -> np.ndarray | None:
    """(T, 44) float array of ``frames`` if every frame is a list of 44 numbers (JSON
    ``true``/``false`` are not numbers here, though numpy would take them), else None."""
    if not (
        all(type(f) is list and len(f) == FRAME_LENGTH for f in frames)
        and {type(v) for f in frames for v in f} <= {float, int}
    ):
        return None
    try:
        return np.array(frames, dtype=float)
    except OverflowError:  # an integer too large for a float
        return None


# --------------------------------------------------------------------------- poses


@dataclass(frozen=True, eq=False)
class DeepMimicPoses:
    """The numbers of a DeepMimic clip, checked, with quaternions normalised.

    Everything is in the clip's own frame (y up); quaternions are ``(w, x, y, z)``.

    Attributes:
        durations: (T,) duration of each frame [s] (the last is usually 0).
        root_position: (T, 3) root (pelvis) position [m].
        rotations: joint name -> (T, 4) unit quaternion; ``"root"`` is the world orientation
            of the pelvis, the others are local rotations of spherical joints.
        angles: joint name -> (T,) revolute angle [rad] (knees, elbows).
        loop: True for ``"Loop": "wrap"``.
        source: the file read.
        max_quat_norm_error: largest ``| |q| - 1 |`` found before normalising.
    """

    durations: np.ndarray
    root_position: np.ndarray
    rotations: dict[str, np.ndarray]
    angles: dict[str, np.ndarray]
    loop: bool
    source: str
    max_quat_norm_error: float

    @property
    def frames(self) -> int:
        """Number of frames T."""
        return int(self.durations.shape[0])

    @property
    def times(self) -> np.ndarray:
        """(T,) start time of each frame [s]: cumulative durations, from 0."""
        return np.concatenate(([0.0], self.durations[:-1].cumsum()))


def _frame_lines(text: str) -> list[int]:
    """Best-effort 1-based line where each element of ``"Frames"`` starts (for messages)."""
    key = text.find('"Frames"')
    start = text.find("[", key) if key >= 0 else -1
    if start < 0:
        return []
    lines: list[int] = []
    line = text.count("\n", 0, start) + 1
    depth = 0
    in_str = escaped = in_scalar = False
    for ch in text[start:]:
        if ch == "\n":
            line += 1
        if in_str:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_str = False
            continue
        if depth == 1 and not in_scalar and not ch.isspace() and ch not in ",]":
            lines.append(line)  # an element of Frames starts here
            in_scalar = ch not in "[{"
        if ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
            if depth == 0:
                break
        if in_scalar and depth == 1 and ch in ",]":
            in_scalar = False
    return lines


def load_deepmimic(
    path: str | os.PathLike[str], *, quat_norm_range: tuple[float, float] = (0.5, 1.5)
) -> DeepMimicPoses:
    """Read and check a DeepMimic clip.

    Args:
        path: the ``.txt`` (JSON) clip.
        quat_norm_range: quaternions whose norm lies in this range are normalised (DeepMimic
            itself normalises: PyBullet's shipped clips have norms from 0.58 to 1.12); zero or
            other norms are rejected.

    Raises:
        MotionFileError: unreadable or malformed JSON (with line and column), missing
            ``Frames``, a frame of the wrong length (frame number, line, count), a non-number,
            NaN or infinity (frame, index, field), a negative duration, a quaternion of zero or
            out-of-range norm (frame, field, norm), an unknown ``Loop`` value; more than
            :data:`~bodymap.limits.MAX_FRAMES` frames, a duration neither 0 nor within
            :data:`~bodymap.limits.FRAME_TIME_RANGE`, a clip spanning more than
            :data:`~bodymap.limits.MAX_DURATION`, a root coordinate beyond
            :data:`~bodymap.limits.MAX_POSITION` or a joint angle beyond
            :data:`~bodymap.limits.MAX_JOINT_ANGLE` (frame, index, field, value, range).
    """
    path = path if isinstance(path, Path) else Path(path)
    arr, unit, norm, loop = _load(path, quat_norm_range)
    return DeepMimicPoses(
        durations=arr[:, 0].copy(),
        root_position=arr[:, 1:4].copy(),
        rotations={name: unit[:, f] for f, (name, _) in enumerate(_QUAT_FIELDS)},
        angles={name: arr[:, start].copy() for name, start in _ANGLE_FIELDS},
        loop=loop,
        source=str(path),
        max_quat_norm_error=float(np.abs(norm - 1.0).max()),
    )


def _load(
    path: Path, quat_norm_range: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """:func:`load_deepmimic`'s reading and checks: the (T, 44) numbers, the (T, 9, 4) unit
    quaternions (``_QUAT_FIELDS`` order), their (T, 9) norms before normalising, and the
    loop flag. Raises as :func:`load_deepmimic` does."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MotionFileError(f"{path}: cannot read DeepMimic clip: {exc}") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MotionFileError(
            f"{path}: line {exc.lineno}, column {exc.colno}: not valid JSON "
            f"(truncated or malformed clip): {exc.msg}"
        ) from None
    except (ValueError, RecursionError) as exc:  # an integer of > 4300 digits, deep nesting
        raise MotionFileError(f"{path}: not a DeepMimic clip: {exc}") from None
    if not isinstance(data, dict) or "Frames" not in data:
        raise MotionFileError(f'{path}: expected a JSON object with a "Frames" list')
    frames = data["Frames"]
    if not isinstance(frames, list) or not frames:
        raise MotionFileError(f'{path}: field "Frames" must be a non-empty list of frames')
    if len(frames) > MAX_FRAMES:
        raise MotionFileError(
            f'{path}: field "Frames" has {len(frames)} frames; at most {MAX_FRAMES} are read'
        )
    loop_value = data.get("Loop", "none")
    if not isinstance(loop_value, str) or loop_value not in ("wrap", "none"):
        raise MotionFileError(f'{path}: field "Loop" is {loop_value!r}; valid: "wrap", "none"')

    def where(i: int) -> str:
        lines = _frame_lines(text)
        at = f" (line {lines[i]})" if i < len(lines) else ""
        return f"{path}: frame {i}{at}"

    arr = _numbers(frames)
    if arr is None:  # some frame is not a list of 44 numbers: find the first, say where
        for i, frame in enumerate(frames):
            if not isinstance(frame, list):
                raise MotionFileError(f"{where(i)}: expected a list of {FRAME_LENGTH} numbers")
            if len(frame) != FRAME_LENGTH:
                raise MotionFileError(
                    f"{where(i)}: has {len(frame)} numbers, expected {FRAME_LENGTH} "
                    "(duration, root xyz, 9 quaternions wxyz, 4 joint angles)"
                )
            for k, v in enumerate(frame):
                if type(v) is not float and type(v) is not int:
                    raise MotionFileError(
                        f"{where(i)}, index {k} ({_field_of(k)}): {v!r} is not a number"
                    )
                if type(v) is int and abs(v) > 1e300:  # float() would overflow
                    raise MotionFileError(
                        f"{where(i)}, index {k} ({_field_of(k)}): an integer of "
                        f"{len(str(abs(v)))} digits is out of range"
                    )
        arr = np.array(frames, dtype=float)  # (T, 44)
    if not np.isfinite(arr).all():
        i, k = (int(x) for x in np.argwhere(~np.isfinite(arr))[0])
        raise MotionFileError(
            f"{where(i)}, index {k} ({_field_of(k)}): value {arr[i, k]} is not finite"
        )
    if (arr[:, 0] < 0.0).any():
        i = int(np.flatnonzero(arr[:, 0] < 0.0)[0])
        raise MotionFileError(f"{where(i)}, index 0 (duration): {arr[i, 0]} s is negative")
    _check_ranges(arr, where)

    lo, hi = quat_norm_range
    q = arr[:, _QUAT_COLUMNS]  # (T, 9, 4), fields in file order
    norm = np.sqrt(np.add.reduce(q * q, axis=-1))  # (T, 9), as np.linalg.norm
    out = ~((norm >= lo) & (norm <= hi))
    if out.any():  # the first field (in file order) with a bad norm, its first frame
        f = int(np.flatnonzero(out.any(axis=0))[0])
        i = int(np.flatnonzero(out[:, f])[0])
        name, start = _QUAT_FIELDS[f]
        raise MotionFileError(
            f"{where(i)}, indices {start}-{start + 3} ({name} quaternion w,x,y,z): norm "
            f"{norm[i, f]:.6g} is {'zero' if norm[i, f] == 0 else 'not close to 1'}; "
            f"accepted norms: {lo}..{hi}"
        )
    return arr, q / norm[..., None], norm, loop_value == "wrap"


def _check_ranges(arr: np.ndarray, where: Callable[[int], str]) -> None:
    """Refuse durations, a total time, root positions and angles outside the ranges of
    :mod:`bodymap.limits` (before anything is computed from them)."""
    lo, hi = FRAME_TIME_RANGE
    d = arr[:, 0]
    bad = np.flatnonzero((d != 0.0) & ~((d >= lo) & (d <= hi)))
    if bad.size:
        i = int(bad[0])
        raise MotionFileError(
            f"{where(i)}, index 0 (duration): {d[i]:.6g} s is out of range; expected 0 or "
            f"{lo:g}..{hi:g} s"
        )
    total = np.cumsum(d[:-1])  # the start time of frames 1..T-1
    if total.size and total[-1] > MAX_DURATION:
        i = int(np.flatnonzero(total > MAX_DURATION)[0]) + 1
        raise MotionFileError(
            f"{where(i)}: starts at {total[i - 1]:.6g} s; a clip may span at most "
            f"{MAX_DURATION:g} s"
        )
    for cols, bound, unit in (([1, 2, 3], MAX_POSITION, "m"),
                              ([i for _, i in _ANGLE_FIELDS], MAX_JOINT_ANGLE, "rad")):
        part = np.abs(arr[:, cols])
        if (part > bound).any():
            i, c = (int(x) for x in np.argwhere(part > bound)[0])
            k = cols[c]
            raise MotionFileError(
                f"{where(i)}, index {k} ({_field_of(k)}): {arr[i, k]:.6g} {unit} is out of "
                f"range; expected -{bound:.6g}..{bound:.6g} {unit}"
            )


# --------------------------------------------------------------------------- skeleton


@lru_cache(maxsize=1)
def humanoid_urdf_path() -> Path:
    """``pybullet_data/humanoid/humanoid.urdf``, the model DeepMimic clips animate."""
    import pybullet_data  # lazy: only needed to find the file

    return Path(pybullet_data.getDataPath()) / "humanoid" / "humanoid.urdf"


@dataclass(frozen=True, eq=False)
class _HumanoidModel:
    skeleton: Skeleton
    axes: dict[str, np.ndarray]  # revolute joint -> unit axis in its own frame
    spherical: tuple[str, ...]
    # revolute joint -> axis / |axis| as quat_from_axis_angle computes it (None if zero)
    unit_axes: dict[str, np.ndarray | None] = field(default_factory=dict)


@lru_cache(maxsize=8)
def _humanoid_model(urdf: Path, scale: float) -> _HumanoidModel:
    robot = read_urdf(urdf)  # RobotLoadError names the file
    names: list[str] = []
    parents: list[int] = []
    offsets: list[np.ndarray] = []
    axes: dict[str, np.ndarray] = {}
    spherical: list[str] = []
    index: dict[str, int] = {}
    index[robot.tree.root] = -1  # the massless "base" link; its fixed "root" child becomes joint 0
    pending = list(robot.joints)
    while pending:
        rest = []
        for j in pending:
            if j.parent not in index:
                rest.append(j)
                continue
            xyz = j.origin[:3, 3].copy()
            if not np.array_equal(j.origin[:3, :3], np.eye(3)):
                raise RobotLoadError(
                    f"{urdf}: joint {j.name!r} has a rotated origin; only rpy 0 0 0 is supported"
                )
            if index[j.parent] == -1:
                if j.type != "fixed" or np.any(xyz != 0.0):
                    raise RobotLoadError(f"{urdf}: the base link's joint must be fixed at 0 0 0")
            elif j.type not in ("fixed", "spherical", "revolute", "continuous"):
                raise RobotLoadError(f"{urdf}: joint {j.name!r} has unsupported type {j.type!r}")
            index[j.child] = len(names)
            names.append(j.child)
            parents.append(index[j.parent])
            offsets.append(xyz * scale)
            if j.type == "spherical":
                spherical.append(j.child)
            elif j.type in ("revolute", "continuous"):
                axes[j.child] = j.axis.copy()
        if len(rest) == len(pending):
            raise RobotLoadError(
                f"{urdf}: joints not connected to the base: {[j.name for j in rest]}"
            )
        pending = rest

    def collision(link: str, kind: str) -> tuple[np.ndarray, UrdfShape]:
        shapes = robot.link(link).collisions
        if not shapes or shapes[0].kind != kind:
            raise RobotLoadError(f"{urdf}: link {link!r} has no {kind} collision geometry")
        return shapes[0].xyz.copy(), shapes[0]

    extras: list[tuple[str, str, np.ndarray]] = []
    centre, _ = collision("neck", "sphere")
    extras.append(("head", "neck", centre))
    for side in ("right", "left"):
        centre, box = collision(f"{side}_ankle", "box")
        size = np.array(box.size)
        sole = centre[1] - size[1] / 2  # the box's bottom face, local -y
        heel = np.array([centre[0] - size[0] / 2, sole, centre[2]])
        toe = np.array([centre[0] + size[0] / 2, sole, centre[2]])
        extras += [(f"{side}_heel", f"{side}_ankle", heel), (f"{side}_toe", f"{side}_ankle", toe)]
    # (name, parent name, offset): URDF joints in file order, each extra point after its parent
    entries = [(n, names[p] if p >= 0 else "", off) for n, p, off in zip(names, parents, offsets)]
    for name, parent, off in extras:
        at = [e[0] for e in entries].index(parent) + 1
        while at < len(entries) and entries[at][1] == parent and entries[at][0] not in names:
            at += 1  # after extras already placed under the same parent
        entries.insert(at, (name, parent, off * scale))
    final_names = [e[0] for e in entries]
    final_parents = [final_names.index(e[1]) if e[1] else -1 for e in entries]
    skeleton = Skeleton(tuple(final_names), tuple(final_parents), np.array([e[2] for e in entries]))
    unit_axes = {
        n: (ax / np.linalg.norm(ax) if np.linalg.norm(ax) != 0.0 else None)
        for n, ax in axes.items()
    }
    return _HumanoidModel(skeleton, axes, tuple(spherical), unit_axes)


def humanoid_skeleton(
    urdf_path: str | os.PathLike[str] | None = None, scale: float = DEEPMIMIC_SCALE
) -> Skeleton:
    """The DeepMimic humanoid's joint tree, offsets in metres in the clip's frame (y up).

    Joints are the URDF's links (``root`` = pelvis, then chest, neck, hips, knees, ankles,
    shoulders, elbows, wrists) plus ``head`` (centre of the neck link's sphere) and
    ``*_heel`` / ``*_toe`` (back and front of the foot box's sole), each right after its parent.
    """
    urdf = Path(urdf_path) if urdf_path is not None else humanoid_urdf_path()
    return _humanoid_model(urdf, float(scale)).skeleton


def deepmimic_positions(
    poses: DeepMimicPoses,
    urdf_path: str | os.PathLike[str] | None = None,
    scale: float = DEEPMIMIC_SCALE,
) -> np.ndarray:
    """(T, J, 3) joint positions [m] in the **clip's** frame (y up), by quaternion FK.

    Joint order is :func:`humanoid_skeleton`'s.
    """
    urdf = Path(urdf_path) if urdf_path is not None else humanoid_urdf_path()
    return _positions(poses, urdf, _humanoid_model(urdf, float(scale)))


def _positions(poses: DeepMimicPoses, urdf: Path, model: _HumanoidModel) -> np.ndarray:
    """:func:`deepmimic_positions` for the humanoid ``model`` read from ``urdf``."""
    sk = model.skeleton
    missing = [n for n in model.spherical if n not in poses.rotations]
    missing += [n for n in model.axes if n not in poses.angles]
    if missing:
        raise MotionFileError(f"{poses.source}: no rotation for joints {missing} of {urdf}")
    rot = np.zeros((poses.frames, len(sk.joint_names), 4))  # (T, J, 4), identity by default
    rot[..., 0] = 1.0
    spherical = [(j, n) for j, n in enumerate(sk.joint_names) if n in poses.rotations]
    revolute = [
        (j, n) for j, n in enumerate(sk.joint_names) if n not in poses.rotations and n in model.axes
    ]
    if spherical:
        rot[:, [j for j, _ in spherical]] = np.array(
            [poses.rotations[n] for _, n in spherical]
        ).transpose(1, 0, 2)
    if revolute:  # quat_from_axis_angle for all of them at once
        unit = [model.unit_axes[n] for _, n in revolute]
        if any(u is None for u in unit):
            raise ConfigError("rotation axis must be non-zero")
        half = 0.5 * np.array([poses.angles[n] for _, n in revolute], dtype=float).T
        cols = [j for j, _ in revolute]
        rot[:, cols, 0] = np.cos(half)
        rot[:, cols, 1:] = np.sin(half)[..., None] * np.array(unit)
    return sk.forward(poses.root_position, rot)


def read_deepmimic(
    path: str | os.PathLike[str],
    *,
    urdf_path: str | os.PathLike[str] | None = None,
    scale: float = DEEPMIMIC_SCALE,
    quat_norm_range: tuple[float, float] = (0.5, 1.5),
) -> MotionClip:
    """A DeepMimic clip as a :class:`MotionClip` in bodymap's frame (z up, x forward) [m].

    Args:
        path: the clip (``pybullet_data/data/motions/humanoid3d_walk.txt``, ...).
        urdf_path: the humanoid; default ``pybullet_data/humanoid/humanoid.urdf``.
        scale: URDF scale (PyBullet's DeepMimic environment uses 0.25).
        quat_norm_range: see :func:`load_deepmimic`.

    Frame times are the cumulative durations; ``frame_time`` is the median duration of all
    but the last frame (whose duration is 0 in most shipped clips).
    """
    poses = load_deepmimic(path, quat_norm_range=quat_norm_range)
    urdf = Path(urdf_path) if urdf_path is not None else humanoid_urdf_path()
    model = _humanoid_model(urdf, float(scale))
    durations = poses.durations[:-1] if poses.frames > 1 else poses.durations
    positive = durations[durations > 0.0]
    sk = model.skeleton
    return MotionClip(
        joint_names=sk.joint_names,
        parents=sk.parents,
        positions=_positions(poses, urdf, model) @ Y_UP_TO_Z_UP.T,
        times=poses.times,
        frame_time=statistics.median(positive.tolist()) if positive.size else 1.0 / 30.0,
        source=poses.source,
        loop=poses.loop,
    )
