"""What a batch worker does with one clip: retarget it with the worker's own
:class:`~bodymap.retarget.Retargeter` (built once per worker), write its run folder with the
batch's record (:data:`RECORD`: the key of its inputs and options, and its index row), and
return the row. Any error of the clip is a failed row, never an exception.

The row's figures are the summary's numeric values, by dotted name: ``metrics.*`` (the
induced metrics, the effect metrics where the map has effects), ``tracking.*``,
``joint_limits.*``, ``balance.*`` and whatever the run's ``quality`` section holds
(:mod:`bodymap.quality`: skating, penetration, floating feet, self-collision, jitter, ...).
"""

from __future__ import annotations

import json
import math
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bodymap.run.options import RunOptions, SubgoalOptions

#: The batch's record in each run folder (listed in its manifest like the run's own files).
RECORD = "batch.json"
#: What :data:`RECORD` says it is.
RECORD_FORMAT = "bodymap-batch-clip/1"
#: The columns every index row has, in order; the figures follow.
CORE_COLUMNS = ("clip", "run", "status", "error", "frames", "steps", "wall_s",
                "finished_clip", "fell")
#: The summary sections whose numeric values become figures: (column prefix, path).
FIGURE_SECTIONS = (("metrics", ("metrics",)), ("tracking", ("retarget", "tracking")),
                   ("joint_limits", ("retarget", "joint_limits")),
                   ("balance", ("retarget", "balance")),
                   ("quality", ("retarget", "quality")), ("quality", ("quality",)))


@dataclass(frozen=True)
class BatchSpec:
    """One batch's robot, map and options: the same for every clip (picklable; a worker
    builds its :class:`~bodymap.retarget.Retargeter` from it).

    Attributes:
        robot: A built-in rig, a named robot or a URDF path.
        mapping: A map file or ready-made map's name; None: the robot's own.
        options: The run options (:class:`~bodymap.run.options.RunOptions`).
        subgoals: Reactive (default) or a subgoal memory.
        settle: See :class:`~bodymap.retarget.Retargeter` (None: its default).
        bvh_up, bvh_forward: BVH axes (``bodymap retarget --bvh-up/--bvh-forward``).
        figures: Write each run folder's PNG figures.
        formats, links: Export files per run folder (:mod:`bodymap.exports`).
    """

    robot: str
    mapping: str | None = None
    options: RunOptions = field(default_factory=RunOptions)
    subgoals: SubgoalOptions = field(default_factory=SubgoalOptions)
    settle: float | None = None
    bvh_up: str = "y"
    bvh_forward: str | None = None
    figures: bool = False
    formats: tuple[str, ...] = ()
    links: tuple[str, ...] = ()

    def retargeter(self) -> Any:
        from bodymap.retarget.runner import Retargeter

        return Retargeter(self.robot, self.mapping, self.options, settle=self.settle)

    def describe(self) -> str:
        """Every choice that changes a run folder, as text (a part of each clip's key)."""
        return repr((self.robot, self.mapping, self.options, self.subgoals, self.settle,
                     self.bvh_up, self.bvh_forward, self.figures, self.formats, self.links))


@dataclass(frozen=True)
class ClipTask:
    """One clip of a batch: its position in the index, file, run folder and key."""

    index: int
    clip: str
    out: str
    run: str
    key: str


def failed_row(task: ClipTask, error: str, wall_s: float | None = None) -> dict[str, Any]:
    """The index row of a clip that did not run through."""
    return {"clip": task.clip, "run": task.run, "status": "failed",
            "error": " ".join(error.split()) or "failed", "frames": None, "steps": None,
            "wall_s": wall_s, "finished_clip": None, "fell": None}


def _figures(d: Any, prefix: str, out: dict[str, Any]) -> None:
    """The numeric leaves of ``d`` (bools, ints, floats, None) into ``out`` by dotted name."""
    if isinstance(d, Mapping):
        for k, v in d.items():
            _figures(v, f"{prefix}.{k}", out)
    elif d is None or isinstance(d, (bool, int, float)):
        out[prefix] = None if isinstance(d, float) and not math.isfinite(d) else d


