"""bodymap.sim.rig: the PyBullet rig of a run (real PyBullet, DIRECT mode, no mocks)."""

from __future__ import annotations

import time

import numpy as np
import pybullet as p
import pytest
from PIL import Image

from bodymap.bodies import BUILTIN_BODIES, get_body
from bodymap.errors import ConfigError, ShapeError
from bodymap.sim.rig import DEFAULT_CLEARANCE, PyBulletRig
from bodymap.sim.urdf_file import urdf_for
from bodymap.sim.video import render_frame
from bodymap.urdf import urdf_joint_name


def rig_for(name: str, **kw) -> PyBulletRig:
    body = get_body(name)
    return PyBulletRig(urdf_for(body), body.dof_names, **kw)


def lowest_point(rig: PyBulletRig) -> float:
    n = p.getNumJoints(rig.world.robot_id, physicsClientId=rig.world.client_id)
    return min(p.getAABB(rig.world.robot_id, k, physicsClientId=rig.world.client_id)[0][2]
               for k in range(-1, n))


@pytest.mark.parametrize("name", list(BUILTIN_BODIES))
def test_builtin_rigs_have_their_joints_in_dof_order_and_respond_by_name(name):
    body = get_body(name)
    with rig_for(name, mount_height=2.0) as rig:  # high: no pose reaches the plane
        # the file's movable joints are the body's DOFs, in the body's order: nothing permuted
        assert rig.world.joint_names == tuple(urdf_joint_name(d) for d in body.dof_names)
        assert rig._perm is None
        np.testing.assert_allclose(rig.lower, body.lower)
        np.testing.assert_allclose(rig.upper, body.upper)
        # a distinct target per DOF reaches the joint of that *name* (looked up in the file)
        target = body.lower + (body.upper - body.lower) * np.linspace(0.3, 0.7, body.n_dofs)
        rig.reset(target)
        for _ in range(10):
            s = rig.apply(target).state
        cid, rid = rig.world.client_id, rig.world.robot_id
        by_name = {p.getJointInfo(rid, j, physicsClientId=cid)[1].decode(): j
                   for j in range(p.getNumJoints(rid, physicsClientId=cid))}
        for k, dof in enumerate(body.dof_names):
            got = p.getJointState(rid, by_name[urdf_joint_name(dof)], physicsClientId=cid)[0]
            assert got == pytest.approx(s[k], abs=1e-12)
            assert got == pytest.approx(target[k], abs=5e-3), dof


def test_a_permuted_dof_order_is_mapped_by_name():
    body = get_body("dual-arm")
    order = np.random.default_rng(3).permutation(body.n_dofs)
    names = [body.dof_names[i] for i in order]
    target = (body.lower + (body.upper - body.lower) * np.linspace(0.3, 0.7, body.n_dofs))
    with PyBulletRig(urdf_for(body), names, mount_height=2.0) as rig:
        assert rig._perm is not None
        np.testing.assert_allclose(rig.lower, body.lower[order])
        rig.reset(target[order])
        for _ in range(10):
            s = rig.apply(target[order]).state
        np.testing.assert_allclose(s, target[order], atol=5e-3)
        cid, rid = rig.world.client_id, rig.world.robot_id
        for k, dof in enumerate(names):
            j = rig.world.joint_indices[rig.world.joint_names.index(urdf_joint_name(dof))]
            assert p.getJointState(rid, j, physicsClientId=cid)[0] == pytest.approx(s[k])


def test_names_shapes_and_options_are_checked(monkeypatch, tmp_path):
    body = get_body("dual-arm")
    path = urdf_for(body)
    with pytest.raises(ConfigError, match="LS_theta"):  # lists the file's joints
        PyBulletRig(path, ["nope", *body.dof_names[1:]])
    with pytest.raises(ConfigError, match="one-to-one"):
        PyBulletRig(path, [body.dof_names[0]] * body.n_dofs)
    with pytest.raises(ConfigError, match="divide"):
        PyBulletRig(path, body.dof_names, control_dt=0.03)
    with pytest.raises(ConfigError, match="mount_height"):
        PyBulletRig(path, body.dof_names, fixed_base=False, mount_height=1.0)
    with pytest.raises(ConfigError, match="into the plane"):
        PyBulletRig(path, body.dof_names, mount_height=0.1)
    with pytest.raises(ConfigError, match=".gif or .mp4"):
        PyBulletRig(path, body.dof_names, video=tmp_path / "x.avi")
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ConfigError, match="DISPLAY"):
        PyBulletRig(path, body.dof_names, gui=True)
    with rig_for("dual-arm") as rig:
        with pytest.raises(ShapeError, match="LS.theta"):
            rig.reset(np.zeros(3))
        assert rig.substeps == 12 and rig.physics_hz == 240.0
    assert rig.closed
    rig.close()  # idempotent


