"""Reading URDF files (the exporter is :mod:`bodymap.urdf`): one parse per file version, with
yourdfpy, into plain frozen dataclasses.

:func:`read_urdf` gives a :class:`UrdfRobot`: the robot's name, its links (mass, inertia,
collision shapes) and joints (type, parent, child, origin, axis, limits) in file order, and
the kinematic tree (:class:`UrdfTree`) in PyBullet's order. A file is parsed once per
version (its resolved path, modification time and size, :func:`bodymap.fileio.parsed`): a
retarget that builds a robot, its controller and its contact points several times reads it
once. The returned objects are shared; their arrays are read-only.

The XML is checked first (well-formed once NUL bytes are dropped, as urdfdom's TinyXML does:
pybullet_data's ``humanoid.urdf`` ends in one; a ``<robot>`` root; every link named; every
joint with a name, a parent and a child) and then handed to ``yourdfpy.URDF.load`` without
scene graphs or meshes. PyBullet's extensions are kept: a ``spherical`` joint is read as
written (yourdfpy validates types only on request), a ``<capsule>`` (which yourdfpy does not
know) is read as a cylinder of the same radius and length and reported as ``"capsule"``.
``<visual>`` elements are not read.

Units: lengths [m], angles [rad], masses [kg], inertias [kg m^2]; limits as the file gives
them ([rad] or [m], [rad/s] or [m/s], [N m] or [N]).
"""

from __future__ import annotations

import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bodymap.errors import RobotLoadError
from bodymap.fileio import parsed

__all__ = [
    "DEFAULT_EFFORT_LIMIT",
    "DEFAULT_VELOCITY_LIMIT",
    "UrdfJoint",
    "UrdfLink",
    "UrdfPhysicsError",
    "UrdfRobot",
    "UrdfShape",
    "UrdfTree",
    "limit_or_default",
    "read_urdf",
    "read_urdf_tree",
]

#: Velocity limit used when the file gives none, 0, or an infinite one: [rad/s] or [m/s].
DEFAULT_VELOCITY_LIMIT = 10.0
#: Effort limit used when the file gives none, 0, or an infinite one: [N m] or [N].
DEFAULT_EFFORT_LIMIT = 100.0

_IDENTITY = np.eye(4)
_IDENTITY.flags.writeable = False


