"""The compiler switch shared by bodymap's kernel modules (numba; compiled on first use,
cached on disk).

Every module of compiled inner loops (:mod:`bodymap.control._kernels`,
:mod:`bodymap.balance._geometry_kernels`, :mod:`bodymap.balance._feet_kernels`) decorates
its functions with :func:`kernel`: plain loops over float64 arrays, compiled by numba with
its on-disk cache.

``BODYMAP_NO_JIT=1`` in the environment runs the same functions as plain Python (slow;
for debugging and for checking the compiled ones against their source).

The first compile after an install (numba reports no compile when it loads a kernel from
its cache) says so once on stderr, whichever kernel module compiles first.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

__all__ = ["NO_JIT", "kernel"]

#: True when ``BODYMAP_NO_JIT`` is set: the kernels run as plain Python.
NO_JIT = bool(os.environ.get("BODYMAP_NO_JIT"))

_MODULES: set[str] = set()  # the modules whose kernels the first-compile notice is about

if NO_JIT:
    def kernel(fn: Callable[..., Any]) -> Callable[..., Any]:
        """The function itself (``BODYMAP_NO_JIT`` is set)."""
        return fn
else:
    import numba
    from numba.core import event as _event

    _njit = numba.njit(cache=True, nogil=True)

    def kernel(fn: Callable[..., Any]) -> Callable[..., Any]:
        """``fn`` compiled by numba (nopython, cached on disk, without the GIL)."""
        _MODULES.add(fn.__module__)
        return _njit(fn)

    class _FirstCompile(_event.Listener):  # type: ignore[misc]
        """Says once, on stderr, that the kernels are being compiled (numba reports no
        compile when it loads them from its cache: the first run after an install only)."""

        said = False

        def on_start(self, ev: Any) -> None:
            fn = getattr(ev.data.get("dispatcher"), "py_func", None)
            if not _FirstCompile.said and getattr(fn, "__module__", None) in _MODULES:
                _FirstCompile.said = True
                sys.stderr.write("bodymap: compiling the QP step's kernels (once after an "
                                 "install, 20-30 s; cached for later runs)\n")

        def on_end(self, ev: Any) -> None:
            pass

    _event.register("numba:compile", _FirstCompile())
