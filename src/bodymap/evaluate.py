"""``bodymap evaluate``: the quality figures (:mod:`bodymap.quality`) of a run folder or of any
robot motion file, printed as a table and written as ``quality.json`` and ``quality.png``.

* ``bodymap evaluate RUN_DIR``: a ``bodymap retarget`` (or ``batch``) run folder; the robot,
  its feet, the frame step, the source's contact labels and the effect targets come from
  the folder (``summary.json``, ``trace.npz``, ``correspondence.toml``), so the numbers are
  the ones the run's ``summary.json`` holds (``retarget.quality``).
* ``bodymap evaluate MOTION_FILE --robot ROBOT_OR_URDF``: a robot motion file
  (:func:`bodymap.exports.read_robot_motion`: ``.csv``, ``.npz``, GMR's ``.pkl``) on a named
  robot or a URDF (its feet: the named robot's, else the lowest leaf links); with
  ``--motion SOURCE_CLIP [--map MAP]`` the source's contact labels and the map's effect
  targets as a retarget of that clip would have them (:func:`source_effects`).

The fall rule is a retarget's (:func:`bodymap.retarget.summary.fall`: the root tilted over
60 degrees or below 0.4 of its height at the first frame).
"""

from __future__ import annotations

import importlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bodymap.errors import ConfigError, MotionFileError

if TYPE_CHECKING:  # the command line imports this module to register the command: kept light
    from bodymap.quality.motion import MotionQuality, QualityOptions

__all__ = ["Evaluation", "add_evaluate_parser", "evaluate_command", "evaluate_file",
           "evaluate_run", "source_effects", "write_evaluation"]


@dataclass
class Evaluation:
    """What ``evaluate`` found.

    Attributes:
        quality: The figures.
        source: What was evaluated (the folder or file, the robot's URDF).
        fall_time: When the motion fell [s] (:func:`bodymap.retarget.summary.fall`), or None.
        out: Where ``quality.json`` goes by default (the run folder, or beside the file).
    """

    quality: MotionQuality
    source: dict[str, Any]
    fall_time: float | None
    out: Path

    def to_dict(self) -> dict[str, Any]:
        fell = {"fell": self.fall_time is not None, "fall_time_s": self.fall_time}
        return {**self.quality.to_dict(), "evaluated": self.source, "fall": fell}


def _fall(q: MotionQuality, standing_z: float | None) -> float | None:
    from bodymap.retarget.summary import fall

    s = q.series
    if s.root is None:
        return None
    z0 = float(s.root[0, 2]) if standing_z is None else standing_z
    return fall(s.times, s.tilt, s.root[:, 2], z0)


def _effect_pairs(folder: Path) -> Any:
    """The run's effect pairs from its ``correspondence.toml`` (None without any)."""
    from bodymap.correspondence import tomllib

    path = folder / "correspondence.toml"
    try:
        table = tomllib.loads(path.read_text()).get("effects")
    except (OSError, tomllib.TOMLDecodeError):
        return None
    if not table:
        return None
    try:  # the effect pairs' reader (bodymap.effects), where this version has it
        effects = importlib.import_module("bodymap.effects")
    except ImportError:
        return None
    return effects.parse_effects(table, str(path))


def evaluate_run(folder: str | os.PathLike[str], options: QualityOptions | None = None
                 ) -> Evaluation:
    """The quality of a run folder (module doc).

    Raises:
        MotionFileError: not a run folder of a URDF robot (the message names the file).
    """
    import numpy as np

    from bodymap.exports import RobotMotion
    from bodymap.quality.trace import run_quality
    from bodymap.robot import Robot

    folder = Path(folder)
    motion = RobotMotion.from_run(folder)
    summary = json.loads((folder / "summary.json").read_text())
    ret = summary.get("retarget", {})
    robot_info = ret.get("robot", {})
    urdf = robot_info.get("urdf")
    if not urdf:
        raise MotionFileError(f"{folder / 'summary.json'}: the run's robot "
                              f"{robot_info.get('name')!r} has no URDF (a built-in paper body);"
                              " expected a URDF robot's run")
    floating = bool(robot_info.get("floating_base"))
    feet = tuple(ret.get("start", {}).get("feet") or ()) or None
    robot = Robot.from_urdf(urdf, floating_base=floating, name=robot_info.get("name"),
                            feet=feet if floating else None)
    with np.load(folder / "trace.npz") as f:
        arrays = {k: f[k] for k in f.files}
    joints = motion.reordered(robot.joint_names).dof_pos
    root = np.column_stack([motion.root_pos, motion.root_rot]) if floating else None
    pose = robot_info.get("standing") or {}
    standing = robot.state({n: float(v) for n, v in pose.items()}) if pose else None
    q, _ = run_quality(robot, root, joints, float(summary["dt"]), arrays,
                       _effect_pairs(folder), feet, standing, options)
    standing = ret.get("balance", {}).get("standing_base_height_m")
    return Evaluation(q, {"run": str(folder), "urdf": str(urdf)},
                      _fall(q, standing), folder)


