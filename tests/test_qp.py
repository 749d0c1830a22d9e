"""Tests of the QP layer against independent references, on every installed solver.

References: closed forms (clipping a diagonal problem, a 2-D projection worked by hand),
brute-force enumeration of active sets, the median (L1) versus the mean (L2), and scipy's
``linprog`` for the exact L1 optimum. No mocks: every solver is the real one.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from bodymap.control import (
    Box,
    BoxConstraint,
    LinearEquality,
    LinearInequality,
    LinearTask,
    QPProblem,
    VariableBounds,
    available_solvers,
    make_solver,
)
from bodymap.control.solvers import QPSolver, _Raw
from bodymap.errors import ConfigError, ShapeError, SolverError, UnknownNameError

SOLVERS = available_solvers()
DAMPING = 1e-6
PROXQP_LP_NOTE = (
    "proxqp through qpsolvers declares LP-like problems (linear slack costs) primal "
    "infeasible: its eps_primal_inf (1e-4) cannot be passed through qpsolvers.solve_problem"
)


def xfail_if_proxqp_refused(solver_name: str, *solutions) -> None:
    """proxqp's known false infeasibility: must come as a non-solved fallback, never wrong."""
    if solver_name == "qpsolvers:proxqp" and any(s.status == "infeasible" for s in solutions):
        assert all(s.fallback or s.status == "solved" for s in solutions)
        pytest.xfail(PROXQP_LP_NOTE)


@pytest.fixture(params=SOLVERS)
def solver_name(request: pytest.FixtureRequest) -> str:
    return request.param


# ---------------------------------------------------------------------------------------
# problem factories and references
# ---------------------------------------------------------------------------------------


def tracking_problem(
    w: np.ndarray, t: np.ndarray, lb: np.ndarray, ub: np.ndarray, G=None, h=None
) -> QPProblem:
    """0.5 sum_j w_j (x_j - t_j)^2 + 0.5 damping |x|^2, lb <= x <= ub, G x <= h."""
    n = len(t)
    cons = [VariableBounds(lb, ub)]
    if G is not None:
        cons.append(LinearInequality(G, h))
    return QPProblem(n, [LinearTask(np.eye(n), t, w)], cons, damping=DAMPING).update()


def enumerate_active_sets(H, c, C, d) -> np.ndarray:
    """Brute-force minimiser of 0.5 x'Hx + c'x s.t. C x <= d (strictly convex H).

    Tries every set of at most n rows as the active set, solves the KKT equations and keeps
    the primal-feasible point with non-negative multipliers (unique for strictly convex H).
    """
    n = H.shape[0]
    for size in range(n + 1):
        for S in itertools.combinations(range(C.shape[0]), size):
            S = list(S)
            K = np.block([[H, C[S].T], [C[S], np.zeros((size, size))]])
            rhs = np.concatenate([-c, d[S]])
            try:
                sol = np.linalg.solve(K, rhs)
            except np.linalg.LinAlgError:
                continue
            x, mu = sol[:n], sol[n:]
            if np.all(C @ x <= d + 1e-9) and np.all(mu >= -1e-9):
                return x
    raise AssertionError("no KKT point found")


# ---------------------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_box_only_equals_clipped_unconstrained_minimiser(solver_name: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 7
    w = rng.uniform(0.5, 3.0, n)
    t = rng.uniform(-1.0, 1.0, n)
    lb = rng.uniform(-0.5, 0.0, n)
    ub = rng.uniform(0.0, 0.5, n)
    problem = tracking_problem(w, t, lb, ub)
    sol = make_solver(solver_name).solve(problem)
    # diagonal H = w + damping: each coordinate is independent, its minimiser is
    # w t / (w + damping), and a 1-D convex quadratic on an interval is minimised at the clip
    expected = np.clip(w * t / (w + DAMPING), lb, ub)
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, expected, atol=1e-6)
    at_bound = int(np.sum((expected <= lb) | (expected >= ub)))
    assert sol.n_active == at_bound == sol.active["VariableBounds"]
    assert sol.slack == {}
    assert sol.solve_time > 0
    # the reported objective is the true cost 0.5 sum w (x - t)^2 + 0.5 damping |x|^2
    cost = 0.5 * np.sum(w * (sol.x - t) ** 2) + 0.5 * DAMPING * sol.x @ sol.x
    assert sol.objective == pytest.approx(cost, abs=1e-6)


