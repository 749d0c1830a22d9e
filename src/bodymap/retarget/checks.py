"""A map checked against the robot before a run: every target of the whole clip against the
joint limits, and a map that drives nothing.

:func:`target_limit_counts` counts, per mapped DOF, the frames whose target lies outside the
DOF's limits; :func:`check_targets` refuses a run where any DOF's share exceeds
:data:`LIMIT_TARGET_SHARE` (naming the DOFs, their counts and the override:
``--allow-limit-targets``, ``RunOptions(allow_limit_targets=True)``). The counts go to
``summary.json`` (``retarget.map.targets_outside_limits``) either way.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bodymap.errors import CorrespondenceError

__all__ = ["LIMIT_TARGET_SHARE", "check_map_drives", "check_targets", "target_limit_counts"]

#: A run is refused when more than this share of a clip's frames target some DOF outside its
#: limits (the QP clips them: the robot then holds a limit instead of following the map).
LIMIT_TARGET_SHARE = 0.05


def check_map_drives(C: Any, source: str) -> None:
    """Refuse a map whose every weight and offset is 0: it drives nothing.

    Raises:
        CorrespondenceError: names the file.
    """
    if not np.any(C.matrix) and not np.any(C.offset):
        raise CorrespondenceError(f"{source}: map {C.name!r} drives nothing: every weight and "
                                  "offset is 0")


def target_limit_counts(C: Any, targets: np.ndarray, lower: np.ndarray, upper: np.ndarray
                        ) -> dict[str, int]:
    """``{DOF name: frames}`` of the mapped DOFs whose target (T, m) [rad] is outside
    [lower, upper] (m,) on at least one frame, in DOF order."""
    mapped = np.asarray(C.eps) > 0
    out = ((targets < lower) | (targets > upper)) & mapped
    counts = out.sum(axis=0)
    return {n: int(k) for n, k in zip(C.columns, counts) if k}


def check_targets(counts: dict[str, int], frames: int, source: str, robot: str,
                  allow: bool, share: float = LIMIT_TARGET_SHARE) -> list[str]:
    """Refuse (or, with ``allow``, warn about) DOFs targeted outside their limits on more than
    ``share`` of the ``frames``.

    Returns:
        The warnings (empty when nothing is over the threshold).

    Raises:
        CorrespondenceError: over the threshold without ``allow``: names the DOFs, their
            counts, and the override.
    """
    over = {n: k for n, k in counts.items() if frames and k > share * frames}
    if not over:
        return []
    listed = ", ".join(f"{n} ({k} of {frames} frames)" for n, k in over.items())
    msg = (f"{source}: the map targets {robot}'s joints outside their limits on more than "
           f"{share:.0%} of the clip's frames: {listed}")
    if not allow:
        raise CorrespondenceError(f"{msg}; fix the map's weights or [offset], or run anyway "
                                  "with --allow-limit-targets")
    return [msg + " (allowed: the QP holds those joints at their limits)"]