def evaluate_file(path: str | os.PathLike[str], robot: str | os.PathLike[str],
                  options: QualityOptions | None = None, *,
                  source: str | os.PathLike[str] | None = None,
                  mapping: str | os.PathLike[str] | None = None) -> Evaluation:
    """The quality of a robot motion file on ``robot`` (a named robot or a URDF path).

    With ``source`` (the human clip the motion was made from: DeepMimic or BVH), the
    source's contact labels and, with a map that has an ``[[effects]]`` table (``mapping``,
    default the robot's own ready-made map), the effect targets come from it
    (:func:`source_effects`).

    Raises:
        MotionFileError, ConfigError, RobotLoadError, UnknownNameError: unreadable inputs,
            or joints the robot does not have.
    """
    import numpy as np

    from bodymap.exports import read_robot_motion
    from bodymap.quality.motion import motion_quality
    from bodymap.robots import load_imitator

    path = Path(path)
    motion = read_robot_motion(path)
    if source is None and mapping is not None:
        raise ConfigError(f"--map {mapping!r}: the effect targets need the source clip "
                          "(--motion CLIP) too")
    if source is not None:
        model, standing, contacts, effects = source_effects(robot, mapping, source,
                                                            motion.times)
    else:
        im = load_imitator(robot, free_base=True)
        model, standing, contacts, effects = im.model, im.standing, None, None
        if not hasattr(model, "link_names"):
            raise ConfigError(f"--robot {robot!r} is a built-in paper body; expected a named "
                              "robot or a URDF file")
    feet = tuple(model.feet)
    root = np.column_stack([motion.root_pos, motion.root_rot])
    q = motion_quality(model, root, motion.dof_pos, 1.0 / motion.fps,
                       joint_names=motion.joint_names, feet=feet, contacts=contacts,
                       effects=effects, standing=standing, options=options)
    info = {"motion": str(path), "robot": str(robot), "urdf": str(model.path)}
    if source is not None:
        info.update(source=str(source), map=str(mapping) if mapping else None)
    return Evaluation(q, info, _fall(q, None), path.parent)


def source_effects(robot: str | os.PathLike[str], mapping: str | os.PathLike[str] | None,
                   clip: str | os.PathLike[str], times: Any) -> tuple[Any, Any, Any, Any]:
    """``(robot model, standing pose, SourceContacts or None, EffectData or None)`` of a
    source clip as a retarget onto ``robot`` with ``mapping`` would see it: the clip
    perceived, the map's effect targets and the clip's contact labels
    (:func:`bodymap.effects.targets.effect_targets`), each robot frame at time
    ``times[k]`` [s] taking the clip's step nearest in time. The targets place the robot
    where a retarget starts it (standing at the origin, heading +x): a motion that starts
    elsewhere has that offset in its effect error."""
    import numpy as np

    from bodymap.effects.targets import effect_targets
    from bodymap.quality.motion import EffectData, SourceContacts
    from bodymap.quality.trace import foot_drives
    from bodymap.retarget.runner import Retargeter
    from bodymap.run.options import RunOptions, WorldOptions

    rt = Retargeter(robot, mapping, RunOptions(WorldOptions(free_base=True)))
    job = rt.prepare(clip)
    im, C = rt.imitator, rt.correspondence
    model = im.model
    if not hasattr(model, "link_names"):
        raise ConfigError(f"--robot {robot!r} is a built-in paper body; expected a named "
                          "robot or a URDF file")
    pairs = tuple(getattr(C, "effects", ()) or ())
    if not pairs:
        return model, im.standing, None, None
    demo = job.seen.demonstration
    targets = effect_targets(pairs, demo, model, job.start.pose,
                             job.start.base if im.floating_base else None, job.seen.placement)
    idx = np.clip(np.rint(np.asarray(times) / demo.dt), 0, len(targets.absolute) - 1
                  ).astype(np.intp)
    effects = EffectData(targets.names, targets.absolute[idx])
    contacts = None
    names = tuple(targets.contact_names)
    drives = foot_drives(model, model.feet, names,
                         [(p.point, p.frame, p.contact) for p in pairs])
    if names and drives:
        contacts = SourceContacts(names, np.asarray(targets.contact)[idx], drives)
    return model, im.standing, contacts, effects


