"""The names of the run loop's former home, kept for existing imports.

The loop is :mod:`bodymap.run.session`; what it records, :mod:`bodymap.run.recorder`.
"""

from __future__ import annotations

from bodymap.run.recorder import RunResult, load_trace, read_summary
from bodymap.run.session import Controller, World, run_imitation

__all__ = ["Controller", "RunResult", "World", "load_trace", "read_summary", "run_imitation"]
