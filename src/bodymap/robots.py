"""Imitators by name: the built-in rigs, named URDF robots, or any URDF file.

:func:`load_imitator` turns what a user types after ``--robot`` into an :class:`Imitator`:

| name | what | base | default map |
|---|---|---|---|
| ``humanoid``, ``upper-torso``, ``quadruped``, ``dual-arm``, ``v`` | built-in paper body (exported to URDF for PyBullet) | mounted | ``humanoid-identity``, ``humanoid-upper-torso``, ``humanoid-quadruped``, ``humanoid-dual-arm``, ``v-identity`` |
| ``a1`` | Unitree A1, ``pybullet_data/a1/a1.urdf`` | floating (stands on its feet) | ``humanoid-a1`` |
| ``panda`` | one Franka Panda, ``pybullet_data/franka_panda/panda.urdf`` | fixed | ``humanoid-panda`` |
| ``dual-panda`` | two Pandas side by side, a URDF generated at run time (:func:`dual_panda_urdf`) | fixed | ``humanoid-dual-panda`` |
| ``g1`` | Unitree G1 humanoid, 29 joints, from the ``example-robot-data`` package (:func:`example_robot_urdf`) | floating | ``humanoid-g1`` |
| ``go2`` | Unitree Go2 quadruped, from ``example-robot-data`` | floating | ``humanoid-go2`` |
| a path | any URDF with 1-DOF joints | fixed unless ``free_base`` | none: give ``--map`` |

Each imitator carries a **standing pose** (m,) [rad]: the pose it starts a retargeting run
in and around which the ready-made maps place their targets (their ``[offset]`` tables).
For the built-in bodies and an arbitrary URDF it is the rest state (0 clipped into the
limits); the a1 stands on bent legs (thighs 0.8 / 1.0 rad front / rear, calves -1.5 rad: its
calves cannot reach 0), the Go2 likewise (:data:`GO2_STANDING`), the G1 upright on slightly
bent knees with level soles (:data:`G1_STANDING`), and the Pandas start in Franka's "ready" pose.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import re
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.body import Body
from bodymap.errors import ConfigError, RobotLoadError, UnknownNameError
from bodymap.fileio import write_text
from bodymap.robot import Robot, pybullet_data_path

__all__ = [
    "A1_STANDING",
    "BUILTIN_RIGS",
    "EXAMPLE_ROBOT_DATA",
    "G1_STANDING",
    "GO2_STANDING",
    "NAMED_ROBOTS",
    "PANDA_READY",
    "Imitator",
    "NamedRobot",
    "dual_panda_urdf",
    "example_robot_urdf",
    "imitator_names",
    "load_imitator",
]

#: Built-in rigs and their ready-made map (``bodymap/data/maps/NAME.toml``).
BUILTIN_RIGS: dict[str, str] = {
    "humanoid": "humanoid-identity",
    "upper-torso": "humanoid-upper-torso",
    "quadruped": "humanoid-quadruped",
    "dual-arm": "humanoid-dual-arm",
    "v": "v-identity",
}

#: The a1 standing on its four feet [rad]: hips level, thighs 0.8 (front) / 1.0 (rear),
#: calves -1.5 (the toes a little behind the hips: a longer support polygon).
A1_STANDING: dict[str, float] = {
    **{f"{leg}_hip_joint": 0.0 for leg in ("FR", "FL", "RR", "RL")},
    **{f"{leg}_upper_joint": 0.8 for leg in ("FR", "FL")},
    **{f"{leg}_upper_joint": 1.0 for leg in ("RR", "RL")},
    **{f"{leg}_lower_joint": -1.5 for leg in ("FR", "FL", "RR", "RL")},
}

#: Franka's "ready" pose of one Panda [rad] (joint 1..7), fingers half open [m].
PANDA_READY: tuple[float, ...] = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02)

#: Distance [m] between the two Panda bases of ``dual-panda`` (human shoulders: ~0.4 m).
DUAL_PANDA_SPACING = 0.7


@dataclass(frozen=True)
class Imitator:
    """What a retargeting run acts on.

    Attributes:
        name: The name the user gave (``"a1"``, ``"quadruped"``, a file stem).
        model: The control model: a paper :class:`~bodymap.body.Body` or a URDF :class:`Robot`.
        urdf: The URDF PyBullet loads (for a Body: ``None``, exported when a world needs it).
        floating_base: True if the robot stands free (PyBullet: not fixed to the world; the
            QP's balance constraint applies).
        standing: The standing pose (m,) [rad], in ``model.dof_names`` order, within limits.
        joint_names: URDF joint name of each DOF (m,) (``SEG_theta`` for a paper body), the
            column names of the written joint trajectory.
        default_map: Name of the ready-made map for this imitator, if any.
        kind: ``"rig"`` (built-in body), ``"named"`` or ``"urdf"``.
    """

    name: str
    model: Any
    urdf: Path | None
    floating_base: bool
    standing: np.ndarray
    joint_names: tuple[str, ...]
    default_map: str | None
    kind: str

    @property
    def dof_names(self) -> tuple[str, ...]:
        return tuple(self.model.dof_names)

    @property
    def lower(self) -> np.ndarray:
        return np.asarray(self.model.lower)

    @property
    def upper(self) -> np.ndarray:
        return np.asarray(self.model.upper)


@dataclass(frozen=True)
class NamedRobot:
    """A URDF robot known by name.

    Attributes:
        description: One line for listings.
        urdf: Returns the URDF file (may build it, e.g. :func:`dual_panda_urdf`).
        floating_base: Default base (``free_base`` overrides it).
        standing: ``{joint name: value}`` of the standing pose; others 0 clipped into limits.
        default_map: Name of the ready-made map.
        feet: The contact links of a free-standing robot (default: the lowest leaf links,
            :meth:`bodymap.robot.Robot.from_urdf`).
    """

    description: str
    urdf: Callable[[], Path]
    floating_base: bool
    standing: Mapping[str, float] = field(default_factory=dict)
    default_map: str | None = None
    feet: tuple[str, ...] | None = None


def _panda_ready(prefixes: tuple[str, ...]) -> dict[str, float]:
    names = [f"panda_joint{k}" for k in range(1, 8)] + ["panda_finger_joint1",
                                                        "panda_finger_joint2"]
    return {f"{p}{n}": v for p in prefixes for n, v in zip(names, PANDA_READY)}


def _cache_dir() -> Path:
    """``$BODYMAP_CACHE`` or ``$XDG_CACHE_HOME/bodymap`` or ``~/.cache/bodymap``; a temp
    folder if none of them can be created."""
    env = os.environ.get("BODYMAP_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    d = base if env else base / "bodymap"
    try:
        d.mkdir(parents=True, exist_ok=True)
        if os.access(d, os.W_OK):
            return d
    except OSError:
        pass
    d = Path(tempfile.gettempdir()) / f"bodymap-cache-{os.getuid() if hasattr(os, 'getuid') else 0}"
    d.mkdir(parents=True, exist_ok=True)
    return d


def _cached_urdf(stem: str, source: str, cache: str | os.PathLike[str] | None) -> Path:
    """Where a URDF generated from ``source`` (the text and whatever else shapes the result)
    is cached: ``STEM-HASH.urdf`` in ``cache`` (default :func:`_cache_dir`), so that a changed
    source makes a new file; the folder is created, the file may not exist yet."""
    folder = Path(cache) if cache is not None else _cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    return folder / f"{stem}-{hashlib.sha1(source.encode()).hexdigest()[:12]}.urdf"


def _prefixed_panda(text: str, prefix: str, mesh_dir: Path) -> tuple[str, str]:
    """The links and joints of ``panda.urdf`` with ``prefix`` on every link and joint name
    and absolute mesh paths; also the name of its root link (prefixed)."""
    body = text.split("<robot", 1)[1].split(">", 1)[1].rsplit("</robot>", 1)[0]
    body = re.sub(r'(<(?:link|joint)\s+name=")', rf"\g<1>{prefix}", body)
    body = re.sub(r'(<(?:parent|child)\s+link=")', rf"\g<1>{prefix}", body)

    def mesh(m: re.Match[str]) -> str:
        rel = m.group(2)
        rel = rel.removeprefix("package://")
        return f'{m.group(1)}{(mesh_dir / rel).as_posix()}"'

    body = re.sub(r'(<mesh\s+filename=")([^"]+)"', mesh, body)
    roots = re.findall(r'<link\s+name="([^"]+)"', body)
    children = set(re.findall(r'<child\s+link="([^"]+)"', body))
    root = [r for r in roots if r not in children]
    if len(root) != 1:
        raise RobotLoadError(f"panda.urdf: expected one root link, found {root}")
    return body, root[0]


def dual_panda_urdf(spacing: float = DUAL_PANDA_SPACING, cache: str | os.PathLike[str] | None = None
                    ) -> Path:
    """Two Franka Pandas side by side, as one fixed-base URDF (built once, then cached).

    The arms of ``pybullet_data/franka_panda/panda.urdf`` are copied with every link and
    joint name prefixed (``left_panda_joint1``, ``right_panda_link0``, ...), mesh paths made
    absolute, and their bases welded to a massless ``dual_panda_base`` link at
    ``y = +-spacing / 2`` [m], both facing +x: a dual-arm robot with the human's left arm on
    the left (+y).

    Args:
        spacing: Distance between the two bases [m].
        cache: Folder for the generated file (default :func:`_cache_dir`); the file name
            carries a hash of the source file and the spacing, so a changed source or spacing
            makes a new file.

    Returns:
        The path of the generated URDF.
    """
    if not (np.isfinite(spacing) and spacing > 0):
        raise ConfigError(f"spacing={spacing!r}; expected a positive distance [m]")
    src = pybullet_data_path("franka_panda/panda.urdf")
    text = src.read_text()
    out = _cached_urdf("dual_panda", f"{text}|{spacing!r}|{src.parent}", cache)
    if out.is_file():
        return out
    parts = ['<?xml version="1.0"?>',
             ("<!-- Generated by bodymap.robots.dual_panda_urdf from " f"{src} -->"),
             '<robot name="dual_panda">',
             '  <link name="dual_panda_base">',
             ('    <inertial><origin xyz="0 0 0"/><mass value="0.001"/>'
             '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>'),
             '  </link>']
    for prefix, y in (("left_", spacing / 2.0), ("right_", -spacing / 2.0)):
        body, root = _prefixed_panda(text, prefix, src.parent)
        parts.append(body)
        parts.append(f'  <joint name="{prefix}mount" type="fixed">\n'
                     f'    <parent link="dual_panda_base"/>\n    <child link="{root}"/>\n'
                     f'    <origin xyz="0 {y:.6g} 0" rpy="0 0 0"/>\n  </joint>')
    parts.append("</robot>\n")
    write_text(out, "\n".join(parts))
    return out


# ---------------------------------------------------------------------- example-robot-data
#: The PyPI distribution that ships the G1 and Go2 URDFs with their meshes.
EXAMPLE_ROBOT_DATA = "example-robot-data"
_ERD_ROBOTS = "example-robot-data/robots"  # folder of its robots, under its share/ prefix
_ERD_INSTALL = (f"pip install '{EXAMPLE_ROBOT_DATA}>=6.0' (a dependency of bodymap: "
                "'pip install .' in bodymap's folder brings it)")
#: Inertial given to a link the file leaves without one (a sensor frame): PyBullet would make
#: it 1 kg with a unit inertia; Pinocchio (and the robot) take it as massless.
_TINY_INERTIAL = ('<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>'
                  '<inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/></inertial>')


@functools.lru_cache(maxsize=1)
def _example_robot_data_share() -> Path:
    """The ``share/`` folder of the installed example-robot-data (``site-packages/cmeel.prefix/
    share``): found through the distribution's file list, not a hard-coded path.

    Raises:
        RobotLoadError: the package is not installed (says what to install).
    """
    try:
        dist = importlib.metadata.distribution(EXAMPLE_ROBOT_DATA)
    except importlib.metadata.PackageNotFoundError:
        raise RobotLoadError(f"the {EXAMPLE_ROBOT_DATA} package is not installed; "
                             f"{_ERD_INSTALL}") from None
    marker = f"/{_ERD_ROBOTS}/"
    for f in dist.files or ():
        text = f.as_posix()
        if marker in f"/{text}":
            share = Path(str(dist.locate_file(text.split(f"{_ERD_ROBOTS}/", 1)[0] or ".")))
            if (share / _ERD_ROBOTS).is_dir():
                return share
    raise RobotLoadError(f"{EXAMPLE_ROBOT_DATA} {dist.version} is installed but has no "
                         f"{_ERD_ROBOTS} folder; reinstall it: {_ERD_INSTALL}")


def _resolved_mesh(m: re.Match[str], share: Path, src: Path) -> str:
    name = m.group(2)
    if name.startswith("package://"):
        path = share / name.removeprefix("package://")
    else:
        path = src.parent / name
    if not path.is_file():
        raise RobotLoadError(f"URDF {src}: mesh {name!r} not found (looked for {path}); "
                             f"reinstall {EXAMPLE_ROBOT_DATA}: {_ERD_INSTALL}")
    return f'{m.group(1)}{path.as_posix()}"'


def example_robot_urdf(rel: str, cache: str | os.PathLike[str] | None = None) -> Path:
    """A URDF of the installed example-robot-data, made loadable anywhere (built once, cached).

    The package's files name their meshes ``package://example-robot-data/robots/...``.
    PyBullet finds them by searching up from the file's folder (or after
    ``setAdditionalSearchPath`` to the ``share/`` folder) and Pinocchio's geometry models
    need ``package_dirs``; the copy written here has every mesh path made absolute instead,
    so that both load it (meshes included) as a plain file. Links the file leaves without an
    ``<inertial>`` (the G1's IMU, camera and lidar frames) get a 1 g one: without it PyBullet
    makes each a 1 kg body with a unit inertia (and says so on the terminal), while
    Pinocchio takes it as massless. Nothing else changes.

    Args:
        rel: Path under ``share/example-robot-data/robots/``, e.g.
            ``"g1_description/urdf/g1_29dof_rev_1_0.urdf"``.
        cache: Folder for the copy (default :func:`_cache_dir`); its name carries a hash of
            the source text and location.

    Raises:
        RobotLoadError: the package is missing (says what to install), the file or one of
            its meshes is not in it.
    """
    share = _example_robot_data_share()
    src = share / _ERD_ROBOTS / rel
    if not src.is_file():
        raise RobotLoadError(f"{rel} is not in {EXAMPLE_ROBOT_DATA} ({share / _ERD_ROBOTS})")
    text = src.read_text()
    out = _cached_urdf(Path(rel).stem, f"{text}|{src}", cache)
    if out.is_file():
        return out
    body = re.sub(r'(<mesh\s+filename=")([^"]+)"', lambda m: _resolved_mesh(m, share, src), text)

    def inertial(m: re.Match[str]) -> str:
        if m.group(1) is None or (m.group(2) and "<inertial" in m.group(3)):
            return m.group(0)  # a comment, or a link with its inertial
        inner = m.group(3) or ""  # "" for <link name="x"/>
        return f"{m.group(1)}>{_TINY_INERTIAL}{inner}</link>"

    body = re.sub(r'<!--.*?-->|(<link\s+name="[^"]*")\s*(?:/>|(>)(.*?)</link>)', inertial, body,
                  flags=re.DOTALL)
    note = f"<!-- Generated by bodymap.robots.example_robot_urdf from {src} -->\n"
    head, sep, rest = body.partition("?>")
    body = f"{head}{sep}\n{note}{rest}" if sep and head.lstrip().startswith("<?xml") else note + body
    write_text(out, body)
    return out


#: The G1 standing upright [rad]: knees slightly bent, hip pitch + knee + ankle pitch = 0 so
#: that the soles are level (the file's +-0.1749 rad pitch offsets at the hip roll and knee
#: joints cancel), the pitch split so that the CoM is over the middle of the feet; arms
#: hanging straight down (the G1's elbow is 0 at a right angle, +pi/2 straight; its upper
#: arm at zero points 5 deg forward and 2 deg out, which the shoulder pitch and roll undo):
#: the human's rest pose, so that each limb's direction follows the human's
#: (the humanoid-g1 map's [offset]).
G1_STANDING: dict[str, float] = {
    **{f"{side}_hip_pitch_joint": -0.05 for side in ("left", "right")},
    **{f"{side}_knee_joint": 0.1 for side in ("left", "right")},
    **{f"{side}_ankle_pitch_joint": -0.05 for side in ("left", "right")},
    **{f"{side}_elbow_joint": 1.5 for side in ("left", "right")},
    **{f"{side}_shoulder_pitch_joint": 0.085 for side in ("left", "right")},
    "left_shoulder_roll_joint": -0.035, "right_shoulder_roll_joint": 0.035,
}

#: The Go2 on bent legs like the a1 [rad]: hips level, thighs 0.8 (front) / 1.0 (rear), calves
#: -1.5 (front) / -1.4 (rear) (its calves cannot reach 0: limits -2.72..-0.84): the four feet
#: level with the trunk level, the rear ones 10 cm behind their hips (a longer support polygon
#: than Unitree's own standing pose in the package's go2.srdf, thighs 0.785 and calves -1.44,
#: with which the walk's trot tilts it 36 deg in PyBullet instead of 11).
GO2_STANDING: dict[str, float] = {
    **{f"{leg}_hip_joint": 0.0 for leg in ("FR", "FL", "RR", "RL")},
    **{f"{leg}_thigh_joint": 0.8 for leg in ("FR", "FL")},
    **{f"{leg}_thigh_joint": 1.0 for leg in ("RR", "RL")},
    **{f"{leg}_calf_joint": -1.5 for leg in ("FR", "FL")},
    **{f"{leg}_calf_joint": -1.4 for leg in ("RR", "RL")},
}


NAMED_ROBOTS: dict[str, NamedRobot] = {
    "a1": NamedRobot("Unitree A1 quadruped (pybullet_data/a1/a1.urdf), free on its feet",
                     lambda: pybullet_data_path("a1/a1.urdf"), True, A1_STANDING, "humanoid-a1"),
    "panda": NamedRobot("one Franka Panda arm (pybullet_data/franka_panda/panda.urdf)",
                        lambda: pybullet_data_path("franka_panda/panda.urdf"), False,
                        _panda_ready(("",)), "humanoid-panda"),
    "dual-panda": NamedRobot("two Franka Pandas side by side (generated URDF)", dual_panda_urdf,
                             False, _panda_ready(("left_", "right_")), "humanoid-dual-panda"),
    "g1": NamedRobot("Unitree G1 humanoid, 29 joints (example-robot-data: g1_description/urdf/"
                     "g1_29dof_rev_1_0.urdf), free on its feet",
                     lambda: example_robot_urdf("g1_description/urdf/g1_29dof_rev_1_0.urdf"),
                     True, G1_STANDING, "humanoid-g1",
                     ("left_ankle_roll_link", "right_ankle_roll_link")),
    "go2": NamedRobot("Unitree Go2 quadruped (example-robot-data: go2_description/urdf/go2.urdf),"
                      " free on its feet", lambda: example_robot_urdf("go2_description/urdf/go2.urdf"),
                      True, GO2_STANDING, "humanoid-go2", ("FR_foot", "FL_foot", "RR_foot", "RL_foot")),
}


def imitator_names() -> tuple[str, ...]:
    """Every name :func:`load_imitator` accepts besides a path."""
    return (*BUILTIN_RIGS, *NAMED_ROBOTS)


def _standing(model: Any, values: Mapping[str, float], who: str) -> np.ndarray:
    s = np.clip(np.zeros(len(model.dof_names)), model.lower, model.upper)
    for name, v in values.items():
        s[model.dof_index(name)] = v
    if not (np.all(s >= model.lower) and np.all(s <= model.upper)):
        bad = [n for n, x, lo, hi in zip(model.dof_names, s, model.lower, model.upper)
               if not lo <= x <= hi]
        raise ConfigError(f"{who}: standing pose outside the joint limits at {', '.join(bad)}")
    return s


def load_imitator(spec: str | os.PathLike[str], free_base: bool | None = None) -> Imitator:
    """The imitator called ``spec``: a built-in rig, a named robot, or a URDF path.

    Args:
        spec: See the module table. A string containing a path separator or ending in
            ``.urdf`` is a path.
        free_base: Stand the robot free (floating base) or fix it; default: the robot's own
            (a1 free, everything else fixed).

    Raises:
        UnknownNameError: a name that is neither a rig, a named robot nor an existing file
            (lists the names).
        RobotLoadError: a URDF that cannot be loaded (names the file and the reason).
    """
    from bodymap.bodies import get_body

    text = os.fspath(spec)
    if text in BUILTIN_RIGS:
        body: Body = get_body(text)
        from bodymap.urdf import urdf_joint_name

        return Imitator(text, body, None, bool(free_base), body.rest_state(),
                        tuple(urdf_joint_name(d) for d in body.dof_names), BUILTIN_RIGS[text], "rig")
    if text in NAMED_ROBOTS:
        nr = NAMED_ROBOTS[text]
        floating = nr.floating_base if free_base is None else bool(free_base)
        path = nr.urdf()
        robot = Robot.from_urdf(path, floating_base=floating, name=text,
                                feet=nr.feet if floating else None)
        return Imitator(text, robot, path, floating, _standing(robot, nr.standing, text),
                        tuple(robot.joint_names), nr.default_map, "named")
    path = Path(text)
    if path.suffix.lower() != ".urdf" and os.sep not in text and not path.exists():
        raise UnknownNameError("robot", text, [*imitator_names(), "<path of a .urdf file>"])
    robot = Robot.from_urdf(path, floating_base=bool(free_base))
    return Imitator(robot.name, robot, path, bool(free_base), robot.rest_state(),
                    tuple(robot.joint_names), None, "urdf")
