"""The correspondence matrices of the paper's examples (Figs. 4-7), by name.

| name | demonstrator -> imitator | mapping |
|---|---|---|
| fig4-identity | humanoid -> humanoid | identity |
| fig4-mirror | humanoid -> humanoid | left/right limbs swapped, azimuth weight -1; torso, head identity |
| fig5-quadruped-legs | humanoid -> quadruped | first 2 of 3 segments of each limb -> dog leg |
| fig5-puppeteer | humanoid -> quadruped | RS, RE -> neck, head; LS -> tail |
| fig6-partial | humanoid -> upper-torso | legs ignored (zero rows), upper body identity |
| fig7-v-arm | v -> humanoid | LA -> LS 1, LE 0.5, LW 0.25 (theta and phi) |
| fig7-v-arm-leg | v -> humanoid | fig7-v-arm plus LA -> LH, LK, LAn as in Sec. VI-A.4 |
"""

from __future__ import annotations

from collections.abc import Callable

from bodymap.bodies import get_body, humanoid, quadruped, upper_torso, v_body
from bodymap.correspondence import Correspondence
from bodymap.errors import UnknownNameError


def _both(pairs: list[tuple[str, str]], w: float = 1.0) -> dict[tuple[str, str], float]:
    return {(f"{a}.{k}", f"{b}.{k}"): w for a, b in pairs for k in ("theta", "phi")}


def fig4_identity() -> Correspondence:
    h = humanoid()
    return Correspondence.identity(h, name="fig4-identity")


def fig4_mirror() -> Correspondence:
    return Correspondence.mirror(humanoid(), unpaired="identity", name="fig4-mirror")


def fig5_quadruped_legs() -> Correspondence:
    pairs = [("RS", "FR1"), ("RE", "FR2"), ("LS", "FL1"), ("LE", "FL2"),
             ("RH", "BR1"), ("RK", "BR2"), ("LH", "BL1"), ("LK", "BL2")]
    return Correspondence.from_weights(humanoid(), quadruped(), _both(pairs),
                                       name="fig5-quadruped-legs")


def fig5_puppeteer() -> Correspondence:
    pairs = [("RS", "neck"), ("RE", "head"), ("LS", "tail")]
    return Correspondence.from_weights(humanoid(), quadruped(), _both(pairs),
                                       name="fig5-puppeteer")


def fig6_partial() -> Correspondence:
    upper = ["torso", "head", "LS", "LE", "LW", "RS", "RE", "RW"]
    return Correspondence.from_weights(humanoid(), upper_torso(), _both([(s, s) for s in upper]),
                                       name="fig6-partial")


def fig7_v_arm() -> Correspondence:
    w = {}
    for seg, weight in (("LS", 1.0), ("LE", 0.5), ("LW", 0.25)):
        w[("LA.theta", f"{seg}.theta")] = weight
        w[("LA.phi", f"{seg}.phi")] = weight
    return Correspondence.from_weights(v_body(), humanoid(), w, name="fig7-v-arm")


def fig7_v_arm_leg() -> Correspondence:
    w = {(r, c): x for r, c, x in fig7_v_arm().nonzero()}
    w.update({
        ("LA.theta", "LH.theta"): 0.2,
        ("LA.phi", "LH.phi"): 1.0,
        ("LA.theta", "LK.theta"): -1.0,
        ("LA.theta", "LAn.theta"): 0.05,
        ("LA.phi", "LAn.phi"): 0.05,
    })
    return Correspondence.from_weights(v_body(), humanoid(), w, name="fig7-v-arm-leg")


PAPER_MAPPINGS: dict[str, Callable[[], Correspondence]] = {
    "fig4-identity": fig4_identity,
    "fig4-mirror": fig4_mirror,
    "fig5-quadruped-legs": fig5_quadruped_legs,
    "fig5-puppeteer": fig5_puppeteer,
    "fig6-partial": fig6_partial,
    "fig6-impersistence": fig6_partial,
    "fig7-v-arm": fig7_v_arm,
    "fig7-v-arm-leg": fig7_v_arm_leg,
}


def get_mapping(name: str) -> Correspondence:
    """A paper mapping by name (see :data:`PAPER_MAPPINGS`)."""
    try:
        return PAPER_MAPPINGS[name]()
    except KeyError:
        raise UnknownNameError("mapping", name, PAPER_MAPPINGS) from None


__all__ = ["PAPER_MAPPINGS", "get_body", "get_mapping"]
