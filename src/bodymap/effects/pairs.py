"""The effect pairs of a map: which demonstrator point an imitator frame follows.

The paper (Sec. III) names three aspects of imitation: actions, states and *effects*, the
changes in the body-world relationship (where a hand or a foot is, where the body has gone).
A map's ``[[effects]]`` table pairs demonstrator points with imitator frames::

    [[effects]]
    point = "LK"                    # the tip of the demonstrator's segment LK (the ankle),
                                    # or "root" (the demonstrator's root: the pelvis)
    frame = "left_ankle_roll_link"  # an imitator frame (a URDF link)
    weight = 1.0                    # >= 0 (default 1)
    scale = 0.8                     # optional; default: the ratio of the two chains' lengths
    contact = "LK"                  # optional: the demonstrator foot whose contact this frame
                                    # follows; default the point itself if it is a foot

A demonstrator point may drive several frames (a one-to-many effect, as a column of ``C``
may be driven by several rows); a frame follows one point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from bodymap.errors import CorrespondenceError

__all__ = ["FOOT_POINTS", "ROOT", "EffectPair", "contact_names", "effects_to_dicts",
           "parse_effects"]

#: The demonstrator point that names the body's root (the pelvis of the humanoid).
ROOT = "root"

#: Points of the paper humanoid that touch the ground in a human's stance: the ankles (tips
#: of the shanks LK, RK) and the soles (tips of the ankle segments LAn, RAn).
FOOT_POINTS = ("LK", "RK", "LAn", "RAn")

_KEYS = ("point", "frame", "weight", "scale", "contact")
MAX_SCALE = 100.0


@dataclass(frozen=True)
class EffectPair:
    """One demonstrator point and the imitator frame that follows it.

    Attributes:
        point: A demonstrator segment whose tip is the point, or :data:`ROOT`.
        frame: The imitator frame (a URDF link name).
        weight: Its weight in the effect metric and the QP's effect term (>= 0).
        scale: Scale of the point's displacement about the rest pose; None: the ratio of
            the two chains' lengths (:func:`bodymap.effects.targets.chain_scale`).
        contact: The demonstrator foot point whose contact label this frame follows (its
            stance), or None (the frame is no foot of the source's).
    """

    point: str
    frame: str
    weight: float = 1.0
    scale: float | None = None
    contact: str | None = None

    @property
    def name(self) -> str:
        """``"point->frame"``: the pair's label in traces and summaries."""
        return f"{self.point}->{self.frame}"

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"point": self.point, "frame": self.frame, "weight": self.weight}
        if self.scale is not None:
            d["scale"] = self.scale
        if self.contact is not None:
            d["contact"] = self.contact
        return d


def _number(v: Any, what: str, source: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo <= v <= hi):
        raise CorrespondenceError(f"{source}: {what} = {v!r}; expected a number in "
                                  f"{lo:g}..{hi:g}")
    return float(v)


def parse_effects(table: Any, source: str = "<map>") -> tuple[EffectPair, ...]:
    """The ``[[effects]]`` array of tables of a map file as :class:`EffectPair` s.

    Raises:
        CorrespondenceError: not an array of tables, an unknown key, a missing or non-string
            point or frame, a weight or scale out of range, a frame given twice (each names
            the entry and what was expected).
    """
    if isinstance(table, Mapping) or not isinstance(table, Sequence) or isinstance(table, str):
        raise CorrespondenceError(f"{source}: 'effects' must be an array of tables "
                                  "([[effects]] entries with point, frame, weight, scale)")
    pairs: list[EffectPair] = []
    seen: dict[str, int] = {}
    for i, entry in enumerate(table):
        where = f"{source}: effects[{i}]"
        if not isinstance(entry, Mapping):
            raise CorrespondenceError(f"{where} must be a table {{point, frame, ...}}, got "
                                      f"{type(entry).__name__}")
        odd = [k for k in entry if k not in _KEYS]
        if odd:
            raise CorrespondenceError(f"{where}: unknown key {odd[0]!r}; an effect has "
                                      f"{', '.join(_KEYS)}")
        for key in ("point", "frame"):
            v = entry.get(key)
            if not isinstance(v, str) or not v:
                raise CorrespondenceError(f"{where}: {key!r} must be a non-empty name, got "
                                          f"{v!r}")
        frame = entry["frame"]
        if frame in seen:
            raise CorrespondenceError(f"{where}: frame {frame!r} already follows effects"
                                      f"[{seen[frame]}]; a frame follows one point")
        seen[frame] = i
        weight = _number(entry.get("weight", 1.0), "weight", where, 0.0, 1e6)
        scale = entry.get("scale")
        if scale is not None and scale != "auto":
            scale = _number(scale, "scale", where, 1.0 / MAX_SCALE, MAX_SCALE)
        else:
            scale = None
        contact = entry.get("contact")
        if contact is not None and (not isinstance(contact, str) or not contact):
            raise CorrespondenceError(f"{where}: 'contact' must be a demonstrator foot point "
                                      f"({', '.join(FOOT_POINTS)}), got {contact!r}")
        if contact is None and entry["point"] in FOOT_POINTS:
            contact = entry["point"]
        pairs.append(EffectPair(entry["point"], frame, weight, scale, contact))
    if not all(math.isfinite(p.weight) for p in pairs):  # (checked above; kept explicit)
        raise CorrespondenceError(f"{source}: effect weights must be finite")
    return tuple(pairs)


def effects_to_dicts(pairs: Sequence[EffectPair]) -> list[dict[str, Any]]:
    """The pairs as the file's ``[[effects]]`` entries."""
    return [p.to_dict() for p in pairs]


def contact_names(pairs: Sequence[EffectPair]) -> tuple[str, ...]:
    """The demonstrator foot points the pairs follow, in order of first mention: the
    columns of a run's contact labels (the index a foot's label is found by)."""
    return tuple(dict.fromkeys(p.contact for p in pairs if p.contact is not None))