def test_two_d_coupling_row_by_hand(solver_name: str) -> None:
    # min 0.5 (x1 - 1)^2 + 0.5 * 4 (x2 - 0.2)^2  s.t.  x1 + x2 <= 0.6,  -1 <= x <= 0.5.
    # Without the box: x1 = 1 - mu, x2 = 0.2 - mu/4, x1 + x2 = 0.6 -> mu = 0.48, x1 = 0.52
    # breaks x1 <= 0.5. With x1 = 0.5 on its bound the row gives x2 <= 0.1 < 0.2, so
    # x2 = 0.1; multipliers: row mu = 4 (0.2 - 0.1) = 0.4 >= 0, bound
    # nu = (1 - 0.5) - 0.4 = 0.1 >= 0. Both active, so damping does not move them.
    problem = tracking_problem(
        np.array([1.0, 4.0]),
        np.array([1.0, 0.2]),
        np.array([-1.0, -1.0]),
        np.array([0.5, 0.5]),
        G=[[1.0, 1.0]],
        h=[0.6],
    )
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, [0.5, 0.1], atol=1e-6)
    assert sol.active == {"VariableBounds": 1, "LinearInequality": 1}


def test_symmetric_projection_by_hand(solver_name: str) -> None:
    # min 0.5 |x - (1, 1)|^2 s.t. x1 + x2 <= 1: the projection onto the half-plane is
    # (0.5, 0.5) (symmetry, the row active), whatever the damping.
    problem = tracking_problem(
        np.ones(2), np.ones(2), np.full(2, -np.inf), np.full(2, np.inf), [[1.0, 1.0]], [1.0]
    )
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, [0.5, 0.5], atol=1e-6)
    assert sol.n_active == 1


@pytest.mark.parametrize("seed", range(4))
def test_coupled_rows_all_solvers_agree_with_enumeration(seed: int) -> None:
    rng = np.random.default_rng(10 + seed)
    n, m = 4, 3
    M = rng.normal(size=(n, n))
    J = M  # full-rank residual: H = J^T W J is dense
    w = rng.uniform(0.5, 2.0, n)
    t = rng.normal(size=n)
    G = rng.normal(size=(m, n))
    h = rng.uniform(0.05, 0.3, m)
    lb, ub = np.full(n, -0.4), np.full(n, 0.4)
    problem = QPProblem(
        n, [LinearTask(J, t, w)], [VariableBounds(lb, ub), LinearInequality(G, h)], damping=DAMPING
    ).update()
    H = J.T @ (w[:, None] * J) + DAMPING * np.eye(n)
    c = -J.T @ (w * t)
    C = np.vstack([np.eye(n), -np.eye(n), G])
    d = np.concatenate([ub, -lb, h])
    reference = enumerate_active_sets(H, c, C, d)
    answers = {}
    for name in SOLVERS:
        sol = make_solver(name).solve(problem)
        assert sol.status == "solved", (name, sol.message)
        answers[name] = sol.x
        np.testing.assert_allclose(sol.x, reference, atol=2e-6, err_msg=name)
    counts = {make_solver(name).solve(problem).n_active for name in SOLVERS}
    assert len(counts) == 1  # every solver sees the same active rows


