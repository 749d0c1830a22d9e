"""The QP controller's cost terms (control/tasks.py) and layouts (control/layouts.py):
targets against their formulas, objectives against the QP layer's generic one."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from bodymap.control.constraints import JointBox
from bodymap.control.layouts import Layout, LayoutCache
from bodymap.control.qp import QPProblem, QPTask
from bodymap.control.tasks import (
    AbsoluteStateTask,
    ActionTask,
    LevelTask,
    PostureTask,
    RelativeStateTask,
    TaskContext,
)
from bodymap.errors import ShapeError

RNG = np.random.default_rng(7)
M, N = 8, 14
MAPPED, REST = np.array([0, 2, 3, 5, 7]), np.array([1, 4, 6])
COLS = RNG.permutation(np.arange(6, N))[:M]  # each DOF's entry of x (after a free base)


def _inputs():
    state, subgoal, action, hold = (RNG.normal(size=M) for _ in range(4))
    T, c = RNG.normal(size=(M, M)), RNG.normal(size=M)
    target = RNG.normal(size=M)
    R = np.linalg.qr(RNG.normal(size=(3, 3)))[0]
    return state, subgoal, action, hold, T, c, target, R


def _tasks(T, c, w=0.8, norm="l2"):
    return [RelativeStateTask(N, MAPPED, COLS[MAPPED], w, norm=norm),
            AbsoluteStateTask(N, MAPPED, T, c, COLS, w, norm=norm),
            ActionTask(N, MAPPED, COLS[MAPPED], w, norm=norm),
            LevelTask(N, 1.5),
            PostureTask(N, REST, COLS[REST], 0.3)]


@pytest.mark.parametrize("to_target", [False, True])
def test_targets_follow_their_formulas(to_target):
    state, subgoal, action, hold, T, c, target, R = _inputs()
    g = 0.7
    ctx = TaskContext(M, g).update(state, subgoal, action, hold,
                                   target if to_target else None, R)
    rel, ab, act, lev, pos = (t.target(ctx) for t in _tasks(T, c))
    d = g * (subgoal - state)
    Tk = T[MAPPED]
    absolute = g * (target[MAPPED] - (Tk @ state + c[MAPPED])) if to_target else Tk @ d
    level = np.array([g * R[1, 2], -g * R[0, 2]]) @ R[:2]
    np.testing.assert_allclose(rel, d[MAPPED], rtol=0, atol=1e-14)
    assert np.array_equal(rel, (subgoal - state)[MAPPED] * g)  # elementwise: to the bit
    np.testing.assert_allclose(ab, absolute, rtol=0, atol=1e-14)
    assert np.array_equal(act, action[MAPPED])
    np.testing.assert_allclose(lev, level, rtol=0, atol=1e-15)
    # the level target turns the base's z axis towards the world's: R (gain * axis) is
    # horizontal and perpendicular to the tilt of z
    z = R[:, 2]
    np.testing.assert_allclose(R @ lev, g * np.array([z[1], -z[0], 0.0]), atol=1e-15)
    assert np.array_equal(pos, hold[REST] - state[REST])


def test_jacobians_pick_the_dofs_entries_of_x():
    _, _, _, _, T, c, _, _ = _inputs()
    rel, ab, act, lev, pos = _tasks(T, c)
    x = RNG.normal(size=N)
    np.testing.assert_array_equal(rel.J @ x, x[COLS[MAPPED]])
    np.testing.assert_array_equal(act.J @ x, x[COLS[MAPPED]])
    np.testing.assert_array_equal(pos.J @ x, x[COLS[REST]])
    np.testing.assert_array_equal(lev.J @ x, x[3:6])
    # the absolute task's rows are T's mapped rows applied to the DOFs' motion
    dq = x[COLS]
    np.testing.assert_allclose(ab.J @ x, T[MAPPED] @ dq, rtol=0, atol=1e-13)


@pytest.mark.parametrize("to_target", [False, True])
def test_objective_equals_the_qp_layers_generic_one(to_target):
    state, subgoal, action, hold, T, c, target, R = _inputs()
    ctx = TaskContext(M, 0.5).update(state, subgoal, action, hold,
                                     target if to_target else None, R)
    step = SimpleNamespace(tasks=ctx)
    for task in _tasks(T, c, w=RNG.uniform(0.1, 2.0, len(MAPPED))):
        H, q, const = task.compute_qp_objective(step)
        H0, q0, const0 = QPTask.compute_qp_objective(task, step)  # from compute_residual
        np.testing.assert_allclose(H, H0, rtol=0, atol=1e-14)
        np.testing.assert_allclose(q, q0, rtol=0, atol=1e-14)
        assert const == pytest.approx(const0, rel=1e-14)


def test_layout_writes_targets_and_the_linear_term_in_place():
    state, subgoal, action, hold, T, c, target, R = _inputs()
    box = JointBox(N, -np.ones(N - 6), np.ones(N - 6), np.full(N - 6, 0.1), first=6)
    tasks = _tasks(T, c, w=RNG.uniform(0.1, 2.0, len(MAPPED)))
    tasks[2] = ActionTask(N, MAPPED, COLS[MAPPED], 0.4, norm="l1")  # one L1 term
    ctx = TaskContext(M, 0.5)
    kin = SimpleNamespace(tasks=ctx.update(state, subgoal, action, hold, target, R),
                          joint_q=np.zeros(N - 6))
    problem = QPProblem(N, tasks, [box])
    problem.update(kin)
    lay = Layout(problem, tasks, box, None, None)
    q_before = problem.q.copy()
    problem.q[:N] = np.nan
    ctx.update(state, subgoal, action, hold, target, R)
    lay.write_targets(ctx)
    # the same linear term as the generic layer's (its per-task sum)
    np.testing.assert_allclose(problem.q[:N], q_before[:N], rtol=0, atol=1e-13)
    want = -sum(t.WJT @ t.t for t in tasks if t.norm == "l2")
    np.testing.assert_allclose(problem.q[:N], want, rtol=0, atol=1e-13)
    # the L2 targets live in one stacked vector; the L1 term's in its own
    assert np.shares_memory(tasks[0].t, lay.t_l2)
    assert not np.shares_memory(tasks[2].t, lay.t_l2)
    np.testing.assert_array_equal(tasks[2].t, action[MAPPED])
    with pytest.raises(ShapeError, match="target view"):
        tasks[0].bind(np.zeros(2))


def test_layout_cache_builds_each_key_once():
    built = []

    def build(key, ctx):
        built.append(key)
        return SimpleNamespace(key=key)

    cache = LayoutCache(build)
    a = cache.get(("held", 1), None)
    assert cache.get(("held", 1), None) is a and built == [("held", 1)]
    cache.get(("held", 2), None)
    assert len(cache) == 2 and [lay.key for lay in cache] == [("held", 1), ("held", 2)]
    cache.clear()
    cache.get(("held", 1), None)
    assert built == [("held", 1), ("held", 2), ("held", 1)]
