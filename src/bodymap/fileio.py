"""Atomic file writing (a file either appears complete or not at all), run folders written
as a whole (:func:`run_folder`), strict JSON (:func:`write_json`), and reading a file once per
version (:func:`parsed`).

A run folder (``bodymap run``, ``compare``, ``retarget``, ``demo``) is staged in a hidden
sibling of its target (``.NAME.partial-XXXX``) and moved into place only once every file is
written. Its :data:`MANIFEST` (``manifest.json``, written last) lists the files the run wrote;
this is how a later run into the same folder knows which files are its predecessor's: it
replaces them as a set (an old file the new run does not write is removed), and leaves every
other file, the user's, alone. A folder holding only a previous run's files is swapped for the
new one in one rename (unless it holds the current folder); a folder that also holds the
user's files is updated file by file, the old manifest removed first and the new one written
last. Interrupts (SIGINT, SIGTERM, SIGHUP) are held while a file is being written and while
the folder is being swapped or cleaned up: an interrupt or an error before then leaves the
previous folder exactly as it was and removes the staging folder (and any parent folder the
run created).
"""

from __future__ import annotations

import ctypes
import errno
import functools
import json
import math
import os
import shutil
import signal
import stat
import tempfile
import threading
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


def _mkstemp(path: Path, prefix: str, suffix: str) -> tuple[int, str]:
    """``tempfile.mkstemp`` beside ``path``; a failure names ``path``, not the temporary file."""
    try:
        return tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=path.parent)
    except OSError as e:
        raise OSError(e.errno, e.strerror, os.fspath(path)) from None


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that wants a file name (imageio, ...);
    renamed onto ``path`` only if the block succeeds, removed otherwise."""
    path = Path(path)
    with _interrupts_held():  # a file is written whole: an interrupt comes after it
        fd, tmp = _mkstemp(path, f".{path.stem}.", suffix)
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
    # a file is written whole: an interrupt meanwhile comes after it (one that lands inside a
    # writer such as numpy's zip writer can leave it raising something else on the way out)
    with _interrupts_held():
        fd, tmp = _mkstemp(path, f".{path.name}.", ".tmp")
        try:
            os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; a finished file: the usual mode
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


def strict_json(data: Any, **kw: Any) -> str:
    """``data`` as strict JSON (RFC 8259: no ``NaN`` nor ``Infinity``).

    A non-finite number becomes ``null``; if ``data`` is a dict, its ``null_values`` entry
    then says which values were replaced and what they were (``{"a.b[2]": "nan"}``).
    numpy scalars and arrays become numbers and lists.
    """
    nulls: dict[str, str] = {}
    clean = _finite(data, "", nulls)
    if nulls and isinstance(clean, dict):
        clean["null_values"] = {**clean.get("null_values", {}), **{
            k: f"{v}: not a finite number" for k, v in nulls.items()}}
    return json.dumps(clean, allow_nan=False, **kw)


def _finite(v: Any, where: str, nulls: dict[str, str]) -> Any:
    if isinstance(v, dict):
        return {k: _finite(x, f"{where}.{k}" if where else str(k), nulls) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x, f"{where}[{i}]", nulls) for i, x in enumerate(v)]
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):  # numpy scalar or array
        return _finite(v.tolist(), where, nulls)
    if isinstance(v, float) and not math.isfinite(v):
        nulls[where] = repr(v)
        return None
    return v


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented strict JSON (:func:`strict_json`) atomically."""
    write_text(path, strict_json(data, indent=2, sort_keys=False) + "\n")


def check_file_target(path: str | os.PathLike[str], option: str = "path") -> Path:
    """Check that ``path`` may be written as a regular file (the option ``option`` gave it):
    not empty, absent or a regular file (never a device, FIFO, socket, symlink or folder),
    in an existing folder.

    Raises:
        ConfigError: one line naming ``option`` and the path.
    """
    from bodymap.errors import ConfigError

    if os.fspath(path) == "":
        raise ConfigError(f"{option} '': expected a file's path, not an empty string")
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    except OSError as e:
        raise ConfigError(f"{option} {str(path)!r}: {e.strerror}") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise ConfigError(f"{option} {str(path)!r} is {_kind(st.st_mode)}; only a regular file "
                          "is written (or replaced)")
    parent = path.parent
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        raise ConfigError(f"{option} {str(path)!r}: its folder {str(parent)!r} {what}")
    _probe(parent, f"{option} {str(path)!r}")
    return path


