"""bodymap.control.qp_controller and .constraints: the QP step against independent answers.

* box constraints only: the step is the clipped paper step (closed form), in L2 and in L1;
* with coupling rows (stance feet, CoM polygon): the fast daqp path, the generic layer and an
  independent second solver (quadprog through qpsolvers, or OSQP) agree;
* whole runs: the QP controller reproduces the paper controller's trajectory on the paper's
  scenarios (box only, weights (1, 0, 0), gain 0.5, the paper's rate cap); in PyBullet the
  recorded joints stay within the URDF limits and speeds within the bounds;
* infeasibility never ends a run; every step's record reaches ``trace.npz``.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import get_body
from bodymap.control.constraints import CoMPolygon, JointBox, StanceFeet, StepKinematics
from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import STATUS_CODES, QPController
from bodymap.control.solvers import available_solvers, make_solver
from bodymap.errors import ConfigError, SolverError, UnknownNameError
from bodymap.report import run_scenario
from bodymap.run.options import ControllerOptions, RunOptions, WorldOptions
from bodymap.run.recorder import load_trace
from bodymap.scenarios import SCENARIOS
from bodymap.sim.urdf_file import urdf_for

SECOND = "qpsolvers:quadprog" if "qpsolvers:quadprog" in available_solvers() else "osqp"
RECORDED = ("qp_status", "qp_slack", "qp_active", "com_xy", "com_margin", "qp_solve_time")


def _controller(body: str = "v", **kw):
    b = get_body(body)
    ctl = QPController(urdf_for(b), b.dof_names, QPOptions(**kw), absolute_model=b)
    return b, ctl


def _reset(ctl, body, eps=None, dt=0.05, start=None):
    eps = np.ones(body.n_dofs) if eps is None else eps
    ctl.reset(body.dof_names, eps, dt=dt, start=body.rest_state() if start is None else start)


# ---------------------------------------------------------------------------- closed form
@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("solver", ["daqp", "daqp-kkt", "osqp"])
def test_box_only_step_is_the_clipped_paper_step(norm, solver):
    body, ctl = _controller("v", gain=0.5, rate_limit=0.05, norm=norm, solver=solver)
    _reset(ctl, body)
    rng = np.random.default_rng(1)
    cap = np.minimum(0.05, ctl.velocity_limit * 0.05)
    for _ in range(40):
        state = rng.uniform(body.lower, body.upper)
        sub = rng.uniform(body.lower - 0.5, body.upper + 0.5)
        nxt = ctl.command(state, sub, np.zeros(body.n_dofs))
        expected = np.clip(state + np.clip(0.5 * (sub - state), -cap, cap), body.lower, body.upper)
        tol = 1e-7 if solver != "osqp" else 1e-5
        np.testing.assert_allclose(nxt, expected, atol=tol)
        assert ctl.info["qp_status"] == STATUS_CODES["solved"]


def test_unmapped_dofs_hold_their_start():
    body, ctl = _controller("v", gain=0.5, rate_limit=0.05)
    eps = np.array([1.0, 1.0, 0.0, 0.0])
    start = body.state({"RA.theta": 0.3, "RA.phi": 0.2})
    _reset(ctl, body, eps=eps, start=start)
    drifted = start.copy()
    drifted[2:] += 0.01  # a physics world lets them sag; they are brought back
    nxt = ctl.command(drifted, body.rest_state(), np.zeros(4))
    np.testing.assert_allclose(nxt[2:], start[2:], atol=1e-6)


def test_limit_margin_keeps_the_steps_inside_the_limits():
    body, ctl = _controller("v", gain=1.0, rate_limit=math.inf, limit_margin=0.05)
    _reset(ctl, body)
    lo, hi = np.asarray(body.lower), np.asarray(body.upper)
    beyond = np.where(np.isfinite(hi), hi + 1.0, 1.0)  # every target past its upper limit
    s = body.rest_state()
    for _ in range(40):  # the velocity bound lets ~0.2 rad a step
        s = ctl.command(s, beyond, np.zeros(body.n_dofs))
    ranged = np.isfinite(hi) & (hi - lo > 0.1)
    np.testing.assert_allclose(s[ranged], hi[ranged] - 0.05, atol=1e-9)  # the margin, exactly
    with pytest.raises(ConfigError, match="limit_margin"):
        QPController(urdf_for(body), body.dof_names, QPOptions(limit_margin=-0.1))


def test_weights_mix_the_three_metrics():
    body, ctl = _controller("v", gain=1.0, rate_limit=math.inf, weights=(1.0, 0.0, 1.0))
    _reset(ctl, body)
    state = body.rest_state()
    sub = state + 0.1
    act = np.full(4, 0.04)  # the target action pulls the step to 0.04; the state to 0.1
    nxt = ctl.command(state, sub, act)
    np.testing.assert_allclose(nxt - state, 0.07, atol=1e-6)  # equal weights: the mean


def test_bad_options_fail_in_the_constructor():
    b = get_body("v")
    path = urdf_for(b)
    for kw in ({"gain": 0}, {"weights": (0, 0, 0)}, {"weights": (1, -1, 0)}, {"norm": "l3"},
               {"check": "maybe"}):
        with pytest.raises(ConfigError, match=next(iter(kw))):
            QPOptions(**kw)
    with pytest.raises(ConfigError, match="margin"):
        BalanceOptions(margin=-1)
    with pytest.raises(ConfigError, match="free-standing"):
        QPController(path, b.dof_names, balance=BalanceOptions(enabled=True))
    with pytest.raises(UnknownNameError):
        QPController(path, ("nope",) * 4)
    ctl = QPController(path, b.dof_names, QPOptions(solver="no-such-solver"))
    with pytest.raises(SolverError) as e:
        ctl.reset(b.dof_names, np.ones(4), dt=0.05)
    assert "available solvers" in str(e.value)


# ---------------------------------------------------------------------------- coupling rows
def _free_quadruped(options=None, **balance):
    body = get_body("quadruped")
    ctl = QPController(urdf_for(body), body.dof_names, options,
                       BalanceOptions(enabled=True, lift_feet=False, **balance),
                       floating_base=True, absolute_model=body)
    eps = np.zeros(body.n_dofs)
    eps[[body.dof_index(d) for d in ("FR1.theta", "FL1.theta", "neck.phi")]] = 1.0
    ctl.reset(body.dof_names, eps, dt=0.05, start=body.rest_state())
    return body, ctl, eps


def test_coupled_step_matches_a_second_solver():
    body, ctl, eps = _free_quadruped()
    rng = np.random.default_rng(2)
    s = body.rest_state()
    for k in range(30):
        sub = s + eps * rng.uniform(-0.6, 0.6, body.n_dofs)
        s_next = ctl.command(s, sub, np.zeros(body.n_dofs))
        p = ctl.problem
        assert p.m > 0 and p.equality.any()  # feet rows and polygon rows are there
        ref = make_solver(SECOND).solve(p)
        assert ref.ok
        np.testing.assert_allclose(ctl.last.x, ref.x, atol=1e-6)
        s = s_next


def test_fast_refill_writes_what_the_layer_writes():
    body, ctl, eps = _free_quadruped()
    s = body.rest_state()
    sub = s + 0.3 * eps
    for _ in range(5):
        s = ctl.command(s, sub, np.zeros(body.n_dofs))
    p = ctl.problem
    fast = [a.copy() for a in (p.P, p.q, p.A, p.lo, p.hi)]
    p.update(ctl._ctx)  # the generic QPProblem.update from the same step's kinematics
    for a, b in zip(fast, (p.P, p.q, p.A, p.lo, p.hi)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("solver", ["daqp-kkt"] + [s for s in ["qpsolvers:proxqp"]
                                                  if s in available_solvers()])
def test_the_same_balance_run_with_another_solver(solver):
    # Four straight legs make the stance rows nearly dependent (smallest singular value
    # ~1e-10 here): quadprog, which factors the equalities, then stops ~3e-4 away from the
    # optimum that daqp, OSQP and proxqp agree on (its cost is higher by ~3e-10), so it is
    # not the reference of a whole run; OSQP kept alive drifts within its tolerance, proxqp
    # by ~1e-5 per step that the near-singular rows carry along the run. daqp through the
    # generic layer is the same algorithm as the fast path: it must agree exactly.
    runs = {}
    for name in ("daqp", solver):
        # better conditioned than the default (damping 1e-6 leaves the stance legs' motion
        # weakly determined: exact solvers then agree per step to 1e-6, not along a run)
        body, ctl, eps = _free_quadruped(QPOptions(solver=name, damping=1e-3))
        s = body.rest_state()
        out = []
        for k in range(40):
            s = ctl.command(s, s + 0.5 * eps * np.sin(0.1 * k), np.zeros(body.n_dofs))
            out.append(s)
        runs[name] = np.array(out)
    np.testing.assert_allclose(runs[solver], runs["daqp"],
                               atol=1e-9 if solver == "daqp-kkt" else 2e-3)


def test_constraints_speak_one_interface():
    n = 8
    ctx = StepKinematics(n, np.zeros(2))
    box = JointBox(n, np.full(2, -1.0), np.ones(2), np.full(2, 0.1), first=6)
    lb, ub = box.compute_qp_box(ctx)
    assert np.all(np.isinf(lb[:6])) and np.allclose(lb[6:], -0.1) and np.allclose(ub[6:], 0.1)
    ctx.joint_q = np.array([-1.5, 0.0])  # outside its limit by 0.5: back at full speed
    lb, ub = box.compute_qp_box(ctx)
    assert lb[6] == ub[6] == pytest.approx(0.1)
    assert box.excess(ctx.joint_q) == pytest.approx(0.5)
    J = np.arange(6 * n, dtype=float).reshape(6, n)
    ctx.foot_jacobians = np.stack([J, 2 * J])
    feet = StanceFeet((0, 1), (3, 6))
    A, b = feet.compute_qp_equalities(ctx)
    np.testing.assert_array_equal(A, np.vstack([J[:3], 2 * J]))
    assert not b.any()
    from bodymap.balance.geometry import SupportPolygon

    ctx.polygon = SupportPolygon(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float))
    ctx.com = np.array([0.5, 0.5, 0.0])
    ctx.com_jacobian = np.ones((3, n))
    ctx.margin, ctx.com_step = 0.1, np.inf
    poly = CoMPolygon(6)
    G, h = poly.compute_qp_inequalities(ctx)
    np.testing.assert_allclose(h[:4], 0.4)  # 0.5 to every edge, less the margin
    assert np.all(np.isinf(h[4:])) and not G[4:].any()


# ---------------------------------------------------------------------------- whole runs
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_qp_reproduces_the_paper_controller(name):
    a = run_scenario(name, RunOptions(max_steps=1500))
    b = run_scenario(name, RunOptions(controller="qp", max_steps=1500))
    assert b.summary["converged"] == a.summary["converged"]
    sa, sb = a.arrays["imitator_state"], b.arrays["imitator_state"]
    assert sa.shape == sb.shape
    np.testing.assert_allclose(sb, sa, atol=1e-6)


def test_trace_records_every_step(tmp_path):
    res = run_scenario("fig6-partial", RunOptions(controller="qp", max_steps=200))
    res.write(tmp_path / "run", figures=False)
    trace = load_trace(tmp_path / "run" / "trace.npz")
    n = len(trace["t"])
    for key in RECORDED:
        assert len(trace[key]) == n, key
    assert trace["com_xy"].shape == (n, 2)
    assert np.all(trace["qp_status"][1:] == STATUS_CODES["solved"])
    assert np.all(trace["qp_solve_time"][1:] > 0)
    legend = res.summary["controller"]["qp_status_codes"]
    assert legend[0] == "solved"


def test_the_step_record_names_what_the_rig_has():
    # mounted: the QP's names and a nan CoM; free-standing with balance in the kinematic
    # world: the feet's and the base's too, the base being where the step put it
    body, ctl = _controller("v")
    _reset(ctl, body)
    assert dict(ctl.info) == {}
    s = body.rest_state()
    ctl.command(s, s + 0.1, np.zeros(body.n_dofs))
    assert list(ctl.info) == ["com_margin", "com_xy", "qp_status", "qp_slack",
                              "qp_limit_excess", "qp_active", "qp_solve_time", "qp_step_time"]
    assert math.isnan(ctl.info["com_margin"]) and np.isnan(ctl.info["com_xy"]).all()
    assert ctl.info["qp_status"] == STATUS_CODES[ctl.last.status] == 0
    assert "foot_phase" not in ctl.info
    with pytest.raises(KeyError):
        ctl.info["foot_phase"]
    body, ctl, eps = _free_quadruped()
    s = body.rest_state()
    ctl.command(s, s + 0.2 * eps, np.zeros(body.n_dofs))
    info = ctl.info
    assert list(info)[:5] == ["support_margin", "com_margin", "foot_phase", "foot_lift",
                              "com_xy"]
    np.testing.assert_array_equal(info["base_position"], ctl.base_command[:3])
    np.testing.assert_array_equal(info["base_orientation"], ctl.base_command[3:])
    assert len(info["foot_phase"]) == len(info["foot_lift"]) == len(ctl.feet) == 4
    assert info["support_margin"] == pytest.approx(
        ctl.balance_step.polygon.signed_distance(info["com_xy"]), abs=1e-12)
    assert info["qp_step_time"] >= info["qp_solve_time"] > 0


def test_a_start_outside_the_limits_does_not_crash():
    body, ctl = _controller("v", gain=0.5, rate_limit=0.05)
    _reset(ctl, body)
    s = body.upper + 0.2  # every joint beyond its upper limit
    excess = []
    for _ in range(10):
        s = ctl.command(s, body.upper + 1.0, np.zeros(4))
        excess.append(ctl.info["qp_limit_excess"])
        assert ctl.info["qp_status"] >= 0
    assert excess[0] == pytest.approx(0.15, abs=1e-6)  # back at the 0.05 rad/step cap
    assert excess[-1] == 0.0
    assert np.all(s <= body.upper + 1e-6)  # daqp's primal tolerance


def test_an_unreachable_polygon_uses_slack_and_recovers():
    # re-entry asked at up to 5 cm per step at once: more than the legs can move in a step
    body, ctl, _ = _free_quadruped(com_speed=1.0, com_accel=1e3)
    s = body.rest_state()
    ctl.command(s, s, np.zeros(body.n_dofs))
    # put the CoM far outside: a margin wider than the polygon allows cannot be met in a step
    ctl.gait.margin = 0.045  # (the margin the gait asks of the CoM)
    statuses, slack = [], []
    for _ in range(30):
        s = ctl.command(s, s, np.zeros(body.n_dofs))
        statuses.append(ctl.info["qp_status"])
        slack.append(ctl.info["qp_slack"])
    assert all(st >= 0 for st in statuses)
    assert max(slack) > 0  # the slack was used and recorded


@pytest.mark.parametrize("name", ["fig4-identity", "fig5-quadruped-legs"])
def test_pybullet_runs_respect_limits_and_speeds(name):
    from bodymap.sim.rig import LIMIT_TOL, PHYSICS_TOL

    res = run_scenario(name, RunOptions(controller="qp", world="pybullet", tol=PHYSICS_TOL,
                                        max_steps=400))
    a = res.arrays
    body = res.imitator
    q = a["imitator_state"]
    assert np.all(q >= body.lower - LIMIT_TOL) and np.all(q <= body.upper + LIMIT_TOL)
    from bodymap.urdf import joint_limits

    vmax = joint_limits(body).velocity
    v = np.abs(a["joint_velocity"][1:])
    assert np.all(v <= 1.05 * vmax + 1e-3), float(np.max(v / vmax))
    # the commands themselves never ask for more than the velocity bound
    step = np.abs(a["command"][1:] - a["imitator_state"][:-1])
    assert np.all(step <= np.minimum(0.05, vmax * 0.05) + 1e-9)
    for key in RECORDED:
        assert key in a


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_scenario_runs_with_the_qp_in_pybullet(name):
    from bodymap.sim.rig import PHYSICS_TOL

    res = run_scenario(name, RunOptions(controller="qp", world="pybullet", tol=PHYSICS_TOL,
                                        max_steps=4))
    assert res.summary["steps"] == 4
    assert np.all(res.arrays["qp_status"][1:] == STATUS_CODES["solved"])


@pytest.mark.parametrize("name", ["fig4-identity", "fig5-quadruped-legs"])
def test_free_standing_paper_scenarios_run_with_balance(name):
    from bodymap.sim.rig import PHYSICS_TOL

    res = run_scenario(name, RunOptions(controller="qp", world=WorldOptions("pybullet", free_base=True),
                                        tol=PHYSICS_TOL, max_steps=60))
    a = res.arrays
    assert res.summary["controller"]["balance"] is True
    assert np.all(a["qp_status"][1:] >= 0)  # never a failed step
    assert np.isfinite(a["com_margin"][1:]).all() and a["foot_phase"].shape[1] > 0


def test_cli_runs_the_qp_controller(tmp_path):
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "bodymap", "run", "fig4-identity", "--controller", "qp",
                        "--weights", "1,0.5,0", "--norm", "l1", "--solver", "osqp",
                        "--out", str(out)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    trace = load_trace(out / "trace.npz")
    assert "qp_status" in trace
    bad = subprocess.run([sys.executable, "-m", "bodymap", "run", "fig7-v-arm", "--controller",
                          "qp", "--balance", "--out", str(tmp_path / "bad")],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "free-standing" in bad.stderr


def test_absolute_weight_minimises_the_papers_absolute_metric():
    # fig7-v-arm maps one V segment onto the whole left arm: the relative targets (1, 0.5, 0.25
    # times the V's angles) and the absolute ones (C applied to the V's absolute angles) cannot
    # both be met. Minimising only the absolute-state metric (weights 0, 1, 0) drives it to 0
    # and leaves the relative one where the two disagree; the run ends settled, not converged.
    s = run_scenario("fig7-v-arm", RunOptions(controller=ControllerOptions(
        "qp", weights=(0.0, 1.0, 0.0)))).summary
    m = s["metrics"]
    assert m["absolute_state"]["final"] < 1e-6
    assert m["relative_state"]["final"] > 0.5
    assert not s["converged"] and s["settled"] and "came to rest" in s["note"]
