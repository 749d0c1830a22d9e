"""A batch's clips: files, folders (searched recursively) and glob patterns, DeepMimic and
BVH mixed; one run folder name per clip; the key of each clip's inputs and options (what
a re-run compares to skip a finished clip)."""

from __future__ import annotations

import glob
import hashlib
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bodymap.errors import ConfigError

#: The suffixes of the motion files a folder is searched for.
MOTION_SUFFIXES = (".txt", ".json", ".bvh")
#: What a clip's key is made of, first (changes when the key's recipe does).
KEY_FORMAT = "bodymap-batch-key/1"


def find_clips(motions: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The clip files ``motions`` name, in the order given (a folder's and a pattern's
    files sorted), each once.

    Raises:
        ConfigError: nothing given, a pattern or folder that finds no clip, a name that is
            no file (nor a clip shipped with pybullet_data).
    """
    from bodymap.retarget.motion import motion_path

    if not motions:
        raise ConfigError("no MOTIONS given; expected motion files, folders or glob patterns")
    found: dict[Path, None] = {}
    for spec in motions:
        text = os.fspath(spec)
        p = Path(text)
        if p.is_dir():
            files = sorted(f for f in p.rglob("*") if f.suffix.lower() in MOTION_SUFFIXES
                           and f.is_file() and not any(part.startswith(".")
                                                       for part in f.relative_to(p).parts))
            if not files:
                raise ConfigError(f"folder {text!r} holds no motion file "
                                  f"({', '.join(MOTION_SUFFIXES)})")
        elif glob.has_magic(text):
            files = sorted(Path(f) for f in glob.glob(text, recursive=True) if Path(f).is_file())
            if not files:
                raise ConfigError(f"pattern {text!r} matches no file")
        else:
            files = [motion_path(text)]  # a file, or a clip shipped with pybullet_data
        for f in files:
            found.setdefault(Path(os.path.abspath(f)), None)
    return list(found)


def run_names(clips: Sequence[Path]) -> list[str]:
    """One run folder name per clip: its file's stem, and where two clips share a stem the
    suffix too, then a number (``walk``, ``walk.bvh``, ``walk-2``), in the clips' order."""
    stems = [c.stem for c in clips]
    taken: set[str] = set()
    out = []
    for c, stem in zip(clips, stems):
        name = stem if stems.count(stem) == 1 else f"{stem}{c.suffix.lower()}"
        base, n = name, 2
        while name in taken or not name or name.startswith("."):
            name = f"{base or 'clip'}-{n}"
            n += 1
        taken.add(name)
        out.append(name)
    return out


def _file_digest(path: str | os.PathLike[str] | None) -> str:
    if path is None:
        return "-"
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return f"unreadable:{os.fspath(path)}"


def batch_salt(spec_text: str, retargeter: Any) -> str:
    """What every clip's key of a batch shares: the robot's URDF and the map file (their
    bytes), every option of the batch (``spec_text``) and the package version."""
    from bodymap import __version__

    source = retargeter.map_source
    return _digest(KEY_FORMAT, __version__, spec_text,
                   _file_digest(getattr(retargeter.imitator, "urdf", None)),
                   _file_digest(source) if Path(source).is_file() else source)


def clip_key(clip: Path, salt: str) -> str:
    """The key of a clip's run: the hash of its file's bytes and the batch's ``salt``."""
    return _digest(salt, _file_digest(clip))


def _digest(*parts: str) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


__all__ = ["MOTION_SUFFIXES", "batch_salt", "clip_key", "find_clips", "run_names"]
