"""How far two maps of one robot agree: per robot joint, the same demonstrator DOFs with the
same signs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bodymap.correspondence import Correspondence

__all__ = ["Agreement", "agreement"]


@dataclass(frozen=True)
class Agreement:
    """The joints two maps drive, and where they differ.

    Attributes:
        joints: Every robot joint either map drives (a non-zero weight).
        agree: Those driven by the same demonstrator DOFs with the same signs in both.
        differ: ``{joint: "a: ROW +1 / b: ROW -1"}`` for the others.
    """

    joints: tuple[str, ...]
    agree: tuple[str, ...]
    differ: dict[str, str]

    @property
    def share(self) -> float:
        """Share of the joints that agree (1 if neither map drives any)."""
        return len(self.agree) / len(self.joints) if self.joints else 1.0


def _column(C: Correspondence, j: int) -> dict[str, float]:
    col = C.matrix[:, j]
    return {C.rows[i]: float(np.sign(col[i])) for i in np.flatnonzero(col)}


def _shown(d: dict[str, float]) -> str:
    return ", ".join(f"{r} {'+' if s > 0 else '-'}" for r, s in sorted(d.items())) or "nothing"


def agreement(a: Correspondence, b: Correspondence) -> Agreement:
    """Compare two maps over the same columns (conform them to the bodies first).

    A joint agrees when the set of rows driving it and each row's sign are equal in both
    (the magnitudes may differ); a joint one map drives and the other leaves out differs.
    """
    cols = [c for c in a.columns if c in b.columns]
    joints, agree, differ = [], [], {}
    for c in cols:
        x, y = _column(a, a.columns.index(c)), _column(b, b.columns.index(c))
        if not x and not y:
            continue
        joints.append(c)
        if x == y:
            agree.append(c)
        else:
            differ[c] = f"{_shown(x)} / {_shown(y)}"
    return Agreement(tuple(joints), tuple(agree), differ)
