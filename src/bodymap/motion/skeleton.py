"""Joint trees, quaternion forward kinematics and the :class:`MotionClip` every source returns.

A motion source (DeepMimic clip, BVH file, ...) ends in a :class:`MotionClip`: joint names,
parent indices and the world position of every joint in every frame, in bodymap's frame
(metres, z up, x forward, right-handed; a body faces +x and its right side is -y; DESIGN §4).

Quaternions are ``(w, x, y, z)`` throughout this module, as in DeepMimic clips (PyBullet uses
``(x, y, z, w)``; convert at that boundary only).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from bodymap.errors import BodyError, ConfigError, MotionFileError, ShapeError, UnknownNameError
from bodymap.limits import MAX_SAMPLES

__all__ = [
    "MotionClip",
    "Skeleton",
    "axes_matrix",
    "quat_from_axis_angle",
    "quat_multiply",
    "quat_rotate",
]


# --------------------------------------------------------------------------- quaternions


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` of ``(..., 4)`` quaternions ``(w, x, y, z)``.

    ``a ⊗ b`` rotates by ``b`` first, then by ``a`` (as matrices: ``R(a) @ R(b)``).
    """
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``(..., 3)`` vectors ``v`` by unit ``(..., 4)`` quaternions ``q`` (broadcasting)."""
    q = np.asarray(q, dtype=float)
    w = q[..., :1]
    u = q[..., 1:]
    v = np.asarray(v, dtype=float)
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_from_axis_angle(
    axis: Sequence[float] | np.ndarray, angle: np.ndarray | float
) -> np.ndarray:
    """Quaternions ``(..., 4)`` for rotations by ``angle`` [rad] ``(...)`` about ``axis`` (3,)."""
    axis = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(axis)
    if norm == 0.0:
        raise ConfigError("rotation axis must be non-zero")
    half = 0.5 * np.asarray(angle, dtype=float)
    return np.concatenate(
        (np.cos(half)[..., None], np.sin(half)[..., None] * (axis / norm)), axis=-1
    )


# Skeleton.forward for all joints of one tree depth at once, with exactly the arithmetic
# of quat_multiply and quat_rotate (the same products, summed in the same order; a - b is
# written a + (-b), which IEEE rounding makes identical), so the same numbers. Arrays are
# component-first; a quaternion (w, x, y, z) is kept as the 6 rows (w, x, y, z, x, y) and a
# vector (x, y, z) as the 5 rows (x, y, z, x, y), so that the cyclic shifts of the cross
# products are slices.

#: Rows of the 5-row form of a vector.
_CYCLIC = np.array([0, 1, 2, 0, 1])
#: ``(a ⊗ b)[c] = sum_k a[k] * _QM_SIGN[k, c] * b[_QM_B[k, c]]`` for the 6 rows c of the
#: product; terms k in quat_multiply's order.
_QM_B = np.array([[0, 1, 2, 3, 1, 2], [1, 0, 3, 2, 0, 3], [2, 3, 0, 1, 3, 0], [3, 2, 1, 0, 2, 1]])
_QM_SIGN = np.array(
    [
        [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        [-1.0, 1.0, -1.0, 1.0, 1.0, -1.0],
        [-1.0, 1.0, 1.0, -1.0, 1.0, 1.0],
        [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0],
    ]
)
#: ``_QM_B`` into ``(b, -b)`` stacked: the signed factors ``_QM_SIGN * b[_QM_B]``.
_QM_B_SIGNED = _QM_B + 4 * (_QM_SIGN < 0)


def _rotate6(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """:func:`quat_rotate` of 6-row quaternions ``q`` and 5-row vectors ``v``; (3, ...)."""
    # cross(u, v) = u[[1, 2, 0]] * v[[2, 0, 1]] - u[[2, 0, 1]] * v[[1, 2, 0]], as np.cross
    t = 2.0 * (q[2:5] * v[2:5] - q[3:6] * v[1:4])
    t5 = t[_CYCLIC]
    return (v[:3] + q[:1] * t) + (q[2:5] * t5[2:5] - q[3:6] * t5[1:4])


# --------------------------------------------------------------------------- axes

_AXES = {"x": 0, "y": 1, "z": 2}


def _signed_axis(name: str, what: str) -> np.ndarray:
    text = name.strip().lower()
    sign = -1.0 if text.startswith("-") else 1.0
    letter = text.lstrip("+-")
    if letter not in _AXES or len(text) - len(letter) > 1:
        raise ConfigError(f"{what} axis {name!r} is not one of x, y, z, -x, -y, -z")
    vec = np.zeros(3)
    vec[_AXES[letter]] = sign
    return vec


def axes_matrix(up: str = "y", forward: str = "x") -> np.ndarray:
    """Rotation (3, 3) taking a source frame's coordinates to bodymap's (z up, x forward).

    Args:
        up: the source's up axis, e.g. ``"y"`` or ``"z"`` (a sign is allowed: ``"-y"``).
        forward: the source's forward axis (the way its body faces), perpendicular to ``up``.

    Returns:
        ``R`` with ``p_bodymap = R @ p_source``; det(R) = +1, so handedness is kept (the
        source's right side, ``forward x up``, lands on bodymap's -y).

    Example: a y-up clip facing +x (DeepMimic) gives ``(x, y, z) -> (x, -z, y)``.
    """
    u = _signed_axis(up, "up")
    f = _signed_axis(forward, "forward")
    if abs(float(u @ f)) > 0.0:
        raise ConfigError(f"forward axis {forward!r} must be perpendicular to up axis {up!r}")
    left = np.cross(u, f)  # up x forward = left, bodymap's +y
    return np.stack((f, left, u))  # rows: source components of bodymap x, y, z


# --------------------------------------------------------------------------- trees


def _check_tree(names: Sequence[str], parents: Sequence[int]) -> None:
    if len(names) != len(parents):
        raise ShapeError(f"{len(names)} joint names but {len(parents)} parent indices")
    if len(names) == 0:
        raise BodyError("a joint tree needs at least one joint")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if list(names).count(n) > 1})
        raise BodyError(f"duplicate joint names: {', '.join(dup)}")
    if parents[0] != -1:
        raise BodyError(f"joint 0 ({names[0]!r}) must be the root (parent -1), got {parents[0]}")
    for j, p in enumerate(parents[1:], start=1):
        if not 0 <= p < j:
            raise BodyError(
                f"joint {j} ({names[j]!r}) has parent {p}; parents must come before their "
                f"children (0 <= parent < {j}) and only joint 0 may be a root"
            )


class _Plan(NamedTuple):
    """How :meth:`Skeleton.forward` goes through the tree: joints in "slots" ordered by depth,
    and at each depth those with children first, so that a depth (and its joints with
    children) is a slice."""

    order: np.ndarray  # (J,) joint in each slot
    inverse: np.ndarray  # (J,) slot of each joint
    parents: np.ndarray  # (J - 1,) slot of the parent of slots 1..J-1
    depths: tuple[tuple[int, int, int], ...]  # per depth: first slot, end, end of those
    # with children
    inner: np.ndarray  # (I,) slots with children, but the root's
    offsets: np.ndarray  # (5, J - 1, 1) offsets of slots 1..J-1 as 5-row vectors


def _plan(parents: Sequence[int], offsets: np.ndarray) -> _Plan:
    n = len(parents)
    depth = [0] * n
    for j in range(1, n):
        depth[j] = depth[parents[j]] + 1
    has_children = {p for p in parents if p >= 0}
    order = sorted(range(n), key=lambda j: (depth[j], j not in has_children, j))
    inverse = np.argsort(order)
    depths = []
    for d in range(1, max(depth) + 1):
        slots = [s for s, j in enumerate(order) if depth[j] == d]
        inner = [s for s in slots if order[s] in has_children]
        depths.append((slots[0], slots[-1] + 1, slots[0] + len(inner)))
    return _Plan(
        order=np.array(order),
        inverse=inverse,
        parents=inverse[[parents[j] for j in order[1:]]],
        depths=tuple(depths),
        inner=np.array([s for s, j in enumerate(order) if j in has_children and s > 0], dtype=int),
        offsets=offsets[order[1:]].T[_CYCLIC][:, :, None],
    )


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A joint tree with fixed offsets: the kinematic model a motion file animates.

    Attributes:
        joint_names: (J,) names; joint 0 is the root.
        parents: (J,) parent index of each joint, -1 for the root; ``parents[j] < j``.
        offsets: (J, 3) position of each joint in its parent's frame, in the source's units
            and axes (the root's entry is unused by :meth:`forward`).
    """

    joint_names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        object.__setattr__(self, "parents", tuple(int(p) for p in self.parents))
        _check_tree(self.joint_names, self.parents)
        offsets = np.array(self.offsets, dtype=float)
        if offsets.shape != (len(self.joint_names), 3):
            raise ShapeError(f"offsets must be ({len(self.joint_names)}, 3), got {offsets.shape}")
        offsets.setflags(write=False)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "_plan", _plan(self.parents, offsets))  # for forward()

    def forward(
        self,
        root_position: np.ndarray,
        rotations: np.ndarray,
        translations: np.ndarray | None = None,
    ) -> np.ndarray:
        """World positions of every joint, frame by frame.

        A joint's frame is its parent's frame, translated by its offset, then rotated by its
        local rotation: ``p_j = p_parent + q_parent ⊗ offset_j``, ``q_j = q_parent ⊗ r_j``.

        Args:
            root_position: (T, 3) world position of joint 0.
            rotations: (T, J, 4) unit local rotations ``(w, x, y, z)``; entry 0 is the root's
                world orientation.
            translations: optional (T, J, 3) per-frame local offsets replacing ``offsets``
                (BVH position channels on non-root joints).

        Returns:
            (T, J, 3) joint positions in the source's units and axes.
        """
        n = len(self.joint_names)
        root_position = np.asarray(root_position, dtype=float)
        rotations = np.asarray(rotations, dtype=float)
        t = root_position.shape[0] if root_position.ndim == 2 else -1
        if root_position.shape != (t, 3) or rotations.shape != (t, n, 4):
            raise ShapeError(
                f"expected root_position (T, 3) and rotations (T, {n}, 4), got "
                f"{root_position.shape} and {rotations.shape}"
            )
        if translations is not None and np.shape(translations) != (t, n, 3):
            raise ShapeError(f"translations must be ({t}, {n}, 3), got {np.shape(translations)}")
        # The world rotations one tree depth at a time, all joints of a depth at once; then
        # every joint's offset rotated at once; then the positions summed down the tree, a
        # depth at a time. The arithmetic of going joint by joint (see _rotate6), so the
        # same numbers. Arrays are (component, joint slot, frame).
        plan = self._plan
        rot = rotations.transpose(2, 1, 0)[:, plan.order]  # (4, J, T)
        if translations is None:
            local = plan.offsets  # (5, J - 1, 1)
        else:
            moved = np.asarray(translations, dtype=float).transpose(2, 1, 0)
            local = moved[:, plan.order[1:]][_CYCLIC]  # (5, J - 1, T)
        # the right factors of the products, b[_QM_B] * sign, of the joints with children:
        # b and -b side by side, gathered
        b = np.empty((8, len(plan.inner), t))
        b[:4] = rot[:, plan.inner]
        np.negative(b[:4], out=b[4:])
        terms = b[_QM_B_SIGNED]  # (4, 6, I, T)
        world_q = np.empty((6, n, t))
        world_q[:4, 0] = rot[:, 0]
        world_q[4:, 0] = rot[1:3, 0]
        done = 0  # joints with children whose world rotations are known, but the root's
        for start, _, stop in plan.depths:
            if stop > start:
                prod = world_q[:4, None, plan.parents[start - 1 : stop - 1]]
                prod = prod * terms[:, :, done : done + stop - start]
                out = world_q[:, start:stop]
                np.add(prod[0], prod[1], out=out)
                out += prod[2]
                out += prod[3]
                done += stop - start
        turned = _rotate6(world_q[:, plan.parents], local)  # (3, J - 1, T)
        pos = np.empty((3, n, t))
        pos[:, 0] = root_position.T
        for start, end, _ in plan.depths:
            np.add(
                pos[:, plan.parents[start - 1 : end - 1]],
                turned[:, start - 1 : end - 1],
                out=pos[:, start:end],
            )
        return np.ascontiguousarray(pos[:, plan.inverse].transpose(2, 1, 0))


