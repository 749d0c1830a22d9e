"""``bodymap compare MOTION --robot ROBOT``: memory versus reactive retargeting of real clips
onto real robots (kinematic world; PyBullet with balance on a cut of the walk)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from bodymap.cli import main
from bodymap.compare import discrete_frechet
from bodymap.compare_motion import compare_motion, frechet_per_point, variant_names
from bodymap.errors import ConfigError
from bodymap.point_paths import PointPaths, default_pairs, stand_in_frames
from bodymap.retarget import read_motion
from bodymap.robots import load_imitator
from bodymap.run.options import ControllerOptions, RunOptions, SubgoalOptions

# the reactive rule removes the whole error each step (gain 1): what is left is the
# velocity limit alone (the paper's gain 0.5 adds a first-order lag of its own)
FULL_GAIN = RunOptions(controller=ControllerOptions(gain=1.0))


@pytest.fixture(scope="module")
def jump_on_panda():
    # humanoid3d_jump: the arms swing up to 2.4x the panda's 2.175 rad/s
    return compare_motion("humanoid3d_jump.txt", "panda", options=FULL_GAIN,
                          granularities=("every", "end"), log=None)


def test_a_fast_clip_beyond_the_velocity_limits_is_cut_short_by_the_reactive_run(jump_on_panda):
    c = jump_on_panda
    v = c.summary["variants"]
    react, mem = v["reactive"], v["memory-every"]
    # the panda's map has no [[effects]] table: its hand follows the demonstrator's right hand
    assert c.summary["points"] == ["RE->panda_hand"]
    assert c.summary["points_source"]["source"] == "default"
    # the reactive run is at the velocity bound on a quarter of the clip's mapped-DOF steps
    assert react["impersistence"]["saturated_share"] > 0.2
    assert react["impersistence"]["subgoal_lead_rad"]["max"] == 0.0
    assert mem["impersistence"]["subgoal_lead_rad"]["max"] > 0.5  # the memory lags behind
    # ... and cuts the hand's path short: at least twice the memory's Frechet distance from
    # the path the map asks for
    f_r = react["path_fidelity_to_mapped_m"]["mean_m"]
    f_m = mem["path_fidelity_to_mapped_m"]["mean_m"]
    assert f_r >= 2 * f_m
    ratio = c.summary["path_fidelity_to_mapped_ratio_reactive_over_memory"]["memory-every"]
    assert ratio == pytest.approx(f_r / f_m)
    # against the scaled demonstrator's hand, the map's own error (the panda's hand does not
    # move as a human hand does) dominates both runs alike
    d_r = react["path_fidelity_m"]["mean_m"]
    d_m = mem["path_fidelity_m"]["mean_m"]
    assert d_r > 0.3 and d_m > 0.3 and abs(d_r - d_m) < 0.1 * d_r
    # the memory reaches every frame's target by the end, the reactive run does not
    assert mem["subgoals"]["by_end"] == mem["subgoals"]["of"] == 107
    assert react["subgoals"]["by_end"] < 0.6 * react["subgoals"]["of"]
    assert mem["beyond_clip_s"] > react["beyond_clip_s"]
    # the paths recomputed from the recorded trace by hand: the hand's FK (the panda's root
    # is the world's origin, heading 0: its root frame is the world; the targets turn with
    # the demonstrator's heading)
    r = c.runs["memory-every"]
    robot = r.imitator.model
    eps = r.run.correspondence.eps
    a = r.run.arrays
    fid = robot.frame_id("panda_hand")

    def hand(states):
        out = []
        for s in states:
            robot.update(s)
            out.append(robot.frame_position(fid))
        return np.array(out)

    P = hand(a["imitator_state"])
    G = np.clip(np.where(eps > 0, a["target_state"], a["imitator_state"]), r.imitator.lower,
                r.imitator.upper)
    Q = np.concatenate([P[:1], hand(G)])
    p = c.paths["memory-every"]
    np.testing.assert_allclose(p.robot[:, 0], P, atol=1e-12)
    np.testing.assert_allclose(p.robot[:, 0], a["effect_position"][:, 0], atol=1e-12)
    np.testing.assert_allclose(p.mapped[:, 0], Q, atol=1e-12)
    # the relative effect metric (one pair, weight 1) is the distance of the two paths' rows
    np.testing.assert_allclose(np.linalg.norm(p.reference[1:, 0] - p.robot[:, 0], axis=1),
                               a["metric_effect"], atol=1e-12)
    # unresampled, the discrete distance can only be larger (fewer couplings to choose from)
    assert discrete_frechet(P, Q) >= f_m - 1e-12


def test_the_trace_says_where_the_reactive_run_saturated(jump_on_panda):
    r = jump_on_panda.runs["reactive"]
    a = r.run.arrays
    eps = r.run.correspondence.eps
    cap = r.imitator.model.velocity_limit * r.summary["dt"]
    moved = np.abs(a["command"][1:] - a["imitator_state"][:-1])
    sat = a["velocity_saturated"][1:]
    assert sat[:, eps > 0].any()
    np.testing.assert_allclose(moved[sat], np.broadcast_to(cap, moved.shape)[sat], rtol=1e-6)


def test_on_the_slow_walk_the_two_are_within_ten_percent():
    c = compare_motion("humanoid3d_walk.txt", "panda", options=FULL_GAIN, log=None)
    v = c.summary["variants"]
    for key in ("path_fidelity_m", "path_fidelity_to_mapped_m"):
        f_r = v["reactive"][key]["mean_m"]
        f_m = v["memory-every"][key]["mean_m"]
        assert abs(f_r - f_m) <= 0.1 * max(f_r, f_m), key
    assert v["reactive"]["impersistence"]["saturated_share"] < 0.05


def test_in_pybullet_with_balance_the_memory_does_not_fall_where_the_reactive_run_does_not():
    clip = read_motion("humanoid3d_walk.txt")
    cut = dataclasses.replace(clip, positions=clip.positions[:16], times=clip.times[:16])
    # balance on (the default for a free robot with the QP); the memory pursues its subgoals
    # past the clip, here up to 100 steps (3.3 s), giving up those it comes no closer to
    # for 10 steps (the balance holds the feet where some frames would lift them)
    opt = RunOptions(world="pybullet", controller="qp", max_steps=100)
    c = compare_motion(cut, "a1", options=opt, memory=SubgoalOptions(give_up=10), log=None)
    v = c.summary["variants"]
    src = v["memory-every"]["subgoal_source"]
    assert src["patience"] == 10 and src["subgoals_given_up"] >= 3  # it went on along the clip
    assert c.summary["points_source"]["source"] == "effects"  # the a1 map's own table
    assert v["reactive"]["fell"] is False
    assert v["memory-every"]["fell"] is False
    assert v["memory-every"]["finished_clip"] and v["memory-every"]["steps"] == 100
    assert v["memory-every"]["max_tilt_deg"] < 30


def test_the_command_writes_a_folder_per_run_the_table_and_the_figure(tmp_path, capsys):
    out = tmp_path / "cmp"
    rc = main(["compare", "humanoid3d_walk", "--robot", "panda", "--granularity",
               "every,end", "--gain", "1", "--out", str(out)])
    assert rc == 0
    assert "reactive" in capsys.readouterr().out
    table = json.loads((out / "compare.json").read_text())
    assert list(table["variants"]) == ["reactive", "memory-every", "memory-end"]
    assert table["points_source"]["source"] == "default"
    assert table["points"] == ["RE->panda_hand"]
    for name in table["variants"]:
        assert (out / name / "summary.json").exists() and (out / name / "joints.csv").exists()
        with np.load(out / name / "trace.npz") as z:
            assert z["velocity_saturated"].dtype == bool
            assert z["subgoal_lead"].shape == z["t"].shape
    assert (out / "compare.png").stat().st_size > 10_000


def test_the_scenario_form_takes_one_granularity_and_a_motion_needs_a_robot(tmp_path, capsys):
    assert main(["compare", "fig6-impersistence", "--granularity", "every,end", "--out",
                 str(tmp_path / "a")]) == 2
    assert "several granularities" in capsys.readouterr().err
    assert main(["compare", "humanoid3d_walk", "--out", str(tmp_path / "b")]) == 2
    assert "needs --robot" in capsys.readouterr().err


def test_variant_names():
    assert variant_names(["every", "end", "every"]) == ("reactive", "memory-every", "memory-end")
    with pytest.raises(ConfigError, match="granularity"):
        variant_names(["often"])


def test_stand_in_points_are_hands_and_feet():
    assert stand_in_frames(load_imitator("panda").model, False) == ("panda_hand",)
    a1 = load_imitator("a1")
    assert stand_in_frames(a1.model, True) == ("FR_toe", "FL_toe", "RR_toe", "RL_toe")
    g1 = load_imitator("g1")
    assert stand_in_frames(g1.model, True) == ("left_rubber_hand", "right_rubber_hand",
                                               "left_ankle_roll_link", "right_ankle_roll_link")


def test_default_pairs_follow_the_limb_that_moves_each_frame():
    from bodymap.bodies import get_body
    from bodymap.retarget import Retargeter

    human = get_body("humanoid")
    for robot, want in (("panda", ["RE->panda_hand"]),
                        ("dual-panda", ["LE->left_panda_hand", "RE->right_panda_hand"])):
        rt = Retargeter(robot)
        im = rt.imitator
        pairs = default_pairs(rt.correspondence, human, im.model, im.standing, False)
        assert [p.name for p in pairs] == want, robot
    rt = Retargeter("g1")
    im = rt.imitator
    pairs = default_pairs(rt.correspondence, human, im.model, im.standing, True)
    assert [p.name for p in pairs] == ["LE->left_rubber_hand", "RE->right_rubber_hand",
                                       "LK->left_ankle_roll_link", "RK->right_ankle_roll_link"]


def test_frechet_per_point_by_hand():
    # the demonstration goes out 1 m along x and back; the robot turns back at 0.6 m: the
    # point at the far end (1, 0, 0) is 0.4 m from every point of the robot's path
    out_back = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0]], dtype=float)
    short = np.array([[0, 0, 0], [0.6, 0, 0], [0, 0, 0]], dtype=float)
    p = PointPaths(("hand",), short[:, None], out_back[:, None], short[:, None], "default")
    assert frechet_per_point(p)["hand"] == pytest.approx(0.4, abs=1e-12)
    assert frechet_per_point(p, against="mapped")["hand"] == 0.0
