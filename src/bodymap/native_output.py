"""What native (C/C++) libraries print, held back from the user's terminal.

PyBullet prints a banner when imported and model warnings when loading a URDF, and
Pinocchio's URDF parser prints its reasons, straight to the process's file descriptors 1 and
2, past ``sys.stdout``/``sys.stderr``. :func:`quiet_native_output` holds that text back and
hands it to the caller (to log, or to quote in an error).
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["quiet_native_output"]


def _c_flush() -> None:
    """Flush C's stdio buffers (``fflush(NULL)``): text printed by C code into a pipe sits
    there until then, and would reach the restored descriptor later."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):  # no C library to reach (not POSIX)
        pass


@contextmanager
def quiet_native_output() -> Iterator[list[str]]:
    """Hold back what C code writes to file descriptors 1 and 2 during the block.

    Inside this block both descriptors
    point to a temporary file; at the end C's buffers are flushed, the descriptors restored
    and the text held back appended to the yielded list (to log, or to quote in an error).
    Python's own streams are flushed first, so that nothing printed before is lost. Used at
    set-up only (import, connect, loadURDF), never per step; process-wide while active.
    """
    said: list[str] = []
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    try:
        saved = (os.dup(1), os.dup(2))
    except OSError:  # no descriptors to redirect (closed): nothing would reach a terminal
        yield said
        return
    try:
        with tempfile.TemporaryFile() as tmp:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            try:
                yield said
            finally:
                _c_flush()
                for stream in (sys.stdout, sys.stderr):
                    try:
                        stream.flush()
                    except (AttributeError, OSError, ValueError):
                        pass
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
                tmp.seek(0)
                said.append(tmp.read().decode(errors="replace"))
    finally:
        os.close(saved[0])
        os.close(saved[1])
