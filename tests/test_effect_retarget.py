"""Retargeting with the effect term: feet planted with the human's timing, the root
travelling, the limbs pointing as the human's (the G1, the a1 and the Go2 on the walk)."""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.effects.limbs import limb_angles
from bodymap.retarget import Retargeter
from bodymap.run.options import ControllerOptions, RunOptions

pytest.importorskip("pinocchio")

WALK = "humanoid3d_walk.txt"
OPTIONS = RunOptions(controller=ControllerOptions(kind="qp", weights=(1.0, 0.0, 0.0, 10.0)))


@pytest.fixture(scope="module", params=["g1", "a1", "go2"])
def walk(request):
    rt = Retargeter(request.param, None, OPTIONS)
    return request.param, rt, rt.run(WALK)


def test_the_robot_travels_with_the_human(walk):
    name, _, r = walk
    a, T = r.run.arrays, r.run.summary["demonstration_steps"]
    root = a["effect_position"][:, 0]
    target = a["effect_root_target"]
    # the demonstrator's travel scaled by the root heights, against the robot's own
    want = np.linalg.norm(target[T - 1, :2] - target[0, :2])
    got = np.linalg.norm(root[T - 1, :2] - root[0, :2])
    assert want > 0.3, name
    assert got >= 0.6 * want, (name, got, want)


def test_each_foot_steps_when_the_human_s_does(walk):
    name, rt, r = walk
    a = r.run.arrays
    c = rt.controller(r.run.summary["dt"])
    src = a["contact_source"]
    lifts_src = (np.diff(src.astype(int), axis=0) == -1).sum(axis=0)
    phase = a["foot_phase"][1:]
    lifts = (np.diff((phase == 0).astype(int), axis=0) == 1).sum(axis=0)
    labels = c.balance_step._labels
    for foot, label in enumerate(labels):
        assert label >= 0, name  # every foot follows a label
        assert lifts[foot] == lifts_src[label], (name, foot, lifts, lifts_src)


def test_held_feet_do_not_skate_float_or_sink(walk):
    name, _, r = walk
    a, T = r.run.arrays, r.run.summary["demonstration_steps"]
    x = a["effect_position"][:T]  # the robot after each step
    feet = [k for k, n in enumerate(a["effect_names"])
            if any(str(n).split("->")[1] in links.split("+")
                   for links in r.run.summary["controller"]["feet"])]
    assert len(feet) == len(r.run.summary["controller"]["feet"]), name
    # each foot frame's height above where the lowest one stood at the start (the a1's rear
    # toes stand 9 mm higher than its front ones)
    height = x[:, feet, 2] - x[0, feet, 2].min()
    src = a["contact_source"][:T]
    # floating: the human has a foot on the ground and no robot foot is within 1 cm
    floating = src.any(axis=1) & ~(height <= 0.01).any(axis=1)
    assert not floating.any(), (name, np.flatnonzero(floating))
    # skating: the median horizontal speed of a robot foot while it is on the ground
    dt = float(a["t"][1] - a["t"][0])
    v = np.linalg.norm(x[1:, feet, :2] - x[:-1, feet, :2], axis=2) / dt  # (T - 1, feet)
    speeds = v[(height[1:] <= 0.01) & (height[:-1] <= 0.01)]
    assert speeds.size and np.median(speeds) <= 0.01, (name, np.median(speeds))
    assert height.min() > -0.005, name  # nothing through the ground


def test_the_g1_s_limbs_point_as_the_human_s():
    rt = Retargeter("g1", None, OPTIONS)
    r = rt.run(WALK)
    a, T = r.run.arrays, r.run.summary["demonstration_steps"]
    ang = limb_angles(rt.demonstrator, a["effect_names"], a["effect_source"],
                      a["effect_source_heading"], a["effect_position"], a["effect_heading"])
    assert len(ang) == 9
    med = {k: float(np.median(v[:T])) for k, v in ang.items()}
    assert max(med.values()) <= 8.0, med
    # the joint-space map alone leaves them further off
    joint = Retargeter("g1", None, RunOptions(controller=ControllerOptions(kind="qp"))).run(WALK)
    b = joint.run.arrays
    ang0 = limb_angles(rt.demonstrator, b["effect_names"], b["effect_source"],
                       b["effect_source_heading"], b["effect_position"], b["effect_heading"])
    assert np.mean([np.median(v[:T]) for v in ang0.values()]) > np.mean(list(med.values()))


def test_a_large_perception_residual_is_on_the_printed_line(tmp_path, capsys):
    from bodymap.cli import main

    # the punch outruns the humanoid's ranges (its knees), the walk does not
    assert main(["retarget", "humanoid3d_punch.txt", "--robot", "a1", "--max-steps", "5",
                 "--out", str(tmp_path / "p")]) in (0, 1)
    line = capsys.readouterr().out
    assert "perception clipped" in line and "residual up to" in line
    import json

    per = json.loads((tmp_path / "p" / "summary.json").read_text())["retarget"]["perception"]
    worst = max(per["max_residual_deg_by_segment"], key=per["max_residual_deg_by_segment"].get)
    assert f"{worst} {per['max_residual_deg']:.0f}" in line
    main(["retarget", WALK, "--robot", "a1", "--max-steps", "5", "--out", str(tmp_path / "w")])
    assert "perception clipped" not in capsys.readouterr().out


def test_a_run_without_observed_base_measures_its_frames_where_it_stands():
    # the paper's rule moves no base: the robot stands where it started, and its frames'
    # positions (the effect metric's) are measured there, as the run folder's base poses say
    r = Retargeter("g1", None, RunOptions()).run(WALK)
    a = r.run.arrays
    assert r.run.base is None
    pelvis = a["effect_position"][:, list(a["effect_names"]).index("root->pelvis")]
    np.testing.assert_allclose(pelvis, r.base[:, :3], atol=1e-12)
    assert pelvis[:, 2].min() > 0.7  # on its feet, not at the origin
