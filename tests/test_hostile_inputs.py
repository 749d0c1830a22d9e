"""Hostile inputs (issue 15): each is refused with one clear error, before anything is
allocated from it, and no output folder is created.

Every case goes through the command line's entry point, :func:`bodymap.cli.main`, in this
process (cheap: the imports and the parsed files are shared); a representative case of each
kind also runs the installed ``bodymap`` command (``PYTHONPATH`` at this tree's ``src``)
under a 4 GB address-space limit, so that an input that would allocate without bound fails
the test instead of the machine. Either way the error is one line on stderr without a
traceback, naming the file or the option, and the output folder does not exist.
"""

from __future__ import annotations

import json
import math
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet_data
import pytest
from factories import TINY_BVH

from bodymap.cli import main
from bodymap.errors import BodymapError, ConfigError, MotionFileError, RobotLoadError
from bodymap.limits import FRAME_TIME_RANGE, MAX_SAMPLES
from bodymap.motion.skeleton import MotionClip
from bodymap.robot import Robot
from bodymap.sim.kinematic import KinematicWorld

SRC = Path(__file__).resolve().parent.parent / "src"
WALK = Path(pybullet_data.getDataPath()) / "data" / "motions" / "humanoid3d_walk.txt"
BODYMAP = shutil.which("bodymap") or ""
MEMORY_CAP = 4 << 30  # bytes of address space for one command


def _cap_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def installed(*args: str, cwd: Path, timeout: float = 120) -> tuple[int, str]:
    """The installed ``bodymap`` command (this tree's package): exit status and stderr."""
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    cmd = [BODYMAP] if BODYMAP else [sys.executable, "-m", "bodymap"]
    r = subprocess.run([*cmd, *args], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=timeout, preexec_fn=_cap_memory, check=False)
    return r.returncode, r.stderr


@pytest.fixture
def cli(capsys):
    """``bodymap.cli.main(args)`` in this process: exit status and stderr."""
    def run(*args: str) -> tuple[int, str]:
        old = np.geterr()
        capsys.readouterr()
        try:
            code = main(list(args))
        except SystemExit as e:  # argparse
            code = e.code
        finally:
            np.seterr(**old)
        return code, capsys.readouterr().err
    return run


def refused(result: tuple[int, str], *named: str, out: Path | None = None) -> str:
    """Assert one clear error: non-zero exit, one line on stderr, no traceback, every string
    of ``named`` in it, and no output folder ``out``. Returns the line."""
    code, err = result
    lines = err.strip().splitlines()
    assert code != 0, err
    assert "Traceback" not in err, err
    assert len(lines) == 1, err
    for text in named:
        assert text in lines[0], lines[0]
    if out is not None:
        assert not out.exists(), sorted(p.name for p in out.iterdir())
    return lines[0]


def retarget_args(tmp_path: Path, motion: Path, *extra: str, robot: str = "humanoid"):
    out = tmp_path / "out"
    return ("retarget", str(motion), "--robot", robot, "--out", str(out), "--no-figures",
            *extra), out


# --------------------------------------------------------------------------- DeepMimic clips
def _clip(tmp_path: Path, change, name: str = "clip.txt") -> Path:
    data = json.loads(WALK.read_text())
    change(data["Frames"])
    p = tmp_path / name
    p.write_text(json.dumps(data))
    return p


def _raw_clip(tmp_path: Path, frame: int, index: int, literal: str) -> Path:
    """The walk with one number written as ``literal`` (JSON cannot carry a huge int else)."""
    data = json.loads(WALK.read_text())
    marker = -123456.789
    data["Frames"][frame][index] = marker
    p = tmp_path / "clip.txt"
    p.write_text(json.dumps(data).replace(repr(marker), literal))
    return p


@pytest.mark.parametrize("value, shown", [(1e6, "1e+06 s"), (1e308, "1e+308 s"),
                                          (1e-9, "1e-09 s")])
