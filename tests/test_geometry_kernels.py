"""The support geometry's compiled kernels (bodymap.balance._geometry_kernels) against
scipy and the numpy formulas they replace (random inputs)."""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.balance import _geometry_kernels as GK
from bodymap.balance.geometry import SupportPolygon, convex_hull

RNG = np.random.default_rng(7)


def test_hull_distance_and_inradius_against_scipy():
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull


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


def test_support_gives_the_depths_and_the_signed_distance():
    poly = SupportPolygon(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]))
    for q, want in (((0.3, 0.5), 0.3), ((1.5, 0.5), -0.5), ((2.0, 2.0), -np.sqrt(2))):
        depth = np.empty(4)
        dmin, dist = GK.support(poly.vertices, poly.normals, poly.offsets, *q, depth)
        assert np.allclose(depth, poly.offsets - poly.normals @ q, atol=1e-15)
        assert dmin == pytest.approx(depth.min()) and dist == pytest.approx(want)


def test_hull_distance_is_the_support_polygon_of_the_kept_points():
    for k in range(60):
        P = RNG.uniform(-0.3, 0.3, size=(6, 2))
        keep = RNG.uniform(size=6) < 0.6
        if k % 10 == 0:
            keep[:] = False
            keep[k % 6] = True  # one point
        q = RNG.uniform(-0.4, 0.4, size=2)
        got = GK.hull_distance(P, keep, 1e-9, *q)
        if not keep.any():
            assert got == -np.inf
        else:
            assert got == pytest.approx(SupportPolygon(P[keep]).signed_distance(q), abs=1e-15)


def test_a_moved_polygon_and_the_touching_hull_equal_their_parts():
    owner = np.arange(4)  # four point feet
    rows = np.array([0, 1, 2, 3])
    for k in range(40):
        P = np.c_[RNG.uniform(-0.3, 0.3, size=(4, 2)), RNG.uniform(0, 0.03, size=4)]
        poly = SupportPolygon(line_width=0.05 if k % 2 else 0.0)
        stance = rows[: 2 + k % 3]  # a band, a triangle, a quadrilateral
        poly.set_points(P, stance)
        Q = P + RNG.normal(0, 0.003, P.shape)  # the feet slid
        q = RNG.uniform(-0.3, 0.3, size=2)
        GK.polygon_move(Q, stance, poly.index, poly.line_width, poly.vertices, poly.normals,
                        poly.offsets)
        moved = SupportPolygon(line_width=poly.line_width)
        moved.set_points(Q, stance)  # the same hull order (the points slid a little)
        if not np.array_equal(moved.index, poly.index):
            continue
        np.testing.assert_array_equal(poly.vertices, moved.vertices)
        np.testing.assert_array_equal(poly.normals, moved.normals)
        np.testing.assert_array_equal(poly.offsets, moved.offsets)
        if moved.n_edges:  # (a segment without a band has none: no depths)
            dmin, dist = GK.support(poly.vertices, poly.normals, poly.offsets, *q, poly.depth)
            assert dist == pytest.approx(moved.signed_distance(q), abs=1e-15)
            assert dmin == pytest.approx((moved.offsets - moved.normals @ q).min(), abs=1e-15)
        # the margin to the touching feet's hull (kinematic world: held feet only)
        held = np.isin(np.arange(4), stance)
        touch = RNG.uniform(size=4) < 0.7
        for only_held in (False, True):
            keep = touch & (held | (not only_held))
            want = GK.hull_distance(Q, keep, 1e-9, *q)
            assert GK.touching_hull_distance(touch, held, only_held, owner, Q, *q) == want


def test_capacity_is_the_inradius_of_the_support_a_line_only_under_the_com():
    for _ in range(30):
        P = RNG.uniform(-0.3, 0.3, size=(RNG.integers(3, 6), 2))
        r, line = GK.capacity(P, 1e-9, 0.05, 0.0, 0.0)
        assert not line and r == pytest.approx(SupportPolygon(P).inradius(), abs=1e-15)
    a, b = np.array([0.2, 0.15]), np.array([-0.2, -0.15])  # a trot's diagonal
    r, line = GK.capacity(np.array([a, b]), 1e-9, 0.05, 0.0, 0.0)  # the CoM on the line
    assert line and r == pytest.approx(0.05)  # the band's half-width
    r, line = GK.capacity(np.array([a, b]), 1e-9, 0.05, 0.1, -0.1)  # the CoM 0.14 m off it
    assert line and r == 0.0
    assert GK.capacity(np.array([a, b]), 1e-9, 0.0, 0.0, 0.0) == (0.0, True)  # no band
