"""bodymap.sim.pybullet_world and bodymap.sim.video: real PyBullet, DIRECT mode."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from PIL import Image

from bodymap.errors import ConfigError, RobotLoadError, ShapeError, UnknownNameError
from bodymap.robot import Robot, pybullet_data_path
from bodymap.sim import PyBulletWorld, VideoRecorder
from bodymap.sim.video import render_frame

PANDA = pybullet_data_path("franka_panda/panda.urdf")
A1 = pybullet_data_path("a1/a1.urdf")
HUMANOID = pybullet_data_path("humanoid/humanoid.urdf")
A1_STAND = np.array([0.0, 0.8, -1.5] * 4)  # hip, thigh, calf per leg: feet under the hips
A1_FEET = ["FR_toe", "FL_toe", "RR_toe", "RL_toe"]


def test_limits_and_names_agree_with_robot():
    robot = Robot.from_urdf(PANDA)
    with PyBulletWorld(robot, fixed_base=True) as world:
        assert world.dof_names == robot.dof_names
        for name in ("lower", "upper", "velocity_limit", "effort_limit"):
            np.testing.assert_allclose(getattr(world, name), getattr(robot, name))
    laikago = Robot.from_urdf(pybullet_data_path("laikago/laikago_toes.urdf"))
    with PyBulletWorld(laikago, fixed_base=True) as world:
        assert np.all(np.isinf(world.lower)) and np.all(np.isinf(world.upper))
        np.testing.assert_allclose(world.velocity_limit, laikago.velocity_limit)


def test_panda_reaches_target_within_limits_and_velocity_bounds():
    target = np.array([0.5, -0.5, 0.3, -1.5, 0.2, 1.2, 0.4, 0.02, 0.02])
    with PyBulletWorld(PANDA, fixed_base=True, control_hz=60) as world:
        positions, velocities = [], []
        for _ in range(120):  # 2 s
            world.apply(target)
            s = world.read()
            positions.append(s.positions)
            velocities.append(s.velocities)
        positions, velocities = np.array(positions), np.array(velocities)
        np.testing.assert_allclose(positions[-1], target, atol=1e-3)
        assert np.all(positions >= world.lower - 1e-6) and np.all(positions <= world.upper + 1e-6)
        # the velocity clamp set once by setJointMotorControl2 holds under the array calls
        # (without it the joints reach ~24 rad/s here, ten times the 2.175 rad/s limit)
        assert np.all(np.abs(velocities) <= world.velocity_limit * 1.01)
        assert np.abs(velocities[:, 0]).max() >= 0.9 * world.velocity_limit[0]  # it was reached
        assert world.time == pytest.approx(2.0)


def test_reset_aims_the_motors_at_the_new_pose():
    # before any apply the motors aim at the set-up pose (zeros here); a reset to another
    # pose must move their targets too, or physics pulls the joints straight back
    pose = np.array([0.5, -0.5, 0.3, -1.5, 0.2, 1.2, 0.4, 0.02, 0.02])
    with PyBulletWorld(PANDA, fixed_base=True) as world:
        world.reset(pose)
        for _ in range(240):  # 1 s of physics, no apply
            p.stepSimulation(physicsClientId=world.client_id)
        held = world.read().positions
    np.testing.assert_allclose(held, pose, atol=2e-3)


def test_targets_beyond_the_limits_are_clipped():
    with PyBulletWorld(PANDA, fixed_base=True) as world:
        beyond = world.upper + 1.0
        worst = 0.0
        for _ in range(150):
            world.apply(beyond)
            s = world.read()
            worst = max(worst, float(np.max(s.positions - world.upper)))
        # arriving at full speed, a joint overshoots its (soft) limit by ~1e-3 rad, then settles
        assert worst < 3e-3
        np.testing.assert_allclose(s.positions, world.upper, atol=1e-4)


def test_a1_stands_for_five_seconds():
    with PyBulletWorld(A1, fixed_base=False, initial_state=A1_STAND, control_hz=60) as world:
        s0 = world.read()
        h0 = s0.base_position[2]
        assert 0.28 < h0 < 0.34  # spawned with the toes on the plane
        np.testing.assert_allclose(s0.positions, A1_STAND)
        heights, tilts, support = [], [], []
        for _ in range(300):  # 5 s
            world.apply(A1_STAND)
            heights.append(world.read().base_position[2])
            tilts.append(world.base_tilt())
            support.append(world.contact_forces(A1_FEET).sum())
        s = world.read()
        assert abs(heights[-1] - h0) < 0.03 * h0 and min(heights) > 0.97 * h0
        assert np.degrees(max(tilts)) < 2.0
        assert np.all(world.in_contact(A1_FEET))
        # the feet carry the weight: on average over the last second (single steps jitter ~15 %)
        weight = Robot.from_urdf(A1).total_mass * 9.81
        assert np.mean(support[-60:]) == pytest.approx(weight, rel=0.03)
        assert np.all(np.abs(s.velocities) <= world.velocity_limit * 1.01)
        assert world.contact_points("FR_toe")
        assert not world.contact_points("FR_hip")
        np.testing.assert_allclose(s.positions, A1_STAND, atol=0.02)


def test_base_pose_read_back_matches_pinocchio():
    robot = Robot.from_urdf(A1, floating_base=True)
    with PyBulletWorld(robot, fixed_base=False, initial_state=A1_STAND) as world:
        quat = np.array([0.05, -0.1, 0.3, 1.0])
        world.reset(A1_STAND + 0.1, base_position=(0.2, -0.3, 0.6),
                    base_orientation=quat / np.linalg.norm(quat))
        for _ in range(5):  # falling and turning: a moving base
            world.apply(A1_STAND)
        s = world.read()
        robot.update(s.positions, s.base)
        ours = robot.link_positions()
        theirs = [p.getLinkState(world.robot_id, k, computeForwardKinematics=True,
                                 physicsClientId=world.client_id)[4]
                  for k in range(len(robot.link_names) - 1)]
        np.testing.assert_allclose(ours[1:], np.array(theirs), atol=1e-6)
        np.testing.assert_allclose(ours[0], s.base_position)
        # base velocity of the link origin: finite difference over one physics step
        x0 = s.base_position
        p.stepSimulation(physicsClientId=world.client_id)
        x1 = world.read().base_position
        np.testing.assert_allclose((x1 - x0) * world.physics_hz, s.base_linear_velocity, atol=0.05)


def test_laikago_is_y_up_and_stands_once_turned():
    robot = Robot.from_urdf(pybullet_data_path("laikago/laikago_toes.urdf"), floating_base=True,
                            up=(0, 1, 0))
    # the file's forward is +z, left +x, up +y: (0.5, 0.5, 0.5, 0.5) maps z->x, x->y, y->z
    with PyBulletWorld(robot, fixed_base=False, base_orientation=(0.5, 0.5, 0.5, 0.5)) as world:
        for _ in range(60):
            world.apply(np.zeros(12))
        assert np.degrees(world.base_tilt(up=(0, 1, 0))) < 2.0
        assert np.degrees(world.base_tilt()) == pytest.approx(90.0, abs=2.0)  # its z is forward
        assert np.all(world.in_contact(robot.feet))
        s = world.read()
        robot.update(s.positions, s.base)
        assert np.all(robot.foot_positions()[:, 2] < 0.05)


def test_ghost_is_kinematic_and_does_not_collide():
    with PyBulletWorld(A1, fixed_base=False, initial_state=A1_STAND) as world:
        base0 = world.read().base_position
        # the humanoid (spherical joints, which Pinocchio rejects) right on top of the rig
        ghost = world.add_ghost(HUMANOID, base_position=(base0[0], base0[1], 0.9),
                                base_orientation=p.getQuaternionFromEuler((np.pi / 2, 0, 0)))
        assert "chest" in ghost.joint_names and 4 in ghost.joint_sizes
        pose = [0.3 if n == 1 else p.getQuaternionFromEuler((0.2, 0.1, 0.0)) for n in ghost.joint_sizes]
        ghost.set_state(pose)
        for _ in range(60):  # 1 s without new poses: it holds this one
            world.apply(A1_STAND)
        chest = p.getJointStateMultiDof(ghost.id, ghost._idx[0], physicsClientId=world.client_id)[0]
        np.testing.assert_allclose(chest, pose[0], atol=1e-3)
        assert not p.getContactPoints(ghost.id, world.robot_id, physicsClientId=world.client_id)
        assert not p.getContactPoints(ghost.id, world.plane_id, physicsClientId=world.client_id)
        ghost.set_state(pose, base_position=(0.0, 1.0, 1.0))
        knee = ghost.joint_names.index("right_knee")
        got = p.getJointStateMultiDof(ghost.id, ghost._idx[knee], physicsClientId=world.client_id)[0]
        assert got[0] == pytest.approx(0.3)
        np.testing.assert_allclose(world.read().base_position, base0, atol=0.01)  # rig undisturbed
        with pytest.raises(ShapeError, match="chest"):
            ghost.set_state([0.0])
        # a 1-DOF ghost takes a flat array
        twin = world.add_ghost(A1, base_position=(0.0, -1.0, 0.5))
        twin.set_state(A1_STAND)
        world.step(30)
        got = [p.getJointState(twin.id, j, physicsClientId=world.client_id)[0] for j in twin._idx]
        np.testing.assert_allclose(got, A1_STAND, atol=1e-3)


def test_configuration_errors(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ConfigError, match="DISPLAY"):
        PyBulletWorld(PANDA, fixed_base=True, gui=True)
    with pytest.raises(ConfigError, match="divide"):
        PyBulletWorld(PANDA, fixed_base=True, physics_hz=240, control_hz=70)
    with pytest.raises(RobotLoadError):
        PyBulletWorld("/no/such.urdf", fixed_base=True)
    with pytest.raises(ConfigError, match="multi-DOF"):
        PyBulletWorld(HUMANOID, fixed_base=True)
    with pytest.raises(ConfigError, match="9 movable joints"):
        PyBulletWorld(PANDA, fixed_base=True, dof_names=["a", "b"])
    with PyBulletWorld(PANDA, fixed_base=True) as world:
        with pytest.raises(ShapeError):
            world.apply(np.zeros(3))
        with pytest.raises(UnknownNameError, match="panda_hand"):
            world.contact_forces(["hand"])
        assert world.substeps == 4
    assert world.closed
    world.close()  # idempotent


# ---------------------------------------------------------------- video
def test_gif_is_written(tmp_path):
    path = tmp_path / "stand.gif"
    with PyBulletWorld(A1, fixed_base=False, initial_state=A1_STAND) as world:
        with VideoRecorder(world, path, fps=15, size=(96, 72), distance=1.0) as video:
            for _ in range(16):
                world.apply(A1_STAND)
                video.step()
        assert video.every == 4 and len(video) == 4
        frame = render_frame(world, size=(64, 48))
        assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.n_frames > 1 and gif.size == (96, 72)
    assert [f.name for f in tmp_path.iterdir()] == ["stand.gif"]


def test_failed_recording_leaves_no_file(tmp_path):
    path = tmp_path / "broken.gif"
    world = PyBulletWorld(PANDA, fixed_base=True)
    with pytest.raises(p.error), VideoRecorder(world, path, size=(64, 48)) as video:
        video.capture()
        world.close()  # rendering now raises inside the recording
        video.capture()
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ConfigError, match=".gif or .mp4"):
        VideoRecorder(world, tmp_path / "x.avi")


def test_mp4_needs_imageio_or_is_written(tmp_path):
    path = tmp_path / "clip.mp4"
    with PyBulletWorld(PANDA, fixed_base=True) as world:
        try:
            import imageio  # noqa: F401
        except ImportError:
            with pytest.raises(ConfigError, match="imageio"):
                VideoRecorder(world, path)
            return
        try:
            with VideoRecorder(world, path, size=(64, 48)) as video:
                for _ in range(3):
                    world.step()
                    video.step()
        except Exception as exc:  # noqa: BLE001 (imageio without its ffmpeg plugin)
            pytest.skip(f"imageio cannot write MP4 here: {exc}")
    assert path.stat().st_size > 0
