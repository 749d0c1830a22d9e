"""Whole motion datasets onto one robot: :func:`run_batch` (``bodymap batch``), its
:class:`BatchSpec` (robot, map, options), the engines (local processes, Ray) and the
index."""

from bodymap.batch.index import read_index, write_index
from bodymap.batch.runner import ENGINES, BatchResult, run_batch
from bodymap.batch.worker import BatchSpec

__all__ = ["ENGINES", "BatchResult", "BatchSpec", "read_index", "run_batch", "write_index"]
