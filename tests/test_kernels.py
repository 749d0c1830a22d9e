"""The compiled step kernels against the numpy formulas they replace (random inputs)."""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.control import _kernels as K

RNG = np.random.default_rng(7)


def test_joint_box_is_the_clipped_distance_to_the_limits():
    for _ in range(50):
        n = 12
        lower, upper = -RNG.uniform(0, 2, n), RNG.uniform(0, 2, n)
        cap = RNG.uniform(0.01, 0.5, n)
        q = RNG.uniform(-3, 3, n)  # some outside the limits
        lo, hi = np.empty(n), np.empty(n)
        K.joint_box(lower, upper, cap, q, lo, hi)
        assert np.array_equal(lo, np.minimum(np.maximum(lower - q, -cap), cap))
        assert np.array_equal(hi, np.maximum(np.minimum(upper - q, cap), -cap))
        assert np.all(lo <= hi)  # never empty, even outside the limits
    q[3] = np.nan  # a broken state stays broken
    K.joint_box(lower, upper, cap, q, lo, hi)
    assert np.isnan(lo[3]) and np.isnan(hi[3]) and np.isfinite(np.delete(lo, 3)).all()


def test_polygon_rows_are_the_edge_normals_times_the_com_jacobian():
    N = RNG.normal(size=(4, 2))
    J = np.asfortranarray(RNG.normal(size=(3, 18)))  # Pinocchio hands out Fortran order
    depth = RNG.normal(size=4)
    A = np.full((6, 22), 7.0)  # a view into a wider matrix, as in the QP
    h = np.full(6, 7.0)
    K.polygon_rows(N, J, depth, 0.02, 0.003, A[:, :18], h)
    assert np.allclose(A[:4, :18], N @ J[:2], rtol=0, atol=1e-15)
    assert np.array_equal(h[:4], np.maximum(depth - 0.02, -0.003))
    assert np.all(A[4:] == 7.0) and np.all(A[:, 18:] == 7.0) and np.all(h[4:] == 7.0)


def test_answer_check_finds_the_worst_violation_active_set_and_slack():
    n, N, m = 5, 7, 4
    A = RNG.normal(size=(m, N))
    z = RNG.normal(size=N)
    lo = np.r_[RNG.normal(size=N) - 1, RNG.normal(size=m) - 1]
    hi = lo + RNG.uniform(0, 2, N + m)
    lam = np.where(RNG.uniform(size=N + m) < 0.5, 0.0, RNG.normal(size=N + m))
    viol, active, slack = K.answer_check(A, z, lo, hi, lam, n)
    zz = np.r_[z, A @ z]
    assert viol == pytest.approx(float(np.maximum(lo - zz, zz - hi).max()), abs=1e-14)
    assert active == np.count_nonzero(lam) - np.count_nonzero(lam[n:N])
    assert slack == z[n:].max()
    assert K.answer_check(A, z, lo, hi, lam, N)[2] == 0.0  # no slacks
    z[2] = np.nan
    assert np.isnan(K.answer_check(A, z, lo, hi, lam, n)[0])  # a NaN answer fails the check


def test_stance_rows_stack_the_held_feet():
    n_feet, n = 4, 18
    J = RNG.normal(size=(n_feet, 6, n))
    targets = RNG.normal(size=(n_feet, 6))
    feet, rows = np.array([0, 2, 3]), np.array([3, 6, 3])
    A, b = np.full((12, 22), 9.0), np.zeros(12)
    K.stance_rows(J, feet, rows, targets, A[:, :n], b)
    assert np.array_equal(A[:, :n], np.vstack([J[0, :3], J[2], J[3, :3]]))
    assert np.array_equal(b, np.r_[targets[0, :3], targets[2], targets[3, :3]])
    assert np.all(A[:, n:] == 9.0)
    K.stance_rows(J, feet, rows, np.zeros((0, 6)), A[:, :n], b)
    assert not b.any()  # no targets: the feet stay where they are


def test_limit_excess_is_the_largest_violation():
    lower, upper = -np.ones(4), np.ones(4)
    q = np.array([0.0, 1.25, -1.5, 0.5])
    assert K.limit_excess(lower, upper, q) == 0.5
    assert K.limit_excess(lower, upper, np.zeros(4)) == -1.0
    q[1] = np.nan
    assert np.isnan(K.limit_excess(lower, upper, q))


def test_ground_rows_keep_the_air_points_above_the_ground():
    J = RNG.normal(size=(4, 6, 18))
    z = RNG.normal(size=4)
    G, h = np.full((2, 22), 5.0), np.zeros(2)
    K.ground_rows(J, np.array([3, 1]), z, -0.1, G[:, :18], h)
    assert np.array_equal(G[:, :18], -J[[3, 1], 2]) and np.array_equal(h, z[[3, 1]] + 0.1)
    assert np.all(G[:, 18:] == 5.0)


def test_configuration_and_advance_follow_the_dof_orders():
    m = 5
    perm_q = np.array([7, 9, 8, 11, 10])  # where each DOF sits in q (after the base)
    dof_of_vj = np.array([0, 2, 1, 4, 3])  # the DOF of each joint entry, velocity order
    state, base = RNG.normal(size=m), RNG.normal(size=7)
    q, jq = np.zeros(12), np.zeros(m)
    K.set_configuration(state, base, perm_q, dof_of_vj, q, jq)
    assert np.array_equal(q[:7], base) and np.array_equal(q[perm_q], state)
    assert np.array_equal(jq, state[dof_of_vj])
    x = RNG.normal(size=11)
    v_of_dof = np.array([6, 8, 7, 10, 9])
    lower, upper = -np.ones(m), np.ones(m)
    nxt, e = K.advance(state, x, v_of_dof, dof_of_vj, lower, upper)
    assert np.array_equal(nxt, state + x[v_of_dof])
    v = nxt[dof_of_vj]
    assert e == np.maximum(lower - v, v - upper).max()


def test_the_first_compile_says_so_once_and_the_cache_is_silent(tmp_path):
    import os
    import subprocess
    import sys

    if os.environ.get("BODYMAP_NO_JIT"):
        pytest.skip("kernels run as Python")
    code = ("import numpy as np; from bodymap.control import _kernels as K; "
            "from bodymap.balance import _geometry_kernels as GK; "
            "print(K.limit_excess(-np.ones(2), np.ones(2), np.array([0.0, 1.5]))); "
            "GK.inradius(np.zeros((0, 2)), np.zeros(0))")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
    assert first.stdout.strip() == again.stdout.strip() == "0.5"
    assert first.stderr.count("compiling the QP step's kernels") == 1
    assert again.stderr == ""


def test_cost_term_kernels_gather_and_multiply():
    a, b = RNG.normal(size=9), RNG.normal(size=9)
    idx = np.array([4, 0, 8, 3])
    out = np.zeros(4)
    K.gather_difference(a, b, idx, 0.3, out)
    assert np.array_equal(out, (a[idx] - b[idx]) * 0.3)  # elementwise: to the bit
    K.gather(a, idx, out)
    assert np.array_equal(out, a[idx])
    A, x = RNG.normal(size=(6, 5)), RNG.normal(size=5)
    y = np.full(6, np.nan)
    K.matvec(A, x, y)
    np.testing.assert_allclose(y, A @ x, rtol=0, atol=1e-14)
    K.matvec(A[:, :0], x[:0], y)
    assert np.all(y == 0.0)  # no L2 term: no linear cost