def _probe(folder: Path, where: str, what: str = "write in") -> None:
    """Raise a one-line ConfigError (``where``, then ``what`` the folder) unless an entry can
    be made in ``folder`` (tried for real: permissions alone do not tell, e.g. for root or on
    a read-only mount)."""
    from bodymap.errors import ConfigError

    try:
        with _interrupts_held():
            os.rmdir(tempfile.mkdtemp(prefix=".bodymap-probe-", dir=folder))
    except OSError as e:
        raise ConfigError(f"{where}: cannot {what} {str(folder)!r}: {e.strerror}") from None


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


# --------------------------------------------------------------------------- run folders
#: The file a run folder lists its own files in (module doc), written last.
MANIFEST = "manifest.json"
#: What :data:`MANIFEST` says it is.
MANIFEST_FORMAT = "bodymap-run-folder/1"


def check_output_folder(out: str | os.PathLike[str], option: str = "--out") -> Path:
    """Check, before a run, that ``out`` can become its run folder; create nothing.

    Raises:
        ConfigError: an empty path, a file at ``out`` or above it, a folder that cannot be
            written; one line naming ``option`` and the user's path.
    """
    from bodymap.errors import ConfigError

    if os.fspath(out) == "":
        raise ConfigError(f"{option} '': expected a folder's path, not an empty string")
    out = Path(out)
    where = f"{option} {str(out)!r}"
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{where} is a file, not a folder")
    anc = out.parent
    while not anc.exists():  # the nearest existing ancestor
        if anc.is_symlink():
            raise ConfigError(f"{where}: {str(anc)!r} is a broken symbolic link")
        anc = anc.parent
    if not anc.is_dir():
        raise ConfigError(f"{where}: {str(anc)!r} is a file, not a folder")
    _probe(anc, where, "create the output folder in")
    return out


@contextmanager
def run_folder(out: str | os.PathLike[str], option: str = "--out") -> Iterator[Path]:
    """Stage a run folder: yield an empty hidden folder beside ``out`` to write the run's
    files into; when the block succeeds, write the :data:`MANIFEST` and move the whole into
    place as ``out`` (module doc). An error or an interrupt in the block leaves ``out`` as it
    was and no staging folder.

    Raises:
        ConfigError: ``out`` unusable (:func:`check_output_folder`), cannot be created, or
            holds a folder where the run writes a file (or the other way round).
    """
    from bodymap.errors import ConfigError

    given = check_output_folder(out, option)
    where = f"{option} {str(given)!r}"
    # staged beside the folder itself: "." or "run/.." name it by its absolute path, and a
    # symbolic link by the folder it points to (the link is kept)
    out = given.resolve() if given.is_symlink() else Path(os.path.abspath(given))
    if not out.name:
        raise ConfigError(f"{where}: the root folder cannot be a run folder")
    made: list[Path] = []  # parents this run created, removed again if it fails
    tmp: Path | None = None
    ok = False
    try:  # one scope from the first folder made: an interrupt held meanwhile comes inside it
        try:
            with _interrupts_held():
                for anc in reversed([*out.parents]):
                    if not anc.exists():
                        anc.mkdir()
                        made.append(anc)
                tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
                os.chmod(tmp, 0o777 & ~_UMASK)  # mkdtemp's 0700 would be kept by the rename
        except OSError as e:
            raise ConfigError(f"{where}: cannot create the output folder: {e.strerror}") from None
        yield tmp
        with _interrupts_held():
            files = _listing(tmp)
            write_text(tmp / MANIFEST, strict_json(
                {"format": MANIFEST_FORMAT, "files": files}, indent=1) + "\n")
            _publish(tmp, out, [*files, MANIFEST], where)
            ok = True
    finally:
        if not ok:
            with _interrupts_held():
                if tmp is not None:
                    shutil.rmtree(tmp, ignore_errors=True)
                _remove_made(made)


def _remove_made(made: list[Path]) -> None:
    for d in reversed(made):
        try:
            d.rmdir()
        except OSError:
            pass


def _listing(folder: Path) -> list[str]:
    """Every file below ``folder`` (relative POSIX paths, sorted)."""
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")
                  if not p.is_dir() or p.is_symlink())


def _manifest(out: Path) -> set[str] | None:
    """The files the run that wrote ``out`` listed (None: no readable manifest there)."""
    try:
        d = json.loads((out / MANIFEST).read_text())
        if not (isinstance(d, dict) and d.get("format") == MANIFEST_FORMAT):
            return None
        files = {f for f in d["files"] if isinstance(f, str)}
    except (OSError, ValueError, KeyError, TypeError):
        return None
    # only plain relative paths inside the folder: a manifest never names anything else
    return {f for f in files if f and not f.startswith("/") and ".." not in f.split("/")
            and "" not in f.split("/") and "." not in f.split("/")}


