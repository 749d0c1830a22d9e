"""The paper's eight scenarios with the imitator as a PyBullet rig (real physics, DIRECT mode).

The claims of the paper (DESIGN.md §1) must still hold within a physics tolerance:
``PHYSICS_TOL`` on the relative-state metric (the position motors leave a steady-state error
under gravity; measured per scenario in ``bodymap.sim.rig``'s module doc) and ``LIMIT_TOL`` on
the URDF joint limits (PyBullet's limits are soft). The full runs take ~10 s together and are
marked ``slow``; the short runs below check the same machinery with a step cap.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from bodymap.errors import ConfigError
from bodymap.report import run_scenario
from bodymap.run.options import RunOptions, WorldOptions
from bodymap.run.recorder import load_trace, read_summary
from bodymap.scenarios import SCENARIOS, get_scenario
from bodymap.sim.rig import LIMIT_TOL, PHYSICS_TOL
from bodymap.urdf import joint_limits

NAMES = list(SCENARIOS)
WORLD_KEYS = ("base_position", "base_orientation", "joint_velocity", "command")


@pytest.fixture(scope="module")
def results():
    return {name: run_scenario(name, RunOptions(world="pybullet", tol=PHYSICS_TOL))
            for name in NAMES}


def limit_excess(res) -> float:
    body = res.imitator
    q = res.arrays["imitator_state"]
    return max(float(np.max(q - body.upper)), float(np.max(body.lower - q)), 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_paper_claims_hold_in_pybullet(results, name):
    res = results[name]
    s, a = res.summary, res.arrays
    assert s["world"] == "pybullet" and s["fk"] == "rigid"
    # terminates: converged, not stopped by the step cap
    assert s["converged"], s.get("note")
    rel = a["metric_relative_state"]
    assert rel[-1] <= PHYSICS_TOL
    assert a["metric_action"][-1] <= PHYSICS_TOL  # both agents stop
    claim = get_scenario(name).absolute_claim
    if claim == "zero":
        assert a["metric_absolute_state"][-1] <= 10 * PHYSICS_TOL
    else:
        assert a["metric_absolute_state"][-1] > 100 * PHYSICS_TOL
    assert limit_excess(res) <= LIMIT_TOL
    # what was recorded is PyBullet's read-back: positions move continuously, the mount holds
    n = len(a["t"])
    for key in WORLD_KEYS:
        assert key in a and len(a[key]) == n
    assert a["joint_velocity"].shape == a["imitator_state"].shape
    assert np.all(np.isnan(a["joint_velocity"][0]))  # row 0 is the start, before any step
    np.testing.assert_allclose(a["base_position"][1:], a["base_position"][1:2].repeat(n - 1, 0),
                               atol=1e-9)
    vmax = np.nanmax(np.abs(a["joint_velocity"]), axis=0)
    assert np.all(vmax <= joint_limits(res.imitator).velocity * 1.01)  # the motors' clamp


@pytest.mark.slow
def test_impersistence_still_shows_under_physics(results):
    s = results["fig6-impersistence"].summary
    r = s["subgoal_reached_during_demonstration"]
    assert r["steps"] < r["of"] / 2
    p = s["tip_path_length_m"]["LW"]
    assert p["imitator"] < 0.8 * p["demonstrator"]


@pytest.mark.slow
def test_pybullet_runs_track_the_kinematic_ones(results):
    """Physics adds a lag, not a different motion: the relative-state metric during the
    demonstration is within 25 % of the kinematic world's (measured: +5 to +13 %)."""
    for name in ("fig4-identity", "fig5-quadruped-legs", "fig6-partial"):
        kin = run_scenario(name).arrays["metric_relative_state"]
        phys = results[name].arrays["metric_relative_state"]
        T = get_scenario(name).demonstration().states.shape[0]
        assert phys[:T].mean() == pytest.approx(kin[:T].mean(), rel=0.25), name


@pytest.mark.parametrize("name", NAMES)
def test_every_scenario_runs_in_pybullet_with_a_step_cap(name):
    res = run_scenario(name, RunOptions(world="pybullet", tol=PHYSICS_TOL, max_steps=4))
    a = res.arrays
    assert res.summary["steps"] == 4 and not res.summary["converged"]
    for key in WORLD_KEYS:
        assert len(a[key]) == 5
    assert a["base_orientation"].shape == (5, 4) and a["base_position"].shape == (5, 3)
    assert limit_excess(res) <= LIMIT_TOL


def test_free_base_run_records_a_moving_base():
    res = run_scenario("fig5-quadruped-legs",
                       RunOptions(world=WorldOptions("pybullet", free_base=True), max_steps=30))
    a = res.arrays
    assert res.summary["world_options"]["free_base"] is True
    z = a["base_position"][1:, 2]
    assert 0.08 < z.min() and z.max() < 0.2  # on its feet on the plane, not on a mount
    assert np.ptp(a["base_position"][1:], axis=0).max() > 1e-4  # the legs move it
    np.testing.assert_allclose(np.linalg.norm(a["base_orientation"][1:], axis=1), 1.0, atol=1e-6)


def test_mp4_without_imageio_fails_before_the_run(tmp_path):
    try:
        import imageio  # noqa: F401
        pytest.skip("imageio is installed")
    except ImportError:
        pass
    with pytest.raises(ConfigError, match="imageio"):
        run_scenario("fig6-partial", RunOptions(world=WorldOptions(
            "pybullet", video=str(tmp_path / "run.mp4"))))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_cli_runs_a_scenario_in_pybullet_with_a_video(tmp_path):
    out, gif = tmp_path / "run", tmp_path / "run.gif"
    r = subprocess.run([sys.executable, "-m", "bodymap", "run", "fig5-quadruped-legs",
                        "--world", "pybullet", "--out", str(out), "--video", str(gif)],
                       check=False, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "converged=True" in r.stdout
    trace = load_trace(out / "trace.npz")
    for key in WORLD_KEYS:
        assert key in trace
    n = len(trace["t"])
    assert trace["base_position"].shape == (n, 3) and trace["base_orientation"].shape == (n, 4)
    assert trace["joint_velocity"].shape == trace["command"].shape == trace["imitator_state"].shape
    summary = read_summary(out / "summary.json")
    assert summary["world"] == "pybullet" and summary["world_options"]["video"] == str(gif)
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 10
