"""The standing pose: a map's offset is the start of every run in both worlds, set down on
the ground by one rule (bodymap.standing), the feet said, the targets checked, one fall rule."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from bodymap.balance.geometry import SupportPolygon
from bodymap.errors import CorrespondenceError
from bodymap.retarget import Retargeter, retarget
from bodymap.retarget.summary import fall
from bodymap.robot import Robot, pybullet_data_path
from bodymap.robots import A1_STANDING, load_imitator
from bodymap.run.options import RunOptions, WorldOptions
from bodymap.standing import FOUND_SOURCE, find_standing, foot_bottoms, standing_base

MAPS = Path(__file__).parent / "data" / "maps"
WALK = pybullet_data_path("data/motions/humanoid3d_walk.txt")


def _pybullet_lowest(urdf: Path, joints: dict[str, float], base: np.ndarray) -> float:
    """Lowest point [m] of the robot's collision shapes as PyBullet has them (its own geometry,
    independent of bodymap's), with the joints and the base set: the contact query of a
    plane far below, each link's closest points."""
    cid = p.connect(p.DIRECT)
    try:
        rid = p.loadURDF(str(urdf), basePosition=base[:3].tolist(),
                         baseOrientation=base[3:].tolist(), physicsClientId=cid)
        for k in range(p.getNumJoints(rid, physicsClientId=cid)):
            name = p.getJointInfo(rid, k, physicsClientId=cid)[1].decode()
            if name in joints:
                p.resetJointState(rid, k, joints[name], physicsClientId=cid)
        plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid),
                                  basePosition=(0, 0, -1.0), physicsClientId=cid)
        pts = p.getClosestPoints(rid, plane, 5.0, physicsClientId=cid)
        return float(min(c[5][2] for c in pts))
    finally:
        p.disconnect(cid)


def test_a1_by_name_and_by_path_give_the_same_trace():
    opt = RunOptions(WorldOptions(free_base=True), "qp")
    by_name = retarget(WALK, "a1", options=opt)
    by_path = retarget(WALK, str(pybullet_data_path("a1/a1.urdf")), "humanoid-a1", options=opt)
    s = by_path.summary["retarget"]
    assert s["robot"]["kind"] == "urdf"
    # the map says imitator "a1", the file <robot name="a1_description">: a warning only
    assert any("is for imitator 'a1'" in w for w in s["warnings"])
    assert np.array_equal(by_path.imitator.standing, by_name.imitator.standing)
    im = load_imitator("a1")
    assert np.array_equal(by_name.imitator.standing, im.standing)  # the offset is A1_STANDING
    assert by_name.imitator.standing[im.model.dof_index("RR_upper_joint")] == A1_STANDING[
        "RR_upper_joint"]
    for key in ("imitator_state", "target_state", "metric_relative_state", "command"):
        assert np.array_equal(by_name.run.arrays[key], by_path.run.arrays[key]), key
    assert np.array_equal(by_name.base, by_path.base)
    assert s["start"]["feet_source"].startswith("feet found from collision shapes")


@pytest.mark.parametrize("robot, map_name", [("aliengo/aliengo.urdf", "humanoid-aliengo"),
                                             ("mini_cheetah/mini_cheetah.urdf",
                                              "humanoid-mini_cheetah")])
@pytest.mark.parametrize("world", ["kinematic", "pybullet"])
def test_a_path_given_quadruped_starts_at_the_offset_on_the_ground(robot, map_name, world):
    urdf = pybullet_data_path(robot)
    mapping = MAPS / f"{map_name}.toml"
    opt = RunOptions(WorldOptions(world, free_base=True), "qp")
    R = Retargeter(str(urdf), mapping, opt)
    im = R.imitator
    offset = R.correspondence.offset
    used = offset != 0
    assert used.sum() == 8 and np.array_equal(im.standing[used], offset[used])
    start = R.start
    assert "[offset]" in start.source
    # the start height from bodymap's geometry puts PyBullet's own lowest shape on z = 0
    joints = dict(zip(im.joint_names, im.standing))
    assert abs(_pybullet_lowest(urdf, joints, start.base)) < 1e-3
    r = R.run(WALK)
    s = r.summary["retarget"]
    assert np.allclose(r.joints[0], im.standing, atol=0.02 if world == "pybullet" else 0)
    base = r.base[0]
    lowest = foot_bottoms(im.model, r.joints[0], base=np.r_[base[:3], base[4:7], base[3]])
    tol = s["start"]["contact_tol_m"]
    assert tol == opt.balance.contact_tol
    assert abs(lowest.min()) < tol
    assert all(abs(f["height_m"]) < tol for f in s["start"]["feet_at_start"].values())
    if map_name == "humanoid-mini_cheetah":
        assert s["start"]["feet_source"].startswith("declared in the map's [robot] table")
    else:
        assert any("is for imitator 'aliengo'" in w for w in s["warnings"])
    assert s["balance"]["standing_base_height_m"] == pytest.approx(start.base_height)


