"""Exports for training (bodymap.exports): every format round-trips, the joint order is the
robot's whatever the map's column order, a run folder reads back as the run it holds."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError, MotionFileError, UnknownNameError
from bodymap.exports import (
    EXPORT_FILES,
    RobotMotion,
    parse_formats,
    read_robot_motion,
    write_robot_motion,
)
from bodymap.retarget import Retargeter
from bodymap.retarget.maps import map_path
from bodymap.robots import load_imitator
from bodymap.run.options import ControllerOptions, RunOptions

WALK = "humanoid3d_walk.txt"
LINKS = ("FR_toe", "RL_toe", "trunk")


@pytest.fixture(scope="module")
def walk_run(tmp_path_factory):
    """The walk onto the a1 with the QP (the kinematic world moves its base), every export."""
    out = tmp_path_factory.mktemp("exports") / "walk"
    opt = RunOptions(controller=ControllerOptions("qp"))
    r = Retargeter("a1", options=opt).run(WALK, out=out, figures=False,
                                           formats=("csv", "npz", "pkl"), links=LINKS)
    return r, out


def test_the_run_folder_holds_each_export_and_lists_it(walk_run):
    _, out = walk_run
    files = json.loads((out / "manifest.json").read_text())["files"]
    for name in EXPORT_FILES.values():
        assert (out / name).is_file() and name in files


def test_motion_of_a_retargeting_is_its_joints_and_base(walk_run):
    r, _ = walk_run
    m = RobotMotion.from_retargeting(r)
    assert m.joint_names == load_imitator("a1").joint_names
    assert np.array_equal(m.dof_pos, r.joints)
    assert np.array_equal(m.root_pos, r.base[:, :3])
    # wxyz in the Retargeting, xyzw here: the same rotation
    assert np.array_equal(m.root_rot[:, 3], r.base[:, 3]) and np.array_equal(
        m.root_rot[:, :3], r.base[:, 4:])
    assert m.fps == pytest.approx(1 / r.summary["dt"], rel=1e-15)
    assert np.ptp(m.root_pos[:, 0]) > 1e-3  # the QP moved the base: a real test of the pose


@pytest.mark.parametrize("fmt", ["csv", "npz", "pkl"])
def test_each_written_export_reads_back_as_the_run(walk_run, fmt):
    r, out = walk_run
    want = RobotMotion.from_retargeting(r, LINKS)
    got = read_robot_motion(out / EXPORT_FILES[fmt])
    assert got.joint_names == want.joint_names
    assert got.fps == pytest.approx(want.fps, rel=1e-12)
    # csv and npz store the numbers as they are (17 digits, binary); the pickle's links are
    # stored in the root frame (GMR's local_body_pos) and turned back
    for a, b in ((got.root_pos, want.root_pos), (got.root_rot, want.root_rot),
                 (got.dof_pos, want.dof_pos)):
        assert np.array_equal(a, b)
    if fmt == "csv":
        assert got.link_positions == {}
    else:
        assert list(got.link_positions) == list(LINKS)
        for k in LINKS:
            assert np.allclose(got.link_positions[k], want.link_positions[k], atol=1e-12, rtol=0)


def test_link_positions_are_the_robot_forward_kinematics(walk_run):
    r, _ = walk_run
    m = RobotMotion.from_retargeting(r, LINKS)
    robot = r.imitator.model
    k = len(r.times) // 2
    robot.update(r.joints[k], np.concatenate([m.root_pos[k], m.root_rot[k]]))
    assert np.allclose(m.link_positions["FR_toe"][k], robot.frame_position("FR_toe"), atol=1e-12)
    # the trunk is the root link: its origin is the root position
    assert np.allclose(m.link_positions["trunk"], m.root_pos, atol=1e-12)
    # the front toes stand on the ground at the start: their frame is the centre of the
    # toe's 2 cm sphere
    assert m.link_positions["FR_toe"][0, 2] == pytest.approx(0.02, abs=1e-9)


def test_gmr_pickle_has_gmr_keys_and_local_positions(walk_run):
    r, out = walk_run
    with open(out / EXPORT_FILES["pkl"], "rb") as fh:
        d = pickle.load(fh)
    assert {"fps", "root_pos", "root_rot", "dof_pos", "local_body_pos", "link_body_list",
            "joint_names"} <= d.keys()
    assert d["link_body_list"] == list(LINKS)
    assert d["local_body_pos"].shape == (len(r.times), len(LINKS), 3)
    assert np.allclose(d["local_body_pos"][:, 2], 0, atol=1e-12)  # the trunk is the root


def test_run_folder_reads_back_as_the_run(walk_run):
    r, out = walk_run
    want = RobotMotion.from_retargeting(r)
    got = read_robot_motion(out)
    assert got.joint_names == want.joint_names and got.robot == "a1"
    assert np.array_equal(got.dof_pos, want.dof_pos)
    # rows 1.. from trace.npz (exact); row 0 (no step recorded it) from motion.json (9 digits)
    assert np.array_equal(got.root_pos[1:], want.root_pos[1:])
    assert np.array_equal(got.root_rot[1:], want.root_rot[1:])
    assert np.allclose(got.root_pos[0], want.root_pos[0], rtol=1e-8, atol=1e-12)
    assert np.allclose(got.root_rot[0], want.root_rot[0], rtol=1e-8, atol=1e-12)
    linked = read_robot_motion(out, links=("FR_toe",))
    assert np.allclose(linked.link_positions["FR_toe"],
                       RobotMotion.from_retargeting(r, ("FR_toe",)).link_positions["FR_toe"],
                       atol=1e-7)


def test_kinematic_paper_run_stands_where_it_started(tmp_path):
    """The paper controller moves no base: the folder's root pose is the start, every row."""
    out = tmp_path / "walk"
    r = Retargeter("a1").run(WALK, out=out, figures=False)
    m = read_robot_motion(out)
    assert np.allclose(m.root_pos, r.base[:, :3], rtol=1e-8) and np.ptp(m.root_pos, 0).max() == 0
    assert np.allclose(m.root_rot, [0, 0, 0, 1])


