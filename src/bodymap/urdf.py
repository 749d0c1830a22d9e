"""Body -> URDF export (DESIGN.md §4).

A paper segment becomes, in the URDF:

* a movable segment with both angles free: revolute joint ``SEG_theta`` about the parent
  frame's z, whose origin is the segment's base (the parent segment's length along the
  parent link's x), then an intermediate link ``SEG_theta_link``, then revolute joint
  ``SEG_phi`` about -y of the rotated frame (positive phi raises the segment), then the
  link ``SEG`` whose x axis points along the segment. The link frame is therefore
  ``R_parent @ Rz(theta) @ Ry(-phi)``, exactly :meth:`bodymap.body.Body.frames_rigid`;
* a segment with one fixed angle: one revolute joint, the fixed angle folded into the joint
  origin. ``Rz(theta0) @ Ry(-phi)`` is origin ``rpy = (0, 0, theta0)`` and axis -y;
  ``Rz(theta) @ Ry(-phi0)`` is origin ``Ry(-phi0)`` and axis ``Ry(phi0) @ z =
  (sin phi0, 0, cos phi0)`` (the parent's z seen from the rotated frame);
* a fully fixed segment: a fixed joint ``PARENT_to_SEG`` whose origin rotation is
  :meth:`bodymap.body.Body.fixed_rotation` (the re-levelling of the rigid chain);
* the root segment: the root link, named after it.

Geometry. Each segment of length ``l > 0`` carries a solid cylinder of the segment's
radius ``r`` along its x axis (``<cylinder>`` is along z, hence ``rpy = 0 pi/2 0``) as
collision shape, and the same cylinder plus a sphere at each end (a capsule) as visual.
``<capsule>`` is not used: PyBullet reads it but yourdfpy and Pinocchio's URDF reader do
not, and all three must load the file. Zero-length segments have no geometry. A *sole* (a
segment of ``body.feet`` lying flat at rest: horizontal, its frame's z vertical, as the
humanoid's toe and heel) collides as a box ``l x w x 2r`` instead, ``w`` being
:data:`SOLE_WIDTH_RATIO` times the body's longest sole (a human foot is about 0.45 times as
wide as long): a cylinder would touch the ground along a line, and nothing can balance on a
line. Masses and inertias stay the cylinder's.

Mass. One uniform density for every cylinder, chosen so that the link masses sum to
``body.mass``. Links without geometry (the root, zero-length mounts, the intermediate
``SEG_theta_link`` between a segment's two joints) get a *placeholder* mass of
``1e-3 * body.mass / n_segments`` with the inertia of a solid sphere of the segment's radius:
PyBullet gives a link without ``<inertial>`` a mass of 1 kg, and PyBullet and Pinocchio
both want mass > 0 on moving links. The placeholders are included in the total, so
``sum of link masses == body.mass`` exactly (up to the 9 printed digits). A cylinder's
inertia is the solid-cylinder tensor about its centre (axial ``m r^2 / 2`` about x,
transverse ``m (3 r^2 + l^2) / 12``), at the segment midpoint, diagonal in the link frame.

Limits. Position limits are the DOF ranges. For the joint at the base of segment ``s``:

* ``reach`` = the longest chain of segment lengths from the joint outwards (the farthest any
  point beyond the joint can be, whatever the pose);
* ``effort = 3 * m_beyond * g * reach`` [N m], ``m_beyond`` being the mass of every link
  beyond the joint: enough to hold the limb against gravity in its worst pose with a safety
  factor of 3 (a floor of :data:`EFFORT_FLOOR` keeps a zero-length leaf movable);
* joints that carry the body's weight (a segment on the way to one of ``body.feet``) add
  ``SUPPORT_FACTOR * body.mass * g * lever``: the whole weight standing on that leg, its
  ground reaction off the joint's vertical by at most ``lever``, the longest horizontal
  extent of a foot segment at rest (at least :data:`SUPPORT_LEVER_MIN`);
* ``velocity = clip(sqrt(g / reach), 3, 6)`` [rad/s]: the pendulum frequency of the limb, so
  that bodies of different size move at the same Froude number. Short limbs (the AIBO-like
  dog, wrists, ankles) get 6 rad/s, a human's hip and torso 3 rad/s.

Joint order. Pinocchio (urdfdom) visits the children of a link sorted by *joint name*;
PyBullet and yourdfpy follow the file. Both walk the tree depth first. Joints are written
depth first with children in body order, and fixed-joint names are chosen (and, if a movable
sibling's name would sort too early, a zero-length ``SEG_mount`` link is inserted) so that
the sorted order is the file order. The movable joints then appear in
:func:`urdf_joint_names` order in all three loaders, which is ``body.dof_names`` order
whenever the body lists its segments depth first (every built-in body does).

Output is deterministic (``%.9g``, values below 1e-12 written as 0), so regenerating a file
gives the same bytes.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from bodymap.body import Body, Segment, rot_y
from bodymap.errors import BodyError
from bodymap.fileio import check_file_target, write_text

GRAVITY = 9.81
"""Gravity [m/s^2] used for the effort and velocity limits."""
SAFETY_FACTOR = 3.0
"""Effort limit = this times the worst-case static gravity torque."""
VELOCITY_RANGE = (3.0, 6.0)
"""Joint velocity limits are ``sqrt(g / reach)`` clipped into this range [rad/s]."""
EFFORT_FLOOR = 1e-3
"""Smallest effort limit written [N m] (a zero-length leaf would otherwise get 0)."""
SOLE_WIDTH_RATIO = 0.45
"""Width of a sole's collision box as a fraction of the body's longest sole."""
SUPPORT_FACTOR = 1.5
"""Safety factor on the body weight a supporting leg joint must hold."""
SUPPORT_LEVER_MIN = 0.05
"""Smallest lever [m] of the ground reaction about a supporting joint."""
PLACEHOLDER_FRACTION = 1e-3
"""A link without geometry weighs ``PLACEHOLDER_FRACTION * body.mass / n_segments`` [kg]."""
PLACEHOLDER_RADIUS = 0.01
"""Radius [m] of a placeholder's sphere inertia when its segment has no positive radius."""
MATERIAL = ("bodymap_segment", (0.72, 0.74, 0.78, 1.0))