# --------------------------------------------------------------------------- clip


@dataclass(frozen=True, eq=False)
class MotionClip:
    """Joint world positions over time: what every motion source produces.

    Attributes:
        joint_names: (J,) joint names; joint 0 is the root.
        parents: (J,) parent index of each joint, -1 for the root; ``parents[j] < j``.
        positions: (T, J, 3) joint world positions [m], z up, x forward (DESIGN §4).
        times: (T,) time of each frame [s], non-decreasing, starting where the source starts.
        frame_time: nominal time between frames [s].
        source: where the clip came from (a file path), for messages.
        loop: True when the source says the clip repeats (DeepMimic ``"Loop": "wrap"``).
    """

    joint_names: tuple[str, ...]
    parents: tuple[int, ...]
    positions: np.ndarray
    times: np.ndarray
    frame_time: float
    source: str = ""
    loop: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        object.__setattr__(self, "parents", tuple(int(p) for p in self.parents))
        _check_tree(self.joint_names, self.parents)
        pos = np.array(self.positions, dtype=float)
        times = np.array(self.times, dtype=float)
        n = len(self.joint_names)
        if pos.ndim != 3 or pos.shape[1:] != (n, 3) or pos.shape[0] < 1:
            raise ShapeError(f"positions must be (T >= 1, {n}, 3), got {pos.shape}")
        if times.shape != (pos.shape[0],):
            raise ShapeError(f"times must be ({pos.shape[0]},), got {times.shape}")
        if not (np.isfinite(pos).all() and np.isfinite(times).all()):
            raise ConfigError("positions and times must be finite")
        if (times[1:] < times[:-1]).any():
            raise ConfigError("times must be non-decreasing")
        if not (np.isfinite(self.frame_time) and self.frame_time > 0.0):
            raise ConfigError(f"frame_time must be > 0 s, got {self.frame_time}")
        pos.setflags(write=False)
        times.setflags(write=False)
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "frame_time", float(self.frame_time))

    # ---- sizes

    @property
    def frames(self) -> int:
        """Number of frames T."""
        return int(self.positions.shape[0])

    @property
    def duration(self) -> float:
        """Time from the first frame to the last [s] (0 for a single frame)."""
        return float(self.times[-1] - self.times[0])

    # ---- names

    def joint_index(self, name: str) -> int:
        """Index of joint ``name``; :class:`UnknownNameError` lists the joints that exist."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise UnknownNameError("joint", name, self.joint_names) from None

    def joint(self, name: str) -> np.ndarray:
        """(T, 3) world positions [m] of joint ``name``."""
        return self.positions[:, self.joint_index(name)]

    @property
    def bones(self) -> tuple[tuple[int, int], ...]:
        """(B,) ``(parent, child)`` index pairs, one per non-root joint, in joint order."""
        return tuple((p, j) for j, p in enumerate(self.parents) if p >= 0)

    @property
    def bone_names(self) -> tuple[str, ...]:
        """(B,) ``"parent->child"`` names matching :attr:`bones`."""
        return tuple(f"{self.joint_names[p]}->{self.joint_names[c]}" for p, c in self.bones)

    # ---- derived quantities

    def bone_lengths(self) -> np.ndarray:
        """(T, B) distance [m] from each bone's parent joint to its child joint, per frame."""
        idx = np.array(self.bones, dtype=int).reshape(-1, 2)
        diff = self.positions[:, idx[:, 1]] - self.positions[:, idx[:, 0]]
        return np.linalg.norm(diff, axis=-1)

    def resample(self, dt: float) -> MotionClip:
        """The clip sampled every ``dt`` [s] from its first frame to its last.

        Raises :class:`~bodymap.errors.MotionFileError` (naming the source) if that is
        more than :data:`~bodymap.limits.MAX_SAMPLES` samples.

        Positions are interpolated linearly between neighbouring frames, so bone lengths are
        kept only approximately (a chord is shorter than the arc) when ``dt`` is not a multiple
        of the frame time.
        """
        if not (np.isfinite(dt) and dt > 0.0):
            raise ConfigError(f"dt must be > 0 s, got {dt}")
        samples = np.floor(self.duration / dt + 1e-9) + 1.0
        if not samples <= MAX_SAMPLES:  # before anything is allocated
            raise MotionFileError(
                f"{self.source or 'clip'}: {self.duration:.6g} s sampled every {dt:g} s gives "
                f"{samples:.6g} samples; at most {MAX_SAMPLES} (bodymap.limits.MAX_SAMPLES)")
        n = int(samples)
        t_new = self.times[0] + dt * np.arange(n)
        if self.frames == 1:
            pos = np.repeat(self.positions, n, axis=0)
        else:
            k = np.clip(np.searchsorted(self.times, t_new, side="right") - 1, 0, self.frames - 2)
            t0 = self.times[k]
            span = self.times[k + 1] - t0
            w = np.divide(t_new - t0, span, out=np.zeros_like(t_new), where=span > 0.0)
            w = np.clip(w, 0.0, 1.0)[:, None, None]
            pos = (1.0 - w) * self.positions[k] + w * self.positions[k + 1]
        return MotionClip(
            joint_names=self.joint_names,
            parents=self.parents,
            positions=pos,
            times=t_new,
            frame_time=dt,
            source=self.source,
            loop=self.loop,
        )

    def isclose(self, other: MotionClip, atol: float = 1e-9) -> bool:
        """True if both clips have the same tree and positions/times agree to ``atol``."""
        return (
            self.joint_names == other.joint_names
            and self.parents == other.parents
            and self.positions.shape == other.positions.shape
            and bool(np.allclose(self.positions, other.positions, rtol=0.0, atol=atol))
            and bool(np.allclose(self.times, other.times, rtol=0.0, atol=atol))
        )
