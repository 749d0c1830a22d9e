"""Atomic file writing (a file either appears complete or not at all), and reading a file
once per version (:func:`parsed`)."""

from __future__ import annotations

import functools
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

_UMASK = os.umask(0)
os.umask(_UMASK)


def _discard(tmp: str) -> None:
    """Remove a temporary file a failed write leaves behind (if it is still there)."""
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that wants a file name (imageio, ...);
    renamed onto ``path`` only if the block succeeds, removed otherwise."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        _discard(tmp)
        raise


@contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; rename it onto ``path`` only on success."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; a finished file gets the usual mode
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        _discard(tmp)
        raise


def make_folder(path: str | os.PathLike[str]) -> Path:
    """Create an output folder (and its parents) or raise a one-line :class:`ConfigError`."""
    from bodymap.errors import ConfigError

    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create output folder {str(path)!r}: {e.strerror}") from None
    return path


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_open(path, "w") as fh:
        fh.write(text)


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented JSON atomically."""
    write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def write_with(path: str | os.PathLike[str], writer: Callable[[IO[Any]], None], binary: bool = True) -> None:
    """Call ``writer(fh)`` on a temporary file and rename it onto ``path`` when it returns."""
    with atomic_open(path, "wb" if binary else "w") as fh:
        writer(fh)


def parsed(path: str | os.PathLike[str], parse: Callable[..., Any], *args: Any) -> Any:
    """``parse(Path(path), *args)``, computed once per version of the file (its path,
    modification time and size) and argument values; later calls return the same object,
    which callers must not change (copy what they modify). Errors are not kept: a failing
    parse runs again next time.

    Raises:
        OSError: the file cannot be stat'ed; whatever ``parse`` raises.
    """
    st = os.stat(path)
    return _parsed(parse, os.fspath(path), st.st_mtime_ns, st.st_size, args)


@functools.lru_cache(maxsize=32)
def _parsed(parse: Callable[..., Any], path: str, mtime_ns: int, size: int,
            args: tuple[Any, ...]) -> Any:
    return parse(Path(path), *args)
