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


def test_task_targets_follow_their_formulas():
    m, n = 8, 14
    mapped, rest = np.array([0, 2, 3, 5, 7]), np.array([1, 4, 6])
    k = len(mapped)
    state, subgoal, action, hold = (RNG.normal(size=m) for _ in range(4))
    T = RNG.normal(size=(k, m))
    c = RNG.normal(size=k)
    target = RNG.normal(size=m)
    R = np.linalg.qr(RNG.normal(size=(3, 3)))[0]
    sizes = [(K.RELATIVE, k), (K.ABSOLUTE, k), (K.ACTION, k), (K.LEVEL, 3), (K.POSTURE, 3)]
    program = np.array([(code, sum(s for _, s in sizes[:i]), size)
                        for i, (code, size) in enumerate(sizes)], dtype=np.int64)
    total = sum(s for _, s in sizes)
    neg_WJT = RNG.normal(size=(n, total))
    g = 0.7
    for to_target in (False, True):
        t, qx = np.zeros(total), np.zeros(n)
        K.task_targets(program, t, state, subgoal, action, hold, mapped, rest, g, R, T, c,
                       target, to_target, neg_WJT, total, qx)
        d = g * (subgoal - state)
        absolute = g * (target[mapped] - (T @ state + c)) if to_target else T @ d
        level = np.array([g * R[1, 2], -g * R[0, 2]]) @ R[:2]
        want = np.r_[d[mapped], absolute, action[mapped], level, hold[rest] - state[rest]]
        assert np.allclose(t, want, rtol=0, atol=1e-14)
        assert np.array_equal(t[:k], d[mapped])  # elementwise: the same to the bit
        assert np.allclose(qx, neg_WJT @ t, rtol=0, atol=1e-13)
    qx[:] = 1.0
    K.task_targets(program[:1], t, state, subgoal, action, hold, mapped, rest, g, R, T, c,
                   target, False, neg_WJT[:, :0], 0, qx)
    assert np.all(qx == 0.0)  # no L2 term: no linear cost


def test_hull_distance_and_inradius_against_scipy():
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull

    from bodymap.control.balance import SupportPolygon, convex_hull

    for _ in range(40):
        P = RNG.uniform(-0.3, 0.3, size=(RNG.integers(3, 9), 2))
        idx = convex_hull(P)
        assert set(idx) == set(ConvexHull(P).vertices)
        poly = SupportPolygon(P)
        V = poly.vertices
        area = 0.5 * np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
        assert area == pytest.approx(ConvexHull(P).volume)  # counter-clockwise: positive
        # the Chebyshev centre by linear programming: max t, N c + t <= b
        N, b = poly.normals, poly.offsets
        lp = linprog([0, 0, -1], A_ub=np.c_[N, np.ones(len(N))], b_ub=b,
                     bounds=[(None, None)] * 3)
        assert poly.inradius() == pytest.approx(-lp.fun, abs=1e-12)
        # signed distance: inside, the depth to the nearest edge line; outside, minus the
        # distance to the nearest point of the boundary (sampled densely)
        for q in RNG.uniform(-0.5, 0.5, size=(5, 2)):
            d = poly.signed_distance(q)
            edges = np.linspace(0, 1, 2001)[:, None, None]
            pts = (V + edges * (np.roll(V, -1, axis=0) - V)).reshape(-1, 2)
            nearest = np.min(np.hypot(*(pts - q).T))
            if d >= 0:
                assert d == pytest.approx(float(np.min(b - N @ q)))
            assert abs(d) == pytest.approx(nearest, abs=2e-4)


