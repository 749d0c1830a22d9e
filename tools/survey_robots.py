"""The robots of the clip survey (``tools/survey_clips.py``): the named ones and the others a
new user would try, each with a URDF and a correspondence from the paper humanoid.

The named robots (``a1``, ``go2``, ``g1``) use their own ready-made maps. The other
``pybullet_data`` quadrupeds (``aliengo``, ``laikago`` in its z-up file with toes,
``mini_cheetah``) get the a1's map with their joint names and the signs of their axes
(measured: the direction a foot moves when a joint turns, compared with the a1's), the
offset their standing pose; Talos (``example-robot-data``'s ``talos_full_v2_box``, 44
joints, box feet) gets the G1's conventions (its legs turn about the same axes with the
same signs), a half-sitting stand, arms from shoulder abduction and elbows.
"""

from __future__ import annotations

import glob
import os
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.correspondence import Correspondence

__all__ = ["ROBOTS", "SurveyRobot", "survey_robot"]


@dataclass(frozen=True)
class SurveyRobot:
    """One robot of the survey: ``robot`` (a name or URDF path) and ``mapping`` (None: the
    robot's own map; else a function of the demonstrator body giving a Correspondence)."""

    robot: str
    mapping: Any = None


def _pybullet(rel: str) -> str:
    import pybullet_data

    return os.path.join(pybullet_data.getDataPath(), rel)


def _talos_urdf() -> str:
    pattern = os.path.join(sys.prefix, "lib", "python*", "site-packages", "cmeel.prefix", "share",
                           "example-robot-data", "robots", "talos_data", "robots",
                           "talos_full_v2_box.urdf")
    found = glob.glob(pattern)
    if not found:
        raise SystemExit("talos: example-robot-data's talos_full_v2_box.urdf not found")
    return found[0]


# the a1's map (humanoid-a1.toml) as (row, leg, joint k of the leg, weight); legs FR FL RR RL
_A1_WEIGHTS = (("LS.theta", 1, 1, 1.0), ("RS.theta", 0, 1, -1.0), ("LH.theta", 3, 1, 1.0),
               ("LH.phi", 3, 0, 1.0), ("LK.theta", 0, 2, -0.3), ("LK.theta", 3, 2, -0.3),
               ("RH.theta", 2, 1, -1.0), ("RH.phi", 2, 0, -1.0), ("RK.theta", 1, 2, 0.3),
               ("RK.theta", 2, 2, 0.3))


def _quadruped(joints: tuple[str, ...], signs: tuple[float, float, float, float],
               stand: tuple[float, float], name: str) -> Any:
    """The a1's map onto a quadruped whose joints are ``joints`` (12, legs FR FL RR RL, each
    hip, thigh, knee); ``signs`` = (right hips, left hips, thighs, knees) relative to the
    a1's axes; ``stand`` = (thigh, knee) of the standing pose in the a1's convention."""

    def build(demonstrator: Any) -> Correspondence:
        sign = (signs[0], signs[2], signs[3], signs[1], signs[2], signs[3]) * 2
        weights = {(row, joints[3 * leg + k]): w * sign[3 * leg + k]
                   for row, leg, k, w in _A1_WEIGHTS}
        C = Correspondence.from_weights(demonstrator, joints, weights, name=f"humanoid-{name}")
        offset = np.zeros(12)
        for leg in range(4):
            offset[3 * leg + 1] = stand[0] * signs[2]
            offset[3 * leg + 2] = stand[1] * signs[3]
        return C.with_offset(offset)

    return build


_LAIKAGO = tuple(f"{leg}_{j}" for leg in ("FR", "FL", "RR", "RL")
                 for j in ("hip_motor_2_chassis_joint", "upper_leg_2_hip_motor_joint",
                           "lower_leg_2_upper_leg_joint"))
_ALIENGO = tuple(f"{leg}_{j}_joint" for leg in ("FR", "FL", "RR", "RL")
                 for j in ("hip", "upper", "lower"))


def _cheetah_joints() -> tuple[str, ...]:
    out = []
    for leg in ("fr", "fl", "hr", "hl"):
        out += [f"torso_to_abduct_{leg}_j", f"abduct_{leg}_to_thigh_{leg}_j",
                f"thigh_{leg}_to_knee_{leg}_j"]
    return tuple(out)


# Talos: (row, joint, weight), the G1's signs (humanoid-g1.toml)
_TALOS_WEIGHTS = (
    ("torso.phi", "torso_2_joint", -1.0),
    ("LS.phi", "arm_left_2_joint", 1.0), ("RS.phi", "arm_right_2_joint", -1.0),
    ("LE.theta", "arm_left_4_joint", 0.5), ("RE.theta", "arm_right_4_joint", -0.5),
    ("LH.theta", "leg_left_3_joint", 1.0), ("LH.phi", "leg_left_2_joint", 1.0),
    ("LK.theta", "leg_left_4_joint", 1.0), ("LK.phi", "leg_left_1_joint", -1.0),
    ("LAn.theta", "leg_left_5_joint", 1.0), ("LAn.phi", "leg_left_6_joint", 1.0),
    ("RH.theta", "leg_right_3_joint", -1.0), ("RH.phi", "leg_right_2_joint", -1.0),
    ("RK.theta", "leg_right_4_joint", -1.0), ("RK.phi", "leg_right_1_joint", 1.0),
    ("RAn.theta", "leg_right_5_joint", -1.0), ("RAn.phi", "leg_right_6_joint", -1.0),
)
_TALOS_STAND = {"leg_left_3_joint": -0.4, "leg_left_4_joint": 0.8, "leg_left_5_joint": -0.4,
                "leg_right_3_joint": -0.4, "leg_right_4_joint": 0.8, "leg_right_5_joint": -0.4,
                "arm_left_2_joint": 0.1, "arm_right_2_joint": -0.1,
                "arm_left_4_joint": -1.1, "arm_right_4_joint": -1.1}


def _talos_map(joints: tuple[str, ...]) -> Any:
    def build(demonstrator: Any) -> Correspondence:
        C = Correspondence.from_weights(demonstrator, joints,
                                        {(r, j): w for r, j, w in _TALOS_WEIGHTS},
                                        name="humanoid-talos")
        return C.with_offset({j: v for j, v in _TALOS_STAND.items()})

    return build


def survey_robot(name: str) -> SurveyRobot:
    """The survey's robot called ``name`` (see :data:`ROBOTS`)."""
    if name in ("a1", "go2", "g1"):
        return SurveyRobot(name)
    if name == "aliengo":
        return SurveyRobot(_pybullet("aliengo/aliengo.urdf"),
                           _quadruped(_ALIENGO, (1, 1, 1, 1), (0.8, -1.5), name))
    if name == "laikago":
        return SurveyRobot(_pybullet("laikago/laikago_toes_zup.urdf"),
                           _quadruped(_LAIKAGO, (-1, 1, 1, 1), (0.67, -1.25), name))
    if name == "mini_cheetah":
        return SurveyRobot(_pybullet("mini_cheetah/mini_cheetah.urdf"),
                           _quadruped(_cheetah_joints(), (1, 1, -1, -1), (0.8, -1.5), name))
    if name == "talos":
        from bodymap.robot import Robot

        path = _talos_urdf()
        joints = tuple(Robot.from_urdf(path, floating_base=True).joint_names)
        return SurveyRobot(path, _talos_map(joints))
    raise SystemExit(f"unknown survey robot {name!r}; choose from {', '.join(ROBOTS)}")


ROBOTS = ("g1", "go2", "a1", "aliengo", "laikago", "mini_cheetah", "talos")