class UrdfPhysicsError(RobotLoadError):
    """A well-formed URDF whose physics no model can use: a negative mass, an inertia that
    is not positive semi-definite, unordered limits, a zero axis (names the link or joint)."""


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class UrdfShape:
    """One ``<collision>`` shape of a link.

    Attributes:
        kind: ``"sphere" | "box" | "cylinder" | "capsule" | "mesh"``.
        origin: (4, 4) pose of the shape in the link frame (identity when not given).
        size: sphere ``(radius,)``; cylinder and capsule ``(radius, length)``; box the full
            edge lengths ``(x, y, z)``; mesh ``()`` [m].
        filename: A mesh's file name as written (``""`` for the other kinds).
    """

    kind: str
    origin: np.ndarray
    size: tuple[float, ...]
    filename: str = ""

    @property
    def xyz(self) -> np.ndarray:
        """Position (3,) of the shape's centre in the link frame [m] (a view)."""
        return self.origin[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        """Orientation (3, 3) of the shape in the link frame (a view)."""
        return self.origin[:3, :3]


@dataclass(frozen=True, eq=False)
class UrdfLink:
    """One ``<link>``: its inertial data (zeros without ``<inertial>``) and collision shapes."""

    name: str
    mass: float
    inertial_origin: np.ndarray  # (4, 4) pose of the centre of mass and inertia frame
    inertia: np.ndarray  # (3, 3) about the centre of mass [kg m^2]
    collisions: tuple[UrdfShape, ...]


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One ``<joint>``, as written.

    Attributes:
        name, type, parent, child: As in the file (``type`` may be PyBullet's ``spherical``).
        origin: (4, 4) pose of the child link's frame in the parent's (identity if not given).
        axis: (3,) as written, ``(1, 0, 0)`` when not given.
        lower, upper: Position limits; 0 where ``<limit>`` leaves one out (the URDF
            default); ``-inf``/``inf`` for a continuous joint or without ``<limit>``.
        velocity, effort: As written; 0 when the file gives none (as urdfdom reads it). See
            :func:`limit_or_default`.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class UrdfTree:
    """The kinematic tree of a URDF file.

    Attributes:
        robot_name: The ``<robot name=...>`` attribute (the file's stem if it has none).
        root: The root link (the one link that is no joint's child).
        links: Link names in PyBullet's order: the root, then each joint's child link in
            depth-first order (children in file order), i.e. PyBullet's link indices + 1.
        joints: Joints in the same order (``joints[k].child == links[k + 1]``).
    """

    robot_name: str
    root: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]


@dataclass(frozen=True, eq=False)
class UrdfRobot:
    """A URDF file's content.

    Attributes:
        path: The file (resolved).
        name: The ``<robot name=...>`` attribute (the file's stem if it has none).
        links: Links in file order (the first of a duplicated name only).
        joints: Joints in file order.
        tree: The kinematic tree, in PyBullet's order.
    """

    path: Path
    name: str
    links: tuple[UrdfLink, ...]
    joints: tuple[UrdfJoint, ...]
    tree: UrdfTree

    def link(self, name: str) -> UrdfLink:
        """The link called ``name``.

        Raises:
            RobotLoadError: no such link (names the file).
        """
        for ln in self.links:
            if ln.name == name:
                return ln
        raise RobotLoadError(f"URDF {self.path} has no link {name!r}")


def limit_or_default(values: np.ndarray, default: float) -> tuple[np.ndarray, np.ndarray]:
    """Replace 0, negative, infinite or huge limits with ``default``; also return the mask."""
    bad = ~np.isfinite(values) | (values <= 0.0) | (values >= 1e300)
    return np.where(bad, default, values), bad


def read_urdf(path: str | os.PathLike[str]) -> UrdfRobot:
    """Read a URDF file (no meshes, no visuals), once per file version.

    Raises:
        RobotLoadError: not readable, not XML, not a ``<robot>``, a link or joint lacking a
            name, parent or child, a value yourdfpy cannot read, not one rooted tree, or
            physics no model can use (a negative mass, an inertia that is not positive
            semi-definite, unordered limits, a zero axis: see :func:`_check_physics`); the
            message names the file and the link or joint.
    """
    p = Path(path)
    try:
        return parsed(p.resolve(), _read)
    except OSError as exc:
        raise RobotLoadError(f"cannot read URDF {p}: {exc.strerror or exc}") from exc


def read_urdf_tree(path: str | os.PathLike[str]) -> UrdfTree:
    """The kinematic tree of a URDF file (:attr:`UrdfRobot.tree` of :func:`read_urdf`)."""
    return read_urdf(path).tree


# ---------------------------------------------------------------------------- parsing
def _checked_xml(path: Path, raw: bytes) -> tuple[bytes, set[tuple[int, int]]]:
    """The bytes to hand to yourdfpy, and the (link, collision) indices of the capsules.

    Raises:
        RobotLoadError: see :func:`read_urdf`.
    """
    from lxml import etree

    data = raw.replace(b"\x00", b"")
    try:
        root = etree.fromstring(data, parser=etree.XMLParser(remove_blank_text=True))
    except etree.XMLSyntaxError as exc:
        raise RobotLoadError(f"URDF {path} is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise RobotLoadError(f"URDF {path}: root element is <{root.tag}>, expected <robot>")
    changed = False
    if root.get("name") is None:
        root.set("name", path.stem)
        changed = True
    capsules: set[tuple[int, int]] = set()
    for i, link in enumerate(root.findall("link")):
        if link.get("name") is None:
            raise RobotLoadError(f"URDF {path}: link number {i + 1} has no name")
        for el in link.findall("visual"):  # not read; yourdfpy would reject a capsule there
            link.remove(el)
            changed = True
        for col in link.findall("collision"):
            geom = col.find("geometry")
            if geom is None or len(geom) == 0:  # no shape, no contact
                link.remove(col)
                changed = True
        for k, col in enumerate(link.findall("collision")):
            shape = col.find("geometry")[0]
            if shape.tag == "capsule":
                shape.tag = "cylinder"
                capsules.add((i, k))
                changed = True
    for i, el in enumerate(root.findall("joint")):
        if el.get("name") is None:
            raise RobotLoadError(f"URDF {path}: joint number {i + 1} has no name")
        for tag in ("parent", "child"):
            end = el.find(tag)
            if end is None or end.get("link") is None:
                raise RobotLoadError(f"URDF {path}: joint {el.get('name')!r} lacks <parent> or "
                                     f"<child> (with a link attribute)")
    return (etree.tostring(root) if changed else data), capsules


def _shape(path: Path, link: str, col: object, capsule: bool) -> UrdfShape:
    geom = col.geometry  # type: ignore[attr-defined]
    origin = _IDENTITY if col.origin is None else _frozen(col.origin)  # type: ignore[attr-defined]
    if geom.sphere is not None:
        return UrdfShape("sphere", origin, (float(geom.sphere.radius),))
    if geom.cylinder is not None:
        return UrdfShape("capsule" if capsule else "cylinder", origin,
                         (float(geom.cylinder.radius), float(geom.cylinder.length)))
    if geom.box is not None:
        size = tuple(float(v) for v in geom.box.size)
        if len(size) != 3:
            raise RobotLoadError(f"URDF {path}: link {link!r} has a box of size {size}; "
                                 f"expected 3 numbers")
        return UrdfShape("box", origin, size)
    return UrdfShape("mesh", origin, (), str(geom.mesh.filename or ""))


def _joint(path: Path, j: object) -> UrdfJoint:
    lim = j.limit  # type: ignore[attr-defined]
    kind = j.type or ""  # type: ignore[attr-defined]
    lower, upper, velocity, effort = -math.inf, math.inf, None, None
    if lim is not None:  # a missing lower or upper is 0 (the URDF spec, urdfdom)
        lower, upper = lim.lower or 0.0, lim.upper or 0.0
        velocity, effort = lim.velocity, lim.effort
    if kind == "continuous":
        lower, upper = -math.inf, math.inf
    axis = np.asarray(j.axis, dtype=float)  # type: ignore[attr-defined]
    if axis.shape != (3,):
        raise RobotLoadError(f"URDF {path}: joint {j.name!r} has axis "  # type: ignore[attr-defined]
                             f"{axis}; expected 3 numbers")
    return UrdfJoint(
        j.name, kind, j.parent, j.child,  # type: ignore[attr-defined]
        _IDENTITY if j.origin is None else _frozen(j.origin),  # type: ignore[attr-defined]
        _frozen(axis),
        float(lower), float(upper),
        0.0 if velocity is None else float(velocity), 0.0 if effort is None else float(effort))


def _read(path: Path) -> UrdfRobot:
    import yourdfpy  # lazy: it imports trimesh and scipy

    data, capsules = _checked_xml(path, path.read_bytes())
    try:
        robot = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False,
                                   build_collision_scene_graph=False, load_meshes=False,
                                   load_collision_meshes=False).robot
        links: dict[str, UrdfLink] = {}
        for i, ln in enumerate(robot.links):
            inertial = ln.inertial
            shapes = tuple(_shape(path, ln.name, c, (i, k) in capsules)
                           for k, c in enumerate(ln.collisions))
            links.setdefault(ln.name, UrdfLink(
                ln.name,
                float(inertial.mass or 0.0) if inertial is not None else 0.0,
                _IDENTITY if inertial is None or inertial.origin is None
                else _frozen(inertial.origin),
                _frozen(np.zeros((3, 3)) if inertial is None or inertial.inertia is None
                        else inertial.inertia),
                shapes))
        joints = tuple(_joint(path, j) for j in robot.joints)
    except (ValueError, TypeError, KeyError, IndexError, AttributeError) as exc:
        raise RobotLoadError(f"URDF {path}: yourdfpy cannot read it: {exc}") from exc
    _check_physics(path, tuple(links.values()), joints)
    return UrdfRobot(path, robot.name, tuple(links.values()), joints,
                     _tree(path, robot.name, tuple(links), joints))


#: Joint types with an axis (a zero axis has no direction to move along).
_AXIS_TYPES = ("revolute", "continuous", "prismatic", "planar")
#: An inertia's eigenvalue may fall this far below 0, relative to its trace (rounding).
_PSD_TOL = 1e-9


def _check_physics(path: Path, links: tuple[UrdfLink, ...], joints: tuple[UrdfJoint, ...]) -> None:
    """Refuse physics no simulator or model can use, naming the link or joint.

    A link's mass must be finite and >= 0 (0: a massless frame), its inertia finite,
    symmetric, with a diagonal >= 0 and positive semi-definite; its inertial and every
    joint's origin finite. (The triangle inequality of the principal moments is not
    required: real files violate it, e.g. pybullet_data's xarm6 and mini_cheetah.) A joint's
    position limits must be ordered, ``lower <= upper`` (PyBullet reads ``lower > upper``
    as no limit; here that is type ``continuous``), and its axis finite and non-zero.

    Raises:
        UrdfPhysicsError: the file, the link or joint, the value and what is expected.
    """
    for ln in links:
        where = f"URDF {path}: link {ln.name!r}"
        if not (math.isfinite(ln.mass) and ln.mass >= 0.0):
            raise UrdfPhysicsError(f"{where} has mass {ln.mass:g} kg; expected a finite mass >= 0")
        inertia = ln.inertia
        if not (np.isfinite(inertia).all() and np.isfinite(ln.inertial_origin).all()):
            raise UrdfPhysicsError(f"{where}: its inertia or inertial origin is not finite")
        if not np.array_equal(inertia, inertia.T):
            raise UrdfPhysicsError(f"{where}: its inertia is not symmetric")
        diagonal = np.diag(inertia)
        eigen = np.linalg.eigvalsh(inertia)
        if (diagonal < 0.0).any() or eigen[0] < -_PSD_TOL * max(float(diagonal.sum()), 0.0):
            raise UrdfPhysicsError(
                f"{where} has inertia ixx, iyy, izz = {', '.join(f'{v:g}' for v in diagonal)} "
                f"with principal moments {', '.join(f'{v:.3g}' for v in eigen)} kg m^2; "
                "expected a positive semi-definite matrix (moments >= 0)")
    for j in joints:
        where = f"URDF {path}: joint {j.name!r}"
        if not np.isfinite(j.origin).all():
            raise UrdfPhysicsError(f"{where}: its origin is not finite")
        if j.type in _AXIS_TYPES and not (np.isfinite(j.axis).all()
                                          and float(np.abs(j.axis).max()) > 0.0):
            raise UrdfPhysicsError(f"{where} ({j.type}) has axis "
                                 f"{' '.join(f'{v:g}' for v in j.axis)}; expected a finite, "
                                 "non-zero direction")
        if j.type in ("revolute", "prismatic") and not j.lower <= j.upper:
            raise UrdfPhysicsError(
                f"{where} has limits lower {j.lower:g} > upper {j.upper:g}; expected lower <= "
                "upper (PyBullet reads lower > upper as no limit: give type continuous for an "
                "unlimited revolute joint)")


def _tree(path: Path, name: str, links: tuple[str, ...], joints: tuple[UrdfJoint, ...]) -> UrdfTree:
    children: dict[str, list[UrdfJoint]] = {ln: [] for ln in links}
    is_child: set[str] = set()
    for j in joints:
        for link in (j.parent, j.child):
            if link not in children:
                raise UrdfPhysicsError(f"URDF {path}: joint {j.name!r} refers to unknown link {link!r}")
        children[j.parent].append(j)
        is_child.add(j.child)
    roots = [ln for ln in links if ln not in is_child]
    if len(roots) != 1:
        raise UrdfPhysicsError(f"URDF {path}: expected one root link, found {roots or 'none'}")
    order_links, order_joints = [roots[0]], []
    stack = list(reversed(children[roots[0]]))
    while stack:  # depth-first, children in file order: PyBullet's link order
        j = stack.pop()
        order_joints.append(j)
        order_links.append(j.child)
        stack.extend(reversed(children[j.child]))
    if len(order_joints) != len(joints):
        raise UrdfPhysicsError(f"URDF {path}: the joints do not form one tree (a cycle?)")
    return UrdfTree(name, roots[0], tuple(order_links), tuple(order_joints))