def summary_row(task: ClipTask, summary: Mapping[str, Any], wall_s: float) -> dict[str, Any]:
    """The index row of a clip that ran (module doc)."""
    s = summary.get("retarget", {})
    row: dict[str, Any] = {
        "clip": task.clip, "run": task.run, "status": "done", "error": "",
        "frames": s.get("clip_frames"), "steps": summary.get("steps"), "wall_s": wall_s,
        "finished_clip": s.get("finished_clip"), "fell": s.get("balance", {}).get("fell")}
    for prefix, path in FIGURE_SECTIONS:
        d: Any = summary
        for key in path:
            d = d.get(key) if isinstance(d, Mapping) else None
        if isinstance(d, Mapping):
            _figures(d, prefix, row)
    row.pop("balance.fell", None)  # the core column
    return row


def one_line(e: BaseException) -> str:
    from bodymap.errors import BodymapError

    text = " ".join(str(e).split())
    return text if isinstance(e, BodymapError) and text else f"{type(e).__name__}: {text}"


class Worker:
    """A batch worker's state: its :class:`~bodymap.retarget.Retargeter` (the robot, map and
    controllers set up once), and :meth:`run` per clip."""

    def __init__(self, spec: BatchSpec, retargeter: Any = None) -> None:
        self.spec = spec
        self.retargeter = retargeter if retargeter is not None else spec.retargeter()

    def run(self, task: ClipTask) -> dict[str, Any]:
        """Retarget ``task``'s clip and write its run folder; the index row (a failed row
        for any error)."""
        t0 = time.perf_counter()
        try:
            return self._run(task, t0)
        except Exception as e:  # noqa: BLE001 - a bad clip is a failed row, whatever it raised
            where = ""
            if not isinstance(e, _expected()) and e.__traceback__ is not None:
                tb = traceback.extract_tb(e.__traceback__)[-1]
                where = f" (at {Path(tb.filename).name}:{tb.lineno})"
            return failed_row(task, one_line(e) + where, time.perf_counter() - t0)

    def _run(self, task: ClipTask, t0: float) -> dict[str, Any]:
        from bodymap.exports.motion import check_links
        from bodymap.fileio import check_output_folder, strict_json
        from bodymap.run.factory import make_subgoals

        spec = self.spec
        check_output_folder(task.out)
        check_links(self.retargeter.imitator.model, spec.links)
        r = self.retargeter.run(task.clip, make_subgoals(spec.subgoals), figures=False,
                                bvh_up=spec.bvh_up, bvh_forward=spec.bvh_forward)
        row = summary_row(task, r.summary, time.perf_counter() - t0)
        record = {"format": RECORD_FORMAT, "key": task.key, "clip": task.clip, "row": row}
        r.write(task.out, figures=spec.figures, formats=spec.formats, links=spec.links,
                files={RECORD: strict_json(record, indent=1) + "\n"})
        return row


def _expected() -> tuple[type[BaseException], ...]:
    from bodymap.errors import BodymapError

    return (BodymapError, OSError)


def read_record(folder: Path, key: str) -> dict[str, Any] | None:
    """The index row a complete run folder of ``key`` recorded; None if the folder is not
    complete (no manifest listing the record, a listed file missing) or its key differs."""
    from bodymap.fileio import MANIFEST

    try:
        manifest = json.loads((folder / MANIFEST).read_text())
        record = json.loads((folder / RECORD).read_text())
    except (OSError, ValueError):
        return None
    files = manifest.get("files") if isinstance(manifest, dict) else None
    if not (isinstance(files, list) and RECORD in files and isinstance(record, dict)
            and record.get("format") == RECORD_FORMAT and record.get("key") == key
            and isinstance(record.get("row"), dict)):
        return None
    if not all(isinstance(f, str) and (folder / f).is_file() for f in files):
        return None
    return record["row"]


def columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The index's columns: :data:`CORE_COLUMNS`, then every figure any row has (in the
    order of :data:`FIGURE_SECTIONS`, then first seen)."""
    seen: dict[str, None] = dict.fromkeys(CORE_COLUMNS)
    for row in rows:
        seen.update(dict.fromkeys(row))
    order = {p: i for i, (p, _) in enumerate(FIGURE_SECTIONS)}
    rest = [c for c in seen if c not in CORE_COLUMNS]
    rest.sort(key=lambda c: order.get(c.split(".")[0], len(order)))  # stable within a section
    return [*CORE_COLUMNS, *rest]


__all__ = ["CORE_COLUMNS", "RECORD", "BatchSpec", "ClipTask", "Worker", "columns",
           "failed_row", "read_record", "summary_row"]
