"""The induced effect metric: how far the imitator's frames are from their effect targets.

The analogue of the paper's state metric (eq. 5) for effects: per pair ``k`` the distance
``d_k = |x_k - target_k|`` [m] of the frame's position to its target, and

    mu_effect = (sum_k w_k d_k^p)^(1/p)          (p = 1: sum_k w_k d_k)

with the L^p norm of :func:`bodymap.metrics.lp_norm`. A pair whose weight is 0 counts zero
(the eps rule's analogue: a frame that follows no point is not measured). Relative effects
compare positions in the heading frame about the root; absolute effects world positions.
"""

from __future__ import annotations

import numpy as np

from bodymap.errors import ShapeError
from bodymap.metrics import lp_norm

__all__ = ["effect_distances", "effect_metric", "relative_positions"]


def effect_distances(positions: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(..., P) the distances [m] of positions (..., P, 3) to targets (..., P, 3)."""
    x, t = np.asarray(positions, dtype=float), np.asarray(targets, dtype=float)
    if x.shape != t.shape or x.shape[-1:] != (3,):
        raise ShapeError(f"effect positions {x.shape} and targets {t.shape}: expected equal "
                         "shapes (..., P, 3)")
    return np.linalg.norm(x - t, axis=-1)


def effect_metric(positions: np.ndarray, targets: np.ndarray, weights: np.ndarray,
                  p: float = 1.0) -> np.ndarray:
    """The weighted L^p effect metric (module doc) over the last pair axis: (T,) or ()."""
    d = effect_distances(positions, targets)
    w = np.asarray(weights, dtype=float)
    if w.shape != d.shape[-1:]:
        raise ShapeError(f"effect weights {w.shape}; expected ({d.shape[-1]},)")
    return lp_norm(d, p, w)


def relative_positions(positions: np.ndarray, root: np.ndarray, heading: np.ndarray
                       ) -> np.ndarray:
    """World positions (T, P, 3) expressed about the root (T, 3), in the heading frame of
    yaw ``heading`` (T,): ``Rz(heading)^T (x - root)``."""
    x = np.asarray(positions, dtype=float) - np.asarray(root, dtype=float)[:, None, :]
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    return np.stack((c * x[..., 0] + s * x[..., 1], -s * x[..., 0] + c * x[..., 1], x[..., 2]),
                    axis=-1)