def _reversed_map(path):
    C = Correspondence.load(map_path("humanoid-a1"))
    order = list(range(len(C.columns)))[::-1]
    Correspondence(C.matrix[:, order], C.rows, tuple(C.columns[i] for i in order),
                   C.demonstrator, C.imitator, "humanoid-a1-reversed",
                   C.offset[order]).save(path)
    return path


def test_joint_order_is_the_robots_whatever_the_map_column_order(tmp_path):
    m = _reversed_map(tmp_path / "reversed.toml")
    assert Correspondence.load(m).columns[0] == "RL_lower_joint"  # the URDF's last joint
    a = Retargeter("a1").run(WALK, out=tmp_path / "a", figures=False, formats=("npz", "csv"))
    b = Retargeter("a1", m).run(WALK, out=tmp_path / "b", figures=False, formats=("npz", "csv"))
    urdf_order = load_imitator("a1").joint_names
    for run in ("a", "b"):
        for f in ("npz", "csv"):
            got = read_robot_motion(tmp_path / run / EXPORT_FILES[f])
            assert got.joint_names == urdf_order
    ma, mb = (read_robot_motion(tmp_path / x / "robot_motion.npz") for x in ("a", "b"))
    assert np.array_equal(ma.dof_pos, mb.dof_pos)
    # each column is its joint's: the run's own trace by name, and joints.csv by header
    trace = np.load(tmp_path / "b" / "trace.npz")
    dofs = list(trace["imitator_dofs"])
    header = (tmp_path / "b" / "joints.csv").read_text().splitlines()[0].split(",")[1:]
    joints = np.loadtxt(tmp_path / "b" / "joints.csv", delimiter=",", skiprows=1)[:, 1:]
    for j, name in enumerate(mb.joint_names):
        assert np.array_equal(mb.column(name), trace["imitator_state"][:, dofs.index(name)])
        assert np.allclose(mb.column(name), joints[:, header.index(name)], rtol=1e-8)
    assert a.joints.shape == b.joints.shape


