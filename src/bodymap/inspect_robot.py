"""``bodymap inspect ROBOT``: what bodymap makes of a robot before any run.

:func:`inspect_robot` reads a built-in rig, a named robot or a URDF file the way a run does
(:func:`bodymap.robots.load_imitator`, :func:`bodymap.urdf_reader.read_urdf`) and returns an
:class:`Inspection`:

* the joints in PyBullet's order (the order of every state vector): type, axis, position
  limits, velocity and effort limits as the file gives them;
* the total mass [kg] and the CoM [m] at the standing pose;
* the feet of a free-standing robot (links, point or flat, contact points) and how they
  were found: declared (a named robot's table) or guessed (the leaf links lowest at the
  zero pose), each with the collision shapes its contact points come from
  (:func:`bodymap.balance.contacts.foot_contact_candidates`);
* the standing pose used (for a URDF path, which declares none, the one
  :func:`bodymap.standing.find_standing` finds) and its check: the robot set down upright with its lowest foot
  contact on z = 0 (:func:`bodymap.standing.standing_base`, the rule of every run), each foot's height above the ground (touching within ``contact_tol``,
  :class:`~bodymap.balance.options.BalanceOptions`), the CoM's margin in the support polygon
  of the touching feet (:class:`~bodymap.balance.geometry.SupportPolygon`, positive inside),
  and whether it stands in PyBullet (DIRECT): the run's own rig
  (:func:`bodymap.run.factory.make_world`) holding the pose for ``seconds``, its largest tilt,
  its root's height and which feet touch the plane at the end (``getContactPoints``);
* warnings: joints without limits (or with lower = upper), zero axes, masses <= 0,
  inertias that are not positive definite or break the triangle inequality, and what
  PyBullet said while loading the file.

:meth:`Inspection.table` is the human-readable report, :meth:`Inspection.to_dict` the
``--json`` one (strict JSON: no NaN or infinity; an unlimited joint's limits are ``null``).
A file that cannot be loaded at all raises :class:`~bodymap.errors.RobotLoadError` (the
command prints one line and exits with 2).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import BodymapError
from bodymap.robots import NAMED_ROBOTS, Imitator, load_imitator
from bodymap.urdf_reader import (
    DEFAULT_EFFORT_LIMIT,
    DEFAULT_VELOCITY_LIMIT,
    UrdfRobot,
    read_urdf,
)

__all__ = ["FootInfo", "Inspection", "JointInfo", "PyBulletCheck", "inspect_robot",
           "urdf_warnings"]

#: Largest tilt [deg] of the root, and smallest share of its starting height, with which the
#: robot still counts as standing in PyBullet.
STAND_TILT_DEG = 5.0
STAND_HEIGHT_SHARE = 0.8
_CONTROL_DT = 1.0 / 60.0  # [s] the check's control step (the physics runs at the rig's rate)
_MOVING = ("revolute", "continuous", "prismatic")


# ---------------------------------------------------------------------------- results
@dataclass(frozen=True)
class JointInfo:
    """One joint as the file gives it (PyBullet's order).

    Attributes:
        name, type, parent, child: As written.
        axis: (3,) as written.
        lower, upper: Position limits [rad] or [m]; ``None`` where there is none
            (a continuous joint, no ``<limit>``).
        velocity, effort: As written, 0 where the file gives none ([rad/s] or [m/s],
            [N m] or [N]); bodymap then uses its defaults (:mod:`bodymap.urdf_reader`).
    """

    name: str
    type: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    lower: float | None
    upper: float | None
    velocity: float
    effort: float


@dataclass(frozen=True)
class FootInfo:
    """One foot at the standing pose.

    Attributes:
        links: The foot's links (links fixed to one body make one foot).
        shapes: The collision shapes its contact points come from (``"sphere r=0.02"``).
        contact: ``"point"`` (one contact point, it may pivot) or ``"flat"`` (several).
        points: (k, 3) the contact points kept (within ``contact_tol`` of the foot's lowest),
            world frame, the robot set down [m].
        height: The foot's lowest point above the ground [m] (a sphere's radius counted).
        touching: ``height <= contact_tol``.
        touching_pybullet: Whether PyBullet reports a contact of one of its links with the
            plane at the end of the check (None: no PyBullet check).
    """

    links: tuple[str, ...]
    shapes: tuple[str, ...]
    contact: str
    points: np.ndarray
    height: float
    touching: bool
    touching_pybullet: bool | None = None


@dataclass(frozen=True)
class PyBulletCheck:
    """The robot holding its standing pose in PyBullet (DIRECT).

    Attributes:
        seconds: How long it held the pose [s] (after the rig's own settling).
        max_tilt_deg: Largest angle between the root's z axis and the world's [deg].
        start_height, end_height: Root link height at the start and at the end [m].
        feet_touching: Per foot, a contact with the plane at the end.
        stands: Tilt below :data:`STAND_TILT_DEG`, the root above
            :data:`STAND_HEIGHT_SHARE` of its start height, every foot touching.
        error: Why PyBullet could not run it (then the rest is empty), or None.
    """

    seconds: float
    max_tilt_deg: float = math.nan
    start_height: float = math.nan
    end_height: float = math.nan
    feet_touching: tuple[bool, ...] = ()
    stands: bool = False
    error: str | None = None


@dataclass(frozen=True)
class Inspection:
    """What ``bodymap inspect`` reports (module doc)."""

    spec: str
    kind: str
    urdf: Path
    file_name: str
    floating_base: bool
    base_how: str
    joints: tuple[JointInfo, ...]
    n_fixed: int
    dof_names: tuple[str, ...]
    mass: float
    com: np.ndarray
    feet: tuple[FootInfo, ...]
    feet_how: str
    standing: dict[str, float]
    standing_how: str
    base: np.ndarray | None
    contact_tol: float
    com_margin: float | None
    pybullet: PyBulletCheck | None
    warnings: tuple[str, ...] = field(default_factory=tuple)

    @property
    def stands(self) -> bool | None:
        """The PyBullet check's verdict (None without one)."""
        return None if self.pybullet is None else self.pybullet.stands

    def to_dict(self) -> dict[str, Any]:
        """The report as plain JSON values (no NaN or infinity: ``null`` instead)."""
        pb = self.pybullet
        return _finite({
            "robot": self.spec, "kind": self.kind, "urdf": str(self.urdf),
            "file_robot_name": self.file_name,
            "base": {"floating": self.floating_base, "how": self.base_how},
            "joints": [{"name": j.name, "type": j.type, "parent": j.parent, "child": j.child,
                        "axis": list(j.axis), "lower": j.lower, "upper": j.upper,
                        "velocity": j.velocity, "effort": j.effort} for j in self.joints],
            "fixed_joints": self.n_fixed,
            "mass_kg": self.mass, "com_m": self.com.tolist(),
            "feet": {"how": self.feet_how, "contact_tol_m": self.contact_tol,
                     "list": [{"links": list(f.links), "shapes": list(f.shapes),
                               "contact": f.contact, "points_m": f.points.tolist(),
                               "height_m": f.height, "touching": f.touching,
                               "touching_pybullet": f.touching_pybullet} for f in self.feet]},
            "standing": {"how": self.standing_how, "pose": self.standing,
                         "base": None if self.base is None else self.base.tolist(),
                         "com_margin_m": self.com_margin},
            "pybullet": None if pb is None else {
                "seconds": pb.seconds, "max_tilt_deg": pb.max_tilt_deg,
                "start_height_m": pb.start_height, "end_height_m": pb.end_height,
                "feet_touching": list(pb.feet_touching), "stands": pb.stands,
                "error": pb.error},
            "warnings": list(self.warnings),
        })

    def table(self) -> str:
        """The human-readable report."""
        return _table(self)


def _finite(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


# ---------------------------------------------------------------------------- warnings
def urdf_warnings(urdf: UrdfRobot) -> list[str]:
    """What looks wrong in a URDF file: moving joints without limits (or lower >= upper),
    without velocity or effort limits, zero axes; links with a mass <= 0 that a moving joint
    carries, negative masses, inertias that are not symmetric positive definite or break the
    triangle inequality (each principal moment at most the sum of the other two)."""
    out: list[str] = []
    moving_child = {j.child: j.name for j in urdf.joints if j.type in _MOVING}
    unit = {"prismatic": ("m", "m/s", "N")}.get
    no_velocity: list[tuple[str, str]] = []
    no_effort: list[tuple[str, str]] = []
    for j in urdf.joints:
        if j.type not in _MOVING:
            continue
        u = unit(j.type, ("rad", "rad/s", "N m"))
        if float(np.linalg.norm(j.axis)) < 1e-12:
            out.append(f"joint {j.name!r}: axis {tuple(float(a) for a in j.axis)} is zero "
                       "(it cannot move)")
        if j.type != "continuous":
            if not (math.isfinite(j.lower) and math.isfinite(j.upper)):
                out.append(f"joint {j.name!r} ({j.type}): no position limits (no <limit>)")
            elif j.lower >= j.upper:
                out.append(f"joint {j.name!r}: limits [{j.lower:g}, {j.upper:g}] {u[0]} leave "
                           "it no range (a <limit> without lower and upper is 0..0)")
        if not (j.velocity > 0 and math.isfinite(j.velocity)):
            no_velocity.append((j.name, u[1]))
        if not (j.effort > 0 and math.isfinite(j.effort)):
            no_effort.append((j.name, u[2]))
    for missing, what, value, who in ((no_velocity, "velocity", DEFAULT_VELOCITY_LIMIT,
                                       "bodymap uses"),
                                      (no_effort, "effort", DEFAULT_EFFORT_LIMIT,
                                       "bodymap and PyBullet's motors use")):
        if missing:
            units = " or ".join(sorted({un for _, un in missing}))
            out.append(f"no {what} limit on {len(missing)} joint(s) "
                       f"({', '.join(n for n, _ in missing)}): {who} {value:g} {units}")
    for ln in urdf.links:
        if ln.mass < 0 or not math.isfinite(ln.mass):
            out.append(f"link {ln.name!r}: mass {ln.mass:g} kg; expected > 0")
            continue
        if ln.mass == 0:
            if ln.name in moving_child:
                out.append(f"link {ln.name!r}: no mass, yet joint {moving_child[ln.name]!r} "
                           "moves it")
            continue
        inertia = np.asarray(ln.inertia)
        if not np.all(np.isfinite(inertia)):
            out.append(f"link {ln.name!r}: inertia is not finite")
            continue
        if not np.allclose(inertia, inertia.T, atol=1e-12):
            out.append(f"link {ln.name!r}: inertia matrix is not symmetric")
            continue
        moments = np.linalg.eigvalsh(inertia)
        scale = max(float(np.abs(moments).max()), 1e-300)
        if moments.min() <= 1e-12 * scale or scale <= 1e-300:
            out.append(f"link {ln.name!r}: inertia is not positive definite (principal "
                       f"moments {', '.join(f'{m:.3g}' for m in moments)} kg m^2)")
        elif moments[2] > moments[0] + moments[1] + 1e-9 * scale:
            out.append(f"link {ln.name!r}: inertia breaks the triangle inequality (principal "
                       f"moments {', '.join(f'{m:.3g}' for m in moments)} kg m^2: the largest "
                       "exceeds the sum of the others)")
    total = sum(max(ln.mass, 0.0) for ln in urdf.links)
    if total <= 0:
        out.append("the robot has no mass")
    return out


# ---------------------------------------------------------------------------- inspection
def inspect_robot(spec: str | os.PathLike[str], free_base: bool | None = None,
                  seconds: float = 2.0, pybullet: bool = True) -> Inspection:
    """Inspect a robot (module doc).

    Args:
        spec: A built-in rig, a named robot (:data:`bodymap.robots.NAMED_ROBOTS`) or a URDF
            path.
        free_base: Stand it free (True) or fix it (False); default: a named robot's own,
            a rig on its mount, and a URDF path free if its lowest leaf link hangs below its
            root at the zero pose (legs), fixed otherwise (an arm).
        seconds: How long the PyBullet check holds the standing pose [s].
        pybullet: Run the PyBullet check (free-standing robots only).

    Raises:
        RobotLoadError: the file cannot be read or loaded.
        UnknownNameError: a name that is neither a rig, a named robot nor a file.
    """
    from bodymap.robot import Robot

    text = os.fspath(spec)
    base_how = "given (--free-base)" if free_base else "given (--fixed-base)"
    if free_base is None:
        im = load_imitator(text)
        if im.kind == "urdf":
            probe = Robot.from_urdf(im.urdf, floating_base=True)  # type: ignore[arg-type]
            free_base = bool(probe.feet) and _hang_axis(probe) is not None
            base_how = ("guessed: the lowest leaf links hang below the root (legs)" if free_base
                        else "guessed: no leaf link hangs below the root (an arm; "
                             "--free-base to stand it)")
        else:
            free_base = im.floating_base
            base_how = ("the named robot's own" if im.kind == "named"
                        else "a built-in rig stands on its mount (--free-base to stand it)")
    im = load_imitator(text, free_base=free_base)
    from bodymap.sim.urdf_file import urdf_for

    path = Path(im.urdf) if im.urdf is not None else urdf_for(im.model)
    urdf = read_urdf(path)
    warnings = urdf_warnings(urdf)
    if im.kind == "named":
        declared = NAMED_ROBOTS[text].feet
        declared_by = "bodymap.robots' named robot table"
    elif im.kind == "rig":  # a paper body declares its feet (the QP stands it on them)
        declared = tuple(getattr(im.model, "feet", ()) or ()) or None
        declared_by = f"by the built-in body {text!r}"
    else:  # a URDF path: the feet Robot.from_urdf guesses
        declared, declared_by = None, ""
    robot = (im.model if isinstance(im.model, Robot)
             else Robot.from_urdf(path, floating_base=im.floating_base,
                                  feet=declared if im.floating_base else None))
    pose = np.asarray(im.standing if isinstance(im.model, Robot) else robot.rest_state(),
                      dtype=float)
    standing_how = {"named": "the named robot's standing pose (bodymap.robots)",
                    "rig": "the rig's rest pose (0 within the limits)",
                    "urdf": "the rest pose: 0 clipped into the limits"}[im.kind]
    check_pose = np.asarray(im.standing, dtype=float)
    if im.kind == "urdf" and im.floating_base and robot.feet:  # no pose declared: find one
        from bodymap.standing import FOUND_SOURCE, find_standing

        found, report = find_standing(robot, robot.feet, pose)
        if report["converged"]:
            pose = check_pose = found
            standing_how = (f"{FOUND_SOURCE} (feet level within {report['feet_level_mm']:.2f} "
                            f"mm, CoM {report['com_offset_mm']:.2f} mm from their centroid, "
                            f"joints moved up to {report['moved_rad']:.3f} rad from the rest "
                            "pose)")
        else:
            standing_how += " (bodymap found no pose with the feet level and the CoM over them)"
    joints = tuple(_joint_info(j) for j in urdf.tree.joints if j.type != "fixed")
    n_fixed = sum(1 for j in urdf.tree.joints if j.type == "fixed")
    from bodymap.balance.options import BalanceOptions

    tol = BalanceOptions().contact_tol
    feet: tuple[FootInfo, ...] = ()
    base = None
    margin = None
    feet_how = "none: a fixed base"
    if im.floating_base:
        feet_how = (f"declared ({declared_by})" if declared
                    else "guessed: the leaf links lowest at the zero pose")
        feet, base, margin = _feet_at(robot, path, pose, tol)
        robot.update(pose, base)
    else:
        robot.update(pose)
    mass, com = robot.total_mass, robot.com()
    check = None
    if im.floating_base and pybullet:
        check, said = _pybullet_check(im, path, check_pose, feet,
                                      seconds, None if base is None else float(base[2]))
        feet = tuple(FootInfo(f.links, f.shapes, f.contact, f.points, f.height, f.touching,
                              t) for f, t in zip(feet, check.feet_touching or [None] * len(feet)))
        warnings += [f"PyBullet: {m}" for m in dict.fromkeys(said)]  # once each, in order
    if im.floating_base:
        if not feet:
            warnings.append("no feet found: a free-standing robot needs feet")
        elif (axis := _hang_axis(Robot.from_urdf(path, floating_base=True,
                                                 feet=robot.feet))) not in (2, None):
            warnings.append(f"the feet hang along -{'xyz'[axis]} from the root at the zero pose, "
                            "not along -z: the file looks "
                            f"{'xyz'[axis]}-up, bodymap stands it z-up (use a z-up file, e.g. "
                            "laikago_toes_zup.urdf for laikago)")
        lifted = [f"{'+'.join(f.links)} {f.height * 1000:.1f} mm" for f in feet if not f.touching]
        if lifted:
            warnings.append(f"feet above the ground at the standing pose (more than "
                            f"{tol * 1000:g} mm): {', '.join(lifted)}")
        if margin is not None and margin < 0:
            warnings.append(f"the CoM is {-margin * 1000:.0f} mm outside the support polygon "
                            "at the standing pose")
    return Inspection(text, im.kind, path, urdf.name, im.floating_base, base_how, joints,
                      n_fixed, tuple(robot.dof_names), mass, np.asarray(com, dtype=float), feet,
                      feet_how, dict(zip(robot.dof_names, pose.tolist())), standing_how, base,
                      tol, margin, check, tuple(warnings))


def _hang_axis(robot: Any) -> int | None:
    """The world axis (0, 1, 2 for x, y, z) along which the robot's guessed feet hang below
    its root at the zero pose by 20 % of its size (legs), None if they do not (an arm's
    fingers). A leg robot's is 2; 1 is a y-up file (laikago's)."""
    robot.update(robot.neutral_state())
    pos = robot.link_positions()
    rel = pos[[robot.link_names.index(f) for f in robot.feet]] - pos[0]
    extent = float(np.max(pos.max(axis=0) - pos.min(axis=0)))
    if extent <= 0:
        return None
    hang = -rel.mean(axis=0)  # how far below the root the feet are, along each axis
    axis = int(np.argmax(hang))
    return axis if hang[axis] > 0.2 * extent else None


def _joint_info(j: Any) -> JointInfo:
    lower = j.lower if math.isfinite(j.lower) else None
    upper = j.upper if math.isfinite(j.upper) else None
    return JointInfo(j.name, j.type, j.parent, j.child,
                     tuple(float(a) for a in j.axis), lower, upper,  # type: ignore[arg-type]
                     float(j.velocity), float(j.effort))


def _shape_text(shape: Any) -> str:
    if shape.kind == "sphere":
        return f"sphere r={shape.size[0]:.4g}"
    if shape.kind in ("cylinder", "capsule"):
        return f"{shape.kind} r={shape.size[0]:.4g} l={shape.size[1]:.4g}"
    if shape.kind == "box":
        return "box " + "x".join(f"{s:.3g}" for s in shape.size)
    return f"mesh {Path(shape.filename).name}"


def _feet_at(robot: Any, path: Path, pose: np.ndarray, tol: float
             ) -> tuple[tuple[FootInfo, ...], np.ndarray, float | None]:
    """The feet with the robot set down upright at ``pose`` by the rule of every run
    (:func:`bodymap.standing.standing_base`: its lowest foot contact on z = 0): the feet,
    the base pose (7,), the CoM's margin in the touching feet's polygon."""
    import pinocchio as pin

    from bodymap.balance.contacts import FootContacts
    from bodymap.balance.geometry import SupportPolygon
    from bodymap.robot import Robot
    from bodymap.standing import foot_bottoms, standing_base

    if not robot.feet:
        return (), np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]), None
    base = standing_base(robot, pose)
    bottoms = dict(zip(robot.feet, foot_bottoms(robot, pose, base=base)))
    twin = Robot.from_urdf(path, floating_base=True, dof_names=robot.dof_names,
                           feet=robot.feet)  # FootContacts adds frames to its model
    contacts = FootContacts(twin, path, robot.feet)
    model = twin.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, twin.to_q(pose, base))
    contacts.select(data, data, tol)
    pts = contacts.points()
    low = np.minimum.reduceat(pts[:, 2] - contacts.reach, contacts.starts)
    urdf = read_urdf(path)
    feet = []
    for i, foot in enumerate(contacts.feet):
        rows = np.flatnonzero(contacts.owner == i)
        height = min(float(low[i]), *(float(bottoms[ln]) for ln in foot.links))
        shapes = [_shape_text(s) for ln in foot.links for s in urdf.link(ln).collisions]
        if not shapes:
            shapes = ["no collision shape (its link origin)"]
        feet.append(FootInfo(foot.links, tuple(shapes), "point" if foot.rows == 3 else "flat",
                             pts[rows], height, bool(height <= tol)))
    robot.update(pose, base)
    com = robot.com()
    touching = [i for i, f in enumerate(feet) if f.touching]
    margin = None
    if touching:
        xy = np.concatenate([feet[i].points[:, :2] for i in touching])
        margin = float(SupportPolygon(xy).signed_distance(com[:2]))
    return tuple(feet), base, margin


