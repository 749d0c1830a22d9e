"""The kinematic world's verdict ("would stand", balance model "zmp") against PyBullet's
outcome on the same runs: the a1's first five clips of the survey (tools/survey_clips.py's
order, not chosen by their outcome), the QP with balance.

Measured over the whole survey (15 clips each, balance model "zmp"): the verdict agrees
with PyBullet on 8 of 15 of the a1's runs and 14 of 15 of the G1's (which falls on every
one, and is predicted to on all but the walk). The issue's target, 90 %, is not met: the
pendulum does not see what tips these robots in physics (motors at their effort limits, a
held foot rolling onto its edge); the test holds the agreement measured on its sample."""

from __future__ import annotations

import pybullet_data
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.retarget import retarget
from bodymap.run.options import RunOptions, WorldOptions

CLIPS = ("walk", "run", "jump", "kick", "punch")


def _run(clip: str, world: str) -> dict:
    path = f"{pybullet_data.getDataPath()}/data/motions/humanoid3d_{clip}.txt"
    opt = RunOptions(WorldOptions(world, free_base=True), "qp",
                     BalanceOptions(enabled=True, model="zmp"), allow_limit_targets=True)
    return retarget(path, "a1", options=opt, figures=False).summary["retarget"]


@pytest.fixture(scope="module")
def outcomes():
    return {c: (_run(c, "kinematic")["prediction"]["would_stand"],
                not _run(c, "pybullet")["balance"]["fell"]) for c in CLIPS}


def test_the_verdict_is_in_every_zmp_summary(outcomes):
    assert set(outcomes) == set(CLIPS)
    assert all(isinstance(v, bool) for v, _ in outcomes.values())


def test_the_kinematic_verdict_agrees_with_pybullet_on_most_of_the_sample(outcomes):
    agree = sum(v == s for v, s in outcomes.values())
    assert agree >= 3, outcomes