def _add_to_manifest(folder: Path, names: list[str]) -> None:
    """List the files ``evaluate`` wrote in a run folder's manifest (so that the next run
    written there replaces them with its own files)."""
    from bodymap.fileio import MANIFEST, MANIFEST_FORMAT, strict_json, write_text

    path = folder / MANIFEST
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError):
        return
    if not (isinstance(d, dict) and d.get("format") == MANIFEST_FORMAT
            and isinstance(d.get("files"), list)):
        return
    files = sorted({*d["files"], *names})
    if files != d["files"]:
        write_text(path, strict_json({**d, "files": files}, indent=1) + "\n")


def write_evaluation(ev: Evaluation, out: str | os.PathLike[str] | None = None,
                     figures: bool = True) -> list[Path]:
    """Write ``quality.json`` (and ``quality.png``) into ``out`` (default ``ev.out``)."""
    from bodymap.fileio import strict_json, write_text

    folder = Path(out) if out is not None else ev.out
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"--out {str(folder)!r} is a file; expected a folder")
    folder.mkdir(parents=True, exist_ok=True)
    written = [folder / "quality.json"]
    write_text(written[0], strict_json(ev.to_dict(), indent=1) + "\n")
    if figures:
        from bodymap.quality.plot import write_quality_png

        written.append(folder / "quality.png")
        write_quality_png(ev.quality, written[1], ev.fall_time)
    _add_to_manifest(folder, [p.name for p in written])
    return written


def evaluate_command(target: str, robot: str | None, out: str | None, as_json: bool,
                     figures: bool = True, source: str | None = None,
                     mapping: str | None = None) -> int:
    """``bodymap evaluate``: print the table (or the JSON), write the files; exit 0."""
    t = Path(target)
    if t.is_dir():
        if robot is not None:
            raise ConfigError(f"--robot {robot!r}: a run folder names its robot; give --robot "
                              "with a motion file only")
        if source is not None or mapping is not None:
            raise ConfigError("--motion and --map: a run folder holds its source's labels and "
                              "targets; give them with a motion file only")
        ev = evaluate_run(t)
    else:
        if robot is None:
            raise ConfigError(f"{target}: a motion file needs --robot (a named robot or a URDF "
                              "file); a run folder does not")
        ev = evaluate_file(t, robot, source=source, mapping=mapping)
    written = write_evaluation(ev, out, figures)
    if as_json:
        from bodymap.fileio import strict_json

        print(strict_json(ev.to_dict(), indent=1))
    else:
        print(ev.quality.table())
        if ev.fall_time is not None:
            print(f"  fell at {ev.fall_time:.3f} s")
        print("-> " + ", ".join(str(p) for p in written))
    return 0


def add_evaluate_parser(sub: Any) -> None:
    """Register ``bodymap evaluate`` on the command line's sub-parsers."""
    ev = sub.add_parser("evaluate", help="quality of a run folder or a robot motion file: "
                        "skating, penetration, floating, limits, jitter, CoM margin, steps")
    ev.add_argument("target", metavar="RUN_DIR_OR_MOTION",
                    help="a run folder (bodymap retarget), or a robot motion file (.csv, "
                         ".npz, .pkl) with --robot")
    ev.add_argument("--robot", default=None, metavar="ROBOT_OR_URDF",
                    help="for a motion file: a named robot (a1, g1, go2, ...) or a URDF file")
    ev.add_argument("--motion", default=None, metavar="SOURCE_CLIP",
                    help="for a motion file: the human clip it was made from (DeepMimic or "
                         "BVH): its contact labels and, with the map's effects, the targets")
    ev.add_argument("--map", default=None, metavar="MAP",
                    help="with --motion: the map whose [[effects]] give the targets (default "
                         "the robot's ready-made map)")
    ev.add_argument("--out", default=None, metavar="DIR",
                    help="where quality.json and quality.png go (default: the run folder, or "
                         "beside the motion file)")
    ev.add_argument("--json", action="store_true", help="print the figures as JSON")
    ev.add_argument("--no-figures", action="store_true", help="skip quality.png")
    ev.set_defaults(func=lambda a: evaluate_command(a.target, a.robot, a.out, a.json,
                                                    not a.no_figures, a.motion, a.map))