def test_a_frame_duration_out_of_range_is_refused_before_resampling(tmp_path, cli, value,
                                                                   shown):
    def change(frames):
        frames[3][0] = value
    args, out = retarget_args(tmp_path, _clip(tmp_path, change))
    r = cli(*args)
    refused(r, "clip.txt", "frame 3", "duration", shown, "expected 0 or 0.0001..1 s", out=out)


def test_a_clip_longer_than_the_cap_is_refused(tmp_path, cli):
    def change(frames):
        frames[:] = [list(frames[0]) for _ in range(700)]
        for f in frames:
            f[0] = 1.0
    args, out = retarget_args(tmp_path, _clip(tmp_path, change))
    refused(cli(*args), "clip.txt", "frame 601", "at most 600 s", out=out)


def test_a_400_digit_integer_is_refused(tmp_path, cli):
    args, out = retarget_args(tmp_path, _raw_clip(tmp_path, 2, 1, "9" * 400))
    refused(cli(*args), "clip.txt", "frame 2", "root_position.x", "400 digits", "out of range",
            out=out)


def test_a_5000_digit_integer_is_refused(tmp_path, cli):
    args, out = retarget_args(tmp_path, _raw_clip(tmp_path, 2, 1, "9" * 5000))
    refused(cli(*args), "clip.txt", "not a DeepMimic clip", out=out)


@pytest.mark.parametrize("index, field, value, shown", [
    (20, "right_knee", 1e308, "1e+308 rad"),
    (2, "root_position.y", 1e308, "1e+308 m"),
    (34, "left_knee", -20.0, "-20 rad"),
])
def test_an_absurd_angle_or_position_is_refused(tmp_path, cli, index, field, value, shown):
    def change(frames):
        frames[5][index] = value
    args, out = retarget_args(tmp_path, _clip(tmp_path, change))
    refused(cli(*args), "clip.txt", "frame 5", field, shown, "out of range", out=out)


# --------------------------------------------------------------------------- BVH files
BVH = TINY_BVH


def _bvh(tmp_path: Path, old: str = "", new: str = "") -> Path:
    p = tmp_path / "clip.bvh"
    p.write_text(BVH.replace(old, new, 1) if old else BVH)
    return p


@pytest.mark.parametrize("old, new, named", [
    ("Frame Time: 0.0333", "Frame Time: 1e6",
     ("line 18", "Frame Time: 1e6 s is out of range", "0.0001..1 s")),
    ("0 90 0 0 0 0 10 0 0", "0 90 0 0 1e308 0 10 0 0",
     ("line 20", "frame 1, value 5 (Hips.Xrotation)", "1e308", "-36000..36000 deg")),
    ("0 90 0 0 0 0 10 0 0", "1e308 90 0 0 0 0 10 0 0",
     ("line 20", "frame 1, value 1 (Hips.Xposition)", "-100000..100000 file units")),
    ("OFFSET 0 10 0\n    CHANNELS", "OFFSET 0 1e308 0\n    CHANNELS",
     ("line 8", "OFFSET of 'Spine'", "1e308 is out of range")),
    ("Frames: 2", "Frames: 1000000000", ("line 17", "Frames: 1000000000", "at most 100000")),
    ("Frames: 2\nFrame Time: 0.0333", "Frames: 40000\nFrame Time: 0.5",
     ("line 17", "span 19999.5 s", "at most 600 s")),
    ("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 6 Zrotation Xrotation Yrotation",
     ("line 9", "CHANNELS count of 'Spine' is 6 but 3 channel names follow")),
    # an integer too long for a float (found by the fuzz test: it was an OverflowError)
    ("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS " + "9" * 400 + " Zrotation",
     ("line 9", "CHANNELS count of 'Spine' is 999", "expected 0..6")),
])
def test_a_bvh_value_out_of_range_is_refused(tmp_path, cli, old, new, named):
    args, out = retarget_args(tmp_path, _bvh(tmp_path, old, new), "--world", "pybullet")
    refused(cli(*args), "clip.bvh", *named, out=out)


