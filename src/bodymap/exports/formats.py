"""The files a :class:`~bodymap.exports.motion.RobotMotion` is written to and read from,
each with its joint order in the file.

* ``bodymap``: the run folder itself (``trace.npz``, ``summary.json``, ``motion.json``);
  read with :meth:`RobotMotion.from_run`, nothing extra written.
* ``csv`` (``.csv``): a header ``time,root_x,root_y,root_z,root_qx,root_qy,root_qz,root_qw``
  then one column per joint name; one row per frame, 17 significant digits (exact).
* ``npz`` (``.npz``): ``format``, ``fps``, ``root_pos`` (T, 3), ``root_rot`` (T, 4) xyzw,
  ``dof_pos`` (T, m), ``joint_names`` (m,), and if links were asked ``link_names`` (L,) and
  ``link_pos`` (T, L, 3) world positions [m].
* ``pkl`` (``.pkl``): a pickled dict in the layout GMR writes: ``fps``, ``root_pos``,
  ``root_rot`` (xyzw), ``dof_pos``, ``local_body_pos`` ((T, L, 3) link positions in the root
  frame, or None) and ``link_body_list`` (the L link names, or None), plus ``joint_names``.
  Reading a pickle runs code the file names: read only pickles you trust.

All writers are atomic (:mod:`bodymap.fileio`); readers raise
:class:`~bodymap.errors.MotionFileError` naming the file and what was expected.
"""

from __future__ import annotations

import io
import os
import pickle
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import BodymapError, ConfigError, MotionFileError
from bodymap.exports.motion import MOTION_FORMAT, RobotMotion, _rotations
from bodymap.fileio import write_text, write_with

#: The export formats, in the order ``--format`` lists them.
FORMATS = ("bodymap", "csv", "npz", "pkl")
#: The file each extra format writes into a run folder.
EXPORT_FILES = {"csv": "robot_motion.csv", "npz": "robot_motion.npz", "pkl": "robot_motion.pkl"}
#: The root columns of the CSV layout, after ``time``.
CSV_ROOT = ("root_x", "root_y", "root_z", "root_qx", "root_qy", "root_qz", "root_qw")


def parse_formats(text: str | Sequence[str] | None) -> tuple[str, ...]:
    """``"csv,npz"`` (or a sequence) as format names, checked; ``bodymap`` is always written
    and dropped here (the run folder is the ``bodymap`` format)."""
    if text is None:
        return ()
    items = text.split(",") if isinstance(text, str) else list(text)
    names = [s.strip().lower() for s in items if s.strip()]
    aliases = {"pickle": "pkl", "gmr": "pkl"}
    out = []
    for n in names:
        n = aliases.get(n, n)
        if n not in FORMATS:
            raise ConfigError(f"--format {n!r}: expected one or more of {', '.join(FORMATS)} "
                              "(comma-separated)")
        if n != "bodymap" and n not in out:
            out.append(n)
    return tuple(out)


# --------------------------------------------------------------------------- writers
def csv_text(m: RobotMotion) -> str:
    """The CSV layout (module doc)."""
    buf = io.StringIO()
    buf.write(",".join(("time", *CSV_ROOT, *m.joint_names)) + "\n")
    np.savetxt(buf, np.column_stack([m.times, m.root_pos, m.root_rot, m.dof_pos]),
               delimiter=",", fmt="%.17g")
    return buf.getvalue()


def _npz_arrays(m: RobotMotion) -> dict[str, Any]:
    d: dict[str, Any] = {"format": np.array(MOTION_FORMAT), "fps": np.array(m.fps),
                         "root_pos": m.root_pos, "root_rot": m.root_rot, "dof_pos": m.dof_pos,
                         "joint_names": np.array(m.joint_names, dtype=str)}
    if m.robot:
        d["robot"] = np.array(m.robot)
    if m.link_positions:
        d["link_names"] = np.array(list(m.link_positions), dtype=str)
        d["link_pos"] = np.stack(list(m.link_positions.values()), axis=1)
    return d


