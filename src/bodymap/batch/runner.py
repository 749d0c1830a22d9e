"""One batch: find the clips, skip those whose run folder is complete for the same inputs
and options (resume), run the others on an engine (local processes or Ray), show progress,
and write the index (``DIR/index.csv``, ``DIR/index.parquet`` with pyarrow) as rows come in
and at the end; rows stay in the clips' order whatever order they finish in."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from glob import escape as glob_escape
from pathlib import Path
from typing import Any

from bodymap.batch.index import INDEX_CSV, write_index
from bodymap.batch.inputs import batch_salt, clip_key, find_clips, run_names
from bodymap.batch.worker import BatchSpec, ClipTask, read_record
from bodymap.errors import ConfigError

#: Engines by name.
ENGINES = ("local", "ray")
#: Seconds between two writes of the index while a batch runs.
INDEX_EVERY = 10.0


@dataclass
class BatchResult:
    """What a batch did.

    Attributes:
        rows: One index row per clip, in the clips' order.
        skipped: How many clips were complete already (their rows read from their folders).
        replaced: Workers replaced (died or timed out).
        wall_s: The batch's wall time [s].
        index: The index files written.
    """

    rows: list[dict[str, Any]]
    skipped: int
    replaced: int
    wall_s: float
    index: list[Path]

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] != "done"]


class _Progress:
    """A tqdm bar on stderr (clips, frames/s, ETA); nothing when quiet, failures only."""

    def __init__(self, total: int, done: int, quiet: bool) -> None:
        self.quiet, self.frames, self.t0 = quiet, 0, time.monotonic()
        self.bar = None
        if not quiet:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                tqdm.monitor_interval = 0  # no monitor thread: workers may be forked later
                self.bar = tqdm(total=total, initial=done, unit="clip", file=sys.stderr,
                                dynamic_ncols=True, smoothing=0.1)

    def update(self, row: dict[str, Any]) -> None:
        if row["status"] != "done":
            msg = f"bodymap: batch: {row['run']} failed: {row['error']}"
            if self.bar is not None:
                self.bar.write(msg, file=sys.stderr)
            else:
                print(msg, file=sys.stderr)
        self.frames += int(row.get("frames") or 0)
        if self.bar is not None:
            rate = self.frames / max(time.monotonic() - self.t0, 1e-9)
            self.bar.set_postfix_str(f"{rate:,.0f} frames/s", refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _engine(spec: BatchSpec, engine: str, workers: int, timeout: float | None,
            address: str | None, retargeter: Any) -> Any:
    if engine == "local":
        if address is not None:
            raise ConfigError(f"--address {address!r} applies to --engine ray only")
        from bodymap.batch.local import LocalEngine

        return LocalEngine(spec, workers, timeout, retargeter)
    if engine == "ray":
        from bodymap.batch.ray_engine import RayEngine

        return RayEngine(spec, workers, timeout, address)
    raise ConfigError(f"--engine {engine!r}: expected one of {', '.join(ENGINES)}")


def run_batch(motions: Sequence[str | os.PathLike[str]], spec: BatchSpec,
              out: str | os.PathLike[str], *, workers: int | None = None,
              engine: str = "local", timeout: float | None = None, address: str | None = None,
              quiet: bool = True, redo: bool = False) -> BatchResult:
    """Retarget every clip of ``motions`` onto ``spec``'s robot, one run folder each under
    ``out``, and write the index (module doc).

    Args:
        motions: Files, folders (searched recursively) and glob patterns.
        spec: Robot, map and options, the same for every clip.
        out: The batch's folder.
        workers: Processes or actors (default: the CPUs this process may use).
        engine: ``"local"`` or ``"ray"``.
        timeout: Per-clip limit [s] (None: none).
        address: Ray only: a running cluster's address.
        quiet: No progress bar (failures are still printed).
        redo: Run every clip, complete or not.

    Raises:
        ConfigError, UnknownNameError, CorrespondenceError, RobotLoadError: bad inputs,
            before any clip runs.
    """
    from bodymap.batch.local import cpu_count
    from bodymap.fileio import check_output_folder, make_folder

    t0 = time.perf_counter()
    if timeout is not None and not timeout > 0:
        raise ConfigError(f"--timeout {timeout!r}: expected a time > 0 [s]")
    n_workers = cpu_count() if workers is None else int(workers)
    if n_workers < 1:
        raise ConfigError(f"--workers {workers!r}: expected an integer >= 1")
    check_output_folder(out)
    clips = find_clips(motions)
    retargeter = spec.retargeter()  # every input checked once, before anything runs
    eng = _engine(spec, engine, n_workers, timeout, address, retargeter)
    folder = make_folder(out)
    salt = batch_salt(spec.describe(), retargeter)
    rows: list[dict[str, Any] | None] = [None] * len(clips)
    tasks = []
    for i, (clip, name) in enumerate(zip(clips, run_names(clips))):
        task = ClipTask(i, str(clip), str(folder / name), name, clip_key(clip, salt))
        row = None if redo else read_record(folder / name, task.key)
        if row is None:
            tasks.append(task)
            _remove_staging(folder, name)
        else:
            rows[i] = row
    skipped = len(clips) - len(tasks)
    progress = _Progress(len(clips), skipped, quiet)
    last = time.monotonic()
    try:
        by_run = {t.run: t.index for t in tasks}
        for row in eng.rows(tasks):
            rows[by_run[row["run"]]] = row
            progress.update(row)
            if time.monotonic() - last > INDEX_EVERY:
                write_index(folder, _so_far(rows, clips))
                last = time.monotonic()
    finally:
        progress.close()
        close = getattr(eng, "close", None)
        if close is not None:
            close()
        if any(r is None for r in rows):  # interrupted: the index of what is done
            write_index(folder, _so_far(rows, clips))
    index = write_index(folder, rows)  # type: ignore[arg-type]
    return BatchResult(rows, skipped, eng.replaced, time.perf_counter() - t0,  # type: ignore[arg-type]
                       index)


def _remove_staging(folder: Path, name: str) -> None:
    """Remove what a killed batch left of a run folder it was staging (``.NAME.partial-*``,
    :func:`bodymap.fileio.run_folder`): the clip is run again."""
    import shutil

    for p in folder.glob(f".{glob_escape(name)}.partial-*"):
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)


def _so_far(rows: list[dict[str, Any] | None], clips: Sequence[Path]) -> list[dict[str, Any]]:
    from bodymap.batch.worker import failed_row

    names = run_names(clips)
    return [r if r is not None else {**failed_row(ClipTask(i, str(c), "", names[i], ""), "not "
                                                  "run yet"), "status": "pending"}
            for i, (r, c) in enumerate(zip(rows, clips))]


__all__ = ["ENGINES", "INDEX_CSV", "BatchResult", "run_batch"]
