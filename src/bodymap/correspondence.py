"""Correspondence matrices (paper Sec. IV) with named rows and columns.

``C`` is n x m: row i is a demonstrator DOF, column j an imitator DOF, and ``w_ij`` says how
imitator DOF j depends on demonstrator DOF i. Induced targets are row-vector products
(eqs. 3, 4): ``S_target = S^a @ C`` and ``A_target = A^a @ C``; the corrective term
``eps_j`` (eq. 6) is 0 for an all-zero column and 1 otherwise.

The file format is TOML, one table of non-zero weights per demonstrator DOF::

    name = "fig7-v-arm"
    demonstrator = "v"
    imitator = "humanoid"
    rows = ["LA.theta", "LA.phi", "RA.theta", "RA.phi"]
    columns = ["torso.theta", ...]

    [weights."LA.theta"]
    "LS.theta" = 1.0
    "LE.theta" = 0.5

An optional ``[offset]`` table ``{imitator DOF = value [rad]}`` makes the map affine,
``S_target = S^a @ C + b``: ``b`` is where the demonstrator's zero state lands, e.g. a
robot's standing pose (a matrix alone cannot add a constant). Actions are differences, so
``A_target = A^a @ C`` is unchanged, and so is ``eps`` (a column of zero weights is still
ignored by the metrics, whatever its offset).

Reading a file refuses keys it does not know (:data:`FILE_KEYS`: a misspelt ``[weight.X]``
would otherwise be no weights at all), weights beyond ±:data:`~bodymap.limits.MAX_WEIGHT`
and offsets beyond ±:data:`~bodymap.limits.MAX_OFFSET`, naming the file and the entry.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from bodymap.body import mirror_name
from bodymap.effects.pairs import EffectPair, effects_to_dicts, parse_effects
from bodymap.errors import CorrespondenceError, ShapeError, UnknownNameError
from bodymap.fileio import write_text
from bodymap.limits import MAX_OFFSET, MAX_WEIGHT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class HasDofs(Protocol):
    """Anything with a name and DOF names: a :class:`~bodymap.body.Body` or a URDF robot."""

    name: str
    dof_names: Sequence[str]


def _names_of(x: HasDofs | Sequence[str]) -> tuple[tuple[str, ...], str | None]:
    if hasattr(x, "dof_names"):
        return tuple(x.dof_names), getattr(x, "name", None)  # type: ignore[union-attr]
    return tuple(x), None  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class Correspondence:
    """An n x m correspondence matrix with named rows (demonstrator DOFs) and columns.

    Attributes:
        matrix: Weights, shape (n, m).
        rows: Demonstrator DOF names (n,).
        columns: Imitator DOF names (m,).
        demonstrator: Name of the demonstrator body, if known.
        imitator: Name of the imitator body, if known.
        name: A label for the mapping.
        offset: Constant part ``b`` of the induced state target, shape (m,) [rad];
            ``None`` (the paper's linear map) is stored as zeros.
        effects: The map's effect pairs (:class:`bodymap.effects.EffectPair`: which
            demonstrator point each imitator frame follows), ``()`` if it has none.
    """

    matrix: np.ndarray
    rows: tuple[str, ...]
    columns: tuple[str, ...]
    demonstrator: str | None = None
    imitator: str | None = None
    name: str = ""
    offset: np.ndarray | None = None
    effects: tuple[EffectPair, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "effects", tuple(self.effects))
        m = np.array(self.matrix, dtype=float)
        object.__setattr__(self, "matrix", m)
        object.__setattr__(self, "rows", tuple(self.rows))
        object.__setattr__(self, "columns", tuple(self.columns))
        expected = (len(self.rows), len(self.columns))
        if m.shape != expected:
            raise ShapeError(f"correspondence {self.name!r}: matrix has shape {m.shape}; expected "
                             f"{expected} (demonstrator DOFs x imitator DOFs)")
        for what, names in (("row", self.rows), ("column", self.columns)):
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise CorrespondenceError(f"correspondence {self.name!r}: duplicate {what} "
                                          f"names {dup}")
        bad = np.argwhere(~np.isfinite(m))
        if len(bad):
            i, j = bad[0]
            raise CorrespondenceError(
                f"correspondence {self.name!r}: weight [{self.rows[i]}, {self.columns[j]}] is "
                f"{float(m[i, j])!r}; weights must be finite")
        m.setflags(write=False)
        b = np.zeros(len(self.columns)) if self.offset is None else np.array(self.offset, dtype=float)
        if b.shape != (len(self.columns),):
            raise ShapeError(f"correspondence {self.name!r}: offset has shape {b.shape}; "
                             f"expected ({len(self.columns)},) (one value per imitator DOF)")
        bad = np.flatnonzero(~np.isfinite(b))
        if len(bad):
            raise CorrespondenceError(f"correspondence {self.name!r}: offset of "
                                      f"{self.columns[bad[0]]} is {float(b[bad[0]])!r}; offsets "
                                      "must be finite")
        b.setflags(write=False)
        object.__setattr__(self, "offset", b)
        eps = (np.sum(m * m, axis=0) != 0).astype(float)
        eps.setflags(write=False)
        object.__setattr__(self, "_eps", eps)

    # ------------------------------------------------------------------ the paper's quantities
    @property
    def shape(self) -> tuple[int, int]:
        return self.matrix.shape  # type: ignore[return-value]

    @property
    def eps(self) -> np.ndarray:
        """Corrective term (eq. 6), shape (m,): 0 where column j is all zero, else 1."""
        return self._eps  # type: ignore[attr-defined]

    @property
    def has_offset(self) -> bool:
        """True if the map is affine (some offset is non-zero)."""
        return bool(np.any(self.offset))

    def target_state(self, demonstrator_state: np.ndarray) -> np.ndarray:
        """Induced state target ``S^a @ C + b`` (eq. 3, plus the offset); (n,) -> (m,) or
        (T, n) -> (T, m)."""
        out = self._apply(demonstrator_state, "demonstrator state")
        if self.has_offset:
            out += self.offset  # type: ignore[operator]
        return out

    def target_action(self, demonstrator_action: np.ndarray) -> np.ndarray:
        """Induced action target ``A^a @ C`` (eq. 4); (n,) -> (m,) or (T, n) -> (T, m)."""
        return self._apply(demonstrator_action, "demonstrator action")

    def _apply(self, v: np.ndarray, what: str) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        if v.shape[-1:] != (len(self.rows),):
            raise ShapeError(f"{what} has shape {v.shape}; expected (..., {len(self.rows)}) "
                             f"for correspondence {self.name!r}")
        return v @ self.matrix

    def weight(self, row: str, column: str) -> float:
        return float(self.matrix[self.row_index(row), self.column_index(column)])

    def row_index(self, name: str) -> int:
        try:
            return self.rows.index(name)
        except ValueError:
            raise UnknownNameError(f"demonstrator DOF ({self.demonstrator or 'rows'})", name,
                                   self.rows) from None

    def column_index(self, name: str) -> int:
        try:
            return self.columns.index(name)
        except ValueError:
            raise UnknownNameError(f"imitator DOF ({self.imitator or 'columns'})", name,
                                   self.columns) from None

    def nonzero(self) -> list[tuple[str, str, float]]:
        """The non-zero weights as ``(row, column, weight)`` in row-major order."""
        return [(self.rows[i], self.columns[j], float(self.matrix[i, j]))
                for i, j in zip(*np.nonzero(self.matrix))]

    def check_bodies(self, demonstrator: HasDofs, imitator: HasDofs) -> None:
        """Raise :class:`CorrespondenceError` unless the rows and columns are these bodies' DOFs."""
        for role, body, names, declared in (
            ("demonstrator", demonstrator, self.rows, self.demonstrator),
            ("imitator", imitator, self.columns, self.imitator),
        ):
            dofs, bname = _names_of(body)
            if declared is not None and bname is not None and declared != bname:
                raise CorrespondenceError(
                    f"correspondence {self.name!r} is for {role} {declared!r}, not {bname!r}")
            if tuple(names) != dofs:
                missing = [n for n in names if n not in dofs]
                if missing:
                    raise UnknownNameError(f"{role} DOF of {bname!r}", missing[0], dofs)
                raise CorrespondenceError(
                    f"correspondence {self.name!r}: {role} DOFs {list(names)} do not match "
                    f"{bname!r}'s DOFs {list(dofs)} (same names, same order expected)")

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Correspondence) and self.rows == other.rows
                and self.columns == other.columns and self.demonstrator == other.demonstrator
                and self.imitator == other.imitator and self.name == other.name
                and np.array_equal(self.matrix, other.matrix)
                and np.array_equal(self.offset, other.offset)
                and self.effects == other.effects)

    def __repr__(self) -> str:
        aff = f", offset on {np.count_nonzero(self.offset)}" if self.has_offset else ""
        return (f"Correspondence({self.name!r}, {self.demonstrator} -> {self.imitator}, "
                f"{len(self.rows)}x{len(self.columns)}, {np.count_nonzero(self.matrix)} non-zero"
                f"{aff})")

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_weights(cls, demonstrator: HasDofs | Sequence[str], imitator: HasDofs | Sequence[str],
                     weights: Mapping[tuple[str, str], float] | Iterable[tuple[str, str, float]],
                     name: str = "") -> Correspondence:
        """Build from named weights ``{(demonstrator DOF, imitator DOF): w}`` (or triples).

        This covers one-to-one, one-to-many, many-to-one and many-to-many mappings.
        """
        rows, dname = _names_of(demonstrator)
        cols, iname = _names_of(imitator)
        ri = {n: i for i, n in enumerate(rows)}
        ci = {n: j for j, n in enumerate(cols)}
        items = weights.items() if isinstance(weights, Mapping) else (
            ((r, c), w) for r, c, w in weights)
        m = np.zeros((len(rows), len(cols)))
        for (r, c), w in items:
            if r not in ri:
                raise UnknownNameError(f"demonstrator DOF ({dname or 'rows'})", r, rows)
            if c not in ci:
                raise UnknownNameError(f"imitator DOF ({iname or 'columns'})", c, cols)
            if not math.isfinite(w):
                raise CorrespondenceError(f"weight [{r}, {c}] is {w!r}; weights must be finite")
            m[ri[r], ci[c]] = w
        return cls(m, rows, cols, dname, iname, name)

    @classmethod
    def identity(cls, body: HasDofs, imitator: HasDofs | None = None, name: str = "identity"
                 ) -> Correspondence:
        """Weight 1 between DOFs of the same name (the identity matrix when bodies are equal)."""
        other = body if imitator is None else imitator
        cols, _ = _names_of(other)
        rows, _ = _names_of(body)
        common = [n for n in rows if n in set(cols)]
        return cls.from_weights(body, other, {(n, n): 1.0 for n in common}, name)

    @classmethod
    def mirror(cls, body: HasDofs, theta_weight: float = -1.0, unpaired: str = "mirror",
               name: str = "mirror") -> Correspondence:
        """Left/right swap by name (``LS.theta`` -> ``RS.theta``, ``FL1.phi`` -> ``FR1.phi``).

        Swapped azimuths get ``theta_weight`` (-1: for bodies built with bodymap's conventions
        this is the reflection in the sagittal x-z plane, the paper's "weight of minus one"),
        polar angles weight 1. Unpaired DOFs (torso, head) map to themselves: with the same
        signs (``unpaired="mirror"``, a full reflection) or with weight 1
        (``unpaired="identity"``: only the limbs are mirrored, as in the paper's Fig. 4).
        """
        if unpaired not in ("mirror", "identity"):
            raise CorrespondenceError(f"unpaired={unpaired!r}; expected 'mirror' or 'identity'")
        rows, _ = _names_of(body)
        present = set(rows)
        w = {}
        for n in rows:
            m = mirror_name(n)
            paired = m != n and m in present
            if not paired:
                m = n
            reflect = paired or unpaired == "mirror"
            w[(n, m)] = theta_weight if (reflect and n.endswith(".theta")) else 1.0
        return cls.from_weights(body, body, w, name)

    def inverted(self, columns: Iterable[str] | None = None, name: str | None = None
                 ) -> Correspondence:
        """Sign inversion: weights of the given imitator columns (default all) times -1."""
        m = self.matrix.copy()
        b = self.offset.copy()  # type: ignore[union-attr]
        idx = range(len(self.columns)) if columns is None else [self.column_index(c) for c in columns]
        for j in idx:
            m[:, j] *= -1.0
            b[j] *= -1.0
        return self._with(m, name or f"{self.name}-inverted", b)

    def partial(self, drop_rows: Iterable[str] = (), drop_columns: Iterable[str] = (),
                name: str | None = None) -> Correspondence:
        """Partial mapping: zero the given rows (ignored demonstrator DOFs) and columns."""
        m = self.matrix.copy()
        b = self.offset.copy()  # type: ignore[union-attr]
        for r in drop_rows:
            m[self.row_index(r), :] = 0.0
        for c in drop_columns:
            m[:, self.column_index(c)] = 0.0
            b[self.column_index(c)] = 0.0
        return self._with(m, name or f"{self.name}-partial", b)

    def compose(self, other: Correspondence, name: str | None = None) -> Correspondence:
        """``self`` then ``other``: the (n x k) @ (k x m) product; self's columns = other's rows."""
        if self.columns != other.rows:
            raise CorrespondenceError(
                f"cannot compose {self.name!r} with {other.name!r}: the first's columns "
                f"{list(self.columns)[:8]}... must equal the second's rows {list(other.rows)[:8]}...")
        return Correspondence(self.matrix @ other.matrix, self.rows, other.columns,
                              self.demonstrator, other.imitator,
                              name or f"{self.name}+{other.name}",
                              self.offset @ other.matrix + other.offset)  # type: ignore[operator]

    def scaled(self, factor: float) -> Correspondence:
        """The weights times ``factor`` (the offset, a pose, is kept)."""
        return self._with(self.matrix * factor, self.name)

    def with_offset(self, offset: np.ndarray | Mapping[str, float] | None,
                    name: str | None = None) -> Correspondence:
        """The same weights with offset ``b`` (m,) [rad] or ``{imitator DOF: value}``
        (``None``: the linear map)."""
        if offset is None:
            offset = np.zeros(len(self.columns))
        elif isinstance(offset, Mapping):
            b = np.zeros(len(self.columns))
            for c, v in offset.items():
                b[self.column_index(c)] = v
            offset = b
        return self._with(self.matrix, self.name if name is None else name, offset)

    def _with(self, m: np.ndarray, name: str, offset: np.ndarray | None = None) -> Correspondence:
        return Correspondence(m, self.rows, self.columns, self.demonstrator, self.imitator, name,
                              self.offset if offset is None else offset, self.effects)

    # ------------------------------------------------------------------ file format
    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"format": "bodymap-correspondence/1", "name": self.name}
        if self.demonstrator is not None:
            d["demonstrator"] = self.demonstrator
        if self.imitator is not None:
            d["imitator"] = self.imitator
        d["rows"] = list(self.rows)
        d["columns"] = list(self.columns)
        weights: dict[str, dict[str, float]] = {}
        for r, c, w in self.nonzero():
            weights.setdefault(r, {})[c] = w
        d["weights"] = weights
        if self.has_offset:
            d["offset"] = {c: float(v) for c, v in zip(self.columns, self.offset)  # type: ignore[arg-type]
                           if v != 0.0}
        if self.effects:
            d["effects"] = effects_to_dicts(self.effects)
        return d

    def to_toml(self) -> str:
        import tomli_w

        header = ("# bodymap correspondence matrix (paper Sec. IV): rows are demonstrator DOFs,\n"
                  "# columns imitator DOFs; [weights.ROW] lists the non-zero weights of a row;\n"
                  "# [offset], if present: S_target = S^a C + offset [rad];\n"
                  "# [[effects]], if present: which demonstrator point each imitator frame\n"
                  "# follows (bodymap.effects).\n")
        return header + tomli_w.dumps(self.to_dict())

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the TOML file atomically."""
        write_text(path, self.to_toml())

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "<dict>") -> Correspondence:
        def need(key: str, typ: type) -> Any:
            if key not in d:
                raise CorrespondenceError(f"{source}: missing key {key!r}")
            v = d[key]
            if not isinstance(v, typ):
                raise CorrespondenceError(f"{source}: {key!r} must be a {typ.__name__}, got "
                                          f"{type(v).__name__}")
            return v

        _check_keys(d, source)
        rows = need("rows", list)
        cols = need("columns", list)
        for key, names in (("rows", rows), ("columns", cols)):
            odd = [n for n in names if not isinstance(n, str)]
            if odd:
                raise CorrespondenceError(f"{source}: {key!r} must list DOF names (strings), "
                                          f"found {odd[0]!r}")
        weights = d.get("weights", {})
        if not isinstance(weights, Mapping):
            raise CorrespondenceError(f"{source}: 'weights' must be a table of tables")
        triples = []
        for r, row in weights.items():
            if not isinstance(row, Mapping):
                raise CorrespondenceError(f"{source}: weights.{r} must be a table "
                                          "{imitator DOF = weight}")
            for c, w in row.items():
                if isinstance(w, bool) or not isinstance(w, (int, float)):
                    raise CorrespondenceError(f"{source}: weight [{r}, {c}] = {w!r} is not a number")
                if not abs(w) <= MAX_WEIGHT:  # before float(): a TOML integer may be huge
                    raise CorrespondenceError(
                        f"{source}: weight [{r}, {c}] = {_shown(w)}; weights must be finite "
                        f"and within -{MAX_WEIGHT:g}..{MAX_WEIGHT:g}")
                triples.append((r, c, float(w)))
        c = cls.from_weights(rows, cols, triples, name=str(d.get("name", "")))
        offset = d.get("offset", {})
        if not isinstance(offset, Mapping):
            raise CorrespondenceError(f"{source}: 'offset' must be a table {{imitator DOF = value}}")
        b = np.zeros(len(c.columns))
        for col, v in offset.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise CorrespondenceError(f"{source}: offset of {col} = {v!r} is not a number")
            if not abs(v) <= MAX_OFFSET:
                raise CorrespondenceError(
                    f"{source}: offset of {col} = {_shown(v)}; offsets must be finite and within "
                    f"-{MAX_OFFSET:.6g}..{MAX_OFFSET:.6g} [rad] (or [m])")
            b[c.column_index(col)] = float(v)
        effects = parse_effects(d["effects"], source) if "effects" in d else ()
        return Correspondence(c.matrix, c.rows, c.columns, d.get("demonstrator"),
                              d.get("imitator"), c.name, b, effects)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Correspondence:
        """Read a TOML file written by :meth:`save` (or by hand)."""
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as e:
            raise CorrespondenceError(f"{p}: cannot read correspondence file: {e.strerror}") from None
        try:
            d = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise toml_error(p, e) from None
        try:
            return cls.from_dict(d, str(p))
        except (UnknownNameError, ShapeError) as e:
            raise CorrespondenceError(f"{p}: {e}") from None
        except CorrespondenceError as e:
            msg = str(e)
            raise CorrespondenceError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None


#: The keys a correspondence file may have. ``robot`` is the table of a retargeting map
#: whose contents (the robot's feet and standing pose) are read by :mod:`bodymap.robots`.
FILE_KEYS = ("format", "name", "demonstrator", "imitator", "rows", "columns", "weights",
             "offset", "effects", "robot")
_TABLES = ("weights", "offset", "robot")


def toml_error(path: str | os.PathLike[str], e: Exception) -> CorrespondenceError:
    """A file's TOML error, saying what a repeated key is in a map."""
    hint = ""
    if "Cannot overwrite a value" in str(e):
        hint = " (a key given twice in one table: a duplicate column of that row?)"
    elif "twice" in str(e):
        hint = " (a table given twice: a duplicate row?)"
    return CorrespondenceError(f"{path}: not valid TOML: {e}{hint}")


