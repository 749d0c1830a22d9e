"""Balance scenarios: a free-standing rig imitates a motion that lifts one of its feet.

Each scenario is built from bodymap's own pieces: a keyframe demonstration of the humanoid
(:func:`bodymap.motion.scripted.keyframe_demonstration`), a correspondence
(:meth:`bodymap.correspondence.Correspondence.from_weights`), the imitator standing free on
the plane (:class:`bodymap.sim.rig.PyBulletRig`, or the kinematic world), the QP controller
(:class:`bodymap.control.qp_controller.QPController`), built by
:mod:`bodymap.run.factory`, and the session loop (:func:`bodymap.run.session.run_imitation`).

=====================  =========================================================================
scenario               what happens
=====================  =========================================================================
``quadruped-arm-leg``  the human raises its right arm forward (RS.theta 0 -> 90 deg and back);
                       the AIBO-like quadruped's front-right leg follows (FR1.theta, weight 0.7)
``a1-arm-leg``         the same arm, onto the a1's front-right thigh (FR_upper_joint, weight
                       -0.6 about its standing pose: the a1's joint zero is not a stance)
``humanoid-leg-lift``  the human lifts its right leg forward (RH.theta 0 -> 35 deg and back);
                       a humanoid copies it (identity on RH.theta) and stands on its left foot
=====================  =========================================================================

With balance on, the controller shifts the weight over the other feet first, then lifts the
foot, and puts it down again at the end; with balance off the same command lifts the foot at
once and the rig tips over (or its CoM leaves the polygon of the feet on the ground).

Two facts about the exported bodies these scenarios work around, stated here so that nobody
mistakes them for the controller's:

* **Soles.** The exported humanoid's toe and heel collide as flat boxes
  (:func:`bodymap.urdf.sole_widths`), so one foot spans a real support polygon and the
  humanoid can stand on it; ``humanoid-leg-lift`` uses the built-in rig as exported.
* **Speed.** The controller is quasi-static (the CoM's projection, no dynamics). The AIBO-size
  quadruped (1.6 kg, 15 cm legs) swung at the paper's 0.05 rad/step rocks on its feet; the
  scenarios use ``RATE`` = 0.02 rad/step (0.4 rad/s), slow enough to be quasi-static.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import get_body
from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError, UnknownNameError
from bodymap.motion.scripted import Demonstration, keyframe_demonstration
from bodymap.run.factory import make_controller, make_world
from bodymap.run.options import ControllerOptions, WorldOptions
from bodymap.run.recorder import RunResult
from bodymap.run.session import run_imitation

__all__ = [
    "A1_STAND",
    "BALANCE_SCENARIOS",
    "RATE",
    "BalanceScenario",
    "get_balance_scenario",
    "run_balance",
]

DT = 0.05  # [s] control step
RATE = 0.02  # [rad/step] rate cap of the balance scenarios (see the module doc)
A1_STAND = np.array([0.0, 0.8, -1.5] * 4)  # a1: hip, thigh, calf per leg, feet under the hips


@dataclass(frozen=True)
class BalanceScenario:
    """A free-standing imitation that lifts one foot.

    Attributes:
        name: Scenario name.
        description: One line.
        imitator: Builds ``(imitator model, its URDF path)``.
        correspondence: Builds the mapping from the demonstrator and the imitator.
        demonstration: Builds the demonstration.
        lifted_foot: The foot link the motion lifts.
        start: Builds the imitator's start state from the imitator (default: its rest state).
        rate_limit: The scenario's rate cap [rad/step] (default :data:`RATE`).
        balance: The scenario's balance options (its margin, ...; ``enabled`` is set by
            :func:`run_balance`).
    """

    name: str
    description: str
    imitator: Callable[[], tuple[Any, Path]]
    correspondence: Callable[[Any, Any], Correspondence]
    demonstration: Callable[[], Demonstration]
    lifted_foot: str
    start: Callable[[Any], np.ndarray] | None = None
    rate_limit: float | None = None
    balance: BalanceOptions = field(default_factory=BalanceOptions)


# ---------------------------------------------------------------------------- pieces
def _arm_raise() -> Demonstration:
    h = get_body("humanoid")
    return keyframe_demonstration(h, [(0.0, {}), (0.5, {}), (3.0, {"RS.theta": 90}),
                                      (6.0, {"RS.theta": 90}), (8.5, {"RS.theta": 0}),
                                      (9.5, {})], dt=DT, name="right arm raised forward")


def _leg_lift() -> Demonstration:
    h = get_body("humanoid")
    return keyframe_demonstration(h, [(0.0, {}), (0.5, {}), (3.0, {"RH.theta": 35}),
                                      (6.0, {"RH.theta": 35}), (8.5, {"RH.theta": 0}),
                                      (9.5, {})], dt=DT, name="right leg lifted forward")


def _exported(name: str) -> tuple[Any, Path]:
    from bodymap.sim.urdf_file import urdf_for

    body = get_body(name)
    return body, urdf_for(body)


def _a1() -> tuple[Any, Path]:
    from bodymap.robot import Robot, pybullet_data_path

    path = pybullet_data_path("a1/a1.urdf")
    return Robot.from_urdf(path, floating_base=True), path


def _quadruped_map(h: Any, q: Any) -> Correspondence:
    return Correspondence.from_weights(h, q, {("RS.theta", "FR1.theta"): 0.7},
                                       name="right arm -> front-right leg")


def _a1_map(h: Any, a1: Any) -> Correspondence:
    c = Correspondence.from_weights(h, a1, {("RS.theta", "FR_upper_joint"): -0.6})
    # the a1's joint zero is a straight leg; the map lands the human's rest on its stance
    return Correspondence(c.matrix, c.rows, c.columns, c.demonstrator, c.imitator,
                          "right arm -> a1 front-right thigh", offset=A1_STAND)


def _humanoid_map(h: Any, imitator: Any) -> Correspondence:
    return Correspondence.from_weights(h, imitator, {("RH.theta", "RH.theta"): 1.0},
                                       name="right hip -> right hip")


BALANCE_SCENARIOS: dict[str, BalanceScenario] = {s.name: s for s in [
    BalanceScenario("quadruped-arm-leg", "human raises the right arm -> quadruped lifts its "
                    "front-right leg", lambda: _exported("quadruped"), _quadruped_map,
                    _arm_raise, "FR2"),
    BalanceScenario("a1-arm-leg", "human raises the right arm -> a1 lifts its front-right leg",
                    _a1, _a1_map, _arm_raise, "FR_toe", start=lambda r: A1_STAND.copy()),
    BalanceScenario("humanoid-leg-lift", "human lifts the right leg -> humanoid "
                    "stands on its left foot", lambda: _exported("humanoid"), _humanoid_map, _leg_lift, "RFt",
                    rate_limit=0.01,
                    # the free leg's knee and ankle are left to the one-foot balance
                    balance=BalanceOptions(com_speed=0.03, level=0.0, swing_posture=1e-4)),
]}


def get_balance_scenario(name: str) -> BalanceScenario:
    try:
        return BALANCE_SCENARIOS[name]
    except KeyError:
        raise UnknownNameError("balance scenario", name, BALANCE_SCENARIOS) from None


def run_balance(name: str, *, balance: bool = True, world: str = "pybullet",
                rate_limit: float | None = None, margin: float | None = None,
                solver: str | None = None,
                max_steps: int = 600, video: str | None = None,
                rig_options: dict[str, Any] | None = None,
                **controller_options: Any) -> RunResult:
    """Run a balance scenario; the result's arrays hold the controller's per-step record
    (``com_xy``, ``com_margin``, ``foot_lift``, ``foot_phase``, ``qp_*``) and, in PyBullet,
    the rig's (``base_position``, ``base_orientation``, ``joint_velocity``).

    Args:
        name: A key of :data:`BALANCE_SCENARIOS`.
        balance: Balance on (the QP keeps the CoM over the stance feet) or off.
        world: ``"pybullet"`` (the rig standing free on the plane) or ``"kinematic"``.
        rate_limit: Cap per DOF [rad/step] (default the scenario's, else :data:`RATE`).
        margin: Polygon margin [m] (default the scenario's).
        solver: QP solver name (default the controller's).
        max_steps: Step cap.
        video: With PyBullet, a ``.gif``/``.mp4`` path for a video of the run.
        **controller_options: More options: fields of
            :class:`~bodymap.control.options.QPOptions` or of
            :class:`~bodymap.balance.options.BalanceOptions`.

    The summary gains ``balance`` with the run's tilt, margin and lift measurements.
    """
    from bodymap.control.options import QPOptions

    if world not in ("pybullet", "kinematic"):
        raise ConfigError(f"world={world!r}; expected 'pybullet' or 'kinematic'")
    sc = get_balance_scenario(name)
    model, urdf = sc.imitator()
    demo = sc.demonstration()
    C = sc.correspondence(demo.body, model)
    start = model.rest_state() if sc.start is None else sc.start(model)
    if rate_limit is None:
        rate_limit = RATE if sc.rate_limit is None else sc.rate_limit
    qp_names = {f.name for f in fields(QPOptions)}
    qp = {k: v for k, v in controller_options.items() if k in qp_names}
    more = {k: v for k, v in controller_options.items() if k not in qp_names}
    if margin is not None:
        more["margin"] = margin
    controller = make_controller(ControllerOptions("qp", gain=0.5, solver=solver),
                                 replace(sc.balance, enabled=balance, **more), model,
                                 rate=rate_limit, urdf=urdf, floating_base=True, **qp)
    w = make_world(WorldOptions(world, free_base=True, video=video), model, DT, urdf=urdf,
                   free_base=True, rest_state=start, **(rig_options or {}))
    if world == "pybullet":
        # one control step holding the start pose before the run's reset: the rig has then
        # settled on its feet once (the one-foot humanoid balance is that sensitive to how
        # it starts; the runs' tests were measured so)
        w.apply(start)
    try:
        result = run_imitation(demo, C, model, controller, w, max_steps=max_steps, start=start,
                               name=name, fk="rigid", on_step=getattr(w, "on_step", None))
        finish = getattr(w, "finish", None)
        if finish is not None:
            result.extras.update(finish() or {})
    finally:
        w.close()
    result.summary["balance"] = measure(result, controller.foot_index(sc.lifted_foot))
    result.summary["balance"]["on"] = balance
    return result


def measure(result: RunResult, lifted: int) -> dict[str, float]:
    """Tilt, margin and lift of a balance run (from its arrays)."""
    a = result.arrays
    out: dict[str, float] = {
        "min_com_margin_m": float(np.nanmin(a["com_margin"])),
        "max_foot_lift_m": float(np.nanmax(a["foot_lift"][:, lifted])),
        "max_slack": float(np.nanmax(a["qp_slack"])),
    }
    if "base_orientation" in a:
        q = np.asarray(a["base_orientation"], dtype=float)
        # angle between the base's z axis and the world's: R[2, 2] = 1 - 2 (x^2 + y^2)
        c = 1.0 - 2.0 * (q[:, 0] ** 2 + q[:, 1] ** 2)
        tilt = np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))
        out["max_tilt_deg"] = float(np.nanmax(tilt))
        out["final_tilt_deg"] = float(tilt[-1])
    return out
