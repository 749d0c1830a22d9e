"""The balance options of a free-standing rig (feet, support, foot phases), typed and frozen.

One :class:`BalanceOptions` says whether the controller balances and how: the feet it
stands on, the margin of the support polygon, how fast the CoM is brought back into it, when
a foot is lifted, held, released and landed. Every option is checked once, in
``__post_init__`` (a :class:`~bodymap.errors.ConfigError` names the option and the range
expected). The feet and ``contact_tol`` also serve a free-standing rig without balance (the
recorded foot lifts and CoM margins).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bodymap.errors import ConfigError

__all__ = ["BALANCE_MODELS", "BalanceOptions"]

#: The balance models (:attr:`BalanceOptions.model`).
BALANCE_MODELS = ("static", "zmp")


@dataclass(frozen=True)
class BalanceOptions:
    """How a free-standing rig keeps its balance (see :mod:`bodymap.control.qp_controller`).

    Attributes:
        enabled: Keep the CoM over the support polygon and the stance feet planted (needs a
            floating base); ``None``: on for a floating base (:meth:`active`).
        feet: Foot links (default: the ``feet`` of the controller's ``absolute_model`` if it
            declares them, else :class:`~bodymap.robot.Robot`'s choice for a floating base).
            Links fixed to the same body make one foot.
        margin: The polygon is shrunk by this much [m] (>= 0).
        com_speed: Fastest the CoM is asked to re-enter the polygon [m/s] (> 0).
        com_accel: Largest change of that re-entry speed [m/s^2] (> 0); ``None``:
            ``g * margin / h`` with h the CoM's height at the start (the centre of pressure
            of an inverted pendulum so accelerated stays within the margin).
        lift_height: A foot is wanted in the air while the subgoal (set on the pose the robot
            stood in at the start) puts it more than this above the lowest foot [m]; wanted
            down again below half of it.
        move_threshold: A foot is also wanted in the air while the subgoal (judged the same
            way) moves any of its contact points more than this from where it stood [m] (> 0):
            a scripted motion from a standing pose slides or swings a foot forward before it
            rises, and a planted leg cannot follow it. ``inf``: off, for targets that never
            pass through the start pose (a motion-capture clip: every foot would count as
            moved; :mod:`bodymap.retarget` turns it off).
        swing_posture: Weight of the posture term on the DOFs nobody imitates of the legs
            in the air (>= 0; those of the legs on the ground have the QP's ``posture``): 0
            leaves a free leg to the balance, larger keeps it from flailing.
        line_margin: Two or more feet whose contact points lie on one line (a trot's
            diagonal pair of point feet) support a CoM within this distance of the line [m]
            (the band is ``margin + line_margin`` wide on each side, shrunk by ``margin``):
            balance on a line is dynamic. 0: static balance only.
        contact_tol: A foot within this height of the ground touches it [m].
        release_tol: A foot is released once the CoM is within this of the full margin [m].
        foot_gain: Fraction of a held foot's drift from its anchor corrected per step, in
            [0, 1].
        level: Weight of a term turning the base back upright (the QP's ``gain`` of its tilt
            per step; >= 0): the weight is shifted by the legs, not by tipping the trunk.
        land_tol: A lifted foot lands once the subgoal no longer lifts it, it is within
            ``contact_tol`` of the ground and either its leg's imitated DOFs are within this
            of the subgoal [rad] (> 0) or it is down on the ground.
        unload_depth: Before a foot is released the CoM is brought this fraction of the way
            from the edge of the remaining polygon to its deepest point, in [0, 1).
        lift_feet: Let the subgoal lift feet; if false every foot that stands at the start
            stays held.
        held_weight: While a foot the subgoal wants to lift is still held on the ground, the
            weights of the imitated DOFs that move it are scaled by this factor in [0, 1].
        com_support: Keep the CoM over the support polygon (the quasi-static constraint).
            False: the stance feet are held and the feet in the air kept above the ground,
            but the CoM is free (a motion retargeted with the demonstrator's contact timing
            in the kinematic world, where the CoM margin is recorded, not imposed).
        model: ``"static"`` (the CoM's projection in the polygon, the default) or ``"zmp"``
            (also the linear inverted pendulum's ZMP of each step in the polygon and the
            CoM's vertical acceleration bounded, :mod:`bodymap.control.zmp`; the step
            records the ZMP margin). ``--balance-model``
        com_accel_z: With ``model="zmp"``, the largest vertical acceleration of the CoM
            [m/s^2] (> 0).
        joint_accel: With ``model="zmp"``, the largest joint acceleration [rad/s^2] (> 0;
            ``inf``: unbounded), which keeps the motors within their effort.
        yaw_moment: With ``model="zmp"``, the largest rate of the centroidal angular
            momentum about the vertical, as a lever [m] times the robot's weight (> 0):
            what friction under the feet can hold.

    Raises:
        ConfigError: a bad value (the message names the option and the range expected).
    """

    enabled: bool | None = None
    feet: tuple[str, ...] | None = None
    margin: float = 0.02
    com_speed: float = 0.1
    com_accel: float | None = None
    lift_height: float = 0.02
    move_threshold: float = 0.01
    swing_posture: float = 0.1
    line_margin: float = 0.03
    contact_tol: float = 0.01
    release_tol: float = 0.002
    foot_gain: float = 0.5
    level: float = 1.0
    land_tol: float = 0.002
    unload_depth: float = 0.75
    lift_feet: bool = True
    held_weight: float = 0.0
    com_support: bool = True
    model: str = "static"
    com_accel_z: float = 2.0
    yaw_moment: float = 0.05
    joint_accel: float = 50.0

    def __post_init__(self) -> None:
        for label in ("margin", "lift_height", "line_margin", "contact_tol", "swing_posture",
                      "release_tol"):
            v = getattr(self, label)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"{label}={v!r}; expected a finite length >= 0 [m]")
        if not (math.isfinite(self.com_speed) and self.com_speed > 0):
            raise ConfigError(f"com_speed={self.com_speed!r}; expected a finite number > 0")
        if not (self.move_threshold > 0):
            raise ConfigError(f"move_threshold={self.move_threshold!r}; expected a length > 0 "
                              "[m] or inf (off)")
        if not (0 <= self.foot_gain <= 1):
            raise ConfigError(f"foot_gain={self.foot_gain!r}; expected a fraction in [0, 1]")
        if not (math.isfinite(self.level) and self.level >= 0):
            raise ConfigError(f"level={self.level!r}; expected a finite weight >= 0")
        if not (self.land_tol > 0):
            raise ConfigError(f"land_tol={self.land_tol!r}; expected > 0 [rad]")
        a = self.com_accel
        if a is not None and not (math.isfinite(a) and a > 0):
            raise ConfigError(f"com_accel={a!r}; expected a finite number > 0 [m/s^2]")
        if not (0 <= self.unload_depth < 1):
            raise ConfigError(f"unload_depth={self.unload_depth!r}; expected a fraction in "
                              "[0, 1)")
        if not (0 <= self.held_weight <= 1):
            raise ConfigError(f"held_weight={self.held_weight!r}; expected a factor in [0, 1]")
        if self.model not in BALANCE_MODELS:
            raise ConfigError(f"model={self.model!r}; expected one of {', '.join(BALANCE_MODELS)}")
        for label in ("com_accel_z", "yaw_moment"):
            v = getattr(self, label)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{label}={v!r}; expected a finite number > 0")
        if not (self.joint_accel > 0):
            raise ConfigError(f"joint_accel={self.joint_accel!r}; expected > 0 [rad/s^2] or inf")
        if isinstance(self.feet, str):
            raise ConfigError(f"feet={self.feet!r}; expected a sequence of link names")
        for name in ("margin", "com_speed", "lift_height", "move_threshold", "swing_posture",
                     "line_margin", "contact_tol", "release_tol", "foot_gain", "level",
                     "land_tol", "unload_depth", "held_weight", "com_accel_z", "yaw_moment", "joint_accel"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "com_accel", None if a is None else float(a))
        object.__setattr__(self, "lift_feet", bool(self.lift_feet))
        object.__setattr__(self, "com_support", bool(self.com_support))
        object.__setattr__(self, "enabled", None if self.enabled is None else bool(self.enabled))
        if self.feet is not None:
            object.__setattr__(self, "feet", tuple(str(f) for f in self.feet))

    def active(self, floating_base: bool) -> bool:
        """Whether balance is on for a rig (``enabled``, by default on for a floating base)."""
        return bool(floating_base) if self.enabled is None else self.enabled

