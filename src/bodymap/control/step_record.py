"""What one QP step reports: :class:`StepRecord`, a frozen record read by name.

The session hands each step's record to the recorder, which turns the steps' values into
one array per name (``trace.npz``). A record reads like a mapping of its names (only those
the step has: the feet's values for a rig with feet, the base pose in the kinematic world).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["STATUS_CODES", "StepRecord"]

#: ``qp_status`` codes recorded per step (also in the controller's ``params()``).
STATUS_CODES: dict[str, int] = {
    "solved": 0,
    "solved_inaccurate": 1,
    "relaxed": 2,  # infeasible with hard stance feet; solved with soft feet
    "infeasible": -1,
    "max_iter": -2,
    "unbounded": -3,
    "time_limit": -4,
    "rejected": -5,
    "failed": -6,
}


@dataclass(slots=True, eq=False)
class StepRecord(Mapping):
    """One QP step's outcome, by name (made new each step and not changed after: a plain
    slotted record, as cheap to build as a dict; a frozen dataclass costs ~3 us more).

    Read as a mapping, it has the names whose value is not None, in this order.

    Attributes:
        support_margin: Signed distance of the CoM to the polygon the QP keeps it in [m]
            (with balance), else None.
        com_margin: Its signed distance to the support of the feet on the ground [m]
            (positive inside; nan without feet).
        foot_phase: (n_feet,) int8 each foot's phase (a rig with feet), else None.
        foot_lift: (n_feet,) each foot's height above its ground [m] (a rig with feet).
        com_xy: (2,) the CoM over the ground [m] (nan for a mounted rig).
        base_position, base_orientation: (3,), (4,) xyzw the base pose the step reaches
            (a free-standing rig in the kinematic world), else None.
        qp_status: A code of :data:`STATUS_CODES`.
        qp_slack: Largest slack used by a soft constraint [m].
        qp_limit_excess: How far the next state leaves the joint limits (0 inside) [rad].
        qp_active: Number of active bounds and rows.
        qp_solve_time: Wall time of the solver [s].
        qp_step_time: Wall time of the whole step [s].
        zmp_margin: Signed distance of the step's ZMP (linear inverted pendulum, from the
            CoM's planned motion) to the polygon of the held feet [m] (balance model
            ``"zmp"``), else None.
    """

    support_margin: float | None
    com_margin: float
    foot_phase: np.ndarray | None
    foot_lift: np.ndarray | None
    com_xy: np.ndarray
    base_position: np.ndarray | None
    base_orientation: np.ndarray | None
    qp_status: int
    qp_slack: float
    qp_limit_excess: float
    qp_active: int
    qp_solve_time: float
    qp_step_time: float
    zmp_margin: float | None = None

    def __getitem__(self, name: str) -> Any:
        try:
            value = getattr(self, name)
        except (AttributeError, TypeError):
            raise KeyError(name) from None
        if value is None or name not in _NAMES:
            raise KeyError(name)
        return value

    def __iter__(self) -> Iterator[str]:
        return (name for name in _NAMES if getattr(self, name) is not None)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def __bool__(self) -> bool:
        return True  # the qp_ names are always there

    def as_dict(self) -> dict[str, Any]:
        """The record as a dict of its names (faster than ``dict(record)``)."""
        return {name: v for name in _NAMES if (v := getattr(self, name)) is not None}


_NAMES = tuple(f for f in StepRecord.__dataclass_fields__)