def _dirs_of(files: set[str]) -> set[str]:
    return {"/".join(f.split("/")[:i]) for f in files for i in range(1, f.count("/") + 1)}


def _publish(tmp: Path, out: Path, new: list[str], where: str) -> None:
    """Move the staged folder ``tmp`` (its files ``new``) into place as ``out`` (module doc).
    Called with interrupts held; a pending interrupt is honoured before anything moves."""
    from bodymap.errors import ConfigError

    if not os.path.lexists(out):
        _commit_point()
        os.rename(tmp, out)
        return
    old = _manifest(out) or set()
    present = set(_listing(out))
    present_dirs = {p.relative_to(out).as_posix() for p in out.rglob("*")
                    if p.is_dir() and not p.is_symlink()}
    theirs = present - old - {MANIFEST}
    cwd = Path(os.getcwd())
    if not theirs and present_dirs <= _dirs_of(old) and out != cwd and out not in cwd.parents:
        # only a previous run's files (and not the folder we are in): swap the folders whole
        os.chmod(tmp, stat.S_IMODE(out.stat().st_mode))
        _commit_point()
        if _exchange(tmp, out):
            shutil.rmtree(tmp, ignore_errors=True)
            return
        gone = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.replace(out, gone / "old")
        try:
            os.rename(tmp, out)
        except BaseException:
            os.replace(gone / "old", out)
            raise
        shutil.rmtree(gone, ignore_errors=True)
        return
    # the user's files are there too: the old run's files out, the new run's in
    for rel in new:
        target = out / rel
        if target.is_dir() and not target.is_symlink():
            raise ConfigError(f"{where}: {rel!r} is a folder there; the run writes a file "
                              "of that name")
        for d in _dirs_of({rel}):
            if (out / d).exists() and not (out / d).is_dir():
                raise ConfigError(f"{where}: {d!r} is a file there; the run writes a folder "
                                  "of that name")
    _commit_point()
    (out / MANIFEST).unlink(missing_ok=True)
    for rel in sorted(old - set(new)):
        p = out / rel
        if p.is_file() or p.is_symlink():
            p.unlink()
    for rel in new:
        if rel != MANIFEST:
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp / rel, out / rel)
    for d in sorted(_dirs_of(old) - _dirs_of(set(new)), key=len, reverse=True):
        try:
            (out / d).rmdir()
        except OSError:
            pass  # the user's files are in it
    os.replace(tmp / MANIFEST, out / MANIFEST)
    shutil.rmtree(tmp, ignore_errors=True)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one step (Linux ``renameat2(RENAME_EXCHANGE)``); False if the
    system cannot."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(err, os.strerror(err), os.fspath(b))


#: The signals held while a run folder is swapped or cleaned up.
_HELD = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))
_caught: list[int] = []  # held signals that arrived, in order
_holding = [False]  # inside an _interrupts_held block


def _note(signum: int, frame: object) -> None:
    _caught.append(signum)


@contextmanager
def _interrupts_held(held: tuple[int, ...] = _HELD) -> Iterator[None]:
    """Hold the signals ``held`` (default SIGINT, SIGTERM, SIGHUP) until the block ends: one
    that arrives meanwhile is noted, and sent again once the block is over (its usual handling, a
    ``KeyboardInterrupt`` or the end of the process, then comes after the block). Python runs
    signal handlers in the main thread whichever thread the system picked, so this holds
    them for the whole process; outside the main thread nothing can be held."""
    if _holding[0] or threading.current_thread() is not threading.main_thread():
        yield  # held by an outer block already, or cannot be held here
        return
    before = {s: signal.getsignal(s) for s in held}
    for s, h in before.items():
        if h is not signal.SIG_IGN:
            signal.signal(s, _note)
    _holding[0] = True
    try:
        yield
    finally:
        _holding[0] = False
        for s, h in before.items():
            signal.signal(s, signal.SIG_DFL if h is None else h)
        caught = list(dict.fromkeys(_caught))
        _caught.clear()
        for s in caught:
            os.kill(os.getpid(), s)  # now handled as usual


def _commit_point() -> None:
    """Last moment to give up: an interrupt held so far stops the write here (before
    anything of the previous folder has moved)."""
    if signal.SIGINT in _caught:
        _caught.remove(signal.SIGINT)
        raise KeyboardInterrupt
    if _caught:
        raise InterruptedError("interrupted before the run folder was written")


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
    # SIGINT held while a file is read (a Ctrl-C then comes right after): a reader's first
    # use imports its library, and trimesh (yourdfpy's) catches BaseException around its
    # own imports, which would swallow a KeyboardInterrupt raised meanwhile
    with _interrupts_held((signal.SIGINT,)):
        return parse(Path(path), *args)
