"""Offscreen video of a PyBullet world: TinyRenderer frames to an animated GIF or an MP4.

TinyRenderer (``p.ER_TINY_RENDERER``) is PyBullet's software rasteriser and needs no display.
GIFs are written with Pillow (which comes with matplotlib); MP4 needs ``imageio`` with its
ffmpeg plugin (``pip install 'bodymap[video]'``: imageio and imageio-ffmpeg), imported only
when asked for. The file is written once, atomically, when the recorder closes without an
error: an interrupted or failed run leaves no file that looks complete.

The camera looks at a target from one of :data:`VIEWS` (``front`` by default); with
``follow`` it moves with the robot's base, so a walking robot stays in the middle of the
frame with its demonstrator's ghost beside it. :class:`bodymap.sim.film.FilmedWorld` films
a world that has no pictures (the kinematic world) from the poses it went through.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bodymap.errors import ConfigError
from bodymap.fileio import atomic_open, atomic_path
from bodymap.sim.pybullet_world import p

if TYPE_CHECKING:
    from bodymap.sim.pybullet_world import PyBulletWorld

__all__ = ["DEFAULT_VIDEO_SIZE", "VIEWS", "VideoRecorder", "check_video_target",
           "parse_video_size", "render_frame"]

#: Camera angles (yaw, pitch) [deg] of the named views, PyBullet's convention (z up): the
#: robot faces +x, its demonstrator's ghost stands at its left (+y).
VIEWS: dict[str, tuple[float, float]] = {
    "front": (90.0, -12.0),  # facing the robot, the ghost on the right of the picture
    "side": (0.0, -12.0),  # from the robot's right
    "iso": (50.0, -25.0),  # in front, to the robot's right, from above
    "back": (-90.0, -12.0),
    "top": (90.0, -75.0),
}

#: Default ``(width, height)`` of a video [px].
DEFAULT_VIDEO_SIZE = (480, 360)


def parse_video_size(text: str) -> tuple[int, int]:
    """``"WxH"`` as ``(width, height)`` [px], each 8 to 4096.

    Raises:
        ConfigError: not of that form or out of range.
    """
    parts = str(text).lower().split("x")
    try:
        w, h = (int(x) for x in parts)
    except ValueError:
        raise ConfigError(f"--video-size {text!r}: expected WIDTHxHEIGHT in pixels, such as "
                          "640x480") from None
    if not (8 <= w <= 4096 and 8 <= h <= 4096):
        raise ConfigError(f"--video-size {text!r}: expected each side in 8..4096 px")
    return w, h


def check_video_target(path: str | os.PathLike[str]) -> Path:
    """The checks a video file passes before a run: a ``.gif`` or ``.mp4`` name, and for MP4
    imageio with its ffmpeg plugin installed.

    Raises:
        ConfigError: another extension, or MP4 without imageio / imageio-ffmpeg.
    """
    out = Path(path)
    kind = out.suffix.lower()
    if kind not in (".gif", ".mp4"):
        raise ConfigError(f"video file {out} must end in .gif or .mp4")
    if kind == ".mp4":
        try:
            import imageio  # noqa: F401
        except ImportError as exc:
            raise ConfigError("MP4 output needs imageio with ffmpeg: pip install "
                              "'bodymap[video]' (imageio, imageio-ffmpeg), or write a .gif"
                              ) from exc
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError as exc:
            raise ConfigError("MP4 output needs imageio's ffmpeg plugin: pip install "
                              "imageio-ffmpeg (or write a .gif)") from exc
    return out


def render_frame(world: PyBulletWorld, size: tuple[int, int] = (320, 240),
                 target: Sequence[float] = (0.0, 0.0, 0.3), distance: float = 1.5,
                 yaw: float = 45.0, pitch: float = -25.0, fov: float = 60.0) -> np.ndarray:
    """One RGB frame (height, width, 3) uint8 from a camera orbiting ``target``.

    Args:
        size: ``(width, height)`` [px].
        target: Point looked at, (3,) [m].
        distance: Camera distance from ``target`` [m].
        yaw, pitch: Camera angles [deg] (PyBullet's convention, z up).
        fov: Vertical field of view [deg].
    """
    w, h = int(size[0]), int(size[1])
    cid = world.client_id
    view = p.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0.0, 2,
                                               physicsClientId=cid)
    proj = p.computeProjectionMatrixFOV(fov, w / h, 0.01, 100.0, physicsClientId=cid)
    img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid)
    rgba = np.asarray(img[2], dtype=np.uint8).reshape(h, w, 4)
    return rgba[:, :, :3].copy()


class VideoRecorder:
    """Capture a frame every ``every`` control steps; write the video when closed.

    Use as a context manager and call :meth:`step` once per control step::

        with VideoRecorder(world, "run.gif", fps=15) as video:
            for _ in range(n):
                world.apply(targets)
                video.step()

    Args:
        world: The world to film.
        path: Output file; ``.gif`` (Pillow) or ``.mp4`` (imageio + ffmpeg).
        fps: Frames per second of the video; default ``world.control_hz / every``.
        size: ``(width, height)`` [px].
        target: Point looked at (3,) [m]; None follows the rig's base.
        distance, yaw, pitch: Camera placement, [m] and [deg].
        follow: Move ``target`` with the base: by the base's horizontal displacement since
            the first frame (the framing of the robot and its ghost kept).
        every: Capture every k-th control step; default ``round(world.control_hz / fps)``
            (real-time playback), or 1 when ``fps`` is not given either.

    Raises:
        ConfigError: unknown extension, bad sizes or rates, MP4 without imageio.
    """

    def __init__(self, world: PyBulletWorld, path: str | os.PathLike[str], fps: float | None = None,
                 size: tuple[int, int] = (320, 240), target: Sequence[float] | None = None,
                 distance: float = 1.5, yaw: float = 45.0, pitch: float = -25.0,
                 every: int | None = None, follow: bool = False) -> None:
        self.world = world
        self.path = check_video_target(path)
        self.kind = self.path.suffix.lower()
        self.follow = bool(follow)
        self._origin: np.ndarray | None = None
        if len(size) != 2 or min(size) < 8:
            raise ConfigError(f"size must be (width, height) >= 8 px, got {size}")
        if every is None:
            every = max(1, round(world.control_hz / fps)) if fps else 1
        if every < 1:
            raise ConfigError(f"every must be >= 1, got {every}")
        self.every = int(every)
        self.fps = float(fps) if fps else world.control_hz / self.every
        if self.fps <= 0:
            raise ConfigError(f"fps must be > 0, got {fps}")
        self.size = (int(size[0]), int(size[1]))
        self.target = None if target is None else tuple(float(x) for x in target)
        self.distance, self.yaw, self.pitch = float(distance), float(yaw), float(pitch)
        self.frames: list[np.ndarray] = []
        self._count = 0
        self._done = False

    def capture(self) -> np.ndarray:
        """Render and keep one frame now; returns it, (height, width, 3) uint8."""
        if self.target is None:
            pos, _ = self.world.base_pose()
            target = (pos[0], pos[1], max(pos[2], 0.2))
        elif self.follow:
            pos = np.asarray(self.world.base_pose()[0], dtype=float)
            if self._origin is None:
                self._origin = pos
            d = pos - self._origin
            target = (self.target[0] + d[0], self.target[1] + d[1], self.target[2])
        else:
            target = self.target
        frame = render_frame(self.world, self.size, target, self.distance, self.yaw, self.pitch)
        self.frames.append(frame)
        return frame

    def step(self) -> None:
        """Count one control step; capture a frame on every ``every``-th (the first included)."""
        if self._count % self.every == 0:
            self.capture()
        self._count += 1

    def close(self) -> None:
        """Write the frames to :attr:`path` atomically (nothing is written for no frames)."""
        if self._done:
            return
        self._done = True
        if not self.frames:
            return
        if self.kind == ".gif":
            self._write_gif()
        else:
            self._write_mp4()

    def discard(self) -> None:
        """Drop the frames; :meth:`close` then writes nothing."""
        self.frames.clear()
        self._done = True

    def _write_gif(self) -> None:
        from PIL import Image

        images = [Image.fromarray(f) for f in self.frames]
        duration = max(20, round(1000.0 / self.fps))  # [ms]; browsers floor < 20 ms
        with atomic_open(self.path, "wb") as fh:
            images[0].save(fh, format="GIF", save_all=True, append_images=images[1:],
                           duration=duration, loop=0)

    def _write_mp4(self) -> None:
        import imageio.v2 as imageio

        with atomic_path(self.path, suffix=".mp4") as tmp, \
                imageio.get_writer(tmp, fps=self.fps, macro_block_size=1) as writer:
            for f in self.frames:
                writer.append_data(f)

    def __enter__(self) -> VideoRecorder:  # noqa: PYI034 (typing.Self needs 3.11)
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *rest: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()  # a failed run leaves no video that looks complete

    def __len__(self) -> int:
        return len(self.frames)