def test_an_unknown_bvh_axis_names_the_option_and_the_axes(tmp_path, cli):
    args, out = retarget_args(tmp_path, _bvh(tmp_path), "--bvh-up", "q")
    line = refused(cli(*args), "--bvh-up", "'q'", "x, y, z, -x, -y, -z", out=out)
    assert "forward" not in line
    with pytest.raises(ConfigError, match="up axis 'q' is not one of x, y, z"):
        from bodymap.motion.bvh import read_bvh
        read_bvh(_bvh(tmp_path), up="q")


# --------------------------------------------------------------------------- URDF files
LINK = ('<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="{mass}"/>'
        '<inertia ixx="{ixx}" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<collision><origin xyz="0 0 0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry>'
        '</collision></link>')


def one_joint_urdf(path: Path, *, mass: float | str = 0.5, ixx: float = 0.01,
                   axis: str = "0 1 0", lower: float = -1.0, upper: float = 1.0) -> Path:
    """A base and one arm on a revolute joint ``j1``."""
    path.write_text(
        '<robot name="one">' + LINK.format(name="base", mass=1.0, ixx=0.01)
        + LINK.format(name="arm", mass=mass, ixx=ixx)
        + f'<joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>'
          f'<origin xyz="0 0 0.2"/><axis xyz="{axis}"/>'
          f'<limit lower="{lower}" upper="{upper}" velocity="2" effort="10"/></joint></robot>')
    return path


ONE_MAP = 'demonstrator = "humanoid"\n[weights."LS.theta"]\nj1 = 1.0\n'


def test_a_one_joint_robot_has_2d_jacobians(tmp_path):
    """Pinocchio returns a 1-D Jacobian for one velocity coordinate (an IndexError once)."""
    robot = Robot.from_urdf(one_joint_urdf(tmp_path / "one.urdf"))
    q = 0.3
    robot.update(np.array([q]))
    J = robot.frame_jacobian("arm")
    assert J.shape == (6, 1)
    assert np.allclose(J[3:, 0], [0, 1, 0])  # the joint's axis, in the world
    Jc = robot.com_jacobian()
    assert Jc.shape == (3, 1)
    h = 1e-6  # the arm's CoM swings about y: central differences of the CoM

    def com(x):
        robot.update(np.array([x]))
        return robot.com()
    assert np.allclose(Jc[:, 0], (com(q + h) - com(q - h)) / (2 * h), atol=1e-8)
    assert np.array_equal(robot.absolute_matrix, [[1.0]])


@pytest.mark.parametrize("kw, named", [
    ({"lower": 1.0, "upper": -1.0}, ("joint 'j1'", "lower 1 > upper -1")),
    ({"mass": -2.0}, ("link 'arm'", "mass -2 kg", "finite mass >= 0")),
    ({"ixx": -0.01}, ("link 'arm'", "positive semi-definite")),
    ({"mass": "nan"}, ("link 'arm'", "mass nan")),
    ({"axis": "0 0 0"}, ("joint 'j1'", "axis 0 0 0", "non-zero")),
])
def test_broken_urdf_physics_is_refused_naming_the_link_or_joint(tmp_path, cli, kw, named):
    (tmp_path / "one.toml").write_text(ONE_MAP)
    urdf = one_joint_urdf(tmp_path / "one.urdf", **kw)
    args, out = retarget_args(tmp_path, WALK, "--map", str(tmp_path / "one.toml"),
                              "--free-base", "--controller", "qp", robot=str(urdf))
    refused(cli(*args), "one.urdf", *named, out=out)
    with pytest.raises(RobotLoadError, match="one.urdf"):
        Robot.from_urdf(urdf)


# --------------------------------------------------------------------------- maps
def _map(body: str) -> str:
    return 'demonstrator = "humanoid"\n' + body


