"""``bodymap evaluate``: a real retarget's run folder gives the numbers of its summary's
quality section; a hand-made motion file gives its known figures."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bodymap.cli import main
from bodymap.errors import ConfigError
from bodymap.evaluate import evaluate_command, evaluate_file, evaluate_run
from bodymap.exports import RobotMotion, write_robot_motion
from bodymap.retarget import retarget
from bodymap.robots import load_imitator
from bodymap.run.options import RunOptions, WorldOptions
from bodymap.standing import standing_base

WALK = "humanoid3d_walk.txt"


def _close(a, b, path="quality"):
    """Equal up to the 9 significant digits motion.json keeps of row 0's root."""
    if isinstance(a, dict):
        assert sorted(a) == sorted(b), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-8), f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.fixture(scope="module")
def a1_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval") / "a1walk"
    r = retarget(WALK, "a1", options=RunOptions(WorldOptions(free_base=True), "qp"), out=out,
                 figures=False)
    return out, r.summary


def test_evaluate_of_a_run_folder_equals_its_summary(a1_run):
    out, summary = a1_run
    want = summary["retarget"]["quality"]
    assert want["frames"] == summary["steps"] + 1
    assert want["skating"]["steps_in_contact"] > 0
    ev = evaluate_run(out)
    _close(ev.quality.to_dict(), want)
    assert summary["retarget"]["timing"]["quality_s"] > 0


def test_evaluate_command_writes_json_and_figure_and_lists_them(a1_run, capsys):
    out, summary = a1_run
    assert main(["evaluate", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "stance-foot skating" in printed and "penetration" in printed
    q = json.loads((out / "quality.json").read_text())
    _close({k: q[k] for k in summary["retarget"]["quality"]}, summary["retarget"]["quality"])
    assert q["fall"] == {"fell": summary["retarget"]["balance"]["fell"],
                         "fall_time_s": summary["retarget"]["balance"]["fall_time_s"]}
    assert (out / "quality.png").stat().st_size > 1000
    files = json.loads((out / "manifest.json").read_text())["files"]
    assert "quality.json" in files and "quality.png" in files
    assert main(["evaluate", str(out), "--json", "--no-figures", "--out",
                 str(out / "again")]) == 0
    assert json.loads(capsys.readouterr().out)["robot"] == "a1"
    assert not (out / "again" / "quality.png").exists()


def _standing_motion(name, T, dz, fps=50.0):
    im = load_imitator(name)
    base = standing_base(im.model, im.standing)
    root = np.tile(base, (T, 1))
    root[:, 2] += dz
    return RobotMotion(fps, root[:, :3], root[:, 3:], np.tile(im.standing, (T, 1)),
                       im.joint_names, robot=name)


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".pkl"])
def test_evaluate_of_a_motion_file_raised_floats_lowered_penetrates(tmp_path, suffix):
    path = write_robot_motion(_standing_motion("a1", 8, 0.05), tmp_path / f"up{suffix}")
    ev = evaluate_file(path, "a1")
    assert ev.quality.floating.frames_share == 1.0
    assert ev.quality.penetration.max_depth_m == 0.0
    assert ev.out == tmp_path and ev.fall_time is None
    path = write_robot_motion(_standing_motion("a1", 8, -0.03), tmp_path / f"down{suffix}")
    ev = evaluate_file(path, "a1")
    assert ev.quality.penetration.max_depth_m == pytest.approx(0.03, abs=1e-9)
    assert ev.quality.floating.frames_share == 0.0


def test_evaluate_command_on_a_motion_file_and_its_errors(tmp_path, capsys):
    path = write_robot_motion(_standing_motion("a1", 8, 0.05), tmp_path / "up.csv")
    assert main(["evaluate", str(path), "--robot", "a1", "--no-figures"]) == 0
    assert "100.0 %" in capsys.readouterr().out
    assert json.loads((tmp_path / "quality.json").read_text())["floating"]["frames_share"] == 1
    with pytest.raises(ConfigError, match="needs --robot"):
        evaluate_command(str(path), None, None, False)
    with pytest.raises(ConfigError, match="run folder names its robot"):
        evaluate_command(str(tmp_path), "a1", None, False)
    assert main(["evaluate", str(path)]) != 0  # the command line reports the error


def test_a_motion_file_with_its_source_clip_measures_what_the_run_folder_does(tmp_path):
    """The G1 walk exported to CSV, evaluated with the clip and the map: the source's labels
    and the effect targets are those the run recorded (the same figures as the folder's)."""
    out = tmp_path / "g1walk"
    retarget(WALK, "g1", "humanoid-g1", RunOptions(WorldOptions(free_base=True), "qp"),
             out=out, figures=False)
    path = write_robot_motion(RobotMotion.from_run(out), tmp_path / "g1walk.csv")
    want = evaluate_run(out).quality.to_dict()
    assert want["effect_error"] is not None and want["skating"]["contact"] == "source labels"
    got = evaluate_file(path, "g1", source=WALK, mapping="humanoid-g1").quality.to_dict()
    _close(got, want)
    # without the clip: contact from geometry, no effect error
    bare = evaluate_file(path, "g1").quality.to_dict()
    assert bare["skating"]["contact"] == "geometry" and bare["effect_error"] is None
    with pytest.raises(ConfigError, match="source clip"):
        evaluate_file(path, "g1", mapping="humanoid-g1")