def test_equality_constraint(solver_name: str) -> None:
    # min 0.5 |x - (1, 0, 0)|^2 s.t. x1 = x2 + x3 (row [1, -1, -1] x = 0): the projection
    # of (1, 0, 0) onto the plane with normal a = (1, -1, -1) is p - (a.p / a.a) a
    # = (1, 0, 0) - (1/3)(1, -1, -1) = (2/3, 1/3, 1/3).
    problem = QPProblem(
        3,
        [LinearTask(np.eye(3), [1.0, 0.0, 0.0])],
        [LinearEquality([[1.0, -1.0, -1.0]], [0.0])],
        damping=DAMPING,
    ).update()
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, [2 / 3, 1 / 3, 1 / 3], atol=1e-5)
    assert sol.active == {"LinearEquality": 1}


# ---------------------------------------------------------------------------------------
# L1 objective
# ---------------------------------------------------------------------------------------


def test_l1_is_the_median_l2_the_mean(solver_name: str) -> None:
    # One variable, five targets, one an outlier: sum |x - t_j| is minimised by the median
    # 0.2; 0.5 sum (x - t_j)^2 by the mean (0 + 0.1 + 0.2 + 0.3 + 5) / 5 = 1.12.
    t = np.array([0.0, 0.1, 0.2, 0.3, 5.0])
    J = np.ones((5, 1))
    l1 = QPProblem(1, [LinearTask(J, t, norm="l1")], damping=DAMPING).update()
    l2 = QPProblem(1, [LinearTask(J, t, norm="l2")], damping=DAMPING).update()
    s1 = make_solver(solver_name).solve(l1)
    s2 = make_solver(solver_name).solve(l2)
    xfail_if_proxqp_refused(solver_name, s1)
    assert s1.status == "solved" and s2.status == "solved", (s1.message, s2.message)
    assert s1.x[0] == pytest.approx(0.2, abs=1e-5)
    assert s2.x[0] == pytest.approx(5 * 1.12 / (5 + DAMPING), abs=1e-6)
    # objective: sum |0.2 - t| = 0.2 + 0.1 + 0 + 0.1 + 4.8 = 5.2 (+ O(damping))
    assert s1.objective == pytest.approx(5.2, abs=1e-4)
    assert s1.slack == {}  # L1 slacks are not constraint violations


def test_weighted_l1_is_the_weighted_median(solver_name: str) -> None:
    # weights (1, 1, 3) at targets (0, 1, 2): the weighted median is 2 (3 > 1 + 1)
    task = LinearTask(np.ones((3, 1)), [0.0, 1.0, 2.0], [1.0, 1.0, 3.0], norm="l1")
    sol = make_solver(solver_name).solve(QPProblem(1, [task]).update())
    xfail_if_proxqp_refused(solver_name, sol)
    assert sol.status == "solved", sol.message
    assert sol.x[0] == pytest.approx(2.0, abs=1e-5)


@pytest.mark.parametrize("seed", [0, 1])
def test_l1_matches_linprog(solver_name: str, seed: int) -> None:
    from scipy.optimize import linprog

    rng = np.random.default_rng(seed)
    n, k = 3, 9
    J = rng.normal(size=(k, n))
    x_true = np.array([0.2, -0.1, 0.3])
    t = J @ x_true + 0.01 * rng.normal(size=k)
    t[0] += 3.0  # an outlier that L2 follows and L1 ignores
    w = rng.uniform(0.5, 2.0, k)
    lb, ub = np.full(n, -0.25), np.full(n, 0.25)  # x_true[2] = 0.3 is cut by the box
    G = np.array([[1.0, 1.0, 1.0]])
    h = np.array([0.35])
    cons = [VariableBounds(lb, ub), LinearInequality(G, h)]
    p1 = QPProblem(n, [LinearTask(J, t, w, norm="l1")], cons, damping=DAMPING).update()
    p2 = QPProblem(n, [LinearTask(J, t, w, norm="l2")], cons, damping=DAMPING).update()
    # LP in (x, s): min w.s s.t. J x - s <= t, -J x - s <= -t, G x <= h, box, s >= 0
    I = np.eye(k)
    A_ub = np.block([[J, -I], [-J, -I], [G, np.zeros((1, k))]])
    b_ub = np.concatenate([t, -t, h])
    lp = linprog(
        np.concatenate([np.zeros(n), w]),
        A_ub=A_ub,
        b_ub=b_ub,
        bounds=list(zip(lb, ub)) + [(0, None)] * k,
        method="highs",
    )
    assert lp.status == 0
    s1 = make_solver(solver_name).solve(p1)
    s2 = make_solver(solver_name).solve(p2)
    xfail_if_proxqp_refused(solver_name, s1)
    assert s1.status == "solved" and s2.status == "solved", (s1.message, s2.message)
    np.testing.assert_allclose(s1.x, lp.x[:n], atol=1e-4)
    assert s1.objective == pytest.approx(lp.fun, abs=1e-4)
    assert np.max(np.abs(s2.x - s1.x)) > 0.02  # the two norms give visibly different steps


