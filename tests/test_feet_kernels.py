"""The feet's compiled kernels (bodymap.balance._feet_kernels) against the numpy formulas
they replace (random inputs)."""

from __future__ import annotations

import numpy as np

from bodymap.balance import _feet_kernels as FK

RNG = np.random.default_rng(7)


def test_point_drift_and_its_damped_projection():
    n_feet, n = 4, 18
    J = RNG.normal(size=(n_feet, 6, n))
    feet, rows = np.array([0, 2, 3]), np.array([3, 6, 3])
    # drift of point feet, then its damped least-squares projection
    pts = RNG.normal(size=(4, 3))
    anchors = RNG.normal(size=(3, 3))
    E = np.zeros((3, 3))
    worst = FK.point_drift(pts, np.array([0, 2, 3]), anchors, False, E)
    assert np.array_equal(E, pts[[0, 2, 3]] - anchors) and worst == np.abs(E).max()
    FK.point_drift(pts, np.array([0, 2, 3]), anchors, True, E)
    assert not E[:, :2].any() and np.array_equal(E[:, 2], pts[[0, 2, 3], 2] - anchors[:, 2])
    rhs = RNG.normal(size=12)
    out = np.zeros((n_feet, 6))
    FK.drift_projection(J, feet, rows, rhs, 1e-3, out)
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
    worst = FK.point_foot_targets(pts, pf, anchors, False, 0.5, 1e-4, J, pf, pr, 1e-3, E2, b2,
                                 out2)
    assert worst == np.abs(pts[pf] - anchors).max()
    Jp = np.vstack([J[0, :3], J[2, :3], J[3, :3]])
    JJ = Jp @ Jp.T
    want = JJ @ np.linalg.solve(JJ + 1e-3 * np.eye(9), -0.5 * (pts[pf] - anchors).ravel())
    assert np.allclose(out2[pf, :3].ravel(), want, rtol=0, atol=1e-12)
    out3 = np.zeros((n_feet, 6))
    FK.point_foot_targets(pts, pf, pts[pf], False, 0.5, 1e-4, J, pf, pr, 1e-3, E2, b2, out3)
    assert not out3.any()


def test_foot_lift_and_heights_are_the_lowest_points():
    pts = RNG.normal(size=(6, 3))
    starts = np.array([0, 1, 4])  # feet of 1, 3 and 2 contact points
    ground = RNG.normal(size=3)
    lift, touching = np.empty(3), np.empty(3, dtype=bool)
    FK.foot_lift(pts, starts, ground, 0.01, lift, touching)
    low = np.minimum.reduceat(pts[:, 2], starts)
    assert np.array_equal(lift, low - ground) and np.array_equal(touching, lift <= 0.01)
    out = np.empty(3)
    ref = RNG.normal(size=3)
    FK.foot_heights(pts, starts, np.array([True, False, True]), ref, out)
    assert np.array_equal(out, [low[0], ref[1], low[2]])


def test_largest_gap_is_the_max_abs_difference_at_the_indices():
    a, b = RNG.normal(size=8), RNG.normal(size=8)
    idx = np.array([6, 1, 3])
    assert FK.largest_gap(a, b, idx) == np.max(np.abs(a[idx] - b[idx]))
    assert FK.largest_gap(a, b, np.zeros(0, dtype=np.int64)) == -np.inf
    a[3] = np.nan
    assert np.isnan(FK.largest_gap(a, b, idx))


def test_set_clipped_writes_only_the_given_dofs():
    q = np.arange(10.0)
    values = np.array([5.0, -5.0, 0.25, np.nan])
    FK.set_clipped(values, np.array([0, 1, 3]), -np.ones(3), np.ones(3),
                  np.array([9, 8, 7, 6]), q)
    assert q[9] == 1.0 and q[8] == -1.0 and np.isnan(q[6])
    assert np.array_equal(q[:6], np.arange(6.0)) and q[7] == 7.0  # DOF 2 not given


def test_the_plain_python_projection_makes_numbas_blas_calls():
    """Under BODYMAP_NO_JIT the projection's product and solve call scipy's BLAS and LAPACK
    as numba does (numpy's own differ in the last bits, which PyBullet runs amplify)."""
    import os

    import pytest
    from scipy.linalg import blas, lapack

    if os.environ.get("BODYMAP_NO_JIT"):
        pytest.skip("kernels run as Python")
    for _ in range(50):
        k, n = RNG.integers(3, 25), RNG.integers(18, 50)
        A = RNG.normal(size=(k, n))
        G = FK._gram(A)
        assert np.array_equal(G, blas.dgemm(1.0, A.T, A.T, trans_a=True))
        M, b = G + 1e-4 * np.eye(k), RNG.normal(size=k)
        assert np.array_equal(FK._solve(M, b), lapack.dgesv(M, b)[2])