def gmr_dict(m: RobotMotion) -> dict[str, Any]:
    """The pickle's dict (module doc): GMR's keys, plus ``joint_names``."""
    local = names = None
    if m.link_positions:
        names = list(m.link_positions)
        world = np.stack(list(m.link_positions.values()), axis=1)  # (T, L, 3)
        R = _rotations(m.root_rot)  # root to world
        local = np.einsum("tji,tlj->tli", R, world - m.root_pos[:, None, :])
    return {"fps": m.fps, "root_pos": m.root_pos, "root_rot": m.root_rot, "dof_pos": m.dof_pos,
            "local_body_pos": local, "link_body_list": names,
            "joint_names": list(m.joint_names)}


def write_robot_motion(m: RobotMotion, path: str | os.PathLike[str],
                       fmt: str | None = None) -> Path:
    """Write ``m`` to ``path`` in ``fmt`` (default: by the suffix: .csv, .npz, .pkl)."""
    path = Path(path)
    fmt = fmt or _format_of(path)
    if fmt == "csv":
        write_text(path, csv_text(m))
    elif fmt == "npz":
        arrays = _npz_arrays(m)
        write_with(path, lambda fh: np.savez(fh, **arrays))
    elif fmt == "pkl":
        d = gmr_dict(m)
        write_with(path, lambda fh: pickle.dump(d, fh, protocol=4))
    else:
        raise ConfigError(f"{path}: format {fmt!r}; a file is written as one of "
                          f"{', '.join(EXPORT_FILES)} (bodymap is the run folder itself)")
    return path


def write_exports(m: RobotMotion, folder: str | os.PathLike[str],
                  formats: Sequence[str]) -> list[Path]:
    """Write ``m`` into ``folder`` in each of ``formats`` (:data:`EXPORT_FILES`)."""
    return [write_robot_motion(m, Path(folder) / EXPORT_FILES[f], f)
            for f in formats if f != "bodymap"]


# --------------------------------------------------------------------------- readers
def _format_of(path: Path) -> str:
    suf = path.suffix.lower()
    fmt = {".csv": "csv", ".npz": "npz", ".pkl": "pkl", ".pickle": "pkl"}.get(suf)
    if fmt is None:
        raise ConfigError(f"{path}: suffix {suf or '(none)'!r}; expected .csv, .npz, .pkl or "
                          "a run folder")
    return fmt


def read_csv(path: Path) -> RobotMotion:
    """Read the CSV layout (module doc)."""
    try:
        with open(path) as fh:
            header = fh.readline().strip().split(",")
            data = np.loadtxt(fh, delimiter=",", ndmin=2)
    except OSError as e:
        raise MotionFileError(f"{path}: {e.strerror}") from None
    except ValueError as e:
        raise MotionFileError(f"{path}: not numeric rows ({e}); expected bodymap's robot "
                              "motion CSV") from None
    lead = ("time", *CSV_ROOT)
    if tuple(header[:len(lead)]) != lead or len(header) < len(lead):
        raise MotionFileError(f"{path}: header starts {','.join(header[:len(lead)])!r}; "
                              f"expected {','.join(lead)!r} then one column per joint")
    if data.shape[1] != len(header):
        raise MotionFileError(f"{path}: rows of {data.shape[1]} values; the header names "
                              f"{len(header)} columns")
    t = data[:, 0]
    if len(t) < 2:
        raise MotionFileError(f"{path}: {len(t)} frame(s); expected at least 2 to tell the "
                              "frame rate")
    dt = np.diff(t)
    if not (dt > 0).all():
        raise MotionFileError(f"{path}: the time column does not increase; expected k / fps")
    fps = (len(t) - 1) / (t[-1] - t[0])
    return RobotMotion(fps, data[:, 1:4], data[:, 4:8], data[:, 8:], tuple(header[8:]))


