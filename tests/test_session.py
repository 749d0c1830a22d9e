"""The imitation loop and the paper's eight examples (Figs. 4-15), on the kinematic world."""

import math
import subprocess
import sys

import numpy as np
import pytest

from bodymap.bodies import get_body
from bodymap.control.paper import PaperController
from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError
from bodymap.metrics import InducedMetrics
from bodymap.motion.scripted import keyframe_demonstration
from bodymap.report import run_scenario
from bodymap.run.options import ControllerOptions, RunOptions
from bodymap.run.recorder import load_trace, read_summary
from bodymap.run.session import run_imitation
from bodymap.scenarios import SCENARIOS
from bodymap.sim.kinematic import KinematicWorld
from bodymap.sim.observation import Observation


@pytest.fixture(scope="module")
def results():
    return {name: run_scenario(name) for name in SCENARIOS}


def test_paper_controller_step_by_hand():
    c = PaperController(gain=0.5, rate_limit=0.1)
    c.reset(("a", "b", "c"), np.array([1.0, 1.0, 0.0]))
    # a: error 0.1 -> half = 0.05 (under the cap); b: error 1.0 -> half 0.5, capped at 0.1;
    # c: eps = 0, stays.
    out = c.command(np.zeros(3), np.array([0.1, 1.0, 5.0]), np.zeros(3))
    np.testing.assert_allclose(out, [0.05, 0.1, 0.0])
    c = PaperController(gain=0.5, rate_limit={"a": 0.01}, default_rate=1.0)
    c.reset(("a", "b"), np.ones(2))
    np.testing.assert_allclose(c.command(np.zeros(2), np.array([-1.0, -1.0]), np.zeros(2)),
                               [-0.01, -0.5])


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_relative_metric_converges_and_action_ends_at_zero(results, name):
    s = results[name].summary
    assert s["converged"], s.get("note")
    assert s["metrics"]["relative_state"]["final"] <= s["tol"]
    assert s["metrics"]["action"]["final"] <= s["tol"]
    # the demonstrator has stopped at the end: its action is exactly 0 in the last rows
    a = results[name].arrays["demonstrator_state"]
    np.testing.assert_array_equal(a[-1], a[-2])


def test_absolute_metric_zero_for_identity_nonzero_elsewhere(results):
    def final(n):
        return results[n].summary["metrics"]["absolute_state"]["final"]

    assert final("fig4-identity") <= 10 * 1e-3
    # dissimilar chains: the quadruped's legs hang from other offsets; the V maps one
    # segment onto whole chains (absolute angles accumulate 1 + 0.5 + 0.25 on the wrist)
    for n in ("fig4-mirror", "fig5-quadruped-legs", "fig5-puppeteer", "fig7-v-arm",
              "fig7-v-arm-leg"):
        assert final(n) > 0.1, n


def test_fig7_wrist_absolute_angle_by_hand(results):
    r = results["fig7-v-arm"]
    h = get_body("humanoid")
    sb = r.arrays["imitator_state"][-1]
    sa = r.arrays["demonstrator_state"][-1]
    # relative targets: LS.phi = phi_LA, LE.phi = phi_LA / 2, LW.phi = phi_LA / 4, so the
    # wrist's absolute phi (sum along the arm, fixed offsets aside) is 1.75 phi_LA.
    phi = sa[get_body("v").dof_index("LA.phi")]
    total = sum(sb[h.dof_index(f"{s}.phi")] for s in ("LS", "LE", "LW"))
    assert total == pytest.approx(1.75 * phi, abs=2e-3)


def test_impersistence_under_a_severe_rate_cap(results):
    s = results["fig6-impersistence"].summary
    r = s["subgoal_reached_during_demonstration"]
    assert r["steps"] < r["of"] / 2  # the subgoal changes before it is reached
    p = s["tip_path_length_m"]["LW"]
    assert p["imitator"] < 0.6 * p["demonstrator"]  # the loop is cut short
    # without the cap the same imitator keeps up and traces the loop
    free = run_scenario("fig6-impersistence", RunOptions(controller=ControllerOptions(rate_limit=math.inf))).summary
    assert free["subgoal_reached_during_demonstration"]["steps"] > r["of"] / 2
    q = free["tip_path_length_m"]["LW"]
    assert q["imitator"] == pytest.approx(q["demonstrator"], rel=0.1)


