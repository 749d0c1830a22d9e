"""Built-in bodies: full humanoid, upper-torso humanoid, AIBO-like quadruped, dual-arm rig, "V".

Proportions: a 1.75 m human from standard anthropometric segment ratios (hip joint at
0.93 m, shoulders at 1.43 m, upper arm 0.30, forearm 0.26, hand 0.19, thigh and shank 0.43,
foot 0.20 m) and a dog the size of Sony's AIBO ERS-7 (hip spacing 0.13 x 0.10 m, upper and
lower leg 0.07 m, 1.6 kg).

Conventions (DESIGN.md §4): x forward, y left, z up. Fixed segments (clavicles, pelvis,
zero-length "mounts") place each limb so that **the rest state of every movable DOF is 0**
and, at rest, limbs hang straight down; at rest both forward kinematics draw the same body.

In the rigid chain (the URDF, PyBullet, and ``fk="rigid"``) a limb's ``theta`` swings it
fore and aft (for the left limbs of a human negative is forward; the right limbs mirror
this) and its ``phi`` moves it sideways (positive is away from the body on both sides).
Hence the mirror of a left-side state is the right-side state with ``theta`` negated and
``phi`` kept. In the paper's additive-angle FK a hanging limb sits at the pole
``Phi = -90 deg``, where ``theta`` changes nothing: there ``phi`` raises the limb sideways
as in the rigid chain, but a fore/aft swing or a knee bend is not drawn the same way (the
difference DESIGN.md §4 documents; metrics, which live in joint space, are unaffected).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from bodymap.body import Body, Segment, deg_range
from bodymap.errors import UnknownNameError

D = math.radians


def _mov(name: str, length: float, parent: str, theta: tuple[float, float],
         phi: tuple[float, float], radius: float) -> Segment:
    """A movable segment with ranges in degrees."""
    return Segment(name, length, parent, deg_range(*theta), deg_range(*phi), radius)


def _fix(name: str, length: float, parent: str, theta: float, phi: float,
         radius: float = 0.03) -> Segment:
    """A fixed segment with paper-relative angles in degrees."""
    return Segment.fixed(name, length, parent, D(theta), D(phi), radius)


def _mirror_theta(r: tuple[float, float]) -> tuple[float, float]:
    return (-r[1], -r[0])


def _arm(side: str, parent: str, shoulder: float) -> list[Segment]:
    """Clavicle, shoulder mount and the three arm segments (S, E, W) of one side."""
    s = 1.0 if side == "L" else -1.0
    th = (lambda r: r) if side == "L" else _mirror_theta
    return [
        _fix(f"{side}Cl", shoulder, parent, 90 * s, -90, 0.05),
        _fix(f"{side}Sm", 0.0, f"{side}Cl", 0, -90),
        _mov(f"{side}S", 0.30, f"{side}Sm", th((-180, 60)), (-30, 170), 0.045),
        _mov(f"{side}E", 0.26, f"{side}S", th((-150, 0)), (-60, 60), 0.038),
        _mov(f"{side}W", 0.19, f"{side}E", th((-80, 70)), (-45, 45), 0.03),
    ]


def _leg(side: str) -> list[Segment]:
    """Pelvis offset, hip mount, thigh (H), shank (K), ankle (An) and fixed foot (Ft)."""
    s = 1.0 if side == "L" else -1.0
    th = (lambda r: r) if side == "L" else _mirror_theta
    return [
        _fix(f"{side}Pv", 0.09, "waist", 90 * s, 0, 0.07),
        _fix(f"{side}Hm", 0.0, f"{side}Pv", 0, -90),
        _mov(f"{side}H", 0.43, f"{side}Hm", th((-120, 30)), (-30, 60), 0.07),
        _mov(f"{side}K", 0.43, f"{side}H", th((0, 150)), (-15, 15), 0.05),
        _mov(f"{side}An", 0.07, f"{side}K", th((-20, 45)), (-25, 25), 0.04),
        # The foot points forward and the heel back: at rest the ankle segment has
        # Theta = +-90, Phi = -90, so these relative angles make Theta = 0 and 180, Phi = 0.
        _fix(f"{side}Ft", 0.20, f"{side}An", -90 * s, 90, 0.04),
        _fix(f"{side}Hl", 0.06, f"{side}An", 90 * s, 90, 0.04),
    ]


def _upper_body() -> list[Segment]:
    return [
        _fix("TRm", 0.0, "waist", 0, 90),
        _mov("torso", 0.50, "TRm", (-30, 30), (-60, 20), 0.12),
        _mov("head", 0.30, "torso", (-40, 40), (-45, 45), 0.09),
        *_arm("L", "torso", 0.20),
        *_arm("R", "torso", 0.20),
    ]


def humanoid() -> Body:
    """Full 1.75 m, 70 kg humanoid: torso, head, arms LS/LE/LW, RS/RE/RW, legs LH/LK/LAn,
    RH/RK/RAn, rooted at the waist (hip-joint height 0.93 m)."""
    return Body("humanoid", [Segment("waist", 0.0, None), *_upper_body(), *_leg("L"), *_leg("R")],
                mass=70.0, feet=("LFt", "LHl", "RFt", "RHl"))


def upper_torso() -> Body:
    """Upper-torso humanoid robot on a stand (torso, head, two arms), 40 kg."""
    return Body("upper-torso", [Segment("waist", 0.0, None), *_upper_body()], mass=40.0)


def _dog_leg(front: bool, side: str) -> list[Segment]:
    fb = "F" if front else "B"
    s = 1.0 if side == "L" else -1.0
    th = (lambda r: r) if side == "L" else _mirror_theta
    x, y = (0.065 if front else -0.065), 0.05 * s
    az = math.degrees(math.atan2(y, x))
    n = f"{fb}{side}"
    return [
        _fix(f"{n}o", math.hypot(x, y), "trunk", az, 0, 0.02),
        _fix(f"{n}m", 0.0, f"{n}o", 90 * s - az, -90),
        _mov(f"{n}1", 0.07, f"{n}m", th((-115, 130)), (-10, 88), 0.018),
        _mov(f"{n}2", 0.075, f"{n}1", th((-130, 130)), (-15, 15), 0.014),
    ]


def quadruped() -> Body:
    """AIBO-like quadruped (1.6 kg): four 2-segment legs FL/FR/BL/BR (1 = upper, 2 = lower),
    neck, head and tail, rooted at the trunk centre."""
    segs = [Segment("trunk", 0.0, None)]
    for front in (True, False):
        for side in ("L", "R"):
            segs += _dog_leg(front, side)
    segs += [
        _fix("chest", 0.09, "trunk", 0, 0, 0.03),
        _fix("NKm", 0.0, "chest", 0, 60),
        _mov("neck", 0.08, "NKm", (-90, 90), (-30, 60), 0.015),
        _fix("HDm", 0.0, "neck", 0, -60),
        _mov("head", 0.09, "HDm", (-45, 45), (-30, 45), 0.035),
        _fix("rear", 0.09, "trunk", 180, 0, 0.03),
        _fix("TLm", 0.0, "rear", 0, 30),
        _mov("tail", 0.08, "TLm", (-60, 60), (-30, 60), 0.008),
    ]
    return Body("quadruped", segs, mass=1.6, feet=("FL2", "FR2", "BL2", "BR2"))


def dual_arm() -> Body:
    """Two human-size 3-segment arms on a fixed rack (shoulders 0.5 m apart), 15 kg."""
    # The arms hang from an upright mount, as the human arms hang from the torso.
    return Body("dual-arm", [Segment("rack", 0.0, None), _fix("RKm", 0.0, "rack", 0, 90),
                             *_arm("L", "RKm", 0.25), *_arm("R", "RKm", 0.25)], mass=15.0)


def v_body() -> Body:
    """The paper's "V" (Fig. 7): a waist marker and two hand markers (LA, RA). At rest the
    hands hang 40 degrees below the horizontal, to the sides."""
    segs = [Segment("waist", 0.0, None)]
    for side, s in (("L", 1.0), ("R", -1.0)):
        th = (lambda r: r) if side == "L" else _mirror_theta
        segs += [
            _fix(f"{side}Am", 0.0, "waist", 90 * s, -40),
            _mov(f"{side}A", 0.55, f"{side}Am", th((-170, 170)), (-50, 130), 0.03),
        ]
    return Body("v", segs, mass=5.0)


BUILTIN_BODIES: dict[str, Callable[[], Body]] = {
    "humanoid": humanoid,
    "upper-torso": upper_torso,
    "quadruped": quadruped,
    "dual-arm": dual_arm,
    "v": v_body,
}


def get_body(name: str) -> Body:
    """A built-in body by name (see :data:`BUILTIN_BODIES`)."""
    try:
        return BUILTIN_BODIES[name]()
    except KeyError:
        raise UnknownNameError("body", name, BUILTIN_BODIES) from None