def read_npz(path: Path) -> RobotMotion:
    """Read the npz layout (module doc)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError) as e:
        raise MotionFileError(f"{path}: not a readable npz ({e})") from None
    _need(d, ("fps", "root_pos", "root_rot", "dof_pos", "joint_names"), path)
    links = {}
    if "link_names" in d:
        pos = np.asarray(d.get("link_pos"))
        names = [str(n) for n in d["link_names"]]
        if pos.ndim != 3 or pos.shape[1] != len(names):
            raise MotionFileError(f"{path}: link_pos has shape {pos.shape}; expected "
                                  f"(T, {len(names)}, 3) for link_names")
        links = {n: pos[:, i] for i, n in enumerate(names)}
    return _motion(path, d["fps"], d["root_pos"], d["root_rot"], d["dof_pos"],
                   [str(n) for n in d["joint_names"]], links,
                   str(d["robot"]) if "robot" in d else None)


def read_pickle(path: Path) -> RobotMotion:
    """Read the GMR-layout pickle (module doc); ``joint_names`` is required (a GMR file
    without it does not say its joint order)."""
    try:
        with open(path, "rb") as fh:
            d = pickle.load(fh)
    except OSError as e:
        raise MotionFileError(f"{path}: {e.strerror}") from None
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError,
            KeyError, TypeError, ValueError) as e:  # the ways a bad pickle fails
        raise MotionFileError(f"{path}: not a readable pickle ({type(e).__name__}: {e})") from None
    if not isinstance(d, dict):
        raise MotionFileError(f"{path}: holds a {type(d).__name__}; expected a dict in GMR's "
                              "layout")
    _need(d, ("fps", "root_pos", "root_rot", "dof_pos", "joint_names"), path)
    links = {}
    if d.get("local_body_pos") is not None:
        local = np.asarray(d["local_body_pos"], dtype=float)
        names = [str(n) for n in (d.get("link_body_list") or ())]
        if local.ndim != 3 or local.shape[1] != len(names):
            raise MotionFileError(f"{path}: local_body_pos has shape {local.shape}; expected "
                                  f"(T, {len(names)}, 3) for link_body_list")
        root_pos = np.asarray(d["root_pos"], dtype=float)
        R = _rotations(np.asarray(d["root_rot"], dtype=float))
        world = np.einsum("tij,tlj->tli", R, local) + root_pos[:, None, :]
        links = {n: world[:, i] for i, n in enumerate(names)}
    return _motion(path, d["fps"], d["root_pos"], d["root_rot"], d["dof_pos"],
                   [str(n) for n in d["joint_names"]], links)


def _need(d: dict[str, Any], keys: Sequence[str], path: Path) -> None:
    missing = [k for k in keys if k not in d]
    if missing:
        raise MotionFileError(f"{path}: no {', '.join(missing)}; expected the keys "
                              f"{', '.join(keys)}")


def _motion(path: Path, *args: Any) -> RobotMotion:
    try:
        return RobotMotion(float(np.asarray(args[0])), *args[1:])
    except (BodymapError, TypeError, ValueError) as e:
        raise MotionFileError(f"{path}: {e}") from None


_READERS: dict[str, Callable[[Path], RobotMotion]] = {
    "csv": read_csv, "npz": read_npz, "pkl": read_pickle}


def read_robot_motion(path: str | os.PathLike[str], links: Sequence[str] = ()) -> RobotMotion:
    """Read a robot motion: a run folder (``bodymap``: :meth:`RobotMotion.from_run`,
    ``links`` computed if asked), or a ``.csv``, ``.npz`` or ``.pkl`` export, by its suffix.

    Raises:
        MotionFileError: a file that is not what its suffix says (the message names it).
        ConfigError: an unknown suffix.
    """
    path = Path(path)
    if path.is_dir():
        return RobotMotion.from_run(path, links)
    fmt = _format_of(path)
    if not path.exists():
        raise MotionFileError(f"{path}: no such file; expected a robot motion ({fmt})")
    return _READERS[fmt](path)


__all__ = ["CSV_ROOT", "EXPORT_FILES", "FORMATS", "csv_text", "gmr_dict", "parse_formats",
           "read_csv", "read_npz", "read_pickle", "read_robot_motion", "write_exports",
           "write_robot_motion"]