def _shown(v: float) -> str:
    """``v`` for a message: a huge integer by its size, not its 400 digits."""
    text = repr(v)
    return text if len(text) <= 24 else f"an integer of {len(text.lstrip('-'))} digits"


def _check_keys(d: Mapping[str, Any], source: str) -> None:
    """Refuse keys a correspondence file does not have (a misspelt table would otherwise be
    read as no weights at all) and names that are not strings."""
    import difflib

    for key in d:
        if key in FILE_KEYS:
            continue
        close = difflib.get_close_matches(str(key), FILE_KEYS, n=1)
        what = f"table [{key}]" if isinstance(d[key], Mapping) else f"key {key!r}"
        hint = ""
        if close:
            hint = f" (did you mean [{close[0]}]?)" if close[0] in _TABLES else \
                f" (did you mean {close[0]!r}?)"
        raise CorrespondenceError(f"{source}: unknown {what}{hint}; a correspondence file has "
                                  f"{', '.join(FILE_KEYS)}")
    for key in ("format", "name", "demonstrator", "imitator"):
        if key in d and not isinstance(d[key], str):
            raise CorrespondenceError(f"{source}: {key!r} must be a string, got "
                                      f"{type(d[key]).__name__}")


__all__ = ["FILE_KEYS", "MAX_OFFSET", "MAX_WEIGHT", "Correspondence", "HasDofs", "toml_error"]