def test_trace_metrics_equal_recomputed_metrics(tmp_path, results):
    out = results["fig5-quadruped-legs"].write(tmp_path / "run")
    z = load_trace(out / "trace.npz")
    C = Correspondence.load(out / "correspondence.toml")
    s = read_summary(out / "summary.json")
    demo, imit = get_body(s["demonstrator"]), get_body(s["imitator"])
    assert tuple(z["demonstrator_dofs"]) == demo.dof_names
    assert tuple(z["imitator_dofs"]) == imit.dof_names
    S_a, S_b = z["demonstrator_state"], z["imitator_state"]
    # eq. (5) and (7) written out directly, not through the package's metric functions
    eps = (np.sum(C.matrix**2, axis=0) != 0)
    rel = np.abs(S_a @ C.matrix - S_b)[:, eps].sum(axis=1)
    ab = np.abs(demo.absolute(S_a) @ C.matrix - imit.absolute(S_b))[:, eps].sum(axis=1)
    A_a, A_b = np.diff(S_a, axis=0, prepend=S_a[:1]), np.diff(S_b, axis=0, prepend=S_b[:1])
    act = np.abs(A_a @ C.matrix - A_b)[:, eps].sum(axis=1)
    np.testing.assert_allclose(z["metric_relative_state"], rel, atol=1e-12)
    np.testing.assert_allclose(z["metric_absolute_state"], ab, atol=1e-12)
    np.testing.assert_allclose(z["metric_action"], act, atol=1e-12)
    assert s["metrics"]["relative_state"]["final"] == pytest.approx(rel[-1])
    assert s["metrics"]["action"]["max"] == pytest.approx(act.max())
    for f in ("summary.json", "trace.npz", "correspondence.toml", "metrics.png", "traces.png"):
        assert (out / f).stat().st_size > 0
    assert not list(out.glob(".*.tmp"))


def test_step_cap_ends_not_converged():
    res = run_scenario("fig6-impersistence", RunOptions(max_steps=50))
    assert not res.summary["converged"] and res.summary["steps"] == 50
    assert "step cap of 50" in res.summary["note"]


def test_imitator_never_leaves_its_ranges(results):
    for name, r in results.items():
        b = r.imitator
        assert b.within_limits(r.arrays["imitator_state"], tol=1e-12), name


def test_keyframes_are_smooth_and_checked():
    h = get_body("humanoid")
    d = keyframe_demonstration(h, [(0, {}), (1.0, {"LS.phi": 90})], dt=0.1)
    phi = d.states[:, h.dof_index("LS.phi")]
    assert phi[0] == 0 and phi[-1] == pytest.approx(math.pi / 2)
    # minimum jerk at s = 0.5: 10/8 - 15/16 + 6/32 = 0.5
    assert phi[5] == pytest.approx(math.pi / 4)
    assert np.all(np.diff(phi) >= 0)
    with pytest.raises(ConfigError, match=r"LS.phi = 200 deg, outside its range \[-30, 170\]"):
        keyframe_demonstration(h, [(0, {}), (1.0, {"LS.phi": 200})])
    with pytest.raises(ConfigError, match="strictly increase"):
        keyframe_demonstration(h, [(0, {}), (0, {"LS.phi": 20})])


def test_run_checks_its_inputs():
    h = get_body("humanoid")
    demo = keyframe_demonstration(h, [(0, {}), (0.5, {"LS.phi": 10})])
    C = Correspondence.identity(h)
    w = KinematicWorld(h.lower, h.upper, demo.dt)
    with pytest.raises(ConfigError, match="tol"):
        run_imitation(demo, C, h, PaperController(), w, tol=0)
    with pytest.raises(ConfigError, match="patience=0; expected an integer >= 1"):
        run_imitation(demo, C, h, PaperController(), w, patience=0)
    q = get_body("quadruped")
    with pytest.raises(Exception, match="quadruped"):
        run_imitation(demo, C, q, PaperController(), w)
    m = InducedMetrics(C, h, h)
    assert m.relative_state(h.rest_state(), h.rest_state()) == 0


class _ReportingWorld(KinematicWorld):
    """A kinematic world that reports extras as the PyBullet rig does: an observation per
    step with its own values."""

    def __init__(self, *args) -> None:
        super().__init__(*args)
        self.steps = 0

    def apply(self, command: np.ndarray, base=None) -> Observation:
        obs = super().apply(command, base)
        self.steps += 1
        return Observation(obs.state, obs.base, {"speed": self.velocity.copy(),
                                                 "step": self.steps})


class _ReportingController(PaperController):
    """The paper's controller, with a new info dict every step and one key only now and then."""

    def command(self, state, subgoal, target_action, absolute_target=None, **kw):
        out = super().command(state, subgoal, target_action, absolute_target)
        self.calls = getattr(self, "calls", 0) + 1
        self.info = {"error": float(np.abs(subgoal - state).sum())}
        if self.calls % 3 == 0:
            self.info["every_third"] = self.calls
        return out


