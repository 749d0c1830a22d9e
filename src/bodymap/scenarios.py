"""The paper's examples (Figs. 4-7, metric plots Figs. 8-15) as named, runnable scenarios."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bodymap.bodies import get_body
from bodymap.errors import UnknownNameError
from bodymap.mappings import get_mapping
from bodymap.motion.scripted import Demonstration, function_demonstration, keyframe_demonstration

DT = 0.05  # [s] demonstration and control step of the paper reproductions
RATE = 0.05  # [rad/step] the default rate cap (1 rad/s at DT)
SEVERE_RATE = 0.005  # [rad/step] the severe cap of Fig. 6 right (0.1 rad/s)


# ---------------------------------------------------------------------- demonstrations
def arms_and_legs() -> Demonstration:
    """Figs. 4-5: the humanoid moves both arms, both legs and bends its torso sideways."""
    h = get_body("humanoid")
    return keyframe_demonstration(h, [
        (0.0, {}),
        (1.5, {"LS.phi": 60, "LS.theta": -20, "RS.theta": 50, "RS.phi": 20, "LH.theta": -30,
               "LK.theta": 40, "torso.theta": 10}),
        (3.0, {"LS.phi": 30, "LE.theta": -60, "RS.theta": 80, "RE.theta": 45, "RH.theta": 20,
               "RH.phi": 15, "RK.theta": -50, "LH.theta": -10, "LK.theta": 20}),
        (4.5, {"LS.phi": 45, "LS.theta": -30, "LE.theta": -30, "RS.theta": 30, "RS.phi": 10,
               "RE.theta": 20, "LH.theta": -15, "LK.theta": 10, "RH.theta": 0, "RH.phi": 0,
               "RK.theta": 0}),
        (5.0, {}),
    ], dt=DT, name="arms-and-legs")


def arm_across_body(body: str = "humanoid") -> Demonstration:
    """Fig. 2: the right arm moves forward and across to the body's left; the left leg lifts."""
    b = get_body(body)
    legs = body == "humanoid"
    return keyframe_demonstration(b, [
        (0.0, {}),
        (1.5, {"RS.theta": 90, "RS.phi": -30, "RE.theta": 30,
               **({"LH.theta": -40, "LK.theta": 60} if legs else {})}),
        (3.0, {"RS.theta": 60, "RS.phi": -20, **({"LH.theta": -20, "LK.theta": 30} if legs else {})}),
        (3.5, {}),
    ], dt=DT, name="arm-across-body")


def left_arm_loop() -> Demonstration:
    """Fig. 6 right: the left arm rises (1 s) and then draws a loop of 30 deg radius (4 s)."""
    h = get_body("humanoid")
    d = math.radians

    def ramp(t: np.ndarray) -> np.ndarray:
        s = np.clip(t / 1.0, 0.0, 1.0)
        return s**3 * (10 - 15 * s + 6 * s * s)

    def angle(t: np.ndarray) -> np.ndarray:
        return 2 * math.pi * np.clip((t - 1.0) / 4.0, 0.0, 1.0)

    return function_demonstration(h, 5.0, DT, {
        "LS.theta": lambda t: ramp(t) * (d(-40) + d(30) * np.sin(angle(t))),
        "LS.phi": lambda t: ramp(t) * (d(50) + d(30) * np.cos(angle(t))),
    }, name="left-arm-loop")


def v_left_rising() -> Demonstration:
    """Fig. 7: the "V"'s left segment rises (a human lifting the left arm) and swings forward."""
    v = get_body("v")
    return keyframe_demonstration(v, [
        (0.0, {}),
        (2.0, {"LA.phi": 55, "LA.theta": -20}),
        (2.5, {}),
    ], dt=DT, name="v-left-rising")


# ---------------------------------------------------------------------- scenarios
@dataclass(frozen=True)
class Scenario:
    """A paper example: bodies, mapping, demonstration and the run's defaults.

    Attributes:
        name: Scenario name (``fig4-identity`` ...).
        figure: The paper's figures it reproduces.
        description: One line.
        mapping: Name of the correspondence (:mod:`bodymap.mappings`).
        demonstration: Builds the demonstration.
        rate_limit: Default rate cap [rad/step].
        tracked: Segments whose tip paths are measured (e.g. the loop of Fig. 6).
        absolute_claim: ``"zero"`` or ``"nonzero"``: where the absolute-state metric ends
            (the paper states it for Figs. 8 and 9; for the others it is bodymap's own).
        impersistence: The rate cap makes the imitator miss its subgoals (Fig. 6 right): the
            report contrasts the run with the same demonstration uncapped.
    """

    name: str
    figure: str
    description: str
    mapping: str
    demonstration: Callable[[], Demonstration]
    rate_limit: float = RATE
    tracked: tuple[str, ...] = ()
    absolute_claim: str = "nonzero"
    impersistence: bool = False

    @property
    def demonstrator(self) -> str:
        return get_mapping(self.mapping).demonstrator or ""

    @property
    def imitator(self) -> str:
        return get_mapping(self.mapping).imitator or ""


SCENARIOS: dict[str, Scenario] = {s.name: s for s in [
    Scenario("fig4-identity", "Figs. 4 left, 8", "humanoid -> humanoid, identity mapping",
             "fig4-identity", arms_and_legs, tracked=("LW", "RW"), absolute_claim="zero"),
    Scenario("fig4-mirror", "Figs. 4 right, 9",
             "humanoid -> humanoid, left/right limbs swapped with azimuth weight -1",
             "fig4-mirror", arms_and_legs, tracked=("LW", "RW")),
    Scenario("fig5-quadruped-legs", "Figs. 5 left, 10",
             "humanoid -> AIBO-like quadruped, first two segments of each limb -> a leg",
             "fig5-quadruped-legs", arms_and_legs, tracked=("FL2", "FR2")),
    Scenario("fig5-puppeteer", "Figs. 5 right, 11",
             "humanoid -> quadruped, right arm -> neck and head, left arm -> tail",
             "fig5-puppeteer", arms_and_legs, tracked=("head", "tail")),
    Scenario("fig6-partial", "Figs. 6 left, 12",
             "humanoid -> upper-torso humanoid, legs ignored (zero rows)",
             "fig6-partial", arm_across_body, tracked=("RW",), absolute_claim="zero"),
    Scenario("fig6-impersistence", "Figs. 6 right, 13",
             "as fig6-partial, a left-arm loop under a severe rate cap: impersistence",
             "fig6-partial", left_arm_loop, rate_limit=SEVERE_RATE, tracked=("LW",),
             absolute_claim="zero", impersistence=True),
    Scenario("fig7-v-arm", "Figs. 7 left, 14",
             "\"V\" (waist and hand markers) -> humanoid, one-to-many onto the left arm",
             "fig7-v-arm", v_left_rising, tracked=("LW",)),
    Scenario("fig7-v-arm-leg", "Figs. 7 right, 15",
             "\"V\" -> humanoid, one-to-many onto the left arm and the left leg",
             "fig7-v-arm-leg", v_left_rising, tracked=("LW", "LAn")),
]}


def get_scenario(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise UnknownNameError("scenario", name, SCENARIOS) from None


__all__ = [
    "DT",
    "RATE",
    "SCENARIOS",
    "SEVERE_RATE",
    "Scenario",
    "arm_across_body",
    "arms_and_legs",
    "get_scenario",
    "left_arm_loop",
    "v_left_rising",
]