def test_stance_rows_and_the_drift_projection():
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
    # drift of point feet, then its damped least-squares projection
    pts = RNG.normal(size=(4, 3))
    anchors = RNG.normal(size=(3, 3))
    E = np.zeros((3, 3))
    worst = K.point_drift(pts, np.array([0, 2, 3]), anchors, False, E)
    assert np.array_equal(E, pts[[0, 2, 3]] - anchors) and worst == np.abs(E).max()
    K.point_drift(pts, np.array([0, 2, 3]), anchors, True, E)
    assert not E[:, :2].any() and np.array_equal(E[:, 2], pts[[0, 2, 3], 2] - anchors[:, 2])
    rhs = RNG.normal(size=12)
    out = np.zeros((n_feet, 6))
    K.drift_projection(J, feet, rows, rhs, 1e-3, out)
    Js = np.vstack([J[0, :3], J[2], J[3, :3]])
    JJ = Js @ Js.T
    want = JJ @ np.linalg.solve(JJ + 1e-3 * np.eye(12), rhs)
    got = np.r_[out[0, :3], out[2], out[3, :3]]
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    assert not out[1].any() and not out[0, 3:].any()  # only the held rows are written
    # both in one call for held point feet: -gain times the drift, projected; nothing
    # written while the drift is within the deadband
    pf, pr = np.array([0, 2, 3]), np.array([3, 3, 3])
    E2, b2, out2 = np.zeros((3, 3)), np.zeros(9), np.zeros((n_feet, 6))
    worst = K.point_foot_targets(pts, pf, anchors, False, 0.5, 1e-4, J, pf, pr, 1e-3, E2, b2,
                                 out2)
    assert worst == np.abs(pts[pf] - anchors).max()
    Jp = np.vstack([J[0, :3], J[2, :3], J[3, :3]])
    JJ = Jp @ Jp.T
    want = JJ @ np.linalg.solve(JJ + 1e-3 * np.eye(9), -0.5 * (pts[pf] - anchors).ravel())
    assert np.allclose(out2[pf, :3].ravel(), want, rtol=0, atol=1e-12)
    out3 = np.zeros((n_feet, 6))
    K.point_foot_targets(pts, pf, pts[pf], False, 0.5, 1e-4, J, pf, pr, 1e-3, E2, b2, out3)
    assert not out3.any()


def test_foot_measures_support_and_limit_excess():
    pts = RNG.normal(size=(6, 3))
    starts = np.array([0, 1, 4])  # feet of 1, 3 and 2 contact points
    ground = RNG.normal(size=3)
    lift, touching = np.empty(3), np.empty(3, dtype=bool)
    K.foot_lift(pts, starts, ground, 0.01, lift, touching)
    low = np.minimum.reduceat(pts[:, 2], starts)
    assert np.array_equal(lift, low - ground) and np.array_equal(touching, lift <= 0.01)
    out = np.empty(3)
    ref = RNG.normal(size=3)
    K.foot_heights(pts, starts, np.array([True, False, True]), ref, out)
    assert np.array_equal(out, [low[0], ref[1], low[2]])
    from bodymap.control.balance import SupportPolygon

    poly = SupportPolygon(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]))
    for q, want in (((0.3, 0.5), 0.3), ((1.5, 0.5), -0.5), ((2.0, 2.0), -np.sqrt(2))):
        depth = np.empty(4)
        dmin, dist = K.support(poly.vertices, poly.normals, poly.offsets, *q, depth)
        assert np.allclose(depth, poly.offsets - poly.normals @ q, atol=1e-15)
        assert dmin == pytest.approx(depth.min()) and dist == pytest.approx(want)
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


def test_hull_distance_is_the_support_polygon_of_the_kept_points():
    from bodymap.control.balance import SupportPolygon

    for k in range(60):
        P = RNG.uniform(-0.3, 0.3, size=(6, 2))
        keep = RNG.uniform(size=6) < 0.6
        if k % 10 == 0:
            keep[:] = False
            keep[k % 6] = True  # one point
        q = RNG.uniform(-0.4, 0.4, size=2)
        got = K.hull_distance(P, keep, 1e-9, *q)
        if not keep.any():
            assert got == -np.inf
        else:
            assert got == pytest.approx(SupportPolygon(P[keep]).signed_distance(q), abs=1e-15)