def test_one_driven_joint_moves_only_its_own_column(tmp_path):
    """A map driving only RR_hip_joint (listed first; the URDF's seventh joint)."""
    m = tmp_path / "hip.toml"
    m.write_text('name = "hip"\ndemonstrator = "humanoid"\n[weights."RH.phi"]\n'
                 'RR_hip_joint = -1.0\n[weights."LH.theta"]\nFL_upper_joint = 0.0\n'
                 '[offset]\nFR_upper_joint = 0.8\nFR_lower_joint = -1.5\n'
                 'FL_upper_joint = 0.8\nFL_lower_joint = -1.5\nRR_upper_joint = 1.0\n'
                 'RR_lower_joint = -1.5\nRL_upper_joint = 1.0\nRL_lower_joint = -1.5\n')
    Retargeter("a1", m).run(WALK, out=tmp_path / "o", figures=False, formats=("pkl",))
    got = read_robot_motion(tmp_path / "o" / "robot_motion.pkl")
    moving = [n for n in got.joint_names if np.ptp(got.column(n)) > 1e-6]
    assert moving == ["RR_hip_joint"]
    assert got.joint_names.index("RR_hip_joint") == 6


def test_rig_joint_names_are_the_urdf_names(tmp_path):
    r = Retargeter("quadruped").run(WALK)
    m = RobotMotion.from_retargeting(r)
    assert m.joint_names == r.imitator.joint_names and "_" in m.joint_names[0]
    path = write_robot_motion(m, tmp_path / "q.npz")
    assert read_robot_motion(path).allclose(m)
    with pytest.raises(ConfigError, match="need a URDF robot"):
        Retargeter("quadruped").run(WALK, out=tmp_path / "x", formats=("npz",), links=("a",))


def test_bad_inputs_name_the_file_and_what_was_expected(tmp_path, walk_run):
    _, out = walk_run
    with pytest.raises(ConfigError, match=r"--format 'bvh'.*csv, npz, pkl"):
        parse_formats("csv,bvh")
    assert parse_formats("bodymap,npz,gmr,npz") == ("npz", "pkl")
    with pytest.raises(ConfigError, match=r"suffix '\.txt'.*\.csv, \.npz, \.pkl"):
        read_robot_motion(tmp_path / "m.txt")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,1\n")
    with pytest.raises(MotionFileError, match=r"bad\.csv: header starts 't,x'.*time,root_x"):
        read_robot_motion(bad)
    (tmp_path / "bad.pkl").write_bytes(pickle.dumps({"fps": 30, "root_pos": np.zeros((2, 3))}))
    with pytest.raises(MotionFileError, match=r"bad\.pkl: no root_rot, dof_pos, joint_names"):
        read_robot_motion(tmp_path / "bad.pkl")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(MotionFileError, match=r"junk\.npz: not a readable npz"):
        read_robot_motion(tmp_path / "junk.npz")
    with pytest.raises(MotionFileError, match=r"missing\.npz: no such file"):
        read_robot_motion(tmp_path / "missing.npz")
    (tmp_path / "empty").mkdir()
    with pytest.raises(MotionFileError, match=r"empty/trace\.npz: no such file"):
        read_robot_motion(tmp_path / "empty")
    m = read_robot_motion(out / "robot_motion.npz")
    with pytest.raises(UnknownNameError, match="FR_hip_joint"):
        m.column("elbow")
    with pytest.raises(UnknownNameError, match="FR_toe"):
        Retargeter("a1").run(WALK, out=tmp_path / "y", formats=("npz",), links=("hand",))
    assert not (tmp_path / "y").exists()
    r = m.reordered(m.joint_names[::-1])
    assert np.array_equal(r.column("FR_hip_joint"), m.column("FR_hip_joint"))


def test_cli_retarget_format(tmp_path, capsys):
    from bodymap.cli import main

    out = tmp_path / "o"
    assert main(["retarget", WALK, "--robot", "a1", "--out", str(out), "--no-figures",
                 "--format", "csv,pkl"]) == 0
    assert (out / "robot_motion.csv").is_file() and (out / "robot_motion.pkl").is_file()
    assert not (out / "robot_motion.npz").exists()
    assert main(["retarget", WALK, "--robot", "a1", "--out", str(out), "--format", "fbx"]) == 2
    assert "--format 'fbx'" in capsys.readouterr().err
