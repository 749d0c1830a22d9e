"""The quality of a robot motion from the motion alone: :func:`motion_quality`.

Input: a :class:`bodymap.robot.Robot` (its URDF), per frame the root pose (T, 7) (xyz [m],
quaternion xyzw; None for a fixed base) and the joint positions (T, m) with their joint
names, the frame step dt [s]; optionally the source's contact labels
(:class:`SourceContacts`: which robot foot each label drives) and the effect targets
(:class:`EffectData`, the ``effect_*`` trace keys of EFFECTS.md). The ground is z = 0.

Output: a :class:`MotionQuality`: the figures of :mod:`bodymap.quality.figures` (their
definitions are there), the per-frame series behind them (for the figure), and notes on
what could not be measured. ``to_dict()`` is what ``quality.json`` and a retarget's
``summary.json`` hold; ``table()`` the printed table.

**Contact.** A robot foot is in contact at a frame when the source label driving it says
so (:class:`SourceContacts`); without labels, when its lowest point is within
``contact_height`` (1 cm) of the ground and its sole centre moves slower than
``contact_speed`` over the step ending there.

**Lowest points** of the links (penetration) and **self-collision** come from the robot's
collision geometry (:mod:`bodymap.quality.collisions`); a robot whose geometry cannot be
read gets its link origins and feet instead, and no self-collision figure (a note says so).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from bodymap.errors import ConfigError, ShapeError, UnknownNameError
from bodymap.quality import figures as fig
from bodymap.quality.feet import FootGeometry
from bodymap.quality.kinematics import motion_kinematics

__all__ = ["EffectData", "MotionQuality", "QualityOptions", "QualitySeries", "SourceContacts",
           "motion_quality"]


@dataclass(frozen=True)
class QualityOptions:
    """Thresholds of the figures.

    Attributes:
        contact_height: A foot whose lowest point is this close to the ground touches it [m].
        contact_speed: ... and moves slower than this [m/s] (without source labels).
        lift_height: A foot counts as lifted (a step) above this [m].
        penetration_tol: A frame penetrates with a point below ``-penetration_tol`` [m].
        saturation_band: Share of a joint's range from a limit that counts as saturated.
        limit_tol: A joint past its limit by more than this counts [rad] or [m].
        sole: A foot's sole points are those within this of its lowest point [m].
        collision_tol: A pair of links collides when it penetrates deeper than this [m].
    """

    contact_height: float = 0.01
    contact_speed: float = 1.0
    lift_height: float = 0.02
    penetration_tol: float = 0.005
    saturation_band: float = 0.01
    limit_tol: float = 1e-6
    sole: float = 0.01
    collision_tol: float = 0.001

    def __post_init__(self) -> None:
        for k, v in asdict(self).items():
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"QualityOptions.{k}={v!r}; expected a finite value >= 0")
        if self.lift_height < self.contact_height:
            raise ConfigError(f"QualityOptions.lift_height={self.lift_height!r}; expected >= "
                              f"contact_height ({self.contact_height!r})")


@dataclass(frozen=True)
class SourceContacts:
    """The source's contact labels and the robot feet they drive.

    Attributes:
        names: (F,) the labelled source points (e.g. ``"LK"``, ``"RK"``).
        labels: (T, F) bool, the source point in contact at each frame.
        drives: ``{robot foot link: label name}``; a robot foot not in it has no label
            (its contact is then decided by geometry).
    """

    names: tuple[str, ...]
    labels: np.ndarray
    drives: Mapping[str, str]

    def __post_init__(self) -> None:
        lab = np.asarray(self.labels, dtype=bool)
        if lab.ndim != 2 or lab.shape[1] != len(self.names):
            raise ShapeError(f"contact labels have shape {lab.shape}; expected (T, "
                             f"{len(self.names)}) for {list(self.names)}")
        for foot, name in self.drives.items():
            if name not in self.names:
                raise UnknownNameError(f"contact label driving {foot!r}", name, self.names)
        object.__setattr__(self, "labels", lab)

    def column(self, foot: str) -> np.ndarray | None:
        """(T,) the labels driving ``foot``, or None."""
        name = self.drives.get(foot)
        return None if name is None else self.labels[:, self.names.index(name)]


@dataclass(frozen=True)
class EffectData:
    """Effect targets and, optionally, the robot points' positions (EFFECTS.md).

    Attributes:
        names: (P,) ``"point->frame"`` per pair.
        target: (T, P, 3) the targets in the world [m].
        position: (T, P, 3) the robot frames' world positions [m]; None: computed from
            the motion (the frame after ``->``).
    """

    names: tuple[str, ...]
    target: np.ndarray
    position: np.ndarray | None = None

    @property
    def frames(self) -> tuple[str, ...]:
        return tuple(n.rpartition("->")[2] for n in self.names)


@dataclass
class QualitySeries:
    """The per-frame values behind the figures (for the figure; not in the JSON)."""

    times: np.ndarray  # (T,) [s]
    feet: tuple[str, ...]
    foot_bottom: np.ndarray  # (T, F) [m]
    foot_speed: np.ndarray  # (T, F) [m/s], row 0 NaN
    contact: np.ndarray  # (T, F) bool
    lowest: np.ndarray  # (T,) [m] lowest point of any link
    floating: np.ndarray  # (T,) bool
    limit_excess: np.ndarray  # (T,) [rad]
    jitter: np.ndarray  # (T,) [rad/step^2]
    com_margin: np.ndarray  # (T,) [m]
    tilt: np.ndarray  # (T,) [rad]
    root: np.ndarray | None  # (T, 7)
    effect_error: np.ndarray | None = None  # (T,) [m]
    collision_depth: np.ndarray | None = None  # (T,) [m]


@dataclass
class MotionQuality:
    """The quality figures of a motion (:mod:`bodymap.quality.figures`)."""

    robot: str
    frames: int
    dt: float
    skating: fig.Skating | None
    penetration: fig.Penetration
    floating: fig.Floating | None
    joint_limits: fig.JointLimits
    jitter: fig.Jitter
    com_margin: fig.ComMargin | None
    steps: fig.Steps | None
    effect_error: fig.EffectError | None
    self_collision: fig.SelfCollision | None
    series: QualitySeries
    notes: list[str] = field(default_factory=list)
    options: QualityOptions = field(default_factory=QualityOptions)

    def to_dict(self) -> dict[str, Any]:
        """The figures as plain data (``quality.json``)."""
        out: dict[str, Any] = {"format": "bodymap-quality/1", "robot": self.robot,
                               "frames": self.frames, "dt": self.dt}
        for key in ("skating", "penetration", "floating", "joint_limits", "self_collision",
                    "jitter", "effect_error", "com_margin", "steps"):
            v = getattr(self, key)
            out[key] = None if v is None else asdict(v)
        out["options"] = asdict(self.options)
        out["notes"] = list(self.notes)
        return out

    def table(self) -> str:
        """The figures as a printed table."""
        from bodymap.quality.table import quality_table

        return quality_table(self.to_dict())


def _reordered(state: np.ndarray, joint_names: Sequence[str] | None, robot: Any) -> np.ndarray:
    s = np.asarray(state, dtype=float)
    if s.ndim != 2:
        raise ShapeError(f"joint positions have shape {s.shape}; expected (T, m)")
    if joint_names is None:
        if s.shape[1] != robot.n_dofs:
            raise ShapeError(f"joint positions have {s.shape[1]} columns; robot "
                             f"{robot.name!r} has {robot.n_dofs} joints")
        return s
    names = list(joint_names)
    if len(names) != s.shape[1]:
        raise ShapeError(f"{len(names)} joint names for {s.shape[1]} columns of joint positions")
    col = {robot.dof_index(n): k for k, n in enumerate(names)}  # UnknownNameError if foreign
    missing = [n for i, n in enumerate(robot.joint_names) if i not in col]
    if missing:
        raise ConfigError(f"the motion has no column for the joints {', '.join(missing)} of "
                          f"robot {robot.name!r}")
    return s[:, [col[i] for i in range(robot.n_dofs)]]


def _tilt(quat_xyzw: np.ndarray) -> np.ndarray:
    q = quat_xyzw / np.linalg.norm(quat_xyzw, axis=1, keepdims=True)
    x, y = q[:, 0], q[:, 1]
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))


def motion_quality(robot: Any, root: np.ndarray | None, joints: np.ndarray, dt: float, *,
                   joint_names: Sequence[str] | None = None, feet: Sequence[str] | None = None,
                   contacts: SourceContacts | None = None, effects: EffectData | None = None,
                   standing: np.ndarray | None = None, collisions: bool = True,
                   options: QualityOptions | None = None) -> MotionQuality:
    """The quality figures of a robot motion (module doc).

    Args:
        robot: A :class:`bodymap.robot.Robot` (floating base when ``root`` is given).
        root: (T, 7) root poses (xyz [m], quaternion xyzw), or None (a fixed base).
        joints: (T, m) joint positions [rad] or [m], columns ``joint_names`` (default the
            robot's DOF order).
        dt: The frame step [s].
        feet: Foot links (default ``robot.feet``).
        contacts: The source's contact labels (T rows).
        effects: Effect targets (T rows).
        standing: (m,) the robot's standing pose, DOF order (the pose in which the
            always-touching link pairs are found; default its rest state).
        collisions: Measure self-collision and the links' lowest points on the collision
            geometry (False: link origins and feet only, no self-collision figure).
        options: Thresholds.

    Raises:
        ShapeError, UnknownNameError, ConfigError: inputs that do not fit the robot.
    """
    opt = options or QualityOptions()
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"dt={dt!r}; expected a frame step > 0 [s]")
    state = _reordered(joints, joint_names, robot)
    T = len(state)
    if root is not None:
        root = np.asarray(root, dtype=float)
        if root.shape != (T, 7):
            raise ShapeError(f"root poses have shape {root.shape}; expected ({T}, 7)")
        if not robot.floating_base:
            raise ConfigError(f"robot {robot.name!r} has a fixed base; the motion gives root "
                              "poses (load it with a floating base)")
    elif robot.floating_base:
        raise ConfigError(f"robot {robot.name!r} has a floating base; give the root poses")
    for what, a in (("joint positions", state), ("root poses", root)):
        if a is not None and not np.isfinite(a).all():
            k = int(np.argwhere(~np.isfinite(a).all(axis=1))[0, 0])
            raise ConfigError(f"the motion's {what} are not finite at frame {k}")
    notes: list[str] = []
    feet_t = tuple(robot.feet if feet is None else feet)
    eff_frames = effects.frames if effects is not None and effects.position is None else ()
    links = tuple(dict.fromkeys([*robot.link_names, *feet_t, *eff_frames]))
    mp = motion_kinematics(robot, links).poses(root, state)
    poses, com = mp.links, mp.com
    index = {ln: k for k, ln in enumerate(links)}

    geo = FootGeometry(robot, feet_t)
    fi = [index[f] for f in feet_t]
    tracks = geo.tracks(type(poses)(poses.rotation[:, fi], poses.position[:, fi]))
    speed = fig.foot_speeds(tracks.centre, dt)
    near = tracks.bottom <= opt.contact_height
    contact = near & ~(np.nan_to_num(speed, nan=0.0) > opt.contact_speed)
    source = "geometry"
    should_touch = np.ones(T, dtype=bool)
    rule = "every frame (no source labels)"
    if contacts is not None:
        if len(contacts.labels) != T:
            raise ShapeError(f"contact labels have {len(contacts.labels)} rows; the motion "
                             f"{T} frames")
        driven = [contacts.column(f) for f in feet_t]
        for i, col in enumerate(driven):
            if col is not None:
                contact[:, i] = col
        unlabelled = [f for f, c in zip(feet_t, driven) if c is None]
        if unlabelled:
            notes.append("feet without a source label (contact from geometry): "
                         + ", ".join(unlabelled))
        source = "source labels"
        should_touch = contacts.labels.any(axis=1)
        rule = "frames where the source has a foot in contact"

    lowest, low_links, collide = _lowest_and_collisions(robot, root, state, mp, standing,
                                                        collisions, notes, opt)
    for k, f in enumerate(feet_t):
        if f in low_links:
            j = low_links.index(f)
            lowest[:, j] = np.minimum(lowest[:, j], tracks.bottom[:, k])

    has_feet = bool(feet_t)
    skate = fig.skating(tracks.centre, contact, dt, feet_t, source) if has_feet else None
    flo, flo_flags = fig.floating(tracks.bottom, should_touch, opt.contact_height, rule)
    lim, excess = fig.joint_limits(state, robot.lower, robot.upper, tuple(robot.joint_names),
                                   opt.saturation_band, opt.limit_tol)
    jit, jit_per = fig.jitter(state, root)
    margin, margin_per = fig.com_margin(com, tracks.points, tracks.owner, contact, opt.sole)
    root_xy = root[:, :2] if root is not None else np.zeros((T, 2))
    stp = fig.steps(tracks.bottom, feet_t, root_xy, opt.contact_height, opt.lift_height,
                    None if contacts is None else contacts.labels,
                    () if contacts is None else contacts.names) if has_feet else None
    eff = eff_per = None
    if effects is not None:
        tgt = np.asarray(effects.target, dtype=float)
        if effects.position is not None:
            pos = np.asarray(effects.position, dtype=float)
        else:
            pos = poses.position[:, [index[f] for f in effects.frames]]
        if tgt.shape != pos.shape or tgt.shape[:1] != (T,):
            raise ShapeError(f"effect targets have shape {tgt.shape}; expected {pos.shape}")
        eff, eff_per = fig.effect_error(pos, tgt, tuple(effects.names))
    else:
        notes.append("effect error: no effect targets (a map with an [[effects]] table and "
                     "the source motion are needed)")
    if not has_feet:
        notes.append("no feet: skating, CoM margin and steps not measured")
    series = QualitySeries(
        times=np.arange(T) * dt, feet=feet_t, foot_bottom=tracks.bottom, foot_speed=speed,
        contact=contact, lowest=lowest.min(axis=1) if lowest.size else np.zeros(T),
        floating=flo_flags, limit_excess=excess, jitter=jit_per, com_margin=margin_per,
        tilt=_tilt(root[:, 3:]) if root is not None else np.zeros(T), root=root,
        effect_error=eff_per, collision_depth=None if collide is None else collide[1])
    return MotionQuality(
        robot=robot.name, frames=T, dt=float(dt), skating=skate,
        penetration=fig.penetration(lowest, low_links, opt.penetration_tol),
        floating=flo if has_feet else None, joint_limits=lim, jitter=jit,
        com_margin=margin if has_feet else None, steps=stp, effect_error=eff,
        self_collision=None if collide is None else collide[0], series=series, notes=notes,
        options=opt)


def _lowest_and_collisions(robot: Any, root: np.ndarray | None, state: np.ndarray, mp: Any,
                           standing: np.ndarray | None, collisions: bool, notes: list[str],
                           opt: QualityOptions) -> tuple[np.ndarray, tuple[str, ...], Any]:
    """``(lowest (T, L) [m], the L links, (SelfCollision, depth (T,)) or None)``: on the
    collision geometry, else (no geometry, or not asked) the link origins."""
    from bodymap.errors import RobotLoadError

    if collisions:
        from bodymap.quality.collisions import motion_collisions

        try:
            mc = motion_collisions(robot, standing)
        except RobotLoadError as e:
            notes.append(f"self-collision: not measured, the collision geometry cannot be read "
                         f"({e}); lowest points: the link origins")
        else:
            Rj, pj = mp.joint_rotation, mp.joint_position
            centres = mc.centres(Rj, pj)
            lowest = mc.lowest(Rj, pj, centres)
            sc = mc.self_collisions(
                lambda t: robot.to_q(state[t], None if root is None else root[t]), Rj, pj,
                centres, opt.collision_tol)
            return lowest, mc.links, fig.self_collision(sc.distance, sc.pair, sc.pairs,
                                                        opt.collision_tol)
    else:
        notes.append("self-collision: not measured (off); lowest points: the link origins")
    # the robot's links come first in the posed links (motion_quality)
    L = len(robot.link_names)
    return mp.links.position[:, :L, 2].copy(), tuple(robot.link_names), None
