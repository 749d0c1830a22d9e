"""A batch's index: one row per clip (:mod:`bodymap.batch.worker`'s columns), written as
``index.csv`` and, when pyarrow is installed, ``index.parquet``; both atomically.

In the CSV a number is written so that it reads back exactly (Python's shortest repr), a
boolean as ``true``/``false``, a value not measured (None) as an empty cell.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from bodymap.batch.worker import columns
from bodymap.fileio import write_text, write_with

INDEX_CSV = "index.csv"
INDEX_PARQUET = "index.parquet"


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def index_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """The CSV text of ``rows`` (module doc)."""
    cols = columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in rows:
        w.writerow([_cell(row.get(c)) for c in cols])
    return buf.getvalue()


def write_index(folder: str | os.PathLike[str], rows: Sequence[Mapping[str, Any]]) -> list[Path]:
    """Write ``index.csv`` (and ``index.parquet`` with pyarrow) into ``folder``; the paths."""
    folder = Path(folder)
    out = [folder / INDEX_CSV]
    write_text(out[0], index_text(rows))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return out
    cols = columns(rows)
    table = pa.table({c: _arrow_column([row.get(c) for row in rows], pa) for c in cols})
    write_with(folder / INDEX_PARQUET, lambda fh: pq.write_table(table, fh))
    return [*out, folder / INDEX_PARQUET]


def _arrow_column(values: list[Any], pa: Any) -> Any:
    """One typed column: bool, int64, float64 or string, None as null (a mixed numeric
    column is float64)."""
    kinds = {type(v) for v in values if v is not None}
    if kinds <= {bool}:
        return pa.array(values, type=pa.bool_())
    if kinds <= {int}:
        return pa.array(values, type=pa.int64())
    if kinds <= {int, float}:
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    return pa.array([None if v is None else _cell(v) for v in values], type=pa.string())


def read_index(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """``index.csv`` back as rows of text cells (the column order kept)."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


__all__ = ["INDEX_CSV", "INDEX_PARQUET", "index_text", "read_index", "write_index"]
