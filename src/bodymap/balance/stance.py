"""What the held feet and the CoM are asked each step: the held feet back to where they are
held (:class:`HeldFeet`), an outside CoM back into the support (:class:`ReentryProfile`).

* **Held feet.** A foot is held at its *anchor*: where it stood at the first step, or where
  it was put down (at its height of the first step, its sole levelled as then). Each step
  the drift of the held feet from their anchors, times ``foot_gain``, is the right-hand side
  of their stance rows (:class:`bodymap.control.constraints.StanceFeet`). In the kinematic
  world the anchor is where the foot was put down; in physics only the height and the sole's
  tilt are corrected (where a foot slid to is the ground's business).
* **Re-entry.** A CoM outside the shrunk polygon is brought back along a trapezoidal
  profile, limited in speed (``com_speed``) and acceleration (``com_accel``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.balance import _feet_kernels
from bodymap.balance.contacts import Foot, FootContacts
from bodymap.balance.options import BalanceOptions

__all__ = ["HeldFeet", "ReentryProfile", "reentry_accel"]

_DRIFT_DEADBAND = 5e-4  # [m] / [rad]: held feet are corrected once they drift this far
_DRIFT_EVERY = 4  # steps between drift checks while nothing drifts
_PROJECTION_DAMPING = 1e-4  # [m^2]: row directions weaker than ~1 cm per unit of x are left out


class HeldFeet:
    """The anchors of the feet and the drift correction of the held ones.

    Args:
        contacts: The feet (their contact frames chosen).
        data: The Pinocchio data the step's kinematics are in (the anchors are read there).
        foot_gain: Fraction of a held foot's drift corrected per step, in [0, 1].
        free_xy: Correct only the height and the tilt (a physics world: the ground decides
            where a foot stands).
    """

    def __init__(self, contacts: FootContacts, data: Any, foot_gain: float,
                 free_xy: bool) -> None:
        feet = contacts.feet
        self._feet: list[Foot] = feet
        self._contacts = contacts
        self._data = data
        self._gain = float(foot_gain)
        self._free_xy = bool(free_xy)
        n = len(feet)
        self._anchor_p: list[np.ndarray] = [np.zeros(3)] * n
        self._anchor_R: list[np.ndarray | None] = [None] * n
        # the hold frames' poses at the first step (a landing foot goes back to their height)
        self._ref = [(data.oMf[f.hold_frame].translation.copy(),
                      data.oMf[f.hold_frame].rotation.copy()) for f in feet]
        self._zero = np.zeros((n, 6))
        self._zero.setflags(write=False)
        self._clock = 0
        self._drifting = True  # look at the first step
        # a full correction (foot_gain 1: each step takes the whole drift back) looks every
        # step; a partial one every few steps while nothing drifts
        self._every = 1 if self._gain >= 1.0 else _DRIFT_EVERY
        self._layouts: dict[tuple[int, ...], tuple[Any, ...]] = {}
        self.held: tuple[int, ...] = ()
        self.frames: list[tuple[int, int]] = []  # (foot, hold frame) of the held feet

    def anchor(self, i: int, land: bool = False) -> None:
        """Hold foot ``i`` where it is (a landing foot: at its height of the first step, its
        sole levelled as then with its new heading)."""
        foot = self._feet[i]
        M = self._data.oMf[foot.hold_frame]
        p = M.translation.copy()
        flat = foot.rows == 6  # (a point foot's orientation is free)
        R = M.rotation.copy() if flat else None
        if land:
            p[2] = self._ref[i][0][2]
            if flat:
                R = _with_heading(self._ref[i][1], R)
        self._anchor_p[i] = p
        self._anchor_R[i] = R

    def turn(self, i: int, angle: float) -> None:
        """Turn held foot ``i``'s anchor about the vertical through it by ``angle`` [rad] (a
        flat foot pivoting on the spot; a point foot's orientation is free anyway)."""
        R = self._anchor_R[i]
        if R is None or angle == 0.0:
            return
        c, s = math.cos(angle), math.sin(angle)
        self._anchor_R[i] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R
        self._drifting = True

    def configure(self, held: tuple[int, ...]) -> None:
        """The feet held from now on (after a change of phases; anchors already set)."""
        c = self._layouts.get(held)
        if c is None:
            c = self._layouts[held] = self._layout(held)
        (self._held_M, self._flat, self.frames, self._pt_rows, self._buffers) = c
        self.held = held
        self._anchors = np.array([self._anchor_p[i] for i in held]).reshape(-1, 3)

    def _layout(self, held: tuple[int, ...]) -> tuple[Any, ...]:
        feet = self._feet
        n = len(feet)
        # point feet hold their contact point: its position is a row of pts
        pos = {f: k for k, f in enumerate(self._contacts.frames)}
        pt_rows = (np.array([pos[feet[i].hold_frame] for i in held], dtype=np.intp)
                   if all(feet[i].rows == 3 for i in held) else None)
        # the drift correction's stacked right-hand side, the held feet and their row
        # counts (kernel arrays), the corrections per foot, and per point foot its error
        a = sum(feet[i].rows for i in held)
        buffers = (np.zeros(a), np.array(held, dtype=np.int64),
                   np.array([feet[i].rows for i in held], dtype=np.int64),
                   np.zeros((n, 6)), np.zeros((len(held), 3)))
        hold_M = self._contacts.hold_M
        return ([hold_M[i] for i in held], [(j, i) for j, i in enumerate(held)
                                            if feet[i].rows == 6],
                [(i, feet[i].hold_frame) for i in held], pt_rows, buffers)

    def targets(self, jacobians: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """Per foot (n_feet, 6), the motion of its hold frame that brings it back to its
        anchor, times ``foot_gain`` (the right-hand side of its stance rows; ``jacobians``
        (n_feet, 6, n) of the held feet's hold frames, ``pts`` (k, 3) the contact points [m]).

        Four straight legs on the ground are a singular, over-determined support: their
        feet can only move up and down together with the base, so independent height
        corrections would make the rows inconsistent. The corrections of the held feet are
        therefore projected onto what their rows can do (a damped least-squares projection,
        ``J J^T (J J^T + lambda I)^-1 b``), and only computed once some drift exceeds
        a deadband (5e-4 m or rad).
        """
        zero = self._zero
        if self._gain == 0.0 or not self.held:
            return zero
        # without drift, look again only every few steps (drift builds up slowly)
        self._clock += 1
        if not self._drifting and self._clock % self._every:
            return zero
        free_xy = self._free_xy
        b, held, rows, out, E = self._buffers
        if self._pt_rows is not None:  # point feet: their contact points are rows of pts
            worst = _feet_kernels.point_foot_targets(
                pts, self._pt_rows, self._anchors, free_xy, self._gain, _DRIFT_DEADBAND,
                jacobians, held, rows, _PROJECTION_DAMPING, E, b, out)
            self._drifting = worst > _DRIFT_DEADBAND
            return out if self._drifting else zero
        # flat feet: position and orientation of their hold frames
        feet = self._feet
        E = np.array([M.translation for M in self._held_M])
        E -= self._anchors
        if free_xy:
            E[:, :2] = 0.0
        worst = float(np.abs(E).max())
        W = {}
        for j, i in self._flat:
            w = pin.log3(self._held_M[j].rotation @ self._anchor_R[i].T)
            if free_xy:
                w[2] = 0.0
            W[j] = w
            worst = max(worst, float(np.abs(w).max()))
        if worst > _DRIFT_DEADBAND:
            a = 0
            for j, i in enumerate(self.held):
                b[a:a + 3] = E[j]
                if feet[i].rows == 6:
                    b[a + 3:a + 6] = W[j]
                a += feet[i].rows
            b *= -self._gain
        if worst <= _DRIFT_DEADBAND:
            self._drifting = False
            return zero
        self._drifting = True
        _feet_kernels.drift_projection(jacobians, held, rows, b, _PROJECTION_DAMPING, out)
        return out


def reentry_accel(options: BalanceOptions, com_height: float) -> float:
    """The re-entry's largest acceleration [m/s^2]: ``com_accel``, by default ``g margin /
    h`` (``com_height`` h [m] above the ground, at least 1 mm; the margin at least 5 mm)."""
    if options.com_accel is not None:
        return options.com_accel
    return 9.81 * max(options.margin, 0.005) / max(com_height, 1e-3)


class ReentryProfile:
    """How much [m] the CoM must gain on the shrunk polygon each step while outside it.

    A trapezoidal profile: at most ``com_speed * dt``, at most ``com_accel * dt^2`` more
    than the step before, and slow enough to stop at the edge (``sqrt(2 com_accel depth)
    dt``). An inverted pendulum of height h accelerated by a moves its centre of pressure
    ``a h / g`` away from the CoM, so the default ``com_accel = g margin / h``
    (:func:`reentry_accel`) keeps the pressure inside the polygon.

    Args:
        com_speed: Fastest re-entry [m/s] (> 0).
        com_accel: Largest change of its speed [m/s^2] (> 0).
        dt: The control step [s].
    """

    def __init__(self, com_speed: float, com_accel: float, dt: float) -> None:
        self.com_speed, self.com_accel, self.dt = com_speed, com_accel, dt
        self._last = 0.0

    def step(self, depth: float) -> float:
        """This step's progress [m], ``depth`` [m] being how far the CoM is outside the
        shrunk polygon (<= 0: inside, nothing asked: ``inf``)."""
        if depth <= 0.0:
            self._last = 0.0
            return math.inf
        dt, a = self.dt, self.com_accel
        r = min(self.com_speed * dt, self._last + a * dt * dt, math.sqrt(2.0 * a * depth) * dt)
        self._last = r
        return r


def _with_heading(level: np.ndarray, current: np.ndarray) -> np.ndarray:
    """``level`` (3, 3) turned about the world z axis to the heading of ``current`` (3, 3)."""
    def yaw(R: np.ndarray) -> float:
        return math.atan2(R[1, 0], R[0, 0])

    a = yaw(current) - yaw(level)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ level