@pytest.mark.parametrize("name", ["humanoid", "upper-torso", "quadruped", "dual-arm"])
def test_mounted_rigs_hang_clear_of_the_plane(name):
    body = get_body(name)
    with rig_for(name) as rig:
        rig.reset(body.rest_state())
        assert lowest_point(rig) == pytest.approx(DEFAULT_CLEARANCE, abs=1e-3)
        base0 = rig.world.base_pose()[0]
        for _ in range(20):  # 1 s holding the rest pose on the mount
            s = rig.apply(body.rest_state()).state
        assert not rig.world.contact_points()
        np.testing.assert_allclose(rig.world.base_pose()[0], base0, atol=1e-9)
        np.testing.assert_allclose(s, body.rest_state(), atol=2e-3)
        rig.reset((body.lower + body.upper) / 2)  # another start: the mount stays put
        np.testing.assert_allclose(rig.base_pose()[0], base0, atol=1e-9)
        # so the rig reports the mount's pose without asking PyBullet every step: exactly
        # what PyBullet would say
        obs = rig.apply(body.rest_state())
        pos, orn = rig.world.base_pose()
        assert tuple(obs.base) == (*pos, *orn)
    if name == "humanoid":
        # hip joint 0.93 m above the sole, foot radius 0.04 m; AABBs carry a few mm of margin
        assert rig.base_height == pytest.approx(0.93 + 0.04 + DEFAULT_CLEARANCE, abs=5e-3)


@pytest.mark.parametrize("name, feet", [("humanoid", ["LFt", "RFt", "LHl", "RHl"]),
                                        ("quadruped", ["FL2", "FR2", "BL2", "BR2"])])
def test_free_rig_stands_for_five_seconds(name, feet):
    body = get_body(name)
    with rig_for(name, fixed_base=False) as rig:
        h0 = rig.reset(body.rest_state()).base[2]
        heights, tilts = [], []
        for _ in range(100):  # 5 s at the paper's 0.05 s control step
            obs = rig.apply(body.rest_state())
            s = obs.state
            heights.append(obs.base[2])
            tilts.append(rig.base_tilt())
        assert min(heights) > 0.98 * h0 and max(heights) < 1.02 * h0
        assert np.degrees(max(tilts)) < 2.0
        assert np.all(rig.world.in_contact(feet))
        np.testing.assert_allclose(s, body.rest_state(), atol=2e-3)
        # the feet carry the weight (averaged over the last second)
        weight = rig._weight
        support = rig.world.contact_forces(feet).sum()
        assert support == pytest.approx(weight, rel=0.15)


def test_the_humanoid_survives_being_dropped():
    """Dropped at once (no gentle lowering), the humanoid lands on heels and toes and stays up:
    its feet reach behind the ankle and its ankles carry the body's weight (urdf.py's
    support rule)."""
    body = get_body("humanoid")
    with rig_for("humanoid", fixed_base=False, settle_time=0.0) as rig:
        rig.reset(body.rest_state())
        for _ in range(100):
            rig.apply(body.rest_state())
        assert np.degrees(rig.base_tilt()) < 5.0


def test_what_is_recorded_is_read_back_not_commanded():
    body = get_body("dual-arm")
    with rig_for("dual-arm") as rig:
        start = rig.reset(body.rest_state())
        s0 = start.state
        assert set(start.extras) == {"joint_velocity"} and start.base.shape == (7,)
        cmd = body.rest_state()
        k = body.dof_index("LS.phi")
        cmd[k] = 1.0  # far more than one step can reach at 3 rad/s x 0.05 s
        obs = rig.apply(cmd)
        s = obs.state
        # moved, at most at its velocity limit over the 0.05 s step, not to 1.0
        assert 0.05 < s[k] - s0[k] < rig.velocity_limit[k] * 0.05 * 1.05
        cid, rid = rig.world.client_id, rig.world.robot_id
        j = rig.world.joint_indices[k]
        pos, vel = p.getJointState(rid, j, physicsClientId=cid)[:2]
        assert s[k] == pytest.approx(pos) and obs.extras["joint_velocity"][k] == pytest.approx(vel)
        assert abs(vel) <= rig.velocity_limit[k] * 1.01
        bp, bo = obs.base[:3], obs.base[3:]
        np.testing.assert_allclose(bp, rig.world.base_pose()[0])
        np.testing.assert_allclose(bo, rig.world.base_pose()[1])
        # what the session records: arrays of the right shapes per step
        assert np.asarray(obs.extras["joint_velocity"]).shape == (body.n_dofs,)


