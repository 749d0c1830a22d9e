"""Which pairs of a robot's links can collide: every pair of links with collision shapes,
minus the adjacent ones and those that always touch, found once per robot.

The rule (:func:`candidate_pairs`):

1. **Adjacent** pairs are left out: two links on the same rigid body (welded by fixed
   joints: the same Pinocchio joint) or on a parent and a child body (one joint between
   them).
2. **Touching** pairs are left out: those closer than ``touch`` (1 mm; overlapping ones
   included) in the standing pose, or in at least ``share`` (95 %) of ``samples`` (300)
   random configurations, each joint uniform within its limits (a continuous joint in
   [-pi, pi]), drawn with a fixed seed. Their shapes overlap by design (a hip's housing in
   the pelvis' shell); a constraint could only push them apart from the first step.
3. The rest are the **candidates**.

The search costs about a second on a humanoid with mesh hulls; its outcome is cached on
disk (``pairs-HASH.json`` in bodymap's cache folder, :func:`bodymap.robots._cache_dir`),
keyed by the URDF's text, the standing pose and the rule's parameters.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from bodymap.collision.geometry import CollisionGeometry
from bodymap.fileio import write_text

__all__ = ["PairSet", "candidate_pairs"]

_RULE = "bodymap-collision-pairs/1"


@dataclass(frozen=True)
class PairSet:
    """The link pairs of a robot by kind (names as ``(link_a, link_b)``, a before b in the
    order of the links' first shapes).

    Attributes:
        candidates: The pairs that may collide (the rule's step 3).
        adjacent: Left out as adjacent.
        touching: Left out as touching (in the standing pose or nearly always).
    """

    candidates: tuple[tuple[str, str], ...]
    adjacent: tuple[tuple[str, str], ...]
    touching: tuple[tuple[str, str], ...]


def _link_pairs(geometry: CollisionGeometry, parents: list[int]
                ) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """All link pairs split into (not adjacent, adjacent)."""
    links = list(dict.fromkeys(geometry.link))
    body = {ln: int(j) for ln, j in zip(geometry.link, geometry.joint)}
    free, adjacent = [], []
    for i, a in enumerate(links):
        for b in links[i + 1:]:
            ja, jb = body[a], body[b]
            (adjacent if ja == jb or parents[ja] == jb or parents[jb] == ja else free).append((a, b))
    return free, adjacent


def geometry_pairs(geometry: CollisionGeometry, pairs: list[tuple[str, str]]
                   ) -> tuple[list[tuple[int, int]], list[int]]:
    """The shape pairs of link pairs: ``(shape index pairs, the link pair of each)``."""
    shapes: dict[str, list[int]] = {}
    for g, ln in enumerate(geometry.link):
        shapes.setdefault(ln, []).append(g)
    out, owner = [], []
    for k, (a, b) in enumerate(pairs):
        for ga in shapes[a]:
            for gb in shapes[b]:
                out.append((ga, gb))
                owner.append(k)
    return out, owner


def random_configurations(model: pin.Model, count: int, seed: int = 0) -> np.ndarray:
    """(count, nq) configurations, each 1-DOF joint uniform within its limits (continuous:
    an angle in [-pi, pi]); a free-flyer base at the identity."""
    rng = np.random.default_rng(seed)
    qs = np.tile(pin.neutral(model), (count, 1))
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for j in range(1, model.njoints):
        jm = model.joints[j]
        iq = jm.idx_q
        if jm.nq == 1:
            a, b = float(lo[iq]), float(hi[iq])
            if not (math.isfinite(a) and math.isfinite(b)) or a > b:
                a, b = -math.pi, math.pi
            qs[:, iq] = rng.uniform(a, b, count)
        elif jm.nq == 2 and jm.nv == 1:  # continuous: (cos, sin)
            t = rng.uniform(-math.pi, math.pi, count)
            qs[:, iq], qs[:, iq + 1] = np.cos(t), np.sin(t)
    return qs


def _search(geometry: CollisionGeometry, model: pin.Model, standing_q: np.ndarray,
            free: list[tuple[str, str]], samples: int, touch: float, share: float,
            seed: int) -> list[tuple[str, str]]:
    gm = geometry.model.copy()
    gpairs, owner = geometry_pairs(geometry, free)
    for a, b in gpairs:
        gm.addCollisionPair(pin.CollisionPair(a, b))
    gd = pin.GeometryData(gm)
    data = model.createData()
    owner_a = np.array(owner, dtype=np.intp)
    configs = np.vstack([standing_q[None, :], random_configurations(model, samples, seed)])
    hits = np.zeros((len(configs), len(free)), dtype=bool)
    for s, q in enumerate(configs):
        pin.updateGeometryPlacements(model, data, gm, gd, q)
        pin.computeDistances(gm, gd)
        d = np.fromiter((r.min_distance for r in gd.distanceResults), dtype=float,
                        count=len(gpairs))
        close = np.zeros(len(free), dtype=bool)
        np.logical_or.at(close, owner_a, d < touch)
        hits[s] = close
    rest = hits[0]
    often = hits[1:].mean(axis=0) >= share if samples else np.zeros(len(free), dtype=bool)
    return [p for p, t in zip(free, rest | often) if t]


def _cache_file(path: Path, standing_q: np.ndarray, key: str) -> Path:
    from bodymap.robots import _cache_dir

    h = hashlib.sha1()
    h.update(path.read_bytes())
    h.update(np.asarray(standing_q, dtype=float).tobytes())
    h.update(key.encode())
    return _cache_dir() / f"pairs-{h.hexdigest()[:16]}.json"


def candidate_pairs(geometry: CollisionGeometry, model: pin.Model, urdf: str | Path,
                    standing_q: np.ndarray, *, samples: int = 300, touch: float = 1e-3,
                    share: float = 0.95, seed: int = 0, cache: bool = True) -> PairSet:
    """The link pairs of a robot by the module's rule.

    Args:
        geometry: Its collision geometry (:func:`~bodymap.collision.geometry.collision_geometry`).
        model: The Pinocchio model the geometry was built on.
        urdf: The URDF file (its text keys the cache).
        standing_q: (nq,) the standing configuration.
        samples: Random configurations drawn.
        touch: Distance below which two links touch [m].
        share: Share of the random configurations in which a pair must touch to be left out.
        seed: Seed of the random configurations.
        cache: Read and write the outcome on disk.
    """
    free, adjacent = _link_pairs(geometry, [int(p) for p in model.parents])
    key = f"{_RULE}|{samples}|{touch!r}|{share!r}|{seed}|{model.nq}"
    file = _cache_file(Path(urdf), standing_q, key) if cache else None
    touching: list[tuple[str, str]] | None = None
    if file is not None and file.is_file():
        try:
            stored = json.loads(file.read_text())
            if stored.get("rule") == key:
                touching = [tuple(p) for p in stored["touching"]]  # type: ignore[misc]
        except (OSError, ValueError, KeyError, TypeError):
            touching = None
    if touching is None:
        touching = _search(geometry, model, np.asarray(standing_q, dtype=float), free,
                           samples, touch, share, seed)
        if file is not None:
            try:
                write_text(file, json.dumps({"rule": key, "touching": touching}))
            except OSError:
                pass
    gone = set(touching)
    return PairSet(tuple(p for p in free if p not in gone), tuple(adjacent),
                   tuple(p for p in free if p in gone))
