"""``report.html`` of a run folder: written with the run, or rebuilt from the folder's files.

:func:`write_view` writes it from a :class:`~bodymap.run.recorder.RunResult` (the models in
hand); :func:`view_folder` rebuilds it from ``trace.npz``, ``summary.json`` and, for a
retarget, ``motion.json`` (the models named by the summary: the built-in bodies, or the
retarget's robot and its URDF).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.errors import ConfigError
from bodymap.fileio import write_text

__all__ = ["REPORT_FILE", "models_from_summary", "view_folder", "write_view"]

#: The replay page's file name in a run folder.
REPORT_FILE = "report.html"


def write_view(folder: str | os.PathLike[str], arrays: dict[str, np.ndarray],
               summary: dict[str, Any], demonstrator: Any, imitator: Any, fk: str = "paper",
               base: np.ndarray | None = None) -> Path:
    """Write ``folder/report.html`` for a run (:mod:`bodymap.view.page`); returns its path.

    Args:
        base: (K, 7) base poses, quaternion xyzw, where the trace observed none (a
            retarget's standing robot).
    """
    from bodymap.view.page import render_page
    from bodymap.view.scene import build_scene

    scene = build_scene(arrays, summary, demonstrator, imitator, fk, base)
    t = np.asarray(arrays.get("t", np.arange(len(arrays["imitator_state"])) * scene.dt), float)
    out = Path(folder) / REPORT_FILE
    write_text(out, render_page(scene, summary, t[scene.rows]))
    return out


def models_from_summary(summary: dict[str, Any]) -> tuple[Any, Any]:
    """``(demonstrator, imitator)`` models of a run from its summary.

    Raises:
        ConfigError: the summary names no imitator that can be loaded.
    """
    from bodymap.bodies import BUILTIN_BODIES, get_body

    demo_name = summary.get("demonstrator")
    demonstrator = get_body(demo_name) if demo_name in BUILTIN_BODIES else None
    robot = (summary.get("retarget") or {}).get("robot") or {}
    if robot:
        from bodymap.robots import load_imitator

        floating = bool(robot.get("floating_base"))
        spec = robot.get("name") if robot.get("kind") in ("named", "rig") else robot.get("urdf")
        return demonstrator, load_imitator(spec, free_base=floating).model
    name = summary.get("imitator")
    if name in BUILTIN_BODIES:
        return demonstrator, get_body(name)
    raise ConfigError(f"summary names imitator {name!r}; expected a built-in body "
                      f"({', '.join(BUILTIN_BODIES)}) or a retarget's robot")


def view_folder(folder: str | os.PathLike[str], rebuild: bool = False) -> Path:
    """The run folder's ``report.html``, written from its files if absent (or ``rebuild``).

    Raises:
        ConfigError: not a run folder (no ``trace.npz`` or ``summary.json``).
    """
    import json

    from bodymap.view.scene import base_from_motion

    d = Path(folder)
    out = d / REPORT_FILE
    if out.exists() and (not rebuild or not (d / "trace.npz").is_file()):
        return out  # a run's page, or the index page of a demo or compare folder
    missing = [n for n in ("trace.npz", "summary.json") if not (d / n).is_file()]
    if missing:
        raise ConfigError(f"{d} is not a run folder: no {' or '.join(missing)} (expected the "
                          "folder a `bodymap run` or `bodymap retarget` wrote)")
    with np.load(d / "trace.npz") as z:  # as bodymap.run.recorder.load_trace reads it
        arrays = {k: z[k] for k in z.files}
    summary = json.loads((d / "summary.json").read_text())
    demonstrator, imitator = models_from_summary(summary)
    return write_view(d, arrays, summary, demonstrator, imitator,
                      str(summary.get("fk") or "paper"), base_from_motion(d))
