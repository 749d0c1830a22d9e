"""The Ray engine: the same clips as Ray tasks on actors, each actor a
:class:`~bodymap.batch.worker.Worker` (its Retargeter set up once), on a local Ray started
here or a running cluster (``address``: ``auto``, ``ray://host:10001``, ``host:6379``).

Every node must have bodymap installed (the same version) and see the batch's clips and
output folder at the same paths (a shared file system). An actor that dies, or runs a clip
past the per-clip timeout, is ended and replaced; its clip is a failed row. Ray is an
optional dependency (``pip install "bodymap[ray]"``).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Iterable, Iterator
from typing import Any

from bodymap.batch.worker import BatchSpec, ClipTask, Worker, failed_row, one_line
from bodymap.errors import ConfigError

#: Seconds between two looks at the actors while none has answered.
_POLL = 5.0


def import_ray() -> Any:
    """The ``ray`` module, or a ConfigError that says how to install it."""
    try:
        import ray
    except ImportError:
        raise ConfigError("--engine ray: Ray is not installed; install it with "
                          "pip install \"bodymap[ray]\" (or pip install ray)") from None
    return ray


class _Actor:
    """The actor's class (made a Ray actor by :class:`RayEngine`)."""

    def __init__(self, spec: BatchSpec) -> None:
        self.worker = Worker(spec)

    def run(self, task: ClipTask) -> dict[str, Any]:
        return self.worker.run(task)


class RayEngine:
    """A pool of ``workers`` Ray actors (module doc).

    Args:
        spec: The batch's robot, map and options.
        workers: Number of actors (>= 1), one CPU each.
        timeout: Per-clip limit [s] (None: none).
        address: A running cluster's address; None: a local Ray with ``workers`` CPUs
            (or the one already started in this process).
    """

    def __init__(self, spec: BatchSpec, workers: int, timeout: float | None = None,
                 address: str | None = None) -> None:
        self.ray = import_ray()
        self.spec, self.workers, self.timeout, self.address = spec, max(1, int(workers)), \
            timeout, address
        self.replaced = 0
        self._started = False

    def _init(self) -> None:
        ray = self.ray
        if ray.is_initialized():
            return
        kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                              "configure_logging": False}
        try:
            if self.address:
                ray.init(address=self.address, **kw)
            else:
                ray.init(num_cpus=self.workers, **kw)
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise ConfigError(f"--address {self.address!r}: cannot join the Ray cluster: "
                              f"{one_line(e)}") from None
        self._started = True

    def rows(self, tasks: Iterable[ClipTask]) -> Iterator[dict[str, Any]]:
        """Run ``tasks``; yield each clip's row as it finishes (any order)."""
        todo = deque(tasks)
        if not todo:
            return
        self._init()
        ray = self.ray
        cls = ray.remote(num_cpus=1, max_restarts=0)(_Actor)
        idle = [cls.remote(self.spec) for _ in range(min(self.workers, len(todo)))]
        running: dict[Any, tuple[Any, ClipTask, float]] = {}
        try:
            while todo or running:
                while idle and todo:
                    actor, task = idle.pop(), todo.popleft()
                    running[actor.run.remote(task)] = (actor, task, time.monotonic())
                done, _ = ray.wait(list(running), num_returns=1, timeout=self._wait(running))
                for ref in done:
                    actor, task, t0 = running.pop(ref)
                    try:
                        yield ray.get(ref)
                        idle.append(actor)
                    except ray.exceptions.RayError as e:  # the actor died
                        yield failed_row(task, f"worker died ({type(e).__name__}) while "
                                         "running this clip; worker replaced",
                                         time.monotonic() - t0)
                        idle.append(self._replace(actor, cls))
                if self.timeout is not None:
                    now = time.monotonic()
                    for ref, (actor, task, t0) in list(running.items()):
                        if now - t0 > self.timeout:
                            del running[ref]
                            yield failed_row(task, f"timed out after {self.timeout:g} s "
                                             "(--timeout); worker replaced", now - t0)
                            idle.append(self._replace(actor, cls))
        finally:
            for actor, _, _ in running.values():
                ray.kill(actor)
            for actor in idle:
                ray.kill(actor)

    def _wait(self, running: dict[Any, tuple[Any, ClipTask, float]]) -> float:
        if self.timeout is None:
            return _POLL
        now = time.monotonic()
        left = min(self.timeout - (now - t0) for _, _, t0 in running.values())
        return max(0.0, min(left, _POLL))

    def _replace(self, actor: Any, cls: Any) -> Any:
        self.ray.kill(actor)
        self.replaced += 1
        return cls.remote(self.spec)

    def close(self) -> None:
        """Stop the local Ray this engine started (a cluster joined is left running)."""
        if self._started:
            self.ray.shutdown()
            self._started = False


__all__ = ["RayEngine", "import_ray"]
