"""The dynamic balance rows (bodymap.control.zmp): the inverted pendulum's ZMP, the capture
point, the vertical acceleration and the yaw moment, each checked by hand on a point mass
whose step variables are its own displacement (x = d, J = I), and the option in a run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodymap.balance.geometry import SupportPolygon
from bodymap.balance.options import BalanceOptions
from bodymap.control.constraints import StepKinematics
from bodymap.control.zmp import GRAVITY, CoMHistory, JointAccelBox, ZMPRows, zmp_point
from bodymap.errors import ConfigError

SQUARE = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
DT, H, MARGIN = 0.02, 0.8, 0.02


def point_mass(v0=(0.3, -0.1, 0.05), L0=(0.0, 0.0, 0.0), mass=2.0, AL=None):
    """A point mass at (0.03, 0.01, H) over SQUARE: x = its displacement (3,)."""
    hist = CoMHistory(DT, 0.0)
    com = np.array([0.03, 0.01, H])
    hist.update(com)
    hist.advance(np.asarray(v0) * DT, np.asarray(L0, dtype=float))  # the last step's motion
    hist.polygon = SupportPolygon(SQUARE)
    hist.mass = mass
    hist.angular_map = np.zeros((3, 3)) if AL is None else np.asarray(AL, dtype=float)
    ctx = StepKinematics(3, np.zeros(0), com=com, com_jacobian=np.eye(3), margin=MARGIN)
    return hist, ctx


def test_history_holds_the_last_step_and_the_height():
    hist, _ = point_mass()
    np.testing.assert_allclose(hist.velocity, [0.3, -0.1, 0.05], atol=1e-12)
    assert hist.height == pytest.approx(H)


def test_zmp_rows_are_the_pendulum_by_hand():
    hist, ctx = point_mass()
    rows = ZMPRows(4, hist, accel_z=2.0, yaw_moment=0.05)
    G, h = rows.compute_qp_inequalities(ctx)
    assert G.shape == (12, 3)
    poly, c, v0 = hist.polygon, ctx.com, hist.velocity
    w = math.sqrt(GRAVITY / H)
    rng = np.random.default_rng(0)
    for d in rng.uniform(-0.01, 0.01, (20, 3)):
        a = (d / DT - v0) / DT  # the step's acceleration
        p = c[:2] + d[:2] - H / GRAVITY * a[:2]  # the pendulum's ZMP after the step
        xi = c[:2] + d[:2] + d[:2] / DT / w  # the capture point after the step
        lhs = G @ d - h  # <= 0 where the row holds
        # each edge's row: N p <= b - margin, N xi <= b - margin (rows scaled to unit size)
        kk = H / (GRAVITY * DT**2)
        assert rows.zmp_scale == pytest.approx(kk - 1)
        assert rows.capture_scale == pytest.approx(1 + 1 / (w * DT))
        np.testing.assert_allclose(lhs[:4] * rows.zmp_scale,
                                   poly.normals @ p - poly.offsets + MARGIN, atol=1e-9)
        np.testing.assert_allclose(lhs[4:8] * rows.capture_scale,
                                   poly.normals @ xi - poly.offsets + MARGIN, atol=1e-9)
        # |a_z| <= 2 m/s^2, and no angular momentum: the yaw rows are 0 <= bound
        np.testing.assert_allclose(lhs[8:10], [(a[2] - 2.0) * DT**2, (-a[2] - 2.0) * DT**2],
                                   atol=1e-12)
        np.testing.assert_allclose(lhs[10:], -0.05 * 2.0 * GRAVITY * DT**2, atol=1e-12)
    # the point the controller records is the same ZMP
    d = np.array([0.001, -0.002, 0.0])
    a = (d / DT - v0) / DT
    np.testing.assert_allclose(zmp_point(c + d, a, H), c[:2] + d[:2] - H / GRAVITY * a[:2])


def test_angular_momentum_moves_the_zmp_and_is_bounded_in_yaw():
    # A_L maps the displacement to angular momentum: L = A_L d / dt
    AL = np.array([[0.0, 5.0, 0.0], [-3.0, 0.0, 0.0], [1.0, 2.0, 0.0]])
    L0 = np.array([0.2, -0.1, 0.05])
    hist, ctx = point_mass(L0=L0, AL=AL)
    rows = ZMPRows(4, hist, accel_z=2.0, yaw_moment=0.05)
    G, h = rows.compute_qp_inequalities(ctx)
    mg = hist.mass * GRAVITY
    d = np.array([0.002, 0.001, -0.001])
    a = (d / DT - hist.velocity) / DT
    Ld = (AL @ d / DT - L0) / DT
    p = ctx.com[:2] + d[:2] - H / GRAVITY * a[:2] + np.array([-Ld[1], Ld[0]]) / mg
    lhs = G @ d - h
    poly = hist.polygon
    np.testing.assert_allclose(lhs[:4] * rows.zmp_scale,
                               poly.normals @ p - poly.offsets + MARGIN, atol=1e-9)
    np.testing.assert_allclose(lhs[10:], np.array([Ld[2], -Ld[2]]) * DT**2
                               - 0.05 * mg * DT**2, atol=1e-12)


def test_unused_edges_are_disabled():
    hist, ctx = point_mass()
    tri = np.array([[-0.1, -0.1], [0.1, -0.1], [0.0, 0.1]])
    hist.polygon = SupportPolygon(tri)
    G, h = ZMPRows(4, hist, 2.0, 0.05).compute_qp_inequalities(ctx)
    assert np.all(np.isinf(h[[3, 7]])) and not np.any(G[[3, 7]])
    assert np.all(np.isfinite(h[[0, 1, 2, 4, 5, 6]]))


def test_joint_acceleration_box_keeps_the_limits_first():
    acc = JointAccelBox(np.array([10.0, 10.0]), 0.1)  # 0.1 rad/step^2
    acc.advance(np.array([0.05, -0.3]))  # moved by (0.05, -0.3) in the last step
    lb, ub = np.array([-1.0, 0.1]), np.array([1.0, 1.0])  # joint 2 must move up
    acc.clamp(lb, ub)
    np.testing.assert_allclose(lb, [-0.05, 0.1])
    np.testing.assert_allclose(ub, [0.15, 0.1])  # the limit's box wins where they miss


def test_options_check_the_model():
    assert BalanceOptions().model == "static"
    with pytest.raises(ConfigError, match="model='lip'"):
        BalanceOptions(model="lip")
    with pytest.raises(ConfigError, match="yaw_moment"):
        BalanceOptions(model="zmp", yaw_moment=0.0)


@pytest.fixture(scope="module")
def zmp_walk():
    import pybullet_data

    from bodymap.retarget import retarget
    from bodymap.run.options import RunOptions, WorldOptions

    walk = f"{pybullet_data.getDataPath()}/data/motions/humanoid3d_walk.txt"
    opt = RunOptions(WorldOptions("kinematic", free_base=True), "qp",
                     BalanceOptions(enabled=True, model="zmp"))
    return retarget(walk, "a1", options=opt, figures=False)


def test_a_zmp_run_keeps_and_records_the_zmp_in_the_support(zmp_walk):
    a = zmp_walk.run.arrays
    z, slack = a["zmp_margin"][1:], a["qp_slack"][1:]
    assert np.all(np.isfinite(z))
    # where no soft row gave way, every ZMP row held: the planned ZMP is the margin inside
    held = slack < 1e-9
    assert held.mean() > 0.5
    assert np.all(z[held] >= BalanceOptions().margin - 1e-6)
    assert zmp_walk.summary["controller"]["balance_model"] == "zmp"
    pred = zmp_walk.summary["retarget"]["prediction"]
    assert pred["min_zmp_margin_m"] == pytest.approx(float(z.min()))
    assert pred["would_stand"] == (pred["steps_zmp_outside"] == 0
                                   and not zmp_walk.summary["retarget"]["balance"]["fell"]
                                   and zmp_walk.summary["retarget"]["balance"]["max_tilt_deg"]
                                   <= 30.0)
