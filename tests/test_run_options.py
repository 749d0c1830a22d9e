"""bodymap.run: options checked once (the error names the flag), the factory, observations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import get_body
from bodymap.cli import build_parser, options_from_args
from bodymap.control.paper import PaperController
from bodymap.errors import ConfigError
from bodymap.run.factory import make_controller, make_subgoals, make_world
from bodymap.run.options import (
    ControllerOptions,
    OutputOptions,
    RunOptions,
    SubgoalOptions,
    WorldOptions,
)
from bodymap.sim.kinematic import KinematicWorld
from bodymap.subgoals import SubgoalMemory


@pytest.mark.parametrize("build, flag", [
    (lambda: ControllerOptions(gain=1.5), "--gain 1.5: expected a fraction in (0, 1]"),
    (lambda: ControllerOptions(rate_limit=-1.0), "--rate-limit -1.0: expected a positive"),
    (lambda: ControllerOptions("qp", norm="l3"), "--norm 'l3': norm='l3'; expected"),
    (lambda: ControllerOptions("qp", weights=(0, 0, 0)), "--weights (0.0, 0.0, 0.0):"),
    (lambda: ControllerOptions("mpc"), "--controller 'mpc': expected 'paper' or 'qp'"),
    (lambda: WorldOptions("mujoco"), "--world 'mujoco': expected 'kinematic' or 'pybullet'"),
    (lambda: RunOptions(max_steps=0), "--max-steps 0: expected an integer in 1..1000000"),
    (lambda: RunOptions(tol=math.inf), "--tol inf: expected a positive tolerance"),
    (lambda: RunOptions(fk="none"), "--fk 'none': expected 'paper' or 'rigid'"),
    (lambda: RunOptions(start_noise=-0.1), "--start-noise -0.1: expected a std-dev in 0..3.142"),
    (lambda: SubgoalOptions("memory", every=0), "--every 0: expected an integer >= 1"),
    (lambda: SubgoalOptions(granularity="all"), "--granularity 'all': expected"),
])
def test_a_bad_option_names_its_flag(build, flag):
    with pytest.raises(ConfigError) as e:
        build()
    assert str(e.value).startswith(flag)


def test_options_are_frozen_and_kinds_are_short_forms():
    opt = RunOptions(world="pybullet", controller="qp")
    assert opt.world == WorldOptions("pybullet") and opt.controller == ControllerOptions("qp")
    with pytest.raises(AttributeError):
        opt.tol = 1.0  # type: ignore[misc]
    assert OutputOptions("x").out.name == "x"


def test_the_command_line_turns_into_the_options_with_the_classes_defaults():
    args = build_parser().parse_args(["retarget", "clip.txt", "--robot", "a1", "--out", "o"])
    chosen = options_from_args(args)
    assert chosen.run == RunOptions()  # every default is the classes' own
    assert chosen.subgoals == SubgoalOptions() and chosen.output == OutputOptions("o")
    args = build_parser().parse_args([
        "retarget", "clip.txt", "--robot", "a1", "--out", "o", "--world", "pybullet",
        "--free-base", "--controller", "qp", "--margin", "0.03", "--no-balance",
        "--norm", "l1", "--gain", "0.7", "--no-figures", "--subgoals", "memory",
        "--granularity", "keypoints"])
    chosen = options_from_args(args)
    assert chosen.run.world == WorldOptions("pybullet", free_base=True)
    assert chosen.run.controller == ControllerOptions("qp", gain=0.7, norm="l1")
    assert chosen.run.balance == BalanceOptions(enabled=False, margin=0.03)
    assert chosen.output.figures is False
    memory = make_subgoals(chosen.subgoals)
    assert isinstance(memory, SubgoalMemory) and memory.granularity == "keypoints"


def test_the_factory_builds_what_the_options_say():
    h = get_body("humanoid")
    world = make_world(WorldOptions(), h, 0.05)
    assert isinstance(world, KinematicWorld) and world.physics is False
    ctl = make_controller(ControllerOptions(gain=0.25), BalanceOptions(), h, rate=0.1)
    assert isinstance(ctl, PaperController)
    assert ctl.params()["gain"] == 0.25 and ctl.params()["rate_limit"] == 0.1
    # the user's rate cap wins over the command's default
    ctl = make_controller(ControllerOptions(rate_limit=0.3), BalanceOptions(), h, rate=0.1)
    assert ctl.params()["rate_limit"] == 0.3


def test_the_kinematic_world_adopts_the_base_it_is_given():
    w = KinematicWorld(np.full(2, -1.0), np.ones(2), 0.1)
    obs = w.reset(np.array([0.5, 2.0]))
    assert obs.base is None and obs.state.tolist() == [0.5, 1.0]  # clipped to the ranges
    base = np.array([0.1, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0])
    obs = w.apply(np.array([3.0, 0.0]), base=base)
    assert obs.state.tolist() == [1.0, 0.0] and obs.base is base
    assert w.apply(np.zeros(2)).base is base  # kept until the next one
    assert w.reset(np.zeros(2)).base is None  # a reset starts from none
