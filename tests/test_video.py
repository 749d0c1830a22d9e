"""Videos: size and view options, a camera that frames the robot and its ghost and follows a
free robot, and the kinematic world filmed from its poses (PyBullet DIRECT)."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
from PIL import Image

from bodymap.bodies import get_body
from bodymap.errors import ConfigError
from bodymap.report import run_scenario
from bodymap.run.options import RunOptions, WorldOptions
from bodymap.sim import video as video_mod
from bodymap.sim.rig import PyBulletRig
from bodymap.sim.urdf_file import urdf_for
from bodymap.sim.video import VIEWS, parse_video_size


def test_video_size_and_view_options():
    assert parse_video_size("640x480") == (640, 480)
    assert parse_video_size("320X240") == (320, 240)
    for bad in ("640", "0x480", "axb", "640x480x3", "5000x10"):
        with pytest.raises(ConfigError, match="--video-size"):
            parse_video_size(bad)
    w = WorldOptions(video="v.gif", video_size=(200, 100), video_view="side")
    assert w.kind == "kinematic" and w.video_size == (200, 100)  # a kinematic video is made
    with pytest.raises(ConfigError, match="--video-view"):
        WorldOptions(video="v.gif", video_view="diagonal")
    with pytest.raises(ConfigError, match="--video-size"):
        WorldOptions(video_size=(4, 4))


def _corners(lo, hi):
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                     for z in (lo[2], hi[2])])


@pytest.mark.parametrize("view", ["front", "iso", "side"])
def test_the_camera_frames_the_rig_and_its_ghost(view):
    """Every corner of the rig's and the ghost's boxes at rest projects inside the picture
    (the quadruped beside a human: the old framing, on the ghost, cut the dog off)."""
    body, human = get_body("quadruped"), get_body("humanoid")
    size = (320, 240)
    with PyBulletRig(urdf_for(body), body.dof_names, demonstrator_urdf=urdf_for(human),
                     demonstrator_dofs=human.dof_names, video_size=size,
                     video_view=view) as rig:
        target, dist = rig._camera()
        cid = rig.world.client_id
        yaw, pitch = VIEWS[view]
        V = np.array(p.computeViewMatrixFromYawPitchRoll(list(target), dist, yaw, pitch, 0.0, 2,
                                                         physicsClientId=cid)).reshape(4, 4).T
        P = np.array(p.computeProjectionMatrixFOV(60.0, size[0] / size[1], 0.01, 100.0,
                                                  physicsClientId=cid)).reshape(4, 4).T
        pts = np.concatenate([_corners(*rig._box), _corners(*rig._ghost_box)])
        pts[:, 2] = np.maximum(pts[:, 2], 0.0)
        h = (P @ V @ np.column_stack([pts, np.ones(len(pts))]).T).T
        ndc = h[:, :2] / h[:, 3:4]
        assert np.all(np.abs(ndc) <= 1.0), ndc
        # and not lost in the middle: the boxes span at least a third of the picture
        assert np.ptp(ndc, axis=0).max() > 0.66


def test_the_camera_follows_a_free_robot(monkeypatch, tmp_path):
    targets = []
    real = video_mod.render_frame

    def spy(world, size, target, *a, **k):
        targets.append(tuple(target))
        return real(world, size, target, *a, **k)

    monkeypatch.setattr(video_mod, "render_frame", spy)
    body = get_body("quadruped")
    rest = body.rest_state()
    with PyBulletRig(urdf_for(body), body.dof_names, fixed_base=False, settle_time=0.0,
                     video=tmp_path / "v.gif", video_size=(32, 24), video_every=1) as rig:
        base = rig.base_pose()
        start = np.concatenate(base)
        for dx in (0.0, 0.5, 1.0):
            moved = start.copy()
            moved[0] += dx
            rig.pose(rest, moved)
            rig.on_step(0, np.zeros(0), rest)
        rig.finish()
    xs = [t[0] for t in targets]
    np.testing.assert_allclose(np.diff(xs), 0.5, atol=1e-6)
    assert len({t[2] for t in targets}) == 1  # the height kept


def test_the_kinematic_world_is_filmed_from_its_poses(tmp_path):
    gif = tmp_path / "run.gif"
    opt = RunOptions(max_steps=40, world=WorldOptions(video=str(gif), video_size=(96, 72)))
    res = run_scenario("fig6-partial", opt)
    assert res.extras["video"] == str(gif) and "PyBullet DIRECT" in res.extras["video_source"]
    frames = []
    with Image.open(gif) as im:
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    K = len(res.arrays["t"])
    # one frame per pose, at most 30 per second of the run (dt 0.05 s: every pose)
    every = max(1, round(1.0 / (30 * res.summary["dt"])))
    assert len(frames) == res.extras["video_frames"] == math.ceil(K / every)
    assert frames[0].shape == (72, 96, 3)
    assert np.abs(frames[0] - frames[-1]).max() > 50  # the arm moved


def test_a_bad_video_name_fails_before_a_kinematic_run(tmp_path):
    with pytest.raises(ConfigError, match=r"\.gif or \.mp4"):
        run_scenario("fig4-identity", RunOptions(world=WorldOptions(video=str(tmp_path / "v.avi"))))
    assert list(tmp_path.iterdir()) == []
