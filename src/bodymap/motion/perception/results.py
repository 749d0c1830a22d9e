"""What perceiving a body gives: the states and what perception had to give up."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = ["Perception", "PerceptionInfo"]


@dataclass(frozen=True, eq=False)
class PerceptionInfo:
    """What perception had to give up, frame by frame.

    Attributes:
        body: Name of the perceived body.
        fk: The forward kinematics inverted (``"paper"`` or ``"rigid"``).
        dof_names: (n,) the body's DOF names (columns of ``clipped`` and ``held``).
        segments: (k,) the perceived segments (columns of ``residual``), in body order.
        clipped: (T, n) True where a segment's direction was out of reach within its ranges
            and this DOF ended at its range limit.
        held: (T, n) True where the angle was undefined (theta at a pole, or a zero-length
            direction) and the previous frame's value was kept.
        residual: (T, k) angle [rad] between each wanted direction and the direction the
            perceived state gives under ``fk`` (0 up to rounding where nothing was clipped).
    """

    body: str
    fk: str
    dof_names: tuple[str, ...]
    segments: tuple[str, ...]
    clipped: np.ndarray
    held: np.ndarray
    residual: np.ndarray

    @property
    def frames(self) -> int:
        return int(self.clipped.shape[0])

    @property
    def clipped_frames(self) -> int:
        """Number of frames in which at least one DOF was clipped."""
        return int(np.count_nonzero(self.clipped.any(axis=1)))

    @property
    def clipped_dof_frames(self) -> int:
        """Number of (frame, DOF) pairs clipped."""
        return int(np.count_nonzero(self.clipped))

    @property
    def clipped_dofs(self) -> dict[str, int]:
        """``{DOF name: frames clipped}`` for every DOF clipped at least once."""
        counts = np.count_nonzero(self.clipped, axis=0)
        return {n: int(c) for n, c in zip(self.dof_names, counts) if c}

    @property
    def clipped_segments(self) -> dict[str, int]:
        """``{segment: frames in which its direction was out of reach}``."""
        out: dict[str, int] = {}
        for seg in self.segments:
            cols = [j for j, n in enumerate(self.dof_names) if n.partition(".")[0] == seg]
            c = int(np.count_nonzero(self.clipped[:, cols].any(axis=1))) if cols else 0
            if c:
                out[seg] = c
        return out

    @property
    def max_residual(self) -> float:
        """Largest angle error [rad] over all frames and segments."""
        return float(self.residual.max()) if self.residual.size else 0.0

    def summary(self) -> str:
        """One human-readable paragraph (degrees)."""
        head = (
            f"perceived {self.body} ({self.fk} FK), {self.frames} frames, "
            f"{len(self.segments)} segments: {self.clipped_frames} frames clipped "
            f"({self.clipped_dof_frames} frame-DOFs), "
            f"{int(np.count_nonzero(self.held))} frame-DOFs held, "
            f"max residual {math.degrees(self.max_residual):.3g} deg"
        )
        lines = [head]
        if self.residual.size:
            worst = self.residual.max(axis=0)
            for seg, c in self.clipped_segments.items():
                k = self.segments.index(seg)
                lines.append(
                    f"  {seg}: out of reach in {c} frames, up to "
                    f"{math.degrees(worst[k]):.3g} deg off"
                )
        return "\n".join(lines)


class Perception(NamedTuple):
    """States (T, n) [rad] of the perceived body and what perception gave up."""

    states: np.ndarray
    info: PerceptionInfo