def _pybullet_check(im: Imitator, path: Path, pose: np.ndarray, feet: tuple[FootInfo, ...],
                    seconds: float, base_height: float | None
                    ) -> tuple[PyBulletCheck, list[str]]:
    """Hold ``pose`` in the run's own PyBullet rig (spawned with its root at ``base_height``
    [m]) for ``seconds``; what it did, and what PyBullet said while loading the file."""
    from bodymap.run.factory import make_world
    from bodymap.run.options import WorldOptions

    try:
        rig = make_world(WorldOptions("pybullet"), im.model, _CONTROL_DT, urdf=path,
                         free_base=True, rest_state=pose, base_height=base_height)
    except BodymapError as exc:
        return PyBulletCheck(seconds, error=str(exc)), []
    try:
        said = list(rig.world.load_messages)
        start = float(rig.base_pose()[0][2])
        tilt = 0.0
        for _ in range(round(seconds / _CONTROL_DT)):
            rig.apply(pose)
            t = rig.base_tilt()
            if not t <= tilt:  # larger, or NaN (kept: NaN compares false)
                tilt = t
                if not math.isfinite(t):
                    break
        end = float(rig.base_pose()[0][2])
        world = rig.world
        touching = tuple(any(world.contact_points(ln) for ln in _foot_body_links(world, f))
                         for f in feet)
    finally:
        rig.close()
    if not (math.isfinite(tilt) and math.isfinite(start) and math.isfinite(end)):
        return PyBulletCheck(seconds, error="PyBullet's simulation of it became non-finite "
                             "(NaN): see the warnings (a zero axis, a bad mass or inertia?)"), said
    tilt_deg = math.degrees(tilt)
    stands = (tilt_deg < STAND_TILT_DEG and end >= STAND_HEIGHT_SHARE * start
              and bool(touching) and all(touching))
    return PyBulletCheck(seconds, tilt_deg, start, end, touching, stands), said