@pytest.mark.parametrize("text, named", [
    ("", ("the file is empty",)),
    (_map('[weights."LS.theta"]\nFR_hip_joint = 0.0\n'), ("no weight is non-zero",)),
    (_map('[weight."LS.theta"]\nFR_hip_joint = 1.0\n'),
     ("unknown table [weight]", "did you mean [weights]?")),
    (_map('columns = ["FR_hip_joint", "FR_hip_joint"]\n[weights."LS.theta"]\nFR_hip_joint = 1\n'),
     ("duplicate column", "FR_hip_joint")),
    (_map('[weights."LS.theta"]\nFR_hip_joint = 1\n"FR_hip_joint" = 2\n'),
     ("line 4", "a key given twice in one table: a duplicate column of that row?")),
    (_map('[weights."LS.theta"]\nFR_hip_joint = 1e308\n'),
     ("weight [LS.theta, FR_hip_joint] = 1e+308", "-100..100")),
    (_map('[weights."LS.theta"]\nFR_hip_joint = 1.0\n[offset]\nFR_hip_joint = 1e308\n'),
     ("offset of FR_hip_joint = 1e+308", "-12.5664..12.5664")),
    (_map('[weights."LS.theta"]\nFR_hip_joint = ' + "9" * 400 + "\n"),
     ("integer of 400 digits", "-100..100")),
])
def test_a_bad_map_is_refused_naming_the_table(tmp_path, cli, text, named):
    (tmp_path / "bad.toml").write_text(text)
    args, out = retarget_args(tmp_path, WALK, "--map", str(tmp_path / "bad.toml"), robot="a1")
    refused(cli(*args), "bad.toml", *named, out=out)


def test_a_robot_table_is_accepted(tmp_path):
    from bodymap.bodies import get_body
    from bodymap.retarget.maps import load_map
    from bodymap.robots import load_imitator

    (tmp_path / "m.toml").write_text(_map('[weights."LS.theta"]\nFR_hip_joint = 1.0\n'
                                          '[robot]\nfeet = ["FR_foot"]\n'))
    C, _ = load_map(tmp_path / "m.toml", get_body("humanoid"), load_imitator("a1").model)
    assert C.weight("LS.theta", "FR_hip_joint") == 1.0


# --------------------------------------------------------------------------- options
@pytest.mark.parametrize("args, named", [
    (("--seed", "-1", "--start-noise", "0.1"), ("--seed -1", "integer >= 0")),
    (("--start-noise", "nan"), ("--start-noise", "'nan'", "finite")),
    (("--start-noise", "100"), ("--start-noise 100.0", "0..3.142")),
    (("--gain", "inf"), ("--gain", "'inf'", "finite")),
    (("--tol", "nan"), ("--tol", "'nan'")),
    (("--rate-limit", "nan"), ("--rate-limit", "'nan'")),
    (("--threshold", "inf"), ("--threshold", "'inf'")),
    (("--max-steps", "1" + "0" * 30), ("--max-steps", "1..1000000")),
    (("--controller", "qp", "--margin", "1e308"), ("--margin", "0..1 [m]")),
    (("--controller", "qp", "--weights", "1,inf,0"), ("--weights", "0..1e+06")),
    (("--solver", "osqp"), ("--solver 'osqp'", "--controller qp only")),
    (("--weights", "1,0,0"), ("--weights (1.0, 0.0, 0.0)", "--controller qp only")),
    (("--norm", "l1"), ("--norm 'l1'", "--controller qp only")),
    (("--margin", "0.01"), ("--margin 0.01", "--controller qp only")),
    (("--balance",), ("--balance", "--controller qp only")),
    (("--video", "v.avi"), ("v.avi", "must end in .gif or .mp4")),
    (("--video", "v.gif", "--video-size", "2x2"), ("--video-size", "8..4096")),
    (("--video", "v.gif", "--video-size", "big"), ("--video-size", "WIDTHxHEIGHT")),
])
def test_a_bad_or_idle_option_is_refused_naming_it(tmp_path, cli, args, named):
    out = tmp_path / "out"
    refused(cli("run", "fig4-identity", "--out", str(out), *args), *named, out=out)
    assert not (tmp_path / "v.gif").exists()


# --------------------------------------------------------------------------- the installed command
@pytest.mark.parametrize("case", ["clip-1e6", "bvh-1e6-pybullet", "urdf-zero-axis",
                                  "map-misspelt", "seed", "bvh-up"])
