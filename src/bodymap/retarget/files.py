"""The robot's joint trajectory of a retargeting and its run folder: ``joints.csv``,
``motion.json`` (DeepMimic-style) beside the session's files, the folder written as a whole
(:func:`bodymap.fileio.run_folder`)."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.fileio import check_output_folder, run_folder, write_text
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
        lines = json.dumps(head, indent=1, allow_nan=False)[:-2] + ',\n "Frames": [\n'
        rows = [json.dumps([float(f"{v:.9g}") for v in row], allow_nan=False) for row in frames]
        return lines + ",\n".join(rows) + "\n ]\n}\n"

    def write(self, out: str | os.PathLike[str], figures: bool = True,
              formats: Sequence[str] = (), links: Sequence[str] = (),
              files: Mapping[str, str] | None = None) -> Path:
        """Write the run folder (module doc) as a whole: staged beside ``out``, moved into
        place at the end, a previous run's files replaced as a set. ``formats``: the export
        formats to add (:mod:`bodymap.exports`: ``csv``, ``npz``, ``pkl``), with the world
        positions of ``links``; ``files``: more text files by name (a batch's record)."""
        with run_folder(out) as tmp:
            self.write_into(tmp, figures=figures)
            if formats:
                from bodymap.exports import RobotMotion, write_exports

                write_exports(RobotMotion.from_retargeting(self, links), tmp, formats)
            for name, text in (files or {}).items():
                write_text(tmp / name, text)
        return Path(out)

    def write_into(self, folder: str | os.PathLike[str], figures: bool = True) -> Path:
        """Write the run folder's files into ``folder`` (created if absent), as they are: a
        part of a folder being staged (:meth:`write` stages it)."""
        xyzw = self.base[:, [0, 1, 2, 4, 5, 6, 3]]  # the robot standing if unobserved
        out = self.run.write_into(folder, figures=figures, view=False, base=xyzw)
        write_text(out / "joints.csv", self.csv_text())
        write_text(out / "motion.json", self.motion_text())
        if figures:  # the replay page
            self.run.write_view(out, xyzw)
        return out


def _check_output(out: Path) -> None:
    """Raise a one-line error, before the run, if ``out`` cannot become its run folder."""
    check_output_folder(out)


__all__ = ["MOTION_LAYOUT", "Retargeting"]