def _foot_body_links(world: Any, foot: FootInfo) -> list[str]:
    """The foot's links, and the links fixed to them (their collision shapes touch for the
    foot), as PyBullet knows them."""
    from bodymap.sim.pybullet_world import p as pb

    cid, rid = world.client_id, world.robot_id
    infos = [pb.getJointInfo(rid, k, physicsClientId=cid)
             for k in range(pb.getNumJoints(rid, physicsClientId=cid))]
    name = {i[0]: i[12].decode() for i in infos}
    parent = {i[0]: i[16] for i in infos}
    fixed = {i[0] for i in infos if i[2] == pb.JOINT_FIXED}
    links = set(foot.links)
    changed = True
    while changed:  # close over fixed joints, both ways
        changed = False
        for k in infos:
            idx = k[0]
            if idx not in fixed:
                continue
            child, par = name[idx], name.get(parent[idx])
            if par in links and child not in links:
                links.add(child)
                changed = True
            elif child in links and par is not None and par not in links:
                links.add(par)
                changed = True
    known = {name[k] for k in name} | {world.base_link}
    return sorted(ln for ln in links if ln in known)


# ---------------------------------------------------------------------------- the table
def _num(x: float | None, fmt: str = "+.4g") -> str:
    return "-" if x is None else format(x, fmt)