def urdf_joint_name(dof_name: str) -> str:
    """URDF joint name of a paper DOF: ``"LS.theta"`` -> ``"LS_theta"``."""
    seg, dot, angle = dof_name.rpartition(".")
    if not dot or angle not in ("theta", "phi") or not seg:
        raise BodyError(f"DOF name {dof_name!r} is not of the form 'SEGMENT.theta' or "
                        "'SEGMENT.phi'")
    return f"{seg}_{angle}"


class JointLimits(NamedTuple):
    """Limits written to the URDF, one entry per DOF in ``body.dof_names`` order.

    Attributes:
        names: URDF joint names (``SEG_theta`` / ``SEG_phi``).
        lower: Position lower limits, shape (n_dofs,) [rad].
        upper: Position upper limits, shape (n_dofs,) [rad].
        velocity: Velocity limits, shape (n_dofs,) [rad/s].
        effort: Effort (torque) limits, shape (n_dofs,) [N m].
        reach: Longest chain of segment lengths beyond each joint, shape (n_dofs,) [m].
        mass_beyond: Mass of the links beyond each joint, shape (n_dofs,) [kg].
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    reach: np.ndarray
    mass_beyond: np.ndarray


# ---------------------------------------------------------------------------- the plan
@dataclass
class _Link:
    name: str
    segment: Segment
    has_geometry: bool
    mass: float = 0.0
    children: list[_Joint] = field(default_factory=list)


@dataclass
class _Joint:
    name: str
    kind: str  # "revolute" | "fixed"
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rotation: np.ndarray
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    dof: str | None = None
    segment: str = ""


@dataclass
class _Plan:
    links: dict[str, _Link]
    joints: list[_Joint]  # file (depth-first) order
    root: str
    density: float


def _after(prev: str, name: str) -> str:
    """``name`` if it sorts after ``prev``, else a name that does (``prev~name``)."""
    return name if name > prev else f"{prev}~{name}"


def _plan(body: Body) -> _Plan:
    segs = body.segments
    children: list[list[int]] = [[] for _ in segs]
    for i, p in enumerate(body.parent_index):
        if p >= 0:
            children[p].append(i)
    has_dofs = [False] * len(segs)
    for i in reversed(body.order):
        s = segs[i]
        moves = i != body.root and (s.is_movable("theta") or s.is_movable("phi"))
        has_dofs[i] = moves or any(has_dofs[c] for c in children[i])

    # Names of the first joint (and of an inserted mount) of every non-root segment, chosen
    # so that siblings sort, by joint name, in body order (Pinocchio's visiting order).
    first_name: dict[int, str] = {}
    mount_name: dict[int, str] = {}
    for p in range(len(segs)):
        prev = ""
        for c in children[p]:
            s = segs[c]
            movable = s.is_movable("theta") or s.is_movable("phi")
            if movable:
                stem = f"{s.name}_{'theta' if s.is_movable('theta') else 'phi'}"
                first_name[c] = stem
                if stem <= prev:
                    mount_name[c] = prev = _after(prev, f"{segs[p].name}_to_{s.name}_mount")
                else:
                    prev = stem
            else:
                name = f"{segs[p].name}_to_{s.name}"
                if has_dofs[c]:
                    name = prev = _after(prev, name)
                first_name[c] = name

    links: dict[str, _Link] = {}
    joints: list[_Joint] = []

    def add_link(name: str, seg: Segment, geometry: bool) -> None:
        if name in links:
            raise BodyError(f"body {body.name!r}: URDF link name {name!r} is used twice; "
                            "rename the segment")
        links[name] = _Link(name, seg, geometry)

    def add_joint(j: _Joint) -> None:
        joints.append(j)
        links[j.parent].children.append(j)

    root = segs[body.root]
    add_link(root.name, root, False)
    for i in body.order:
        if i == body.root:
            continue
        s = segs[i]
        parent = segs[body.parent_index[i]]
        base = (parent.length, 0.0, 0.0)
        mt, mp = s.is_movable("theta"), s.is_movable("phi")
        attach = parent.name
        if i in mount_name:
            add_link(f"{s.name}_mount", s, False)
            add_joint(_Joint(mount_name[i], "fixed", attach, f"{s.name}_mount", base,
                             np.eye(3), segment=s.name))
            attach, base = f"{s.name}_mount", (0.0, 0.0, 0.0)
        if mt and mp:
            mid = f"{s.name}_theta_link"
            add_link(mid, s, False)
            add_joint(_Joint(first_name[i], "revolute", attach, mid, base, np.eye(3),
                             (0.0, 0.0, 1.0), f"{s.name}.theta", s.name))
            add_link(s.name, s, s.length > 0)
            add_joint(_Joint(f"{s.name}_phi", "revolute", mid, s.name, (0.0, 0.0, 0.0),
                             np.eye(3), (0.0, -1.0, 0.0), f"{s.name}.phi", s.name))
        elif mt:
            phi0 = s.phi_range[0]
            add_link(s.name, s, s.length > 0)
            add_joint(_Joint(first_name[i], "revolute", attach, s.name, base, rot_y(-phi0),
                             (math.sin(phi0), 0.0, math.cos(phi0)), f"{s.name}.theta", s.name))
        elif mp:
            theta0 = s.theta_range[0]
            rz = np.array([[math.cos(theta0), -math.sin(theta0), 0.0],
                           [math.sin(theta0), math.cos(theta0), 0.0], [0.0, 0.0, 1.0]])
            add_link(s.name, s, s.length > 0)
            add_joint(_Joint(first_name[i], "revolute", attach, s.name, base, rz,
                             (0.0, -1.0, 0.0), f"{s.name}.phi", s.name))
        else:
            rot = body.fixed_rotation(s.name)
            assert rot is not None
            add_link(s.name, s, s.length > 0)
            add_joint(_Joint(first_name[i], "fixed", attach, s.name, base, rot, segment=s.name))

    names = [j.name for j in joints]
    clash = sorted(set(names) & set(links)) or sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise BodyError(f"body {body.name!r}: URDF names {clash} would be used twice "
                        "(joint and link names must be unique); rename the segments")

    for link in links.values():
        if link.has_geometry and not link.segment.radius > 0:
            raise BodyError(f"body {body.name!r}: segment {link.segment.name!r} has length "
                            f"{link.segment.length} m but radius {link.segment.radius!r}; "
                            "a segment with length needs a radius > 0 [m] to be exported")

    # Masses: placeholders first, then one density for all cylinders.
    volume = {n: math.pi * lk.segment.radius ** 2 * lk.segment.length
              for n, lk in links.items() if lk.has_geometry}
    placeholders = [n for n, lk in links.items() if not lk.has_geometry]
    total_volume = sum(volume.values())
    if total_volume > 0:
        m0 = PLACEHOLDER_FRACTION * body.mass / body.n_segments
        density = (body.mass - m0 * len(placeholders)) / total_volume
    else:
        m0, density = body.mass / len(placeholders), 0.0
    for n, lk in links.items():
        lk.mass = density * volume[n] if lk.has_geometry else m0
    return _Plan(links, joints, root.name, density)


def _subtree(plan: _Plan, link: str) -> tuple[float, float]:
    """(mass [kg], longest chain of segment lengths [m]) from ``link``'s frame outwards."""
    lk = plan.links[link]
    mass = lk.mass
    reach = lk.segment.length if lk.segment.name == link else 0.0
    for j in lk.children:
        m, r = _subtree(plan, j.child)
        mass += m
        reach = max(reach, math.hypot(*j.xyz) + r)
    return mass, reach