def test_the_installed_command_refuses_in_one_line(tmp_path, case):
    """A clip frame of 1e6 s once resampled the clip into 24 GB; a BVH Frame Time of 1e6 s
    ran PyBullet past 300 s; a zero axis with a free base crashed in the controller."""
    (tmp_path / "one.toml").write_text(ONE_MAP)
    (tmp_path / "bad.toml").write_text(_map('[weight."LS.theta"]\nFR_hip_joint = 1.0\n'))

    def clip(frames):
        frames[3][0] = 1e6
    bvh = _bvh(tmp_path, "Frame Time: 0.0333", "Frame Time: 1e6")
    one_joint_urdf(tmp_path / "one.urdf", axis="0 0 0")
    args, named = {
        "clip-1e6": (retarget_args(tmp_path, _clip(tmp_path, clip))[0], ("clip.txt", "frame 3")),
        "bvh-1e6-pybullet": (retarget_args(tmp_path, bvh, "--world", "pybullet")[0],
                             ("clip.bvh", "Frame Time: 1e6 s is out of range")),
        "urdf-zero-axis": (retarget_args(tmp_path, WALK, "--map", "one.toml", "--free-base",
                                         "--controller", "qp", robot="one.urdf")[0],
                           ("one.urdf", "joint 'j1'", "non-zero")),
        "map-misspelt": (retarget_args(tmp_path, WALK, "--map", "bad.toml", robot="a1")[0],
                         ("bad.toml", "unknown table [weight]")),
        "seed": (("run", "fig4-identity", "--out", "out", "--seed", "-1", "--start-noise", "0.1"),
                 ("--seed -1",)),
        "bvh-up": (retarget_args(tmp_path, bvh, "--bvh-up", "q")[0], ("--bvh-up", "'q'")),
    }[case]
    refused(installed(*args, cwd=tmp_path), *named, out=tmp_path / "out")


def test_the_installed_command_retargets_onto_a_one_joint_robot(tmp_path):
    """Any valid one-joint URDF once crashed with an IndexError (a 1-D Jacobian)."""
    (tmp_path / "one.toml").write_text(ONE_MAP)
    one_joint_urdf(tmp_path / "one.urdf")
    args, out = retarget_args(tmp_path, WALK, "--map", "one.toml", robot="one.urdf")
    code, err = installed(*args, cwd=tmp_path)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    with np.load(out / "trace.npz") as trace:
        state, target = trace["imitator_state"], trace["target_state"]
        demo, dofs = trace["demonstrator_state"], list(trace["demonstrator_dofs"])
    assert state.shape == (summary["steps"] + 1, 1) and np.isfinite(state).all()
    assert -1.0 <= state.min() and state.max() <= 1.0  # the URDF's limits
    assert np.array_equal(target[:, 0], demo[:, dofs.index("LS.theta")])  # the map's weight 1


# --------------------------------------------------------------------------- worlds, resampling
def test_the_kinematic_world_refuses_a_step_out_of_range():
    lo, hi = FRAME_TIME_RANGE
    for dt in (1e6, 0.0, -0.1, math.nan, 1e-9):
        with pytest.raises(ConfigError, match=f"expected a control step in {lo:g}..{hi:g} s"):
            KinematicWorld(np.zeros(1), np.ones(1), dt)
    assert KinematicWorld(np.zeros(1), np.ones(1), hi).dt == hi


def test_the_pybullet_rig_refuses_a_step_out_of_range(tmp_path):
    from bodymap.sim.rig import PyBulletRig

    urdf = one_joint_urdf(tmp_path / "one.urdf")
    with pytest.raises(ConfigError, match=r"control_dt=1000000.0; expected a control step"):
        PyBulletRig(urdf, ("j1",), control_dt=1e6)


def test_resampling_is_capped_before_allocating():
    clip = MotionClip(("root",), (-1,), np.zeros((2, 1, 3)), [0.0, 600.0], 600.0, "long.txt")
    with pytest.raises(MotionFileError, match=rf"long.txt: 600 s sampled every 0.0001 s gives "
                                              rf"6e\+06 samples; at most {MAX_SAMPLES}"):
        clip.resample(1e-4)
    assert clip.resample(600.0 / (MAX_SAMPLES - 1)).frames == MAX_SAMPLES
    assert issubclass(MotionFileError, BodymapError)