def test_standing_base_puts_the_lowest_foot_point_on_the_ground():
    im = load_imitator("go2")  # mesh feet: they stand on their bottom, not on their origin
    base = standing_base(im.model, im.standing)
    assert abs(foot_bottoms(im.model, im.standing, base=base).min()) < 1e-12
    joints = dict(zip(im.joint_names, im.standing))
    assert abs(_pybullet_lowest(im.urdf, joints, base)) < 1e-3


def _limit_map(tmp_path: Path) -> Path:
    """The a1 map without its offset: the calves (limits -2.70..-0.92) targeted near 0."""
    text = (Path(__file__).parents[1] / "src/bodymap/data/maps/humanoid-a1.toml").read_text()
    path = tmp_path / "no-offset.toml"
    path.write_text(text.split("[offset]")[0])
    return path


def test_a_map_targeting_outside_the_limits_is_refused_then_allowed(tmp_path):
    path = _limit_map(tmp_path)
    with pytest.raises(CorrespondenceError, match=r"outside their limits.*FR_lower_joint \(\d+ of "
                       r"\d+ frames\).*--allow-limit-targets"):
        retarget(WALK, "a1", path, RunOptions(WorldOptions(free_base=True), "qp"))
    r = retarget(WALK, "a1", path, RunOptions(WorldOptions(free_base=True), "qp",
                                             allow_limit_targets=True))
    s = r.summary["retarget"]
    counts = s["map"]["targets_outside_limits"]["per_dof"]
    # counted another way: the clip's targets against the limits
    im = r.imitator
    from bodymap.retarget import prepare

    job = prepare(WALK, "a1", path, RunOptions(WorldOptions(free_base=True), "qp",
                                               allow_limit_targets=True))
    T = job.C.target_state(job.seen.demonstration.states)
    k = im.model.dof_index("FR_lower_joint")
    assert counts["FR_lower_joint"] == int(np.count_nonzero(T[:, k] > im.upper[k]))
    assert counts["FR_lower_joint"] > 0.9 * len(T)
    assert any("allowed" in w for w in s["warnings"])


def test_the_cli_flag_allows_limit_targets(tmp_path, capsys):
    from bodymap.cli import main

    path = _limit_map(tmp_path)
    args = ["retarget", str(WALK), "--robot", "a1", "--map", str(path), "--controller", "qp",
            "--no-figures"]
    assert main([*args, "--out", str(tmp_path / "a")]) != 0
    assert "--allow-limit-targets" in capsys.readouterr().err
    capsys.readouterr()
    main([*args, "--out", str(tmp_path / "b"), "--allow-limit-targets"])
    assert (tmp_path / "b" / "summary.json").is_file()
    # the counts are printed as well as written: the same numbers as in summary.json
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    outside = summary["retarget"]["map"]["targets_outside_limits"]
    line = next(ln for ln in capsys.readouterr().err.splitlines() if "outside" in ln)
    for name, n in outside["per_dof"].items():
        if n:
            assert f"{name} {n}" in line
    assert f"frames of {outside['frames']}" in line


def test_an_all_zero_map_is_refused(tmp_path):
    path = tmp_path / "zero.toml"
    path.write_text('format = "bodymap-correspondence/1"\nname = "zero"\n'
                    'demonstrator = "humanoid"\n[weights."LS.theta"]\nFL_upper_joint = 0.0\n')
    with pytest.raises(CorrespondenceError, match="drives nothing|empty|no weight"):
        Retargeter("a1", path)


def test_the_fall_rule_is_tilt_or_height_from_the_standing_pose():
    t = np.arange(5) * 0.1
    level = np.zeros(5)
    assert fall(t, level, np.full(5, 0.3), 0.3) is None
    assert fall(t, level, np.array([0.3, 0.2, 0.15, 0.11, 0.1]), 0.3) == pytest.approx(0.3)
    assert fall(t, np.radians([0, 10, 61, 0, 0]), np.full(5, 0.3), 0.3) == pytest.approx(0.2)


