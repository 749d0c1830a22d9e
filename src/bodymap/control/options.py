"""The QP controller's own options (cost, bounds, solver), typed, frozen, checked once.

:class:`QPOptions` holds what every QP step uses whatever the rig: the gain towards the
subgoal, the velocity bound, the weights and norm of the induced metrics, the small
regularising terms and the solver. What concerns the feet and the CoM (a free-standing rig)
is :class:`bodymap.balance.options.BalanceOptions`. Each option is checked once, in
``__post_init__``, and a bad value raises :class:`~bodymap.errors.ConfigError` naming the
option and the range expected; the controller then never checks again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from bodymap.control.solvers import DEFAULT_SOLVER
from bodymap.errors import ConfigError, UnknownNameError

__all__ = ["NORMS", "QPOptions"]

NORMS = ("l2", "l1")
CHECKS = ("primal", "none")


@dataclass(frozen=True)
class QPOptions:
    """Options of :class:`bodymap.control.qp_controller.QPController`'s cost and solver.

    Attributes:
        gain: Fraction of the error to the subgoal removed per step, (0, 1] (the paper's 0.5).
        rate_limit: Cap on each DOF's change per step [rad/step]: one number, ``inf``, or a
            mapping ``{dof: cap}`` (others ``default_rate``). The velocity bound is
            ``min(rate_limit, v_max * dt)`` with ``v_max`` from the URDF.
        weights: ``(relative, absolute, action, effect)`` weights of the induced metrics,
            >= 0, not all 0; default ``(1, 0, 0, 0)`` (the metric the paper minimises). Three
            values are the paper's three metrics (effect 0). The effect term
            (:class:`~bodymap.control.tasks.EffectTask`) needs the map's effect pairs.
        norm: ``"l2"`` (squared, smooth) or ``"l1"`` (the paper's metric, exactly).
        solver: ``"daqp"`` (fast path, default), ``"daqp-kkt"``, ``"osqp"`` or
            ``"qpsolvers:<backend>"`` (an unknown name fails at the controller's ``reset``).
        damping: Weight of ``0.5 * damping * ||x||^2`` (> 0).
        penalty: Cost per unit of slack of the soft constraints (> 0).
        posture: Weight of a term holding the DOFs with eps = 0 at the run's start (as the
            paper controller does; in a physics world they would otherwise sag), >= 0;
            ``None``: 1, or 1e-4 with balance (:meth:`posture_weight`). With balance on it
            also picks, among the ways to shift the weight, the one that moves the stance
            legs least (a straight leg tilting rather than a knee folding), small enough not
            to hold back the imitated DOFs, and the posture held is the one at the last
            change of a foot's phase.
        limit_margin: The steps keep this far inside each joint's limits [rad] ([m] for a
            prismatic joint; 0: up to them). In physics a joint held at its limit under load
            deflects past it (a landing quadruped's leg by ~0.02 rad); :mod:`bodymap.retarget`
            keeps 0.02 rad in PyBullet.
        default_rate: Cap for DOFs a rate mapping does not name [rad/step].
        check: ``"primal"`` (fast path: an answer violating a bound or row by more than
            ``1e-6 (1 + max cap)`` is downgraded, by more than 1e-3 rejected) or ``"none"``.
        solver_settings: Passed to the solver (daqp settings, OSQP settings, ...).
        self_collision: Keep the robot's link pairs that can collide
            (:class:`bodymap.collision.CollisionModel`) ``collision_margin`` apart
            (:class:`~bodymap.control.constraints.SelfCollision`).
        collision_margin: The distance kept between two links [m], >= 0.
        ground: Keep the lowest point of every link at or above the ground
            (:class:`~bodymap.control.constraints.AboveGround`; a free-standing rig only).

    Raises:
        ConfigError: a bad value (the message names the option and the range expected).
    """

    gain: float = 0.5
    rate_limit: float | Mapping[str, float] = 0.05
    weights: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
    norm: str = "l2"
    solver: str = DEFAULT_SOLVER
    damping: float = 1e-6
    penalty: float = 1e3
    posture: float | None = None
    limit_margin: float = 0.0
    default_rate: float = 0.05
    check: str = "primal"
    solver_settings: Mapping[str, Any] = field(default_factory=dict)
    self_collision: bool = False
    collision_margin: float = 0.005
    ground: bool = False

    def __post_init__(self) -> None:
        gain = self.gain
        if not (0 < gain <= 1):
            raise ConfigError(f"gain={gain!r}; expected a fraction in (0, 1]")
        weights = self.weights
        try:
            w = tuple(float(v) for v in weights)
        except (TypeError, ValueError):
            w = ()
        if len(w) == 3:
            w = (*w, 0.0)
        if len(w) != 4 or not all(math.isfinite(v) and v >= 0 for v in w) or not any(w):
            raise ConfigError(f"weights={weights!r}; expected (relative, absolute, action"
                              "[, effect]) >= 0, not all 0")
        if self.norm not in NORMS:
            raise ConfigError(f"norm={self.norm!r}; expected 'l2' or 'l1'")
        for label in ("damping", "penalty"):
            v = getattr(self, label)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{label}={v!r}; expected a finite number > 0")
        rate = self.rate_limit
        if isinstance(rate, Mapping):
            rate = MappingProxyType({str(k): float(v) for k, v in rate.items()})
            caps = list(rate.values())
        else:
            rate = float(rate)
            caps = [rate]
        for r in [*caps, self.default_rate]:
            if not (r > 0):
                raise ConfigError(f"rate limit {r!r}; expected a positive cap [rad/step] or inf")
        posture = self.posture
        if posture is not None and not (math.isfinite(posture) and posture >= 0):
            raise ConfigError(f"posture={posture!r}; expected a finite weight >= 0")
        lm = self.limit_margin
        if not (math.isfinite(lm) and lm >= 0):
            raise ConfigError(f"limit_margin={lm!r}; expected a finite angle >= 0 "
                              "[rad] ([m] for prismatic joints)")
        if self.check not in CHECKS:
            raise ConfigError(f"check={self.check!r}; expected 'primal' or 'none'")
        if not isinstance(self.solver, str):
            raise ConfigError(f"solver={self.solver!r}; expected a solver name (a string)")
        cm = self.collision_margin
        if not (isinstance(cm, (int, float)) and math.isfinite(cm) and 0 <= cm <= 0.5):
            raise ConfigError(f"collision_margin={cm!r}; expected a distance in [0, 0.5] [m]")
        for flag in ("self_collision", "ground"):
            if not isinstance(getattr(self, flag), (bool, np.bool_)):
                raise ConfigError(f"{flag}={getattr(self, flag)!r}; expected True or False")
            object.__setattr__(self, flag, bool(getattr(self, flag)))
        object.__setattr__(self, "collision_margin", float(cm))
        settings = MappingProxyType(dict(self.solver_settings or {}))
        for name, value in (("gain", float(gain)), ("weights", w), ("rate_limit", rate),
                            ("damping", float(self.damping)),
                            ("penalty", float(self.penalty)),
                            ("posture", None if posture is None else float(posture)),
                            ("limit_margin", float(lm)),
                            ("default_rate", float(self.default_rate)),
                            ("solver_settings", settings)):
            object.__setattr__(self, name, value)

    def posture_weight(self, balance: bool) -> float:
        """The posture term's weight: :attr:`posture`, by default 1 (1e-4 with balance on:
        the stance legs then shift the weight, nearly free)."""
        if self.posture is not None:
            return self.posture
        return 1e-4 if balance else 1.0

    def caps(self, dof_names: Sequence[str], velocity_limit: np.ndarray,
             dt: float) -> np.ndarray:
        """Each DOF's cap per step, ``min(rate_limit, v_max dt)`` (m,) [rad/step], for the
        DOFs ``dof_names`` (m,) with velocity limits ``velocity_limit`` (m,) [rad/s] and
        the step ``dt`` [s].

        Raises:
            UnknownNameError: the rate limit names a DOF that is not among ``dof_names``.
        """
        rate_limit = self.rate_limit
        if isinstance(rate_limit, Mapping):
            unknown = set(rate_limit) - set(dof_names)
            if unknown:
                raise UnknownNameError("imitator DOF (rate limit)", min(unknown),
                                       tuple(dof_names))
            rate = np.array([rate_limit.get(n, self.default_rate) for n in dof_names])
        else:
            rate = np.full(len(dof_names), float(rate_limit))
        return np.minimum(rate, velocity_limit * dt)
