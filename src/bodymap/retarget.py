r"""Retargeting: real human motion onto a robot, through the paper's correspondence matrices.

One retargeting run, from the file to the files::

    motion file ──► MotionClip ──► perception ──► Demonstration of the paper humanoid (or "V")
    (DeepMimic,      (joint world    (marker map,      │
     BVH)             positions)      rigid-chain FK)  ▼
                                          Correspondence C, affine: S_target = S^a C + b
                                                       │
                       subgoals ──► controller (paper rule | QP) ──► world (kinematic | PyBullet)
                                                       │
                      run folder: summary.json, trace.npz, correspondence.toml, figures,
                      joints.csv (time + one column per joint), motion.json (DeepMimic-style)

* **Perception** inverts the **rigid-chain** FK by default (``fk="rigid"``), the FK of the
  URDF the robots are: the paper's additive-angle FK cannot reach most poses of a walk
  within the humanoid's ranges (the torso leans, so spherical angles stop adding up) and
  clips them; the rigid inversion reaches every frame of ``humanoid3d_walk.txt``.
* **Standing offsets.** A correspondence matrix cannot add a constant, yet a robot such as
  the a1 cannot stand at 0 (its calves' limits are -2.70..-0.92 rad). The ready-made maps are
  therefore affine, ``S_target = S^a C + b`` with ``b`` (their ``[offset]`` table,
  :class:`~bodymap.correspondence.Correspondence`) the robot's standing pose: the human's rest
  pose (0) lands on the robot standing and human motion moves it about that pose. Actions
  ``A^a C`` and ``eps`` are unchanged (a constant cancels in differences). The run starts
  the robot at its standing pose (:attr:`bodymap.robots.Imitator.standing`), so DOFs the map
  leaves out hold that pose.
* **Nothing half-written.** Every input is read and checked before the run (motion file,
  map names against both bodies, output folder); the run happens in memory; the folder is
  written into a hidden sibling and renamed into place at the end (file by file, summary
  last, when the folder already exists), so an error or an interrupt leaves no partial run
  folder that looks complete.

The written joint trajectory has one row per recorded step of the run (row 0 = the start):

* ``joints.csv``: header ``time,<joint>,...``; ``time`` [s], joint positions [rad] (prismatic
  joints [m]), columns in the robot's DOF order (PyBullet's joint order), named by the URDF
  joint names (``SEG_theta`` for a built-in paper body).
* ``motion.json``: ``{"Loop": "wrap" | "none", "Frames": [[duration, base x, y, z,
  base qw, qx, qy, qz, joint...], ...]}`` like a DeepMimic clip (durations [s], the last 0),
  with the layout spelled out in the file (``"Layout"``, ``"JointNames"``, ``"FrameTime"``).
  The base pose is the root link's in the world (z up): read back from PyBullet, or the QP's
  own free-flyer motion in the kinematic world, or fixed (standing on the plane / on the
  mount) when nothing moves it.

A run plays the clip's frames, then goes on at most ``settle`` seconds until the final pose
is reached within ``tol`` or, in the kinematic world, has come no closer for
``SETTLE_PATIENCE`` (0.2 s) (default: 1 s with reactive subgoals; with a subgoal memory,
until the memory is done or ``max_steps``). ``summary.json`` gains a
``"retarget"`` section: perception (clipped frames, largest residual), robot (joint names,
standing pose), map (file, affine or not, mapped joints), tracking (the induced
relative-state metric during the clip and at the end, RMS and largest joint error over the
mapped joints [rad]), joint limits (violations beyond 0 in the kinematic world, beyond
:data:`bodymap.sim.rig.LIMIT_TOL` in PyBullet), balance (free base: largest tilt, lowest
root, fell or not; with the QP: CoM margin, slack, solver status counts) and timing.

API: :func:`retarget` for one clip; :class:`Retargeter` for many clips onto one robot (the
robot model, the map and the controller are loaded once); :func:`read_motion`,
:func:`marker_map_for` / :func:`bvh_marker_map`, :func:`see_clip` (perception);
:func:`load_map`, :func:`map_names` (ready-made maps in ``bodymap/data/maps``),
:func:`conform` (a hand-written map placed onto two bodies' DOFs).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
import shutil
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.body import Body
from bodymap.correspondence import Correspondence
from bodymap.errors import (
    BodymapError,
    ConfigError,
    CorrespondenceError,
    MotionFileError,
    UnknownNameError,
)
from bodymap.fileio import parsed, write_json, write_text
from bodymap.motion.perception import (
    ClipPerception,
    Marker,
    MarkerMap,
    clip_to_demonstration,
    deepmimic_humanoid_map,
    deepmimic_v_map,
)
from bodymap.motion.skeleton import MotionClip
from bodymap.robots import Imitator, load_imitator
from bodymap.run.factory import make_controller, make_world
from bodymap.run.options import OutputOptions, RunOptions
from bodymap.run.recorder import RunResult
from bodymap.run.session import run_imitation
from bodymap.subgoals import SubgoalSource

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "BALANCE_SPEED",
    "DEFAULT_SETTLE",
    "FALL_TILT",
    "MOTION_LAYOUT",
    "PHYSICS_LIMIT_MARGIN",
    "SETTLE_PATIENCE",
    "Retargeter",
    "Retargeting",
    "bvh_marker_map",
    "conform",
    "load_map",
    "map_names",
    "map_path",
    "marker_map_for",
    "read_motion",
    "retarget",
    "retarget_command",
    "see_clip",
]

#: Seconds the run may go on after the clip's last frame to reach its final pose.
DEFAULT_SETTLE = 1.0

#: Seconds after the clip's last frame without coming closer to the final pose that end a
#: run's settle early (kinematic world, finite settle): a balance controller that must first
#: shift its weight away from that pose to lift a foot for it would otherwise end the motion
#: in the middle of the shift (the a1 walk: the relative-state metric 0.19 rad at the clip's
#: end, 1.6 after 1 s of settle). With physics the settle runs on: a robot that tips over
#: after the clip (the a1 after ``humanoid3d_dance_a``) is then seen to fall.
SETTLE_PATIENCE = 0.2

#: Default joint speed cap [rad/s] of a free-standing robot retargeted with the QP and balance
#: (``rate_limit`` None). The balance is quasi-static (the centre of mass over the support,
#: no dynamics): joints swung at the URDF's limits (21 rad/s on the a1) whip the body about.
#: ``tools/survey_clips.py``, the 15 shipped clips onto the a1 in PyBullet: 11 tip it over
#: uncapped, 2 at 2.5 rad/s (1 at 2, 4 at 3; 1 at 2.5 with the limit margin below); the
#: walk's tracking RMS goes from 0.081 to 0.084 rad (0.221 standing still).
BALANCE_SPEED = 2.5

#: How far inside its limits [rad] the QP keeps each joint in PyBullet: a joint held at a
#: limit under load deflects past it (the built-in quadruped's lower legs, landing in the
#: walk: by up to 0.021 rad, against the 0.002 rad the joint-limit check allows).
PHYSICS_LIMIT_MARGIN = 0.025
#: A free-standing robot whose root tilts more than this [rad] has fallen (60 degrees).
FALL_TILT = math.radians(60.0)
#: What one frame of ``motion.json`` holds, in order.
MOTION_LAYOUT = ("duration [s] (time to the next frame; 0 on the last)",
                 "base position x, y, z [m] (root link, world frame, z up)",
                 "base orientation quaternion w, x, y, z (root link, world frame)",
                 "joint positions in JointNames order [rad; m for prismatic joints]")
_DEMONSTRATORS = ("humanoid", "v")
_MAPS_DIR = Path(__file__).parent / "data" / "maps"


# --------------------------------------------------------------------------- motion files
def read_motion(path: str | os.PathLike[str], *, bvh_up: str = "y",
                bvh_forward: str | None = None) -> MotionClip:
    """A motion file as a :class:`MotionClip`: DeepMimic (``.txt``, ``.json``) or BVH (``.bvh``).

    Raises:
        MotionFileError: a missing, unreadable, malformed or truncated file, or non-finite
            values; the message names the file and the place (line, frame, field).
    """
    p = Path(path)
    if not p.is_file():
        raise MotionFileError(f"{p}: motion file does not exist" if not p.exists()
                              else f"{p}: not a file")
    suffix = p.suffix.lower()
    if suffix == ".bvh":
        from bodymap.motion.bvh import read_bvh

        return read_bvh(p, up=bvh_up, forward=bvh_forward)
    if suffix in (".txt", ".json"):
        from bodymap.motion.deepmimic import read_deepmimic

        return read_deepmimic(p)
    raise MotionFileError(f"{p}: unknown motion file type {p.suffix!r}; expected a DeepMimic "
                          "clip (.txt, .json) or a BVH file (.bvh)")


# --------------------------------------------------------------------------- marker maps
def _norm(name: str) -> str:
    base = name.replace("|", ":").rsplit(":", 1)[-1]
    return "".join(c for c in base.lower() if c.isalnum())


# Candidate joint names (normalised: lower case, alphanumerics only, namespace dropped) in
# order of preference. {s}: "left"/"right", {c}: "l"/"r". CMU/Mixamo, Poser, and generic.
_BVH_NAMES: dict[str, tuple[str, ...]] = {
    "root": ("hips", "pelvis", "root", "hip"),
    "neck": ("neck", "neck1", "lowerneck"),
    "head": ("headend", "headtop", "head"),
    "shoulder": ("{s}arm", "{s}upperarm", "{c}shldr", "{c}upperarm", "{c}uparm", "{c}humerus",
                 "{s}shoulder", "{c}shoulder"),
    "elbow": ("{s}forearm", "{s}lowerarm", "{c}forearm", "{c}lowerarm", "{c}elbow",
              "{s}elbow", "{c}radius"),
    "wrist": ("{s}hand", "{c}hand", "{c}wrist", "{s}wrist"),
    "hip": ("{s}upleg", "{s}upperleg", "{s}thigh", "{c}thigh", "{c}upleg", "{c}femur",
            "{s}hip", "{c}hip"),
    "knee": ("{s}leg", "{s}lowerleg", "{s}shin", "{c}shin", "{c}lowerleg", "{c}tibia",
             "{s}knee", "{c}knee", "{c}leg"),
    "ankle": ("{s}foot", "{c}foot", "{s}ankle", "{c}ankle"),
}


def _find(index: dict[str, str], key: str, side: str | None = None) -> str | None:
    for cand in _BVH_NAMES[key]:
        if side is not None:
            cand = cand.format(s="left" if side == "L" else "right", c=side.lower())
        if cand in index:
            return index[cand]
    return None


def bvh_marker_map(clip: MotionClip, body: Body) -> MarkerMap:
    """Clip joints -> segments of the paper humanoid or the "V", by the usual BVH names.

    Recognised: CMU / Mixamo (``Hips``, ``LeftUpLeg``, ``LeftLeg``, ``LeftFoot``, ``LeftArm``,
    ``LeftForeArm``, ``LeftHand``, ``Neck``, ``Head``; namespaces such as ``mixamorig:`` are
    dropped), Poser (``lThigh``, ``lShin``, ``lShldr``, ...) and generic names
    (``left_knee``, ``LeftElbow``, ...). Humanoid: ``torso`` root -> neck, ``head`` neck ->
    head (end site if any), ``LS`` shoulder -> elbow, ``LE`` elbow -> wrist, ``LH`` hip ->
    knee, ``LK`` knee -> ankle, R alike; ``LAn``/``RAn`` and the wrists stay at rest (a BVH
    foot points forward, the paper ankle segment down). "V": root -> wrists. Heading from
    the hips.

    Raises:
        MotionFileError: a joint the body needs is not found (names the file, the joints
            it has, and the names tried).
    """
    index: dict[str, str] = {}
    for n in clip.joint_names:
        index.setdefault(_norm(n), n)

    def need(key: str, side: str | None = None) -> str:
        found = _find(index, key, side)
        if found is None:
            tried = [c.format(s="left" if side == "L" else "right", c=(side or "").lower())
                     for c in _BVH_NAMES[key]]
            raise MotionFileError(
                f"{clip.source or 'clip'}: no joint for the {'' if side is None else side + ' '}"
                f"{key} (tried, ignoring case and '_': {', '.join(tried)}); the file's joints: "
                f"{', '.join(clip.joint_names)}")
        return found

    heading = (need("hip", "R"), need("hip", "L"))
    segs: dict[str, tuple[Marker, Marker]] = {}
    if body.name == "v":
        for s in ("L", "R"):
            segs[f"{s}A"] = (need("root"), need("wrist", s))
        return MarkerMap("bvh->v", segs, heading, "waist and hand markers; heading from the hips")
    segs["torso"] = (need("root"), need("neck"))
    head = _find(index, "head")
    if head is not None and head != segs["torso"][1]:
        segs["head"] = (segs["torso"][1], head)
    for s in ("L", "R"):
        segs[f"{s}S"] = (need("shoulder", s), need("elbow", s))
        segs[f"{s}E"] = (need("elbow", s), need("wrist", s))
        segs[f"{s}H"] = (need("hip", s), need("knee", s))
        segs[f"{s}K"] = (need("knee", s), need("ankle", s))
    return MarkerMap("bvh->humanoid", segs, heading,
                     "ankles and wrists at rest; directions in the pelvis heading frame")


def marker_map_for(clip: MotionClip, body: Body) -> MarkerMap:
    """The marker map that sees ``clip`` as ``body`` (the humanoid or the "V"): DeepMimic's
    if the clip has the DeepMimic joints, else :func:`bvh_marker_map`."""
    if body.name not in _DEMONSTRATORS:
        raise ConfigError(f"demonstrator {body.name!r}: a motion clip can be perceived as "
                          f"{' or '.join(_DEMONSTRATORS)} only")
    deepmimic = deepmimic_humanoid_map() if body.name == "humanoid" else deepmimic_v_map()
    if set(deepmimic.joints()) <= set(clip.joint_names):
        return deepmimic
    return bvh_marker_map(clip, body)


# --------------------------------------------------------------------------- perception
def see_clip(clip: MotionClip, body: Body, marker_map: MarkerMap, fk: str = "rigid",
             dt: float | None = None) -> ClipPerception:
    """:func:`bodymap.motion.perception.clip_to_demonstration` with the rigid FK by default
    (the FK of the URDF robots; module doc)."""
    return clip_to_demonstration(clip, body, marker_map, fk=fk, dt=dt)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- maps
def map_names() -> tuple[str, ...]:
    """Names of the ready-made correspondence files (``bodymap/data/maps/*.toml``)."""
    return tuple(sorted(p.stem for p in _MAPS_DIR.glob("*.toml")))


def map_path(name: str) -> Path:
    """The file of ready-made map ``name``; :class:`UnknownNameError` lists the names."""
    p = _MAPS_DIR / f"{name}.toml"
    if not p.is_file():
        raise UnknownNameError("ready-made map", name, map_names())
    return p


def conform(C: Correspondence, demonstrator: Any, imitator: Any, source: str = "") -> Correspondence:
    """``C`` with its rows and columns re-indexed to the two bodies' DOFs, in their order.

    A hand-written file may list any subset of the DOFs in any order (left-out rows and
    columns are zero, i.e. ignored); a name the body does not have is an error that names the
    file and lists the DOFs that exist. The declared ``demonstrator`` / ``imitator`` names
    must match the bodies' names (when both are given).

    Raises:
        CorrespondenceError: wrong body names, or unknown DOF names.
    """
    where = f"{source}: " if source else ""
    for role, declared, body in (("demonstrator", C.demonstrator, demonstrator),
                                 ("imitator", C.imitator, imitator)):
        name = getattr(body, "name", None)
        if declared is not None and name is not None and declared != name:
            raise CorrespondenceError(f"{where}map {C.name!r} is for {role} {declared!r}, not "
                                      f"{name!r}")
    rows, cols = tuple(demonstrator.dof_names), tuple(imitator.dof_names)
    if C.rows == rows and C.columns == cols:
        return C
    ri = {n: i for i, n in enumerate(rows)}
    ci = {n: j for j, n in enumerate(cols)}
    for role, names, index, body in (("demonstrator", C.rows, ri, demonstrator),
                                     ("imitator", C.columns, ci, imitator)):
        missing = [n for n in names if n not in index]
        if missing:
            used = [n for n in missing if (role == "demonstrator" and C.matrix[C.rows.index(n)].any())
                    or (role == "imitator" and (C.matrix[:, C.columns.index(n)].any()
                                                or C.offset[C.columns.index(n)] != 0))]  # type: ignore[index]
            bad = (used or missing)[0]
            shown = ", ".join(index)
            raise CorrespondenceError(
                f"{where}map {C.name!r} names {role} DOF {bad!r}, which "
                f"{getattr(body, 'name', role)!r} does not have"
                f"{f' ({len(missing)} such names)' if len(missing) > 1 else ''}; its DOFs: {shown}")
    m = np.zeros((len(rows), len(cols)))
    m[np.ix_([ri[n] for n in C.rows], [ci[n] for n in C.columns])] = C.matrix
    b = np.zeros(len(cols))
    b[[ci[n] for n in C.columns]] = C.offset
    return Correspondence(m, rows, cols, C.demonstrator, C.imitator, C.name, b)


def load_map(spec: str | os.PathLike[str] | Correspondence, demonstrator: Any = None,
             imitator: Any = None) -> tuple[Correspondence, str]:
    r"""A correspondence from a file path or a ready-made map's name, and where it came from.

    With the bodies given, the map is :func:`conform`\ ed to them. A hand-written file may
    omit ``rows`` / ``columns`` when the bodies are given (they are taken from the bodies).

    Raises:
        CorrespondenceError: an unreadable or invalid file, or names the bodies lack (the
            message names the file).
        UnknownNameError: neither a file nor a ready-made map (lists the ready-made ones).
    """
    if isinstance(spec, Correspondence):
        C, source = spec, spec.name or "<correspondence>"
    else:
        p = _map_file(spec)
        source = str(p)
        C = _read_map_file(p, demonstrator, imitator)
    if demonstrator is not None and imitator is not None:
        C = conform(C, demonstrator, imitator, source)
    return C, source


def _map_file(spec: str | os.PathLike[str] | Correspondence) -> Path:
    """The file a map spec names: an existing path, else a ready-made map's file."""
    if isinstance(spec, Correspondence):
        return Path(spec.name or "<correspondence>")
    text = os.fspath(spec)
    p = Path(text)
    if p.is_file():
        return p
    if p.suffix.lower() == ".toml" or os.sep in text:
        raise CorrespondenceError(f"{p}: correspondence file does not exist (ready-made maps: "
                                  f"{', '.join(map_names())})")
    return map_path(text)


def _toml(p: Path) -> dict[str, Any]:
    """The map file's table (a fresh copy: callers fill in defaults), parsed once per file
    version (a run reads the declared demonstrator first, then the map)."""
    try:
        return copy.deepcopy(parsed(p, _parse_toml))
    except OSError as e:
        raise CorrespondenceError(f"{p}: cannot read correspondence file: {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise CorrespondenceError(f"{p}: not valid TOML: {e}") from None


def _parse_toml(p: Path) -> dict[str, Any]:
    return tomllib.loads(p.read_text())


def _declared_demonstrator(spec: str | os.PathLike[str] | Correspondence) -> str | None:
    if isinstance(spec, Correspondence):
        return spec.demonstrator
    d = _toml(_map_file(spec)).get("demonstrator")
    return d if isinstance(d, str) else None


def _read_map_file(p: Path, demonstrator: Any, imitator: Any) -> Correspondence:
    d = _toml(p)
    if isinstance(d.get("weights"), dict):
        used_rows = list(d["weights"])
        used_cols = [c for row in d["weights"].values() if isinstance(row, dict) for c in row]
    else:
        used_rows, used_cols = [], []
    if isinstance(d.get("offset"), dict):
        used_cols += list(d["offset"])
    for key, body, used in (("rows", demonstrator, used_rows), ("columns", imitator, used_cols)):
        if key not in d:
            if body is None:
                raise CorrespondenceError(f"{p}: missing key {key!r}")
            d[key] = list(dict.fromkeys(used))  # the names used; conform() places them
    try:
        return Correspondence.from_dict(d, str(p))
    except BodymapError as e:
        msg = str(e)
        raise CorrespondenceError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None


# --------------------------------------------------------------------------- the result
@dataclass
class Retargeting:
    """A retargeting run: the session's result plus the robot's joint trajectory.

    Attributes:
        run: The :class:`~bodymap.run.recorder.RunResult` (arrays, summary, correspondence).
        imitator: The robot or rig.
        perception: What perception gave up (:class:`~bodymap.motion.perception.PerceptionInfo`).
        times: (K,) time of each recorded row [s].
        joints: (K, m) joint positions [rad] (m for prismatic), robot DOF order.
        base: (K, 7) root link pose: position xyz [m], quaternion wxyz (world, z up).
        loop: The clip's loop flag (``"Loop": "wrap"``).
        map_source: The map's file.
        motion_source: The motion file.
    """

    run: RunResult
    imitator: Imitator
    perception: Any
    times: np.ndarray
    joints: np.ndarray
    base: np.ndarray
    loop: bool
    map_source: str
    motion_source: str
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def summary(self) -> dict[str, Any]:
        return self.run.summary

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.imitator.joint_names

    def csv_text(self) -> str:
        """``joints.csv``: ``time,<joint>,...`` then one row per recorded step."""
        import io

        buf = io.StringIO()
        buf.write(",".join(("time", *self.joint_names)) + "\n")
        np.savetxt(buf, np.column_stack([self.times, self.joints]), delimiter=",", fmt="%.9g")
        return buf.getvalue()

    def motion_text(self) -> str:
        """``motion.json``, DeepMimic-style: one frame per recorded step (module doc)."""
        K = len(self.times)
        dur = np.zeros(K)
        dur[:-1] = np.diff(self.times)
        frames = np.column_stack([dur, self.base, self.joints])
        head = {
            "Format": "bodymap-robot-motion/1",
            "Robot": self.imitator.name,
            "Urdf": None if self.imitator.urdf is None else str(self.imitator.urdf),
            "Source": self.motion_source,
            "Layout": list(MOTION_LAYOUT),
            "JointNames": list(self.joint_names),
            "FrameTime": float(self.run.summary["dt"]),
            "Loop": "wrap" if self.loop else "none",
        }
        lines = json.dumps(head, indent=1)[:-2] + ',\n "Frames": [\n'
        rows = [json.dumps([float(f"{v:.9g}") for v in row]) for row in frames]
        return lines + ",\n".join(rows) + "\n ]\n}\n"

    def write(self, out: str | os.PathLike[str], figures: bool = True) -> Path:
        """Write the run folder (module doc): built in a hidden sibling folder, then renamed
        into place, so that an error leaves nothing that looks like a finished run."""
        out = Path(out)
        _check_output(out)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp's 0700 would be kept by the rename
        try:
            self.run.write(tmp, figures=False)
            if figures:
                self._figures(tmp)
            write_text(tmp / "joints.csv", self.csv_text())
            write_text(tmp / "motion.json", self.motion_text())
            write_json(tmp / "summary.json", self.run.summary)
            _publish(tmp, out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return out

    def _figures(self, folder: Path) -> None:
        from bodymap import plots

        plots.write_metrics_png(self.run, folder / "metrics.png")
        plots.write_traces_png(self.run, folder / "traces.png")


def _check_output(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise ConfigError(f"output {str(out)!r} exists and is not a folder")
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create output folder {str(out)!r}: {e.strerror}") from None
    if not os.access(parent, os.W_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise ConfigError(f"cannot write to output folder {str(out)!r}: permission denied")


def _publish(tmp: Path, out: Path) -> None:
    """Move the finished folder ``tmp`` to ``out`` (a rename if ``out`` is absent or empty;
    else file by file with the old ``summary.json`` removed first and the new one last)."""
    if out.is_dir() and not any(out.iterdir()):
        out.rmdir()
    if not out.exists():
        os.rename(tmp, out)
        return
    old = out / "summary.json"
    if old.exists():
        old.unlink()
    names = sorted(p.name for p in tmp.iterdir() if p.name != "summary.json")
    for name in [*names, "summary.json"]:
        os.replace(tmp / name, out / name)


# --------------------------------------------------------------------------- the run
def _physics_dt(dt: float, hz: float) -> float:
    k = max(1, round(dt * hz))
    return k / hz


def _rates(imitator: Imitator, dt: float) -> dict[str, float]:
    """Per-DOF cap [rad/step]: the velocity limit (URDF, or the exported body's) times dt."""
    model = imitator.model
    if isinstance(model, Body):
        from bodymap.urdf import joint_limits

        v = joint_limits(model).velocity
    else:
        v = model.velocity_limit
    return {n: float(x) * dt for n, x in zip(model.dof_names, v)}


_STANDING_BASES: dict[tuple[str, bool, bytes], np.ndarray] = {}


def _standing_base(imitator: Imitator, state: np.ndarray) -> np.ndarray:
    """Root pose (7: xyz, quaternion xyzw) of a robot at ``state`` with its lowest contact
    point on the plane z = 0 (a floating base), or the identity (a mount). Cached."""
    base = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    model = imitator.model
    if not imitator.floating_base or isinstance(model, Body) or not model.feet:
        return base
    key = (str(model.path), imitator.floating_base, np.asarray(state, dtype=float).tobytes())
    if key in _STANDING_BASES:
        return _STANDING_BASES[key].copy()
    model.update(state)
    lowest = np.inf
    try:
        from bodymap.balance.contacts import foot_contact_points

        for foot in model.feet:
            R, p = model.frame_rotation(foot), model.frame_position(foot)
            pts = foot_contact_points(model.path, foot) @ R.T + p
            lowest = min(lowest, float(pts[:, 2].min()))
    except ImportError:
        lowest = float(model.foot_positions()[:, 2].min())
    base[2] = -lowest
    _STANDING_BASES[key] = base.copy()
    return base


def _tilt(quat_xyzw: np.ndarray) -> np.ndarray:
    """(K,) angle [rad] between the root's z axis and the world's z axis."""
    x, y = quat_xyzw[:, 0], quat_xyzw[:, 1]
    zz = 1.0 - 2.0 * (x * x + y * y)
    return np.arccos(np.clip(zz, -1.0, 1.0))


def _stats(x: np.ndarray) -> dict[str, float | None]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if not x.size:
        return {"min": None, "max": None, "mean": None}
    return {"min": float(x.min()), "max": float(x.max()), "mean": float(x.mean())}


class _Prepared:
    """Everything a run needs, read and checked; nothing written yet."""

    def __init__(self, clip: MotionClip, seen: ClipPerception, imitator: Imitator,
                 C: Correspondence, map_source: str, options: RunOptions, fk: str) -> None:
        self.clip, self.seen, self.imitator = clip, seen, imitator
        self.C, self.map_source, self.options, self.fk = C, map_source, options, fk


class Retargeter:
    """One robot and one map, any number of clips: the robot model, the map and the
    controller are loaded and checked once (:meth:`run` per clip).

    Args:
        robot: A built-in rig, a named robot or a URDF path
            (:func:`bodymap.robots.load_imitator`), or an :class:`~bodymap.robots.Imitator`.
        mapping: A correspondence file, a ready-made map's name, or a
            :class:`~bodymap.correspondence.Correspondence`; default the robot's own map.
        options: World, controller, balance, tolerance, ...
            (:class:`~bodymap.run.options.RunOptions`). The rate limit defaults to each
            joint's velocity limit times the step; the FK to ``"rigid"``.
        settle: A run stops this long [s] after the clip's last frame at the latest (or at
            ``options.max_steps``), or earlier once the final pose is reached within tol
            or (kinematic world) has come no closer for :data:`SETTLE_PATIENCE`.
            Default (None): :data:`DEFAULT_SETTLE` with reactive subgoals; no limit but
            ``max_steps`` with a subgoal memory (which pursues its subgoals after the clip).

    Raises:
        CorrespondenceError, UnknownNameError, ConfigError, RobotLoadError: bad inputs.
    """

    def __init__(self, robot: str | os.PathLike[str] | Imitator,
                 mapping: str | os.PathLike[str] | Correspondence | None = None,
                 options: RunOptions | None = None, *, settle: float | None = None) -> None:
        from bodymap.bodies import get_body

        opt = options or RunOptions()
        if settle is not None and not (settle >= 0 and math.isfinite(settle)):
            raise ConfigError(f"settle={settle!r}; expected a time >= 0 [s]")
        imitator = robot if isinstance(robot, Imitator) else load_imitator(
            robot, free_base=opt.world.free_base)
        spec = mapping if mapping is not None else imitator.default_map
        if spec is None:
            raise ConfigError(f"robot {imitator.name!r} has no ready-made map; give --map FILE "
                              f"(a correspondence file from the humanoid's DOFs to its joints; "
                              f"ready-made maps to copy from: {', '.join(map_names())})")
        demo_name = _declared_demonstrator(spec) or "humanoid"
        if demo_name not in _DEMONSTRATORS:
            raise CorrespondenceError(f"{_map_file(spec)}: demonstrator {demo_name!r}: a motion "
                                      f"clip is perceived as {' or '.join(_DEMONSTRATORS)} only")
        self.demonstrator = get_body(demo_name)
        self.correspondence, self.map_source = load_map(spec, self.demonstrator, imitator.model)
        self.imitator = imitator
        self.options = opt
        self.fk = opt.fk or "rigid"
        self.settle = None if settle is None else float(settle)
        self._controllers: dict[float, Any] = {}

    def prepare(self, motion: str | os.PathLike[str] | MotionClip, *, bvh_up: str = "y",
                bvh_forward: str | None = None) -> _Prepared:
        """Read, check and perceive a clip (nothing run, nothing written)."""
        opt, body, C, fk = self.options, self.demonstrator, self.correspondence, self.fk
        clip = motion if isinstance(motion, MotionClip) else read_motion(
            motion, bvh_up=bvh_up, bvh_forward=bvh_forward)
        mm = marker_map_for(clip, body)
        seen = see_clip(clip, body, mm, fk=fk)
        if opt.world.kind == "pybullet":
            from bodymap.sim.rig import PHYSICS_HZ

            step = _physics_dt(seen.demonstration.dt, PHYSICS_HZ)
            if abs(step - seen.demonstration.dt) > 0.01 * step:
                seen = see_clip(clip, body, mm, fk=fk, dt=step)
            else:  # retime by < 1 % (e.g. 0.033332 s frames -> 8 physics steps of 1/240 s)
                seen = seen._replace(demonstration=dataclasses.replace(seen.demonstration,
                                                                       dt=step))
        targets = C.target_state(seen.demonstration.states)
        bad = np.argwhere(~np.isfinite(targets))
        if len(bad):
            k, j = bad[0]
            raise MotionFileError(f"{clip.source}: frame {k}: the target of {C.columns[j]} is "
                                  "not finite")
        return _Prepared(clip, seen, self.imitator, C, self.map_source, opt, fk)

    def controller(self, dt: float) -> Any:
        """The run's controller for step ``dt`` [s], built once (``reset`` starts each run)."""
        if dt not in self._controllers:
            job = _Prepared(None, None, self.imitator, self.correspondence,  # type: ignore[arg-type]
                            self.map_source, self.options, self.fk)
            self._controllers[dt] = _controller(job, dt)
        return self._controllers[dt]

    def run(self, motion: str | os.PathLike[str] | MotionClip,
            subgoals: SubgoalSource | None = None, *, out: str | os.PathLike[str] | None = None,
            figures: bool = True, bvh_up: str = "y", bvh_forward: str | None = None,
            progress: Callable[[int, int], None] | None = None) -> Retargeting:
        """Retarget one clip; write the run folder if ``out`` (checked before the run)."""
        if out is not None:
            _check_output(Path(out))
        job = self.prepare(motion, bvh_up=bvh_up, bvh_forward=bvh_forward)
        settle = self.settle
        if settle is None:
            settle = DEFAULT_SETTLE if subgoals is None or subgoals.name == "reactive" else math.inf
        r = run_prepared(job, subgoals, settle=settle, progress=progress,
                         controller=self.controller(job.seen.demonstration.dt))
        if out is not None:
            r.write(out, figures=figures)
        return r


def prepare(motion: str | os.PathLike[str] | MotionClip, robot: str | os.PathLike[str] | Imitator,
            mapping: str | os.PathLike[str] | Correspondence | None = None,
            options: RunOptions | None = None, *, bvh_up: str = "y",
            bvh_forward: str | None = None) -> _Prepared:
    """Read and check every input of a run (module doc); raise before anything is run."""
    return Retargeter(robot, mapping, options).prepare(motion, bvh_up=bvh_up,
                                                        bvh_forward=bvh_forward)


def _world(job: _Prepared, dt: float) -> Any:
    im, opt = job.imitator, job.options
    # The demonstrator's ghost is only worth its cost (posing 28 joints every step, ~3x the
    # rest of the framework's work per step) when someone watches: with a video.
    ghost = opt.world.video is not None
    return make_world(opt.world, im.model, dt, urdf=im.urdf, free_base=im.floating_base,
                      demonstrator=job.seen.demonstration.body if ghost else None, rest_state=im.standing)


def _controller(job: _Prepared, dt: float) -> Any:
    im, opt = job.imitator, job.options
    if opt.controller.kind == "paper":
        return make_controller(opt.controller, opt.balance, im.model, rate=_rates(im, dt))
    if im.floating_base and opt.balance.active(im.floating_base):
        rate = BALANCE_SPEED * dt  # quasi-static balance: see BALANCE_SPEED
    else:
        rate = math.inf  # the URDF's velocity limits only
    physics = opt.world.kind == "pybullet"
    return make_controller(
        opt.controller,
        # a clip's targets never pass through the standing pose: feet go up when the
        # subgoal lifts them, not when it moves them from the start
        dataclasses.replace(opt.balance, enabled=opt.balance.active(im.floating_base),
                move_threshold=math.inf),
        im.model, rate=rate, urdf=im.urdf, floating_base=im.floating_base,
        limit_margin=PHYSICS_LIMIT_MARGIN if physics else 0.0)


def run_prepared(job: _Prepared, subgoals: SubgoalSource | None = None, *,
                 settle: float = DEFAULT_SETTLE,
                 progress: Callable[[int, int], None] | None = None,
                 controller: Any = None) -> Retargeting:
    r"""Run a :func:`prepare`\ d retargeting (in memory; nothing written); ``controller``
    (default: a new one) is reset at the start of the run."""
    if not settle >= 0:
        raise ConfigError(f"settle={settle!r}; expected a time >= 0 [s]")
    demo = job.seen.demonstration
    dt = demo.dt
    im, opt = job.imitator, job.options
    T = demo.n_steps
    max_steps = opt.max_steps if math.isinf(settle) else min(
        opt.max_steps, T - 1 + max(1, math.ceil(settle / dt - 1e-9)))
    world = _world(job, dt)
    try:
        controller = controller if controller is not None else _controller(job, dt)
        t0 = time.perf_counter()
        res = run_imitation(demo, job.C, im.model, controller, world, subgoals, tol=opt.tol,
                            max_steps=max_steps, start=im.standing, name=demo.name, fk=job.fk,
                            patience=None if math.isinf(settle) or opt.world.kind == "pybullet"
                            else max(1, math.ceil(SETTLE_PATIENCE / dt - 1e-9)),
                            progress=progress, on_step=getattr(world, "on_step", None))
        loop_time = time.perf_counter() - t0
        finish = getattr(world, "finish", None)
        if finish is not None:
            res.extras.update(finish() or {})
    finally:
        world.close()
    a = res.arrays
    K = len(a["t"])
    joints = a["imitator_state"]
    base = _base_poses(job, res, K)
    if not (np.all(np.isfinite(joints)) and np.all(np.isfinite(base))):
        k = int(np.argwhere(~(np.isfinite(joints).all(1) & np.isfinite(base).all(1)))[0, 0])
        raise BodymapError(f"retargeting {job.clip.source} onto {im.name}: the run produced "
                           f"non-finite joint or base values at step {k}; nothing written")
    out = Retargeting(res, im, job.seen.info, a["t"].copy(), joints.copy(), base,
                      job.clip.loop, job.map_source, job.clip.source)
    res.summary["retarget"] = _summary(job, out, loop_time, T)
    res.summary["world_options"] = opt.summary()
    return out


def _base_poses(job: _Prepared, res: RunResult, K: int) -> np.ndarray:
    """(K, 7) root pose per row, quaternion w first: the poses the world observed, else
    (nothing observed) the robot standing where it started."""
    im = job.imitator
    xyzw = res.base if res.base is not None else np.tile(_standing_base(im, im.standing), (K, 1))
    return np.column_stack([xyzw[:, :3], xyzw[:, 6:7], xyzw[:, 3:6]])


def _summary(job: _Prepared, r: Retargeting, loop_time: float, T: int) -> dict[str, Any]:
    im, res = job.imitator, r.run
    a = res.arrays
    C = job.C
    eps = C.eps > 0
    n = len(a["t"])
    demo_rows = slice(1, min(T, n))
    err = (a["imitator_state"] - a["target_state"])[:, eps]
    tol = 0.0
    if job.options.world.kind == "pybullet":
        from bodymap.sim.rig import LIMIT_TOL

        tol = LIMIT_TOL
    S = a["imitator_state"]
    over = np.maximum(S - im.upper, im.lower - S)
    viol = over > tol
    info = job.seen.info
    out: dict[str, Any] = {
        "motion": job.clip.source,
        "clip_frames": job.clip.frames,
        "demonstration_steps": T,
        "finished_clip": n >= T,
        "demonstrator": job.seen.demonstration.body.name,
        "perception": {"fk": info.fk, "clipped_frames": info.clipped_frames,
                       "held_frame_dofs": int(np.count_nonzero(info.held)),
                       "max_residual_deg": math.degrees(info.max_residual)},
        "robot": {"name": im.name, "kind": im.kind, "urdf": None if im.urdf is None
                  else str(im.urdf), "floating_base": im.floating_base,
                  "joint_names": list(im.joint_names),
                  "standing": dict(zip(im.joint_names, map(float, im.standing)))},
        "map": {"name": C.name, "file": job.map_source, "affine": C.has_offset,
                "mapped_dofs": [c for c, e in zip(C.columns, eps) if e]},
        "tracking": {
            "metric": "induced relative-state metric (eq. 5, L1 over the mapped DOFs) [rad]",
            "during_clip": _stats(a["metric_relative_state"][demo_rows]),
            "final": float(a["metric_relative_state"][-1]),
            "rms_error_rad": float(np.sqrt(np.mean(err[demo_rows] ** 2))) if err.size else 0.0,
            "max_error_rad": float(np.abs(err[demo_rows]).max()) if err[demo_rows].size else 0.0,
        },
        "joint_limits": {"tol_rad": tol, "violations": int(np.count_nonzero(viol)),
                         "max_excess_rad": float(max(0.0, over.max())) if over.size else 0.0,
                         "held": not bool(viol.any())},
        "timing": {"run_s": loop_time, "loop_s": float(res.summary["wall_time_s"]),
                   "world_s": res.timing["world_s"], "steps": n - 1,
                   "controller_s": res.timing["controller_s"]},
        "files": {"joints_csv": "joints.csv", "motion": "motion.json",
                  "motion_layout": list(MOTION_LAYOUT)},
    }
    for key, what in (("com_margin", "com_margin_m"), ("qp_slack", "slack")):
        if key in a:
            out.setdefault("balance", {})[what] = _stats(a[key][1:])
    if "qp_status" in a:
        # per status code, in increasing order (as np.unique's counts, without its set-up)
        counts = Counter(np.asarray(a["qp_status"][1:]).ravel().tolist())
        out.setdefault("balance", {})["qp_status_counts"] = {
            str(int(k)): counts[k] for k in sorted(counts)}
    if im.floating_base:
        quat = r.base[:, [4, 5, 6, 3]]  # back to xyzw
        tilt = _tilt(quat)
        z = r.base[:, 2]
        bal = out.setdefault("balance", {})
        bal["max_tilt_deg"] = math.degrees(float(tilt.max()))
        bal["min_base_height_m"] = float(z.min())
        bal["start_base_height_m"] = float(z[0])
        # with physics a root that sinks below half its height has collapsed; in the
        # kinematic world nothing can pull it down: the QP lowered it (a crouch) with the
        # feet held and the CoM over them, which no fall is
        physics = job.options.world.kind == "pybullet"
        bal["fell"] = bool(tilt.max() > FALL_TILT or (physics and z.min() < 0.5 * z[0]))
        bal["fall_rule"] = (f"tilt > {math.degrees(FALL_TILT):.0f} deg"
                            + (" or the root below half its starting height" if physics
                               else " (kinematic world: a low root is a crouch)"))
    return out


def retarget(motion: str | os.PathLike[str] | MotionClip, robot: str | os.PathLike[str] | Imitator,
             mapping: str | os.PathLike[str] | Correspondence | None = None,
             options: RunOptions | None = None, subgoals: SubgoalSource | None = None, *,
             out: str | os.PathLike[str] | None = None, figures: bool = True,
             settle: float | None = None, bvh_up: str = "y", bvh_forward: str | None = None,
             progress: Callable[[int, int], None] | None = None) -> Retargeting:
    """Retarget a motion file onto a robot (module doc); write the run folder if ``out``.

    Args:
        motion: A DeepMimic clip or BVH file (or a :class:`MotionClip`).
        robot: A built-in rig, a named robot or a URDF path (:func:`bodymap.robots.load_imitator`),
            or an :class:`~bodymap.robots.Imitator`.
        mapping: A correspondence file, a ready-made map's name, or a
            :class:`~bodymap.correspondence.Correspondence`; default the robot's own map.
        options: World (kind, free base, video), controller (kind, gain, rate limit, QP
            options), balance, tolerance, ... (:class:`~bodymap.run.options.RunOptions`).
            The rate limit defaults to each joint's velocity limit times the step. The FK
            defaults to ``"rigid"``.
        subgoals: Reactive (default) or a :class:`~bodymap.subgoals.SubgoalMemory`.
        out: The run folder; checked before the run, written after it.
        figures: Write ``metrics.png`` and ``traces.png``.
        settle: How long [s] the run may go on after the clip's last frame (see
            :class:`Retargeter`; default 1 s reactive, until done with a memory).

    Raises:
        MotionFileError, CorrespondenceError, UnknownNameError, ConfigError, RobotLoadError:
            bad inputs, before anything runs or is written.
    """
    if out is not None:
        _check_output(Path(out))
    return Retargeter(robot, mapping, options, settle=settle).run(
        motion, subgoals, out=out, figures=figures, bvh_up=bvh_up, bvh_forward=bvh_forward,
        progress=progress)


def retarget_command(motion: str, robot: str, mapping: str | None, options: RunOptions,
                     subgoals: SubgoalSource | None, output: OutputOptions, *,
                     settle: float | None = None, bvh_up: str = "y",
                     bvh_forward: str | None = None,
                     progress: Callable[[int, int], None] | None = None) -> int:
    """``bodymap retarget``: run, write, print one line; exit 0, or 1 if the robot fell or
    left its joint limits."""
    r = retarget(motion, robot, mapping, options, subgoals, out=output.out,
                 figures=output.figures, settle=settle, bvh_up=bvh_up, bvh_forward=bvh_forward,
                 progress=progress)
    s = r.summary["retarget"]
    tr = s["tracking"]
    bal = s.get("balance", {})
    parts = [(f"{Path(motion).name} -> {s['robot']['name']} ({r.summary['world']}, "
             f"{r.summary['controller']['controller']}): {len(r.times)} frames"),
             f"tracking rms {tr['rms_error_rad']:.3g} rad",
             f"joint limits {'held' if s['joint_limits']['held'] else 'VIOLATED'}"]
    if "max_tilt_deg" in bal:
        parts.append(f"max tilt {bal['max_tilt_deg']:.1f} deg{' (FELL)' if bal['fell'] else ''}")
    if bal.get("com_margin_m", {}).get("min") is not None:
        parts.append(f"min CoM margin {bal['com_margin_m']['min'] * 1000:.1f} mm")
    print(", ".join(parts) + f" -> {output.out}")
    bad = not s["joint_limits"]["held"] or bal.get("fell", False)
    if bad:
        print("bodymap: the retargeted motion " + ("fell" if bal.get("fell") else
              "left the joint limits") + "; see summary.json", file=sys.stderr)
    return 1 if bad else 0


def _main_list() -> None:  # pragma: no cover - convenience for `python -m bodymap.retarget`
    from bodymap.robots import imitator_names

    print("robots:", ", ".join(imitator_names()))
    print("maps:", ", ".join(map_names()))


if __name__ == "__main__":  # pragma: no cover
    _main_list()