def test_ghost_replays_the_demonstrator_beside_the_rig():
    human = get_body("humanoid")
    dog = get_body("quadruped")
    with PyBulletRig(urdf_for(dog), dog.dof_names, demonstrator_urdf=urdf_for(human),
                     demonstrator_dofs=human.dof_names) as rig:
        ghost = rig.ghost
        assert ghost is not None and ghost.joint_names == tuple(
            urdf_joint_name(d) for d in human.dof_names)
        s = rig.reset(dog.rest_state()).state
        pose = human.state({"LS.phi": 1.0, "RK.theta": -0.5})
        rig.on_step(1, pose, s)
        cid = rig.world.client_id
        got = [p.getJointState(ghost.id, j, physicsClientId=cid)[0] for j in ghost._idx]
        np.testing.assert_allclose(got, pose, atol=1e-12)
        frame = render_frame(rig.world, (64, 48), *rig._camera())
        for _ in range(3):  # physics in between: the ghost (asleep) does not move (~1e-5 rad
            rig.apply(dog.rest_state())  # in the first physics step only)
        got = [p.getJointState(ghost.id, j, physicsClientId=cid)[0] for j in ghost._idx]
        np.testing.assert_allclose(got, pose, atol=1e-4)
        rig.on_step(2, human.rest_state(), s)  # and a new pose shows in the picture
        assert np.abs(render_frame(rig.world, (64, 48), *rig._camera()).astype(int) - frame).max() > 50
        assert not p.getContactPoints(ghost.id, physicsClientId=cid)
        # beside the rig: to its left, and far enough that the bounding boxes do not overlap
        gpos = p.getBasePositionAndOrientation(ghost.id, physicsClientId=cid)[0]
        assert rig.ghost_offset == pytest.approx(gpos[1], abs=0.05) and rig.ghost_offset > 0.5
        lo = min(p.getAABB(ghost.id, k, physicsClientId=cid)[0][1]
                 for k in range(-1, p.getNumJoints(ghost.id, physicsClientId=cid)))
        hi = max(p.getAABB(rig.world.robot_id, k, physicsClientId=cid)[1][1]
                 for k in range(-1, p.getNumJoints(rig.world.robot_id, physicsClientId=cid)))
        assert lo > hi


def test_video_is_written_by_finish_and_dropped_on_failure(tmp_path):
    body = get_body("upper-torso")
    gif = tmp_path / "sub" / "run.gif"  # the folder is created up front
    with rig_for("upper-torso", video=gif, video_every=2, video_size=(80, 60)) as rig:
        s = rig.reset(body.rest_state()).state
        rig.on_step(0, None, s)
        raise_arm = body.state({"LS.phi": 1.2})  # a moving scene (Pillow merges equal frames)
        for k in range(1, 9):
            s = rig.apply(raise_arm).state
            rig.on_step(k, None, s)
        assert not gif.exists()
        info = rig.finish()
    assert info["video"] == str(gif) and info["video_frames"] == 5
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 5 and im.size == (80, 60)
    broken = tmp_path / "broken.gif"
    rig = rig_for("upper-torso", video=broken, video_size=(80, 60))
    rig.on_step(0, None, rig.reset(body.rest_state()).state)
    rig.close()  # closed without finish(): a failed run leaves no file
    assert not broken.exists() and rig.closed


def test_mp4_needs_imageio_up_front(tmp_path):
    try:
        import imageio  # noqa: F401
    except ImportError:
        with pytest.raises(ConfigError, match="imageio"):
            rig_for("dual-arm", video=tmp_path / "sub" / "run.mp4")
        assert list(tmp_path.iterdir()) == []  # nothing written, not even the folder
        return
    pytest.skip("imageio is installed; MP4 writing is tested in test_pybullet_world.py")


def test_close_always_disconnects():
    rig = rig_for("dual-arm")
    cid = rig.world.client_id
    rig.close()
    assert not p.getConnectionInfo(cid)["isConnected"]


def _median_us(f, n: int) -> float:
    ts = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        f()
        ts[i] = time.perf_counter() - t0
    return float(np.median(ts)) * 1e6


@pytest.mark.parametrize("name", ["humanoid", "quadruped", "upper-torso"])
def test_per_step_overhead_is_small_against_the_physics(name):
    """The rig's own work per control step (motor call, read-back, arrays) against the
    ``substeps`` calls of ``stepSimulation`` it wraps; the ghost adds ~no physics."""
    body, human = get_body(name), get_body("humanoid")
    with rig_for(name) as rig:
        cid = rig.world.client_id
        s = rig.reset(body.rest_state()).state
        alone = _median_us(lambda: p.stepSimulation(physicsClientId=cid), 300)
    with rig_for(name, demonstrator_urdf=urdf_for(human), demonstrator_dofs=human.dof_names) as rig:
        cid = rig.world.client_id
        s = rig.reset(body.rest_state()).state
        step = _median_us(lambda: p.stepSimulation(physicsClientId=cid), 300)
        full = _median_us(lambda: rig.apply(s), 100)
        rig.world.substeps = 0  # the same call without physics: the overhead alone
        overhead = _median_us(lambda: rig.apply(s), 2000)
        rig.world.substeps = rig.substeps
        pose = human.rest_state()
        ghost = _median_us(lambda: rig.on_step(1, pose, s), 2000)
    print(f"\n{name}: stepSimulation {alone:.0f} us alone, {step:.0f} us with the ghost, "
          f"x {rig.substeps} = {step * rig.substeps:.0f} us; rig.apply {full:.0f} us; "
          f"overhead {overhead:.1f} us; on_step (ghost) {ghost:.1f} us")
    assert overhead + ghost < 0.1 * step * rig.substeps
    assert overhead < 60.0
    assert step < 2.0 * alone  # asleep; an awake human ghost would make it 2-6 times dearer
