"""The robot's joint trajectory of a retargeting and its run folder: ``joints.csv``,
``motion.json`` (DeepMimic-style), written atomically beside the session's files."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import (
    ConfigError,
)
from bodymap.fileio import write_json, write_text
from bodymap.robots import Imitator
from bodymap.run.recorder import RunResult

#: What one frame of ``motion.json`` holds, in order.
MOTION_LAYOUT = ("duration [s] (time to the next frame; 0 on the last)",
                 "base position x, y, z [m] (root link, world frame, z up)",
                 "base orientation quaternion w, x, y, z (root link, world frame)",
                 "joint positions in JointNames order [rad; m for prismatic joints]")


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



__all__ = ["MOTION_LAYOUT", "Retargeting"]