def _pybullet_feet_and_com(urdf: Path, joints: dict[str, float], base: np.ndarray,
                           feet: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """PyBullet's own lowest point (3,) of each foot link's collision shapes, (n, 3) [m], and
    the CoM (3,) [m] from its links' masses and inertial frames, robot at the pose."""
    cid = p.connect(p.DIRECT)
    try:
        rid = p.loadURDF(str(urdf), basePosition=base[:3].tolist(),
                         baseOrientation=base[3:].tolist(), physicsClientId=cid)
        link = {}
        for k in range(p.getNumJoints(rid, physicsClientId=cid)):
            info = p.getJointInfo(rid, k, physicsClientId=cid)
            link[info[12].decode()] = k
            if info[1].decode() in joints:
                p.resetJointState(rid, k, joints[info[1].decode()], physicsClientId=cid)
        plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid),
                                  basePosition=(0, 0, -1.0), physicsClientId=cid)
        lows = []
        for foot in feet:
            pts = p.getClosestPoints(rid, plane, 5.0, linkIndexA=link[foot], physicsClientId=cid)
            lows.append(min((c[5] for c in pts), key=lambda q: q[2]))
        masses = [p.getDynamicsInfo(rid, -1, physicsClientId=cid)[0]]
        coms = [p.getBasePositionAndOrientation(rid, physicsClientId=cid)[0]]
        for k in link.values():
            masses.append(p.getDynamicsInfo(rid, k, physicsClientId=cid)[0])
            coms.append(p.getLinkState(rid, k, physicsClientId=cid)[0])
        m = np.array(masses)
        return np.array(lows), m @ np.array(coms) / m.sum()
    finally:
        p.disconnect(cid)


@pytest.mark.parametrize("rel", ["mini_cheetah/mini_cheetah.urdf", "aliengo/aliengo.urdf",
                                 "laikago/laikago_toes_zup.urdf"])
def test_a_found_standing_pose_has_level_feet_and_the_com_over_them(rel):
    """No pose declared: the one found has the feet level and the CoM inside their polygon,
    checked on PyBullet's own geometry and masses (its standing for 5 s in PyBullet:
    tests/test_quadrupeds_stand.py, which holds this same pose)."""
    urdf = pybullet_data_path(rel)
    robot = Robot.from_urdf(urdf, floating_base=True)
    t0 = time.perf_counter()
    pose, report = find_standing(robot)
    assert time.perf_counter() - t0 < 1.0
    assert report["converged"]
    assert np.all(pose >= robot.lower) and np.all(pose <= robot.upper)
    again, _ = find_standing(robot)
    assert np.array_equal(pose, again)  # deterministic
    base = standing_base(robot, pose)
    lows, com = _pybullet_feet_and_com(urdf, dict(zip(robot.joint_names, pose)), base,
                                       robot.feet)
    assert np.ptp(lows[:, 2]) < 2e-3 and np.abs(lows[:, 2]).max() < 2e-3
    margin = SupportPolygon(lows[:, :2]).signed_distance(com[:2])
    assert margin > 0.02
    # the CoM is over the feet's centroid (bodymap's geometry; PyBullet's within 5 mm)
    assert np.hypot(*(com[:2] - lows[:, :2].mean(axis=0))) < 5e-3
    assert np.allclose(foot_bottoms(robot, pose, base=base), 0.0, atol=1e-9)


def test_a_path_given_robot_without_a_standing_pose_starts_at_the_found_one(tmp_path):
    """A map without [offset] or [robot] standing: the run starts at the found pose, says so;
    a map with an offset still starts at the offset (not at a found pose)."""
    urdf = pybullet_data_path("a1/a1.urdf")
    R = Retargeter(str(urdf), _limit_map(tmp_path),
                   RunOptions(WorldOptions(free_base=True), "qp", allow_limit_targets=True))
    assert R.start.source == FOUND_SOURCE
    assert any(FOUND_SOURCE in w for w in R.start.warnings)
    found, _ = find_standing(R.imitator.model)
    assert np.array_equal(R.start.pose, found) and np.array_equal(R.imitator.standing, found)
    assert all(abs(f["height_m"]) < 1e-9 for f in R.start.feet_at_start.values())
    with_offset = Retargeter(str(urdf), "humanoid-a1", RunOptions(WorldOptions(free_base=True)))
    assert "[offset]" in with_offset.start.source