def _limits(body: Body, plan: _Plan) -> JointLimits:
    by_dof = {j.dof: j for j in plan.joints if j.dof is not None}
    n = body.n_dofs
    vel, eff, reach, mass = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    lo, hi = VELOCITY_RANGE
    lever = SUPPORT_LEVER_MIN
    if body.feet:
        base, tip = body.fk_rigid(body.rest_state())
        for f in body.feet:
            i = body.segment_index(f)
            lever = max(lever, float(np.hypot(*(tip[i] - base[i])[:2])))
    for k, dof in enumerate(body.dof_names):
        m, r = _subtree(plan, by_dof[dof].child)
        reach[k], mass[k] = r, m
        eff[k] = max(SAFETY_FACTOR * m * GRAVITY * r, EFFORT_FLOOR)
        if body.supports(dof.split(".")[0]):
            eff[k] += SUPPORT_FACTOR * body.mass * GRAVITY * lever
        vel[k] = hi if r <= 0 else min(max(math.sqrt(GRAVITY / r), lo), hi)
    return JointLimits(tuple(by_dof[d].name for d in body.dof_names), body.lower.copy(),
                       body.upper.copy(), vel, eff, reach, mass)


def joint_limits(body: Body) -> JointLimits:
    """The position, velocity and effort limits :func:`export_urdf` writes (module doc)."""
    return _limits(body, _plan(body))