def test_feet_support_and_the_touching_hull_equal_their_parts():
    from bodymap.control.balance import SupportPolygon

    starts = np.array([0, 1, 2, 3])  # four point feet
    owner = np.arange(4)
    rows = np.array([0, 1, 2, 3])
    for k in range(40):
        P = np.c_[RNG.uniform(-0.3, 0.3, size=(4, 2)), RNG.uniform(0, 0.03, size=4)]
        ground = np.zeros(4)
        poly = SupportPolygon(line_width=0.05 if k % 2 else 0.0)
        stance = rows[: 2 + k % 3]  # a band, a triangle, a quadrilateral
        poly.set_points(P, stance)
        Q = P + RNG.normal(0, 0.003, P.shape)  # the feet slid
        q = RNG.uniform(-0.3, 0.3, size=2)
        lift, touching = np.empty(4), np.empty(4, dtype=bool)
        dmin, dist = K.feet_support(Q, starts, ground, 0.01, lift, touching, True, stance,
                                    poly.index, poly.line_width, poly.vertices, poly.normals,
                                    poly.offsets, *q, poly.depth)
        assert np.array_equal(lift, Q[:, 2]) and np.array_equal(touching, Q[:, 2] <= 0.01)
        moved = SupportPolygon(line_width=poly.line_width)
        moved.set_points(Q, stance)  # the same hull order (the points slid a little)
        if not np.array_equal(moved.index, poly.index):
            continue
        np.testing.assert_array_equal(poly.vertices, moved.vertices)
        if not moved.n_edges:  # a segment: left to the caller
            assert dmin == -np.inf and np.isnan(dist)
        else:
            assert dist == pytest.approx(moved.signed_distance(q), abs=1e-15)
            assert dmin == pytest.approx((moved.offsets - moved.normals @ q).min(), abs=1e-15)
        # the margin to the touching feet's hull (kinematic world: held feet only)
        held = np.isin(np.arange(4), stance)
        touch = RNG.uniform(size=4) < 0.7
        for only_held in (False, True):
            keep = touch & (held | (not only_held))
            want = K.hull_distance(Q, keep, 1e-9, *q)
            assert K.touching_hull_distance(touch, held, only_held, owner, Q, *q) == want


def test_capacity_is_the_inradius_of_the_support_a_line_only_under_the_com():
    from bodymap.control.balance import SupportPolygon

    for _ in range(30):
        P = RNG.uniform(-0.3, 0.3, size=(RNG.integers(3, 6), 2))
        r, line = K.capacity(P, 1e-9, 0.05, 0.0, 0.0)
        assert not line and r == pytest.approx(SupportPolygon(P).inradius(), abs=1e-15)
    a, b = np.array([0.2, 0.15]), np.array([-0.2, -0.15])  # a trot's diagonal
    r, line = K.capacity(np.array([a, b]), 1e-9, 0.05, 0.0, 0.0)  # the CoM on the line
    assert line and r == pytest.approx(0.05)  # the band's half-width
    r, line = K.capacity(np.array([a, b]), 1e-9, 0.05, 0.1, -0.1)  # the CoM 0.14 m off it
    assert line and r == 0.0
    assert K.capacity(np.array([a, b]), 1e-9, 0.0, 0.0, 0.0) == (0.0, True)  # no band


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


def test_largest_gap_is_the_max_abs_difference_at_the_indices():
    a, b = RNG.normal(size=8), RNG.normal(size=8)
    idx = np.array([6, 1, 3])
    assert K.largest_gap(a, b, idx) == np.max(np.abs(a[idx] - b[idx]))
    assert K.largest_gap(a, b, np.zeros(0, dtype=np.int64)) == -np.inf
    a[3] = np.nan
    assert np.isnan(K.largest_gap(a, b, idx))


def test_set_clipped_writes_only_the_given_dofs():
    q = np.arange(10.0)
    values = np.array([5.0, -5.0, 0.25, np.nan])
    K.set_clipped(values, np.array([0, 1, 3]), -np.ones(3), np.ones(3),
                  np.array([9, 8, 7, 6]), q)
    assert q[9] == 1.0 and q[8] == -1.0 and np.isnan(q[6])
    assert np.array_equal(q[:6], np.arange(6.0)) and q[7] == 7.0  # DOF 2 not given


def test_the_first_compile_says_so_once_and_the_cache_is_silent(tmp_path):
    import os
    import subprocess
    import sys

    if os.environ.get("BODYMAP_NO_JIT"):
        pytest.skip("kernels run as Python")
    code = ("import numpy as np; from bodymap.control import _kernels as K; "
            "print(K.limit_excess(-np.ones(2), np.ones(2), np.array([0.0, 1.5])))")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
    assert first.stdout.strip() == again.stdout.strip() == "0.5"
    assert first.stderr.count("compiling the QP step's kernels") == 1
    assert again.stderr == ""