def test_world_and_controller_extras_are_recorded_per_step():
    h = get_body("humanoid")
    demo = keyframe_demonstration(h, [(0, {}), (0.5, {"LS.phi": 10})])
    C = Correspondence.identity(h)
    world = _ReportingWorld(h.lower, h.upper, demo.dt)
    res = run_imitation(demo, C, h, _ReportingController(), world)
    a, n = res.arrays, len(res.arrays["t"])
    # reported every step: one row per step, row 0 (the start) padded
    assert a["step"].tolist() == list(range(n))  # int: padded with 0
    assert a["speed"].shape == (n, h.n_dofs) and np.isnan(a["speed"][0]).all()
    speed = np.diff(a["imitator_state"], axis=0) / demo.dt
    np.testing.assert_array_equal(a["speed"][1:], speed)  # each step's own values, not the last
    assert np.isnan(a["error"][0]) and len(a["error"]) == n
    # reported now and then: the values as reported, unpadded
    assert a["every_third"].tolist() == list(range(3, n, 3))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "bodymap", *args], capture_output=True,
                          text=True, timeout=120, check=False)


@pytest.mark.parametrize("args, message", [
    (("run", "fig99", "--out", "x"), "unknown scenario 'fig99'; valid scenarios: fig4-identity"),
    (("run", "fig4-identity", "--out", "/proc/forbidden/run"),
     "--out '/proc/forbidden/run': cannot create the output folder in '/proc'"),
    (("run", "fig4-identity", "--out", "x", "--gain", "1.5"), "--gain 1.5"),
    (("run", "fig4-identity", "--out", "x", "--rate-limit", "-1"), "--rate-limit -1.0"),
    (("run", "fig4-identity", "--out", "x", "--max-steps", "zero"), "is not an integer"),
    (("export-urdf", "octopus", "-o", "x.urdf"), "unknown body 'octopus'"),
])
def test_cli_errors_are_one_line(tmp_path, args, message):
    r = subprocess.run([sys.executable, "-m", "bodymap", *args], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path, check=False)
    assert r.returncode != 0
    assert message in r.stderr
    assert "Traceback" not in r.stderr


def test_cli_run_and_scenarios(tmp_path):
    r = _cli("scenarios")
    assert r.returncode == 0 and len(r.stdout.strip().splitlines()) == 8
    r = _cli("run", "fig7-v-arm", "--out", str(tmp_path / "v"))
    assert r.returncode == 0, r.stderr
    assert read_summary(tmp_path / "v" / "summary.json")["converged"]


class _BaseMovingController(PaperController):
    """The paper's rule, plus a free base it moves 1 cm along x a step (as the QP's own
    free-flyer integration does in a world without physics)."""

    def reset(self, *args, **context):
        super().reset(*args, **context)
        self.start_base = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0])
        self.base_command = None
        self.seen = []

    def command(self, state, subgoal, target_action, absolute_target=None, *, base=None):
        self.seen.append(base)
        prev = self.start_base if self.base_command is None else self.base_command
        self.base_command = prev + np.array([0.01, 0, 0, 0, 0, 0, 0])
        return super().command(state, subgoal, target_action, absolute_target)


def test_a_free_base_without_physics_is_the_observed_one_the_controller_reached():
    h = get_body("humanoid")
    demo = keyframe_demonstration(h, [(0, {}), (0.5, {"LS.phi": 10})])
    C = Correspondence.identity(h)
    ctl = _BaseMovingController()
    res = run_imitation(demo, C, h, ctl, KinematicWorld(h.lower, h.upper, demo.dt))
    n = len(res.arrays["t"])
    # row 0: where the controller placed the base; row k: the base its step k reached
    np.testing.assert_allclose(res.base[:, 0], 0.01 * np.arange(n), atol=1e-15)
    assert np.isnan(res.arrays["base_position"][0]).all()  # a per-step series: row 0 padded
    np.testing.assert_array_equal(res.arrays["base_position"][1:], res.base[1:, :3])
    np.testing.assert_array_equal(res.arrays["base_orientation"][1:], res.base[1:, 3:])
    # the session handed the controller the base the world observed (none at the start)
    assert ctl.seen[0] is None
    np.testing.assert_array_equal(ctl.seen[1], res.base[1])
    assert set(res.timing) == {"controller_s", "world_s", "loop_s"}
    assert 0 < res.timing["controller_s"] + res.timing["world_s"] <= res.timing["loop_s"]
