"""Filming a world that has no pictures (the kinematic world): its poses replayed in PyBullet.

:class:`FilmedWorld` passes a run's ``reset``/``apply`` on to the world it wraps and keeps each
step's poses; when the run finishes it replays them in PyBullet DIRECT (a
:class:`~bodymap.sim.rig.PyBulletRig` posed frame by frame, no physics step) and films that
with :class:`~bodymap.sim.video.VideoRecorder`: the same camera, views and files as a
PyBullet run's video.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from bodymap.sim.video import check_video_target

__all__ = ["FilmedWorld"]
class FilmedWorld:
    """A world without pictures (the kinematic world), filmed from the poses it went through.

    It passes ``reset``/``apply`` on to ``world`` and keeps each step's poses (``on_step``:
    the imitator's state, its base pose, the demonstrator's state); :meth:`finish` replays
    them in PyBullet DIRECT, one frame per pose (at most 30 frames per second of the run),
    the demonstrator's ghost beside the robot, and writes the video. The file name is checked
    when the world is made, so a bad one fails before the run.

    Args:
        world: The world run (a :class:`~bodymap.sim.kinematic.KinematicWorld`).
        path: The video file (``.gif`` or ``.mp4``).
        rig: Keyword arguments of :class:`~bodymap.sim.rig.PyBulletRig` (the URDF, DOF
            names, base, ghost, size and view of the video, ``control_dt``).
    """

    def __init__(self, world: Any, path: str | os.PathLike[str], **rig: Any) -> None:
        self.world = world
        self.path = check_video_target(path)
        self._rig = rig
        self._rows: list[tuple[np.ndarray, np.ndarray | None, np.ndarray]] = []

    def __getattr__(self, name: str) -> Any:  # name, physics, dt, velocity, state, base ...
        return getattr(self.world, name)

    def reset(self, state: np.ndarray) -> Any:
        self._rows.clear()
        return self.world.reset(state)

    def apply(self, command: np.ndarray, base: np.ndarray | None = None) -> Any:
        return self.world.apply(command, base)

    def on_step(self, k: int, demonstrator_state: np.ndarray, imitator_state: np.ndarray) -> None:
        """Keep step ``k``'s poses (the world's state and base now, the demonstrator's)."""
        base = getattr(self.world, "base", None)
        self._rows.append((np.array(imitator_state, dtype=float),
                           None if base is None else np.array(base, dtype=float),
                           np.array(demonstrator_state, dtype=float)))

    def finish(self) -> dict[str, Any]:
        """Replay the kept poses in PyBullet DIRECT and write the video; what was written."""
        from bodymap.sim.rig import PyBulletRig

        rig_kw = dict(self._rig)
        dt = float(rig_kw["control_dt"])
        every = max(1, round(1.0 / (30.0 * dt)))
        rig_kw.setdefault("settle_time", 0.0)  # a replay: the poses as recorded, no physics
        rig_kw.setdefault("physics_hz", 1.0 / dt)  # never stepped: any rate the step divides
        rig = PyBulletRig(video=self.path, video_every=every, **rig_kw)
        try:
            for k, (state, base, demo) in enumerate(self._rows):
                rig.pose(state, base)
                rig.on_step(k, demo, state)
            info = rig.finish()
        finally:
            rig.close()
        return {"video": info.get("video"), "video_frames": info.get("video_frames", 0),
                "video_source": "the run's poses replayed in PyBullet DIRECT (no physics)"}

    def close(self) -> None:
        self.world.close()
