"""What reaches the user's terminal: no PyBullet banner or model warnings, one-line errors;
motion clips shipped with pybullet_data named by file name."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import bodymap
from bodymap.errors import MotionFileError, RobotLoadError
from bodymap.retarget.motion import motion_path, read_motion, shipped_clips

SRC = Path(bodymap.__file__).resolve().parents[1]
NOISE = ("pybullet build time", "b3Printf", "b3Warning", "b3Error", "startThreads")

# a revolute joint without <axis>: PyBullet's importer warns ("no axis element for Joint")
NO_AXIS_URDF = """<?xml version="1.0"?>
<robot name="no_axis">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="arm"><inertial><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry>
    </collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.05"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
"""


def _bodymap(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """The installed ``bodymap`` command (this tree's package), run from ``cwd``."""
    exe = shutil.which("bodymap")
    cmd = [exe, *args] if exe else [sys.executable, "-m", "bodymap", *args]
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=120,
                          check=False)


def _assert_quiet(res: subprocess.CompletedProcess[str]) -> None:
    for stream in (res.stdout, res.stderr):
        for word in NOISE:
            assert word not in stream, stream


def test_pybullet_run_prints_no_banner_and_a_shipped_clip_by_name(tmp_path: Path) -> None:
    # the README's form: the clip by its file name, from a folder that does not hold it
    res = _bodymap(["retarget", "humanoid3d_walk.txt", "--robot", "a1", "--world", "pybullet",
                    "--max-steps", "3", "--no-figures", "--out", "run"], tmp_path)
    # cut short by --max-steps: exit 1, the reason the only line on stderr
    assert res.returncode == 1, res.stderr
    assert res.stderr.count("\n") == 1 and "--max-steps 3" in res.stderr, res.stderr
    _assert_quiet(res)
    assert res.stdout.startswith("humanoid3d_walk.txt -> a1 (pybullet")
    assert res.stdout.count("\n") == 1  # one line: the result
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["steps"] >= 1


def test_model_warnings_and_load_errors_stay_off_the_terminal(tmp_path: Path) -> None:
    urdf = tmp_path / "no_axis.urdf"
    urdf.write_text(NO_AXIS_URDF)
    bad = tmp_path / "broken.urdf"
    bad.write_text('<robot name="b"><link name="a"/><joint name="j" type="revolute">'
                   '<parent link="a"/><child link="missing"/></joint></robot>')
    code = (
        "from bodymap.sim.pybullet_world import PyBulletWorld, _Body, p\n"
        "from bodymap.errors import RobotLoadError\n"
        "import sys, pathlib\n"
        f"w = PyBulletWorld({str(urdf)!r}, fixed_base=True)\n"
        "print('messages', len(w._rig.load_messages))\n"
        "try:\n"
        f"    PyBulletWorld({str(bad)!r}, fixed_base=True)\n"
        "except RobotLoadError as e:\n"
        "    print('error', e)\n")
    res = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(SRC)},
                         capture_output=True, text=True, timeout=60, check=False)
    assert res.returncode == 0, res.stderr
    _assert_quiet(res)
    lines = res.stdout.splitlines()
    assert lines[0] == "messages 1"  # held back and kept: "no axis element for Joint ..."
    assert lines[1] == (f"error PyBullet cannot load URDF {bad}: Cannot load URDF file. (Joint is "
                        "of type REVOLUTE but it does not specify limits: j; joint xml is not "
                        "initialized correctly)")
    assert res.stderr == ""


def test_load_error_quotes_pybullet(tmp_path: Path) -> None:
    from bodymap.sim.pybullet_world import PyBulletWorld

    bad = tmp_path / "broken.urdf"
    bad.write_text('<robot name="b"><link name="a"/><joint name="j" type="revolute">'
                   '<parent link="a"/><child link="missing"/></joint></robot>')
    with pytest.raises(RobotLoadError, match="broken.urdf"):
        PyBulletWorld(bad, fixed_base=True)


def test_clip_names() -> None:
    clips = shipped_clips()
    assert "humanoid3d_walk.txt" in clips and "humanoid3d_backflip.txt" in clips
    walk = motion_path("humanoid3d_walk.txt")
    assert walk == clips["humanoid3d_walk.txt"] and walk.is_file()
    assert motion_path("humanoid3d_walk") == walk  # the suffix may be left out
    a = read_motion("humanoid3d_walk.txt")
    b = read_motion(walk)
    assert a.joint_names == b.joint_names
    assert (a.positions == b.positions).all() and (a.times == b.times).all()


def test_unknown_clip_lists_the_shipped_ones(tmp_path: Path) -> None:
    with pytest.raises(MotionFileError) as info:
        motion_path("humanoid3d_wakl.txt")
    msg = str(info.value)
    assert msg.startswith("humanoid3d_wakl.txt: motion file does not exist")
    assert "humanoid3d_walk.txt" in msg and "humanoid3d_backflip.txt" in msg
    with pytest.raises(MotionFileError, match=r"^sub/x\.txt: motion file does not exist$"):
        motion_path("sub/x.txt")  # a path (not a bare name) is not looked up
    with pytest.raises(MotionFileError, match="not a file"):
        motion_path(tmp_path)
    res = _bodymap(["retarget", "humanoid3d_wakl.txt", "--robot", "a1", "--out", "o"], tmp_path)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert res.stderr.startswith("bodymap: error: humanoid3d_wakl.txt: motion file does not")


def test_inspect_quotes_pybullet_in_its_report_not_on_the_terminal(tmp_path: Path) -> None:
    import pybullet_data

    path = Path(pybullet_data.getDataPath()) / "mini_cheetah" / "mini_cheetah.urdf"
    res = _bodymap(["inspect", str(path), "--seconds", "0.2"], tmp_path)
    assert res.returncode == 0, res.stderr
    _assert_quiet(res)  # PyBullet's "b3Printf: Bad inertia tensor ..." lines held back
    assert res.stderr == ""
    assert "  - PyBullet: Bad inertia tensor properties, setting inertia to zero for link: " \
           "thigh_fr" in res.stdout.splitlines()
