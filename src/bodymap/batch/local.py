"""The local engine: a pool of worker processes, each with its own
:class:`~bodymap.batch.worker.Worker` (one :class:`~bodymap.retarget.Retargeter`, so the
robot is set up once per worker), one clip at a time per worker over a pipe.

The pool watches each worker: one that dies (a crash in a native library, killed) or runs a
clip past the per-clip timeout is ended and replaced by a new one, and its clip is a failed
row; the others go on. Workers are forked where the system can (they inherit the set-up
Retargeter, nothing to build again), spawned elsewhere. A worker whose parent is gone ends
at its next clip (its pipe closes).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
from collections import deque
from collections.abc import Iterable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any

from bodymap.batch.worker import BatchSpec, ClipTask, Worker, failed_row

#: Seconds between two looks at the workers while none has answered (a dead or late one).
_POLL = 0.5


def _serve(conn: Connection, spec: BatchSpec, retargeter: Any) -> None:
    """A worker process: clips in, rows out, until the pipe closes or says None."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent ends the pool on Ctrl-C
    worker = Worker(spec, retargeter)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        conn.send(worker.run(task))


class _Slot:
    """One worker process and the clip it is running."""

    def __init__(self, ctx: Any, spec: BatchSpec, retargeter: Any) -> None:
        self.conn, child = ctx.Pipe()
        # a forked worker inherits the parent's Retargeter; a spawned one builds its own
        inherit = retargeter if ctx.get_start_method() == "fork" else None
        self.proc = ctx.Process(target=_serve, args=(child, spec, inherit), daemon=True)
        self.proc.start()
        child.close()
        self.task: ClipTask | None = None
        self.started = 0.0

    def give(self, task: ClipTask) -> None:
        self.task, self.started = task, time.monotonic()
        try:
            self.conn.send(task)
        except OSError:
            pass  # the worker is gone: the next look finds it dead

    def end(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()


def _death(proc: Any) -> str:
    code = proc.exitcode
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit status {code}"


class LocalEngine:
    """A process pool of ``workers`` (module doc).

    Args:
        spec: The batch's robot, map and options.
        workers: Number of worker processes (>= 1).
        timeout: Per-clip limit [s] (None: none); a clip past it fails, its worker replaced.
        retargeter: The parent's Retargeter for ``spec`` (forked workers inherit it).
        start_method: ``"fork"``, ``"spawn"`` or ``"forkserver"``; default fork where the
            system has it.
    """

    def __init__(self, spec: BatchSpec, workers: int, timeout: float | None = None,
                 retargeter: Any = None, start_method: str | None = None) -> None:
        methods = mp.get_all_start_methods()
        self.ctx = mp.get_context(start_method or ("fork" if "fork" in methods else "spawn"))
        self.spec, self.workers, self.timeout = spec, max(1, int(workers)), timeout
        self.retargeter = retargeter
        self.replaced = 0

    def rows(self, tasks: Iterable[ClipTask]) -> Iterator[dict[str, Any]]:
        """Run ``tasks``; yield each clip's row as it finishes (any order)."""
        todo = deque(tasks)
        if not todo:
            return
        n = min(self.workers, len(todo))
        slots = [_Slot(self.ctx, self.spec, self.retargeter) for _ in range(n)]
        try:
            while todo or any(s.task for s in slots):
                for s in slots:
                    if s.task is None and todo:
                        s.give(todo.popleft())
                busy = [s for s in slots if s.task is not None]
                wait([x for s in busy for x in (s.conn, s.proc.sentinel)],
                     timeout=self._wait_time(busy))
                for i, s in enumerate(slots):
                    if s.task is None:
                        continue
                    row = self._look(s)
                    if row is not None:
                        yield row
                        if s.task is not None:  # the worker was lost: a new one in its place
                            s.task = None
                            slots[i] = self._replace(s, bool(todo))
        finally:
            for s in slots:
                s.end()

    def _wait_time(self, busy: list[_Slot]) -> float:
        if self.timeout is None:
            return _POLL * 10
        left = min(self.timeout - (time.monotonic() - s.started) for s in busy)
        return max(0.0, min(left, _POLL * 10))

    def _look(self, s: _Slot) -> dict[str, Any] | None:
        """The slot's row if it has one: its answer (task cleared), or a failed row for a
        worker that died or overran (task kept: the caller replaces the worker)."""
        task = s.task
        assert task is not None
        if s.conn.poll():
            try:
                row = s.conn.recv()
            except (EOFError, OSError):
                row = None
            if row is not None:
                s.task = None
                return row
        elapsed = time.monotonic() - s.started
        if not s.proc.is_alive():
            s.proc.join(1)
            return failed_row(task, f"worker process died ({_death(s.proc)}) while running "
                              "this clip; worker replaced", elapsed)
        if self.timeout is not None and elapsed > self.timeout:
            return failed_row(task, f"timed out after {self.timeout:g} s (--timeout); worker "
                              "replaced", elapsed)
        return None

    def _replace(self, s: _Slot, needed: bool) -> _Slot:
        s.end()
        self.replaced += 1
        return _Slot(self.ctx, self.spec, self.retargeter) if needed else s


def cpu_count() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


__all__ = ["LocalEngine", "cpu_count"]