# ---------------------------------------------------------------------------------------
# soft constraints and infeasibility
# ---------------------------------------------------------------------------------------


def test_soft_inequality_slack_is_the_violation(solver_name: str) -> None:
    # hard 0 <= x <= 1, soft x >= 2 (row -x <= -2), target 0.5: the penalty (1e3) beats the
    # pull of the target, x goes to its bound 1 and the row is violated by 2 - 1 = 1.
    problem = QPProblem(
        1,
        [LinearTask([[1.0]], [0.5])],
        [VariableBounds([0.0], [1.0]), LinearInequality([[-1.0]], [-2.0], soft=True, name="reach")],
        damping=DAMPING,
    ).update()
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "solved", sol.message
    assert sol.x[0] == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(sol.slack["reach"], [1.0], atol=1e-6)
    assert sol.max_slack == pytest.approx(1.0, abs=1e-6)
    assert sol.active == {"VariableBounds": 1, "reach": 1}


def test_soft_equality_and_soft_box_slacks(solver_name: str) -> None:
    # hard box [0, 1]^2, soft x1 + x2 = 3: best is x = (1, 1), violation 3 - 2 = 1.
    # soft box x1 <= -0.5 (with a lower penalty 10): competes with the equality (1e3), so
    # the equality wins and x1 stays 1; the soft box is violated by 1 - (-0.5) = 1.5.
    soft_box = VariableBounds([-np.inf, -np.inf], [-0.5, np.inf], soft=True, penalty=10.0)
    problem = QPProblem(
        2,
        [LinearTask(np.eye(2), [0.0, 0.0], 0.01)],
        [
            VariableBounds([0.0, 0.0], [1.0, 1.0], name="hard"),
            LinearEquality([[1.0, 1.0]], [3.0], soft=True, name="sum"),
            soft_box,
        ],
        damping=DAMPING,
    ).update()
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, [1.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(sol.slack["sum"], [1.0], atol=1e-6)
    np.testing.assert_allclose(sol.slack["VariableBounds"], [1.5, 0.0], atol=1e-6)


def test_feasible_soft_constraint_uses_no_slack(solver_name: str) -> None:
    rng = np.random.default_rng(5)
    n = 4
    t = rng.uniform(-1, 1, n)
    G, h = rng.normal(size=(2, n)), np.array([0.1, 0.2])
    box = (np.full(n, -0.5), np.full(n, 0.5))
    hard = tracking_problem(np.ones(n), t, *box, G, h)
    soft = QPProblem(
        n,
        [LinearTask(np.eye(n), t)],
        [VariableBounds(*box), LinearInequality(G, h, soft=True)],
        damping=DAMPING,
    ).update()
    a = make_solver(solver_name).solve(hard)
    b = make_solver(solver_name).solve(soft)
    assert a.status == b.status == "solved", (a.message, b.message)
    np.testing.assert_allclose(b.x, a.x, atol=1e-5)
    np.testing.assert_allclose(b.slack["LinearInequality"], 0.0, atol=1e-5)


def test_hard_infeasible_returns_status_and_zeros(solver_name: str) -> None:
    # hard 0 <= x <= 1 and hard x >= 2: no point satisfies both
    problem = QPProblem(
        1,
        [LinearTask([[1.0]], [0.5])],
        [VariableBounds([0.0], [1.0]), LinearInequality([[-1.0]], [-2.0])],
    ).update()
    solver = make_solver(solver_name)
    sol = solver.solve(problem)
    assert sol.status not in ("solved", "solved_inaccurate")
    assert sol.fallback and not sol.ok
    np.testing.assert_array_equal(sol.x, [0.0])
    assert np.isnan(sol.objective)
    # the same solver recovers on the next, feasible, step
    problem.constraints[1].set(h=[0.0])  # x >= 0
    sol = solver.solve(problem.update())
    assert sol.status == "solved", sol.message
    assert sol.x[0] == pytest.approx(0.5, abs=1e-5)


def test_contradicting_hard_boxes_are_infeasible(solver_name: str) -> None:
    problem = QPProblem(
        2,
        [LinearTask(np.eye(2), [0.1, 0.1])],
        [VariableBounds([0.0, 0.0], [1.0, 1.0]), VariableBounds([2.0, 0.0], [3.0, 1.0])],
    ).update()
    sol = make_solver(solver_name).solve(problem)
    assert sol.status == "infeasible"
    np.testing.assert_array_equal(sol.x, [0.0, 0.0])
    assert problem.names == ["LinearTask", "VariableBounds#1", "VariableBounds#2"]


# ---------------------------------------------------------------------------------------
# OSQP kept alive and daqp warm start
# ---------------------------------------------------------------------------------------


def _moving_target_problem(n: int = 10, m: int = 4, seed: int = 3):
    rng = np.random.default_rng(seed)
    J = np.eye(n) + 0.3 * rng.normal(size=(n, n))
    task = LinearTask(J, np.zeros(n), rng.uniform(0.5, 2.0, n))
    G = LinearInequality(rng.normal(size=(m, n)), rng.uniform(0.05, 0.2, m))
    box = VariableBounds(np.full(n, -0.05), np.full(n, 0.05))
    soft = LinearInequality(rng.normal(size=(2, n)), [0.02, 0.02], soft=True, name="soft")
    problem = QPProblem(n, [task], [box, G, soft], damping=DAMPING)
    phases = rng.uniform(0, 2 * np.pi, n)
    return problem, task, G, phases


@pytest.mark.parametrize("kept", ["osqp", "daqp"])
def test_kept_alive_equals_fresh_solves_and_warm_start_helps(kept: str) -> None:
    problem, task, G, phases = _moving_target_problem()
    alive = make_solver(kept)
    iters_alive, iters_fresh = [], []
    for k in range(60):
        task.set(t=0.2 * np.sin(0.05 * k + phases))
        if k == 30:  # a change of matrix values too (Px and Ax updates)
            G.set(G=G.G * 1.1)
            task.set(J=task.J * 0.9)
        problem.update()
        a = alive.solve(problem)
        fresh = make_solver(kept).solve(problem)
        ref = make_solver("daqp").solve(problem)
        assert a.status == fresh.status == "solved", (k, a.message, fresh.message)
        np.testing.assert_allclose(a.x, fresh.x, atol=1e-6, err_msg=f"step {k}")
        np.testing.assert_allclose(a.x, ref.x, atol=1e-6, err_msg=f"step {k}")
        if k > 0:
            iters_alive.append(a.iterations)
            iters_fresh.append(fresh.iterations)
    assert np.mean(iters_alive) < 0.7 * np.mean(iters_fresh), (
        np.mean(iters_alive),
        np.mean(iters_fresh),
    )


def test_osqp_resets_after_a_new_layout() -> None:
    solver = make_solver("osqp")
    p1 = tracking_problem(np.ones(2), np.array([1.0, -1.0]), -np.ones(2) * 0.5, np.ones(2) * 0.5)
    p2 = tracking_problem(np.ones(3), np.array([0.1, 0.2, 0.3]), -np.ones(3), np.ones(3))
    np.testing.assert_allclose(solver.solve(p1).x, [0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(solver.solve(p2).x, [0.1, 0.2, 0.3], atol=1e-5)
    np.testing.assert_allclose(solver.solve(p1).x, [0.5, -0.5], atol=1e-6)


# ---------------------------------------------------------------------------------------
# checking answers, registry, argument checks
# ---------------------------------------------------------------------------------------


class _WrongAnswer(QPSolver):
    """A backend that calls a wrong point "solved" (what proxqp did with loose defaults)."""

    name = "wrong"

    def __init__(self, z, **kwargs):
        super().__init__(**kwargs)
        self.z = np.asarray(z, dtype=float)

    def _solve(self, problem):
        return _Raw("solved", z=self.z.copy())


def test_wrong_solved_answers_are_downgraded_or_rejected() -> None:
    problem = tracking_problem(np.ones(2), np.array([1.0, 1.0]), -np.ones(2), np.full(2, 0.5))
    # infeasible by 0.3: rejected, the fallback zero step replaces it
    bad = _WrongAnswer([0.8, 0.5]).solve(problem)
    assert bad.status == "rejected" and bad.fallback
    np.testing.assert_array_equal(bad.x, [0.0, 0.0])
    assert bad.kkt.primal == pytest.approx(0.3)
    # infeasible by 1e-4: kept but not "solved"
    close = _WrongAnswer([0.5001, 0.5]).solve(problem)
    assert close.status == "solved_inaccurate" and not close.fallback
    np.testing.assert_allclose(close.x, [0.5001, 0.5])


def test_proxqp_with_its_loose_default_is_never_solved_when_wrong() -> None:
    if "qpsolvers:proxqp" not in SOLVERS:
        pytest.skip("proxqp not installed")
    problem, task, _, phases = _moving_target_problem(n=12, m=6, seed=7)
    loose = make_solver("qpsolvers:proxqp", eps_abs=1e-3)
    for k in range(20):
        task.set(t=0.3 * np.sin(0.3 * k + phases))
        problem.update()
        ref = make_solver("daqp").solve(problem)
        sol = loose.solve(problem)
        if sol.status == "solved":
            np.testing.assert_allclose(sol.x, ref.x, atol=1e-4)


def test_unknown_solver_lists_the_available_ones() -> None:
    with pytest.raises(SolverError) as err:
        make_solver("gurobi")
    for name in SOLVERS:
        assert name in str(err.value)
    with pytest.raises(SolverError, match="qpsolvers:osqp"):
        make_solver("qpsolvers:not_a_solver")
    with pytest.raises(ConfigError, match="eps_abs"):
        make_solver("osqp", eps_absolute=1e-6)
    with pytest.raises(ConfigError, match="primal_tol"):
        make_solver("daqp", primal_tolerance=1e-6)


def test_argument_and_shape_checks() -> None:
    with pytest.raises(ConfigError):
        LinearTask(np.eye(2), [0, 0], norm="l3")
    with pytest.raises(ConfigError):
        LinearTask(np.eye(2), [0, 0], w=[-1, 1])
    with pytest.raises(ShapeError):
        LinearTask(np.eye(2), [0, 0, 0])
    with pytest.raises(ShapeError):  # a box must cover all n variables
        QPProblem(3, [], [VariableBounds([0, 0], [1, 1])])
    with pytest.raises(ConfigError):
        QPProblem(2, damping=0.0)
    with pytest.raises(SolverError, match="update"):
        make_solver("daqp").solve(QPProblem(2, [LinearTask(np.eye(2), [0, 0])]))

    class WrongShape(BoxConstraint):
        def compute_qp_box(self, context):
            return Box(np.zeros(3), np.ones(2))

    with pytest.raises(ShapeError, match="WrongShape: lb has shape"):
        QPProblem(2, [], [WrongShape(2)]).update()
    problem = QPProblem(2, [LinearTask(np.eye(2), [0, 0])])
    with pytest.raises(UnknownNameError, match="LinearTask"):
        problem.block("nope")


def test_fixed_layout_and_sparsity_pattern() -> None:
    n = 3
    diag = np.eye(n, dtype=bool)
    con = LinearInequality(np.eye(n), np.ones(n), soft=True, pattern=diag)
    l1 = LinearTask(np.ones((2, n)), [0.0, 1.0], norm="l1")
    problem = QPProblem(n, [l1], [con, VariableBounds(-np.ones(n), np.ones(n))]).update()
    # slacks: 2 (L1 rows) + 3 (soft rows); rows: 2 * 2 (L1, two-sided) + 3
    assert (problem.n_slack, problem.n_var, problem.m) == (5, 8, 7)
    S = problem.sparse_structure()
    nnz = (S.P_csc.nnz, S.A_csc.nnz)
    for k in range(3):  # values change, shapes and patterns do not
        l1.set(t=[0.1 * k, 1.0])
        con.set(h=np.full(n, 0.5 + k))
        problem.update()
        assert problem.sparse_structure() is S
        assert (S.P_csc.nnz, S.A_csc.nnz) == nnz
    con.set(G=np.ones((n, n)))  # entries outside the declared pattern
    with pytest.raises(ShapeError, match="outside its declared sparsity pattern"):
        problem.update()


def test_context_reaches_custom_constraints(solver_name: str) -> None:
    class RateLimit(BoxConstraint):
        """|x| <= max_rate * dt, with dt from the context."""

        def __init__(self, n, max_rate):
            super().__init__(n, name="rate")
            self.max_rate = max_rate

        def compute_qp_box(self, context):
            step = self.max_rate * context["dt"]
            return Box(-step, step)

    problem = QPProblem(
        2, [LinearTask(np.eye(2), [1.0, -0.01])], [RateLimit(2, np.array([2.0, 2.0]))]
    )
    solver = make_solver(solver_name)
    sol = solver.solve(problem.update({"dt": 0.01}))
    assert sol.status == "solved", sol.message
    np.testing.assert_allclose(sol.x, [0.02, -0.01], atol=1e-6)
    assert sol.active == {"rate": 1}


@pytest.mark.parametrize("kept", ["osqp", "daqp"])
def test_kept_alive_through_an_infeasible_step(kept: str) -> None:
    # feasible -> hard-infeasible -> feasible again, with the same solver object
    row = LinearInequality([[-1.0]], [0.0])  # x >= 0
    problem = QPProblem(1, [LinearTask([[1.0]], [0.5])], [VariableBounds([0.0], [1.0]), row])
    solver = make_solver(kept)
    statuses = []
    for h, expected in ((0.0, 0.5), (-2.0, 0.0), (-0.7, 0.7), (0.0, 0.5)):
        row.set(h=[h])  # -x <= h, i.e. x >= -h
        sol = solver.solve(problem.update())
        statuses.append(sol.status)
        assert sol.x[0] == pytest.approx(expected, abs=1e-5)
    assert statuses[0] == statuses[2] == statuses[3] == "solved"
    assert statuses[1] not in ("solved", "solved_inaccurate")


def test_osqp_polish_message_is_silenced(capfd: pytest.CaptureFixture[str]) -> None:
    # no active row: OSQP 1.1 prints "Polishing not needed ..." from C unless silenced
    problem = tracking_problem(np.ones(2), np.array([0.1, 0.2]), -np.ones(2), np.ones(2))
    for name in ("osqp", "qpsolvers:osqp"):
        if name in SOLVERS:
            assert make_solver(name).solve(problem).status == "solved"
    print("python output still works")
    out = capfd.readouterr().out
    assert "Polishing" not in out
    assert "python output still works" in out


def test_primal_only_check_is_cheaper_but_still_catches_infeasible_answers() -> None:
    problem = tracking_problem(np.ones(2), np.array([1.0, 1.0]), -np.ones(2), np.full(2, 0.5))
    sol = _WrongAnswer([0.8, 0.5], check_dual=False).solve(problem)
    assert sol.status == "rejected"
    sol = make_solver("daqp", check_dual=False).solve(problem)
    assert sol.status == "solved" and sol.kkt.dual is None
