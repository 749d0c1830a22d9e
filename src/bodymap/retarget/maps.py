"""Correspondence maps of a retargeting: ready-made files, hand-written ones, and placing
a map onto two bodies' DOFs."""

from __future__ import annotations

import copy
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.correspondence import Correspondence, toml_error
from bodymap.errors import (
    BodymapError,
    CorrespondenceError,
    UnknownNameError,
)
from bodymap.fileio import parsed

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


_MAPS_DIR = Path(__file__).parent.parent / "data" / "maps"


# --------------------------------------------------------------------------- maps
def map_names() -> tuple[str, ...]:
    """Names of the ready-made correspondence files (``bodymap/data/maps/*.toml``)."""
    return tuple(sorted(p.stem for p in _MAPS_DIR.glob("*.toml")))


def map_path(name: str) -> Path:
    """The file of ready-made map ``name``; :class:`UnknownNameError` lists the names."""
    p = _MAPS_DIR / f"{name}.toml"
    if not p.is_file():
        raise UnknownNameError("ready-made map", name, map_names())
    return p


def conform(C: Correspondence, demonstrator: Any, imitator: Any, source: str = "") -> Correspondence:
    """``C`` with its rows and columns re-indexed to the two bodies' DOFs, in their order.

    A hand-written file may list any subset of the DOFs in any order (left-out rows and
    columns are zero, i.e. ignored); a name the body does not have is an error that names the
    file and lists the DOFs that exist. The declared ``demonstrator`` name must match the
    demonstrator body's (when both are given); the ``imitator`` is matched by its DOF names
    only (a URDF calls itself ``a1_description`` or ``plane``; the runner warns about a
    differing name).

    Raises:
        CorrespondenceError: a wrong demonstrator name, or unknown DOF names.
    """
    where = f"{source}: " if source else ""
    name = getattr(demonstrator, "name", None)
    if C.demonstrator is not None and name is not None and C.demonstrator != name:
        raise CorrespondenceError(f"{where}map {C.name!r} is for demonstrator "
                                  f"{C.demonstrator!r}, not {name!r}")
    rows, cols = tuple(demonstrator.dof_names), tuple(imitator.dof_names)
    if C.rows == rows and C.columns == cols:
        return C
    ri = {n: i for i, n in enumerate(rows)}
    ci = {n: j for j, n in enumerate(cols)}
    for role, names, index, body in (("demonstrator", C.rows, ri, demonstrator),
                                     ("imitator", C.columns, ci, imitator)):
        missing = [n for n in names if n not in index]
        if missing:
            used = [n for n in missing if (role == "demonstrator" and C.matrix[C.rows.index(n)].any())
                    or (role == "imitator" and (C.matrix[:, C.columns.index(n)].any()
                                                or C.offset[C.columns.index(n)] != 0))]  # type: ignore[index]
            bad = (used or missing)[0]
            shown = ", ".join(index)
            raise CorrespondenceError(
                f"{where}map {C.name!r} names {role} DOF {bad!r}, which "
                f"{getattr(body, 'name', role)!r} does not have"
                f"{f' ({len(missing)} such names)' if len(missing) > 1 else ''}; its DOFs: {shown}")
    m = np.zeros((len(rows), len(cols)))
    m[np.ix_([ri[n] for n in C.rows], [ci[n] for n in C.columns])] = C.matrix
    b = np.zeros(len(cols))
    b[[ci[n] for n in C.columns]] = C.offset
    return Correspondence(m, rows, cols, C.demonstrator, C.imitator, C.name, b, C.effects)


def load_map(spec: str | os.PathLike[str] | Correspondence, demonstrator: Any = None,
             imitator: Any = None) -> tuple[Correspondence, str]:
    r"""A correspondence from a file path or a ready-made map's name, and where it came from.

    With the bodies given, the map is :func:`conform`\ ed to them. A hand-written file may
    omit ``rows`` / ``columns`` when the bodies are given (they are taken from the bodies).

    Raises:
        CorrespondenceError: an unreadable or invalid file, or names the bodies lack (the
            message names the file).
        UnknownNameError: neither a file nor a ready-made map (lists the ready-made ones).
    """
    if isinstance(spec, Correspondence):
        C, source = spec, spec.name or "<correspondence>"
    else:
        p = _map_file(spec)
        source = str(p)
        C = _read_map_file(p, demonstrator, imitator)
    if demonstrator is not None and imitator is not None:
        C = conform(C, demonstrator, imitator, source)
    return C, source


def _map_file(spec: str | os.PathLike[str] | Correspondence) -> Path:
    """The file a map spec names: an existing path, else a ready-made map's file."""
    if isinstance(spec, Correspondence):
        return Path(spec.name or "<correspondence>")
    text = os.fspath(spec)
    p = Path(text)
    if p.is_file():
        return p
    if p.suffix.lower() == ".toml" or os.sep in text:
        raise CorrespondenceError(f"{p}: correspondence file does not exist (ready-made maps: "
                                  f"{', '.join(map_names())})")
    return map_path(text)


def _toml(p: Path) -> dict[str, Any]:
    """The map file's table (a fresh copy: callers fill in defaults), parsed once per file
    version (a run reads the declared demonstrator first, then the map)."""
    try:
        return copy.deepcopy(parsed(p, _parse_toml))
    except OSError as e:
        raise CorrespondenceError(f"{p}: cannot read correspondence file: {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise toml_error(p, e) from None


def _parse_toml(p: Path) -> dict[str, Any]:
    return tomllib.loads(p.read_text())


def _declared_demonstrator(spec: str | os.PathLike[str] | Correspondence) -> str | None:
    if isinstance(spec, Correspondence):
        return spec.demonstrator
    d = _toml(_map_file(spec)).get("demonstrator")
    return d if isinstance(d, str) else None


def _read_map_file(p: Path, demonstrator: Any, imitator: Any) -> Correspondence:
    d = _toml(p)
    if isinstance(d.get("weights"), dict):
        used_rows = list(d["weights"])
        used_cols = [c for row in d["weights"].values() if isinstance(row, dict) for c in row]
    else:
        used_rows, used_cols = [], []
    if isinstance(d.get("offset"), dict):
        used_cols += list(d["offset"])
    for key, body, used in (("rows", demonstrator, used_rows), ("columns", imitator, used_cols)):
        if key not in d:
            if body is None:
                raise CorrespondenceError(f"{p}: missing key {key!r}")
            d[key] = list(dict.fromkeys(used))  # the names used; conform() places them
    try:
        C = Correspondence.from_dict(d, str(p))
    except BodymapError as e:
        msg = str(e)
        raise CorrespondenceError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None
    if not C.matrix.any():  # an empty or all-zero map would track nothing, and say so as 0
        raise CorrespondenceError(
            f"{p}: {'the file is empty' if not _toml(p) else 'no weight is non-zero'}; a map "
            "needs a [weights.ROW] table with at least one non-zero weight "
            "(ROW a demonstrator DOF, its keys imitator DOFs)")
    return C



__all__ = ["conform", "load_map", "map_names", "map_path"]
