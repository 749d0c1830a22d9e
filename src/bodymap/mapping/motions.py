"""How each DOF of a chain moves the chain's landmarks: the signature joints are paired by.

For a DOF (a robot joint at the standing pose, a demonstrator DOF at its reference pose) the
landmarks' velocities per radian, found by central finite differences of the forward
kinematics and divided by the chain's length (so that a dog's leg and a human's compare):

* ``disp`` (K, 3): the velocities themselves, in the root frame (x forward, y left, z up);
* ``pattern`` (2K,): per landmark the size of its sideways (y) and of its sagittal (x-z)
  velocity, as a unit vector: which points move and which way, whatever the sign;
* ``fold``: the rate at which the chain's end comes towards its base, over the end's speed
  (-1..1; negative: the limb folds); a knee or an elbow folds, a hip or a shoulder swings.

Two DOFs that move the same points the same way have patterns whose dot product is near 1.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bodymap.mapping.chains import Chain

__all__ = ["FD_STEP", "MIN_SPEED", "DofMotion", "chain_motions"]

#: Finite-difference step [rad].
FD_STEP = 1e-4

#: Below this speed (landmark velocity per radian over the chain's length, the largest of the
#: chain's landmarks) a DOF moves nothing the comparison can see: a twist about the limb.
MIN_SPEED = 0.02


@dataclass(frozen=True)
class DofMotion:
    """What one DOF does to its chain's landmarks (module doc).

    Attributes:
        name: The DOF.
        disp: (K, 3) landmark velocities per radian over the chain length [1/rad].
        pattern: (2K,) unit vector of sideways and sagittal speeds.
        fold: d|end - base|/dq over |d end/dq| (0 when the end does not move).
        speed: The largest landmark speed [1/rad].
        probed: ``fold`` was found by bending a limb that is nearly straight at the pose (a
            guess of which way it folds, not a measurement).
    """

    name: str
    disp: np.ndarray
    pattern: np.ndarray
    fold: float
    speed: float
    probed: bool = False

    @property
    def moves(self) -> bool:
        return self.speed >= MIN_SPEED


def chain_motions(chain: Chain, move: Callable[[int, float], np.ndarray] | None = None,
                  base: np.ndarray | None = None, end: int = -1) -> list[DofMotion]:
    """The :class:`DofMotion` of every DOF of ``chain``.

    Args:
        chain: The chain.
        move: ``move(k, delta) -> (K, 3)`` landmark positions (default ``chain.move``: its
            own landmarks).
        base: (3,) the point the fold is measured from (default ``chain.base``).
        end: The landmark the fold is measured at (a leg: its sole, not its toe, which a
            turning ankle moves towards the hip too).
    """
    mv = chain.move if move is None else move
    b = chain.base if base is None else base
    out = []
    for k, name in enumerate(chain.dofs):
        plus, minus = mv(k, FD_STEP), mv(k, -FD_STEP)
        mid = 0.5 * (plus + minus)
        d = (plus - minus) / (2 * FD_STEP) / max(chain.length, 1e-9)
        lateral = np.abs(d[:, 1])
        sagittal = np.hypot(d[:, 0], d[:, 2])
        pat = np.column_stack([lateral, sagittal]).ravel()
        n = float(np.linalg.norm(pat))
        pat = pat / n if n > 0 else pat
        end_v = d[end]
        r = mid[end] - b
        rn = float(np.linalg.norm(r))
        ev = float(np.linalg.norm(end_v))
        fold = float(end_v @ r / (rn * ev)) if rn > 0 and ev > 1e-9 else 0.0
        speed = float(np.linalg.norm(d, axis=1).max()) if len(d) else 0.0
        out.append(DofMotion(name, d, pat, fold, speed))
    return out


def similarity(a: DofMotion, b: DofMotion) -> float:
    """Dot product of two patterns (0..1)."""
    return float(a.pattern @ b.pattern)


def direction_dot(a: DofMotion, b: DofMotion) -> float:
    """Cosine of the two DOFs' landmark velocities, all landmarks together (-1..1)."""
    x, y = a.disp.ravel(), b.disp.ravel()
    n = float(np.linalg.norm(x) * np.linalg.norm(y))
    return float(x @ y / n) if n > 0 else 0.0