def _table(r: Inspection) -> str:
    lines = [f"robot {r.spec} ({r.kind}): {r.urdf}",
             (f"  file's robot name: {r.file_name}; base: "
              f"{'free (floating)' if r.floating_base else 'fixed'} -- {r.base_how}"),
             (f"  mass {r.mass:.3f} kg; CoM at the standing pose "
              f"({', '.join(f'{c:+.3f}' for c in r.com)}) m"),
             "",
             (f"joints ({len(r.joints)} moving, {r.n_fixed} fixed), in PyBullet's order "
              "(the order of every state vector):")]
    w = max([len(j.name) for j in r.joints] + [5])
    lines.append(f"  {'#':>3} {'joint':<{w}} {'type':<10} {'axis':<17} {'lower':>8} {'upper':>8} "
                 f"{'velocity':>8} {'effort':>8} {'standing':>8}")
    for k, j in enumerate(r.joints):
        axis = " ".join(f"{a:+.2g}" for a in j.axis)
        stand = r.standing.get(j.name)
        lines.append(f"  {k:>3} {j.name:<{w}} {j.type:<10} {axis:<17} {_num(j.lower):>8} "
                     f"{_num(j.upper):>8} {j.velocity:>8.4g} {j.effort:>8.4g} "
                     f"{_num(stand):>8}")
    lines.append("")
    if r.floating_base:
        lines.append(f"feet ({len(r.feet)}): {r.feet_how}; touching within "
                     f"{r.contact_tol * 1000:g} mm")
        for f in r.feet:
            pb = "" if f.touching_pybullet is None else (
                "; PyBullet: touching" if f.touching_pybullet else "; PyBullet: NOT touching")
            pts = "; ".join("(" + ", ".join(f"{c:+.3f}" for c in pt) + ")" for pt in f.points)
            lines.append(f"  {'+'.join(f.links)}: {f.contact}, {len(f.points)} point(s) "
                         f"[{', '.join(f.shapes)}]; height {f.height * 1000:+.1f} mm "
                         f"({'touching' if f.touching else 'LIFTED'}){pb}")
            lines.append(f"      at {pts} m")
        lines.append("")
        lines.append(f"standing pose: {r.standing_how}")
        if r.base is not None:
            lines.append(f"  set down upright, root at z = {r.base[2]:.4f} m; CoM margin in "
                         f"the support polygon: {_num(r.com_margin, '+.4f')} m "
                         f"({'inside' if r.com_margin is not None and r.com_margin > 0 else 'OUTSIDE'})")
        pb = r.pybullet
        if pb is not None:
            if pb.error is not None:
                lines.append(f"  PyBullet check: {pb.error}")
            else:
                n_touch = sum(pb.feet_touching)
                lines.append(f"  PyBullet (DIRECT), holding it {pb.seconds:g} s: max tilt "
                             f"{pb.max_tilt_deg:.2f} deg, root {pb.start_height:.3f} -> "
                             f"{pb.end_height:.3f} m, feet touching {n_touch}/{len(r.feet)}: "
                             f"{'STANDS' if pb.stands else 'DOES NOT STAND'}")
    else:
        lines.append(f"standing pose: {r.standing_how} (fixed base: no feet, no balance check)")
    lines.append("")
    if r.warnings:
        lines.append(f"warnings ({len(r.warnings)}):")
        lines += [f"  - {w}" for w in r.warnings]
    else:
        lines.append("warnings: none")
    return "\n".join(lines)