def urdf_joint_names(body: Body) -> tuple[str, ...]:
    """The movable joints of the exported URDF in the order PyBullet and Pinocchio list them.

    Depth first, children in body order; equal to ``[urdf_joint_name(d) for d in
    body.dof_names]`` when the body lists its segments depth first.
    """
    return tuple(j.name for j in _plan(body).joints if j.dof is not None)


def link_masses(body: Body) -> dict[str, float]:
    """Mass of every URDF link [kg] (cylinders plus placeholders); sums to ``body.mass``."""
    return {n: lk.mass for n, lk in _plan(body).links.items()}


# ---------------------------------------------------------------------------- writing
def _f(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-12:
        x = 0.0
    return f"{x:.9g}"


def _v(xs: tuple[float, ...] | list[float] | np.ndarray) -> str:
    return " ".join(_f(x) for x in xs)


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` [rad].

    At gimbal lock (pitch = +-pi/2) roll is set to 0.
    """
    R = np.asarray(R, dtype=float)
    cp = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cp)
    if cp > 1e-9:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:
        roll = 0.0
        yaw = math.atan2(-R[0, 1], R[1, 1])
    return roll, pitch, yaw


def _origin(xyz: tuple[float, ...], rpy: tuple[float, ...] = (0.0, 0.0, 0.0)) -> str:
    return f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'


def sole_widths(body: Body) -> dict[str, float]:
    """The soles of ``body`` (feet lying flat at rest) and their box widths [m] (module doc)."""
    if not body.feet:
        return {}
    R, _ = body.frames_rigid(body.rest_state())
    flat = [f for f in body.feet if body.segment(f).length > 0
            and abs(R[body.segment_index(f)][2, 0]) < 1e-9
            and R[body.segment_index(f)][2, 2] > 1 - 1e-9]
    if not flat:
        return {}
    width = SOLE_WIDTH_RATIO * max(body.segment(f).length for f in flat)
    return {f: width for f in flat}


def _link_xml(lk: _Link, soles: dict[str, float]) -> list[str]:
    s = lk.segment
    out = [f'  <link name="{lk.name}">', "    <inertial>"]
    if lk.has_geometry:
        l, r, m = s.length, s.radius, lk.mass
        axial, transverse = m * r * r / 2.0, m * (3.0 * r * r + l * l) / 12.0
        out.append(f"      {_origin((l / 2.0, 0.0, 0.0))}")
        out.append(f'      <mass value="{_f(m)}"/>')
        out.append(f'      <inertia ixx="{_f(axial)}" ixy="0" ixz="0" iyy="{_f(transverse)}" '
                   f'iyz="0" izz="{_f(transverse)}"/>')
    else:
        r = s.radius if s.radius > 0 else PLACEHOLDER_RADIUS
        i = 0.4 * lk.mass * r * r
        out.append(f"      {_origin((0.0, 0.0, 0.0))}")
        out.append(f'      <mass value="{_f(lk.mass)}"/>')
        out.append(f'      <inertia ixx="{_f(i)}" ixy="0" ixz="0" iyy="{_f(i)}" iyz="0" '
                   f'izz="{_f(i)}"/>')
    out.append("    </inertial>")
    if lk.has_geometry:
        l, r = s.length, s.radius
        cyl = (f'<geometry><cylinder radius="{_f(r)}" length="{_f(l)}"/></geometry>')
        along_x = _origin((l / 2.0, 0.0, 0.0), (0.0, math.pi / 2.0, 0.0))
        mat = f'<material name="{MATERIAL[0]}"/>'
        out.append(f"    <visual>{along_x}{cyl}{mat}</visual>")
        for x in (0.0, l):
            out.append(f"    <visual>{_origin((x, 0.0, 0.0))}"
                       f'<geometry><sphere radius="{_f(r)}"/></geometry>{mat}</visual>')
        if s.name in soles:
            box = f'<geometry><box size="{_f(l)} {_f(soles[s.name])} {_f(2 * r)}"/></geometry>'
            out.append(f"    <collision>{_origin((l / 2.0, 0.0, 0.0))}{box}</collision>")
        else:
            out.append(f"    <collision>{along_x}{cyl}</collision>")
    out.append("  </link>")
    return out


def _joint_xml(j: _Joint, limits: dict[str, tuple[float, float, float, float]]) -> list[str]:
    out = [f'  <joint name="{j.name}" type="{j.kind}">',
           f'    <parent link="{j.parent}"/>',
           f'    <child link="{j.child}"/>',
           f"    {_origin(j.xyz, rpy_from_matrix(j.rotation))}"]
    if j.kind == "revolute":
        assert j.dof is not None
        lo, hi, vel, eff = limits[j.dof]
        out.append(f'    <axis xyz="{_v(j.axis)}"/>')
        out.append(f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(eff)}" '
                   f'velocity="{_f(vel)}"/>')
    out.append("  </joint>")
    return out


def export_urdf(body: Body, path: str | os.PathLike[str] | None = None) -> str:
    """The URDF of ``body`` (module doc for the realisation, masses and limits).

    Args:
        body: The body to export.
        path: If given, the text is also written there atomically (only as a regular file:
            a device, FIFO, symbolic link or folder there is an error).

    Returns:
        The URDF XML text.

    Raises:
        BodyError: a segment with length but no positive radius, or segment names whose
            URDF link/joint names would clash.
        ConfigError: ``path`` is not a regular file, or its folder cannot be written.
    """
    plan = _plan(body)
    lim = _limits(body, plan)
    limits = {d: (lim.lower[k], lim.upper[k], lim.velocity[k], lim.effort[k])
              for k, d in enumerate(body.dof_names)}
    rgba = _v(MATERIAL[1])
    lines = [
        '<?xml version="1.0"?>',
        (f"<!-- Body {body.name!r} exported by bodymap.urdf: {body.n_segments} segments, "
         f"{body.n_dofs} DOFs, {_f(body.mass)} kg. Generated file; do not edit. -->"),
        f'<robot name="{body.name}">',
        f'  <material name="{MATERIAL[0]}"><color rgba="{rgba}"/></material>',
    ]
    # Links and joints interleaved depth first: root, then each joint followed by its child.
    soles = sole_widths(body)
    lines += _link_xml(plan.links[plan.root], soles)
    for j in plan.joints:
        lines += _joint_xml(j, limits)
        lines += _link_xml(plan.links[j.child], soles)
    lines.append("</robot>")
    text = "\n".join(lines) + "\n"
    if path is not None:
        check_file_target(path)  # a regular file or nothing: never a device, FIFO or link
        write_text(path, text)
    return text


__all__ = [
    "GRAVITY",
    "SAFETY_FACTOR",
    "VELOCITY_RANGE",
    "JointLimits",
    "export_urdf",
    "joint_limits",
    "link_masses",
    "rpy_from_matrix",
    "urdf_joint_name",
    "urdf_joint_names",
]
