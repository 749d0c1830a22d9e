"""Tests of the daqp fast path (``DAQPLayoutSolver``) against closed forms and the generic
layer's KKT-checked daqp, on real daqp problems."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from bodymap.control import LinearInequality, LinearTask, QPProblem, VariableBounds
from bodymap.control.solvers import (
    DAQPLayoutSolver,
    DAQPSolver,
    KKTLayoutSolver,
    LayoutSolution,
    make_layout_solver,
    make_solver,
)
from bodymap.errors import ConfigError

pytest.importorskip("daqp")


def clipping_problem(n: int = 4) -> tuple[QPProblem, LinearTask, VariableBounds]:
    """min 0.5 |x - t|^2 s.t. -0.1 <= x <= 0.1: the answer is clip(t) (up to the damping)."""
    task = LinearTask(np.eye(n), np.zeros(n))
    box = VariableBounds(np.full(n, -0.1), np.full(n, 0.1))
    return QPProblem(n, [task], [box], damping=1e-9), task, box


def test_layout_solver_clips_and_counts_the_active_bounds() -> None:
    problem, task, _ = clipping_problem()
    solver = DAQPLayoutSolver()
    rng = np.random.default_rng(3)
    for _ in range(20):  # warm solves of one layout, targets changing
        t = rng.uniform(-0.3, 0.3, 4)
        task.set(t=t)
        sol = solver.solve(problem.update())
        assert isinstance(sol, LayoutSolution)
        assert sol.status == "solved"
        np.testing.assert_allclose(sol.x, np.clip(t, -0.1, 0.1) / (1 + 1e-9 * (np.abs(t) < 0.1)),
                                   atol=1e-12)
        assert sol.active == int(np.sum(np.abs(t) > 0.1))
        assert sol.slack == 0.0  # no soft constraints, no slack variables
        assert sol.iterations is not None and sol.z is not None


def test_layout_solver_equals_the_generic_layers_daqp() -> None:
    # a soft inequality (slack columns, rows) and a box: both solvers see the same problem
    n = 3
    task = LinearTask(np.eye(n), np.zeros(n))
    box = VariableBounds(np.full(n, -0.2), np.full(n, 0.2))
    row = LinearInequality(np.ones((1, n)), [0.1], soft=True, penalty=10.0)
    problem = QPProblem(n, [task], [box, row])
    fast, generic = DAQPLayoutSolver(), make_solver("daqp")
    rng = np.random.default_rng(7)
    for _ in range(15):
        task.set(t=rng.uniform(-0.3, 0.3, n))
        row.set(h=rng.uniform(-0.2, 0.2, 1))
        problem.update()
        a, b = fast.solve(problem), generic.solve(problem)
        assert a.status == b.status == "solved"
        np.testing.assert_allclose(a.x, b.x, atol=1e-10)
        # the largest slack variable is the soft row's violation at x
        assert a.slack == pytest.approx(max(0.0, a.x.sum() - row.h[0]), abs=1e-10)


def test_start_run_makes_the_next_solve_cold() -> None:
    # after start_run the answer equals a fresh solver's to the bit, whatever came before
    problem, task, _ = clipping_problem()
    used = DAQPLayoutSolver()
    for t in ([0.3, -0.3, 0.05, 0.2], [-0.2, 0.0, 0.3, -0.05]):
        task.set(t=t)
        used.solve(problem.update())
    used.start_run(1.5)
    task.set(t=[0.15, 0.02, -0.4, 0.0])
    problem.update()
    a = used.solve(problem)
    b = DAQPLayoutSolver().solve(problem)
    assert a.status == b.status == "solved"
    assert np.array_equal(a.x, b.x) and a.active == b.active
    assert used.scale == 1.5


def test_infeasible_gives_the_zero_step_and_a_fresh_setup() -> None:
    n = 2
    task = LinearTask(np.eye(n), [0.05, 0.05])
    box = VariableBounds(np.full(n, -0.1), np.full(n, 0.1))
    rows = LinearInequality(np.array([[1.0, 0.0], [-1.0, 0.0]]), [0.0, 0.0])
    problem = QPProblem(n, [task], [box, rows])
    solver = DAQPLayoutSolver()
    assert solver.solve(problem.update()).status == "solved"
    rows.set(h=[-0.05, -0.05])  # x0 <= -0.05 and x0 >= 0.05
    sol = solver.solve(problem.update())
    assert sol.status == "infeasible"
    assert np.array_equal(sol.x, np.zeros(n)) and sol.z is None and np.isnan(sol.slack)
    assert solver._warm[problem].model is None  # a failed active set is no warm start
    rows.set(h=[0.0, 0.0])
    sol = solver.solve(problem.update())
    assert sol.status == "solved"
    np.testing.assert_allclose(sol.x, [0.0, 0.05], atol=1e-6)


def test_models_live_as_long_as_their_problems() -> None:
    solver = DAQPLayoutSolver()
    problem, _, _ = clipping_problem()
    solver.solve(problem.update())
    other, _, _ = clipping_problem(3)
    solver.solve(other.update())
    assert len(solver._warm) == 2
    del problem
    gc.collect()
    assert len(solver._warm) == 1


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"settings": {"no_such_setting": 1}}, "no_such_setting"),
        ({"check": "dual"}, "check='dual'"),
        ({"check_tol": 1e-2, "reject_tol": 1e-3}, "reject_tol"),
        ({"check_tol": -1.0}, "check_tol"),
    ],
)
def test_bad_options_are_refused_at_construction(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        DAQPLayoutSolver(**kwargs)


def test_both_layout_solvers_return_one_record() -> None:
    # the fast path and the generic layer's daqp (the controller's "daqp-kkt") on one
    # problem: the same record, the same answer
    problem, task, _ = clipping_problem()
    task.set(t=[0.3, 0.0, -0.3, 0.05])
    problem.update()
    fast = make_layout_solver("daqp").solve(problem)
    layer = make_layout_solver("daqp-kkt")
    assert isinstance(layer, KKTLayoutSolver) and isinstance(layer.solver, DAQPSolver)
    kkt = layer.solve(problem)
    assert isinstance(fast, LayoutSolution) and isinstance(kkt, LayoutSolution)
    assert fast.status == kkt.status == "solved" and fast.active == kkt.active == 2
    np.testing.assert_allclose(kkt.x, fast.x, rtol=0, atol=1e-12)
    assert kkt.slack == fast.slack == 0.0
