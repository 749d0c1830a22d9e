"""Balance: support-polygon geometry by hand, contact points from URDF shapes, and free-standing
rigs in PyBullet that lift a foot while imitating (bodymap.balance_scenarios).

The PyBullet runs (quadruped, a1, flat-soled humanoid; ~2-5 s each) check what the balance
constraint is for: with balance on the rig shifts its weight first, lifts the foot, puts it
down and never tips (base tilt under 10 degrees, the CoM never outside the polygon of the
feet on the ground); the same run with balance off tips over or leaves the polygon.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodymap.balance.contacts import foot_contact_candidates
from bodymap.balance.gait import STANCE, SWING, UNLOADING
from bodymap.balance.geometry import (
    SupportPolygon,
    convex_hull,
    signed_distance,
)
from bodymap.balance.options import BalanceOptions
from bodymap.balance_scenarios import (
    BALANCE_SCENARIOS,
    run_balance,
)
from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import QPController
from bodymap.errors import ShapeError

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


# ---------------------------------------------------------------------------- geometry
def test_hull_is_counter_clockwise_and_drops_inner_and_collinear_points():
    pts = np.array([[1, 1], [0, 0], [0.5, 0.5], [1, 0], [0.5, 0], [0, 1]], dtype=float)
    h = convex_hull(pts)
    V = pts[h]
    assert len(h) == 4 and set(map(tuple, V)) == set(map(tuple, SQUARE))
    area = 0.5 * np.sum(V[:, 0] * np.roll(V[:, 1], -1) - V[:, 1] * np.roll(V[:, 0], -1))
    assert area == pytest.approx(1.0)  # positive: counter-clockwise
    assert len(convex_hull(np.array([[0, 0], [1, 1], [2, 2.0]]))) == 2  # a segment
    assert len(convex_hull(np.array([[3, 3], [3, 3.0]]))) == 1


def test_signed_distance_by_hand():
    poly = SupportPolygon(SQUARE)
    assert poly.signed_distance([0.5, 0.5]) == pytest.approx(0.5)
    assert poly.signed_distance([0.9, 0.5]) == pytest.approx(0.1)
    assert poly.signed_distance([1.5, 0.5]) == pytest.approx(-0.5)
    assert poly.signed_distance([2.0, 2.0]) == pytest.approx(-math.sqrt(2))  # to the corner
    assert signed_distance([0.5, 1.0], np.array([[0, 0], [1, 0.0]])) == pytest.approx(-1.0)
    assert poly.area() == pytest.approx(1.0)
    assert poly.inradius() == pytest.approx(0.5)
    tri = SupportPolygon(np.array([[0, 0], [3, 0], [0, 4.0]]))
    assert tri.inradius() == pytest.approx(1.0)  # 3-4-5 triangle: area / semi-perimeter
    N, b = tri.normals, tri.offsets
    assert np.all(N @ np.array([0.5, 0.5]) <= b)
    np.testing.assert_allclose(np.hypot(N[:, 0], N[:, 1]), 1.0)


def test_moved_points_keep_the_hull_order():
    poly = SupportPolygon(SQUARE)
    poly.move_points(SQUARE + [0.1, -0.2])
    assert poly.signed_distance([0.6, 0.3]) == pytest.approx(0.5)


@pytest.mark.parametrize("line_width", [0.0, 0.05])
def test_moving_rows_of_points_in_place_equals_a_new_polygon(line_width):
    rng = np.random.default_rng(3)
    P = rng.uniform(-1, 1, (7, 3))
    for rows in (np.array([6, 0, 2, 4, 1]), np.array([5, 2])):  # a polygon, a band
        poly = SupportPolygon(P[rows, :2], line_width=line_width)
        of_rows = SupportPolygon(line_width=line_width)
        of_rows.set_points(P, rows)  # the rows of a (K, 3) array: the same polygon
        for a in ("index", "vertices", "normals", "offsets"):
            np.testing.assert_array_equal(getattr(of_rows, a), getattr(poly, a))
        arrays = (poly.vertices, poly.normals, poly.offsets)
        Q = P + rng.normal(0, 0.01, P.shape)  # slid a little: the hull order holds
        poly.move_points(Q, rows)
        fresh = SupportPolygon(P[rows, :2], line_width=line_width)
        fresh.move_points(Q[rows, :2])
        assert all(a is b for a, b in zip(arrays, (poly.vertices, poly.normals, poly.offsets)))
        # the same numbers as the polygon set up from the moved points in the same order
        V = Q[rows][poly.index, :2]
        if len(rows) == 2 and line_width:
            d = (V[1] - V[0]) / np.linalg.norm(V[1] - V[0])
            n = np.array([-d[1], d[0]]) * line_width
            u = d * line_width
            V = np.array([V[0] - u - n, V[1] + u - n, V[1] + u + n, V[0] - u + n])
        np.testing.assert_allclose(poly.vertices, V, atol=1e-15)
        np.testing.assert_array_equal(poly.vertices, fresh.vertices)
        np.testing.assert_array_equal(poly.normals, fresh.normals)
        if len(poly.normals):
            inside = V.mean(0)
            assert np.all(poly.normals @ inside <= poly.offsets)
    with pytest.raises(ShapeError, match="3 points; the polygon was set up with 2"):
        poly.move_points(P, np.array([0, 1, 2]))
    with pytest.raises(ShapeError, match=r"rows \[5, 9\] go outside the 7 points"):
        poly.move_points(P, np.array([5, 9]))  # (the kernel would read past the array)
    with pytest.raises(ShapeError, match="outside the 3 points"):
        poly.move_points(P[:3], rows)  # the rows of set-up, fewer points than they need
    with pytest.raises(ShapeError, match="integer indices"):
        poly.set_points(P, np.array([True, False]))
    poly.move_points(Q[rows, :2])  # without rows: the points of set-up in their order
    np.testing.assert_array_equal(poly.vertices, fresh.vertices)


def _humanoid_urdf():
    from bodymap.bodies import get_body
    from bodymap.sim.urdf_file import urdf_for

    return urdf_for(get_body("humanoid"))


def test_contact_candidates_from_urdf_shapes():
    # the humanoid's toe segment (a sole): a box, eight corners, none reaching below
    pts, reach = foot_contact_candidates(_humanoid_urdf(), "LFt")
    assert pts.shape == (8, 3) and np.all(reach == 0)
    assert pts[:, 0].min() == pytest.approx(0.0) and pts[:, 0].max() == pytest.approx(0.2)
    from bodymap.robot import pybullet_data_path

    # the a1's toe: a sphere (its centre, reaching one radius below)
    pts, reach = foot_contact_candidates(pybullet_data_path("a1/a1.urdf"), "FR_toe")
    assert pts.shape == (1, 3) and reach[0] > 0


def test_feet_are_rigid_bodies_and_chosen_in_the_standing_pose():
    from bodymap.bodies import get_body

    h = get_body("humanoid")
    ctl = QPController(_humanoid_urdf(), h.dof_names, floating_base=True,
                       absolute_model=h)
    ctl.reset(h.dof_names, np.zeros(h.n_dofs), dt=0.05, start=h.rest_state())
    ctl.command(h.rest_state(), h.rest_state(), np.zeros(h.n_dofs))
    assert ctl.feet == (("LFt", "LHl"), ("RFt", "RHl"))  # toe and heel: one foot
    assert all(f.rows == 6 for f in ctl.balance_step.feet)  # flat feet: position and orientation held
    assert ctl.info["com_margin"] > 0.02
    assert ctl.balance_step.polygon.area() == pytest.approx(0.26 * (0.18 + 0.09), rel=1e-6)


# ---------------------------------------------------------------------------- PyBullet runs
@pytest.fixture(scope="module")
def runs():
    return {}


def _run(runs, name, balance):
    key = (name, balance)
    if key not in runs:
        runs[key] = run_balance(name, balance=balance)
    return runs[key]


@pytest.mark.parametrize("name", list(BALANCE_SCENARIOS))
def test_with_balance_the_rig_shifts_its_weight_lifts_the_foot_and_stands(runs, name):
    res = _run(runs, name, True)
    m = res.summary["balance"]
    assert res.summary["converged"]
    assert m["max_tilt_deg"] < 10.0
    assert m["min_com_margin_m"] >= 0.0
    assert m["max_foot_lift_m"] > 0.03
    a = res.arrays
    phases = a["foot_phase"][1:]
    lifted = BALANCE_SCENARIOS[name].lifted_foot
    i = next(k for k, links in enumerate(_feet_of(res)) if lifted in links)
    seen = [int(p) for p in phases[:, i]]
    # stance, then unloading (weight shifted, foot still down), then swing, then stance
    first = {ph: seen.index(ph) for ph in (UNLOADING, SWING)}
    assert seen[0] == STANCE and first[UNLOADING] < first[SWING]
    assert seen[-1] == STANCE
    # the foot leaves the ground only once the CoM is inside the smaller polygon
    k = first[SWING]
    assert a["support_margin"][k] >= 0.0
    assert np.all(a["foot_lift"][1:first[UNLOADING], i] < 0.01)
    assert np.all(a["qp_status"][1:] >= 0)


def _feet_of(res):
    return [tuple(f.split("+")) for f in res.summary["controller"]["feet"]]


@pytest.mark.parametrize("name", list(BALANCE_SCENARIOS))
def test_without_balance_the_same_run_tips_or_leaves_the_polygon(runs, name):
    m = _run(runs, name, False).summary["balance"]
    assert m["max_tilt_deg"] >= 10.0 or m["min_com_margin_m"] < 0.0


def test_balance_logic_in_the_kinematic_world():
    res = run_balance("quadruped-arm-leg", world="kinematic")
    m = res.summary["balance"]
    assert res.summary["converged"]
    assert m["min_com_margin_m"] >= 0.02 - 1e-6  # the margin, exactly (no physics)
    assert m["max_foot_lift_m"] > 0.05
    assert "base_position" in res.arrays  # the controller's own base is the record


# ---------------------------------------------------------------------------- line supports
def test_a_line_support_stands_for_a_band_of_its_width():
    a, b = np.array([0.0, 0.0]), np.array([3.0, 4.0])  # length 5, along u = (0.6, 0.8)
    u, n = np.array([0.6, 0.8]), np.array([-0.8, 0.6])
    bare = SupportPolygon(np.array([a, b]))
    assert bare.n_edges == 0 and bare.inradius() == 0.0  # statics: a line holds nothing
    band = SupportPolygon(np.array([a, b]), line_width=0.1)
    assert band.n_edges == 4 and band.area() == pytest.approx(0.2 * 5.2)
    assert band.inradius() == pytest.approx(0.1)
    mid = 0.5 * (a + b)
    assert band.signed_distance(mid) == pytest.approx(0.1)
    assert band.signed_distance(mid + 0.04 * n) == pytest.approx(0.06)
    assert band.signed_distance(mid - 0.15 * n) == pytest.approx(-0.05)
    assert band.signed_distance(b + 0.05 * u) == pytest.approx(0.05)  # the ends reach w on
    assert band.signed_distance(b + 0.3 * u) == pytest.approx(-0.2)


def _diagonal_lift(**options):
    """The a1 in the kinematic world: the human's right arm raised forward flexes the
    front-right and rear-left calves together (a trot's diagonal pair)."""
    from bodymap.balance_scenarios import A1_STAND, DT
    from bodymap.bodies import get_body
    from bodymap.correspondence import Correspondence
    from bodymap.motion.scripted import keyframe_demonstration
    from bodymap.robot import Robot, pybullet_data_path
    from bodymap.run.session import run_imitation
    from bodymap.sim.kinematic import KinematicWorld

    h = get_body("humanoid")
    path = pybullet_data_path("a1/a1.urdf")
    a1 = Robot.from_urdf(path, floating_base=True)
    c = Correspondence.from_weights(h, a1, {("RS.theta", "FR_lower_joint"): -0.45,
                                            ("RS.theta", "RL_lower_joint"): -0.45})
    C = Correspondence(c.matrix, c.rows, c.columns, c.demonstrator, c.imitator, "diagonal",
                       offset=A1_STAND)
    demo = keyframe_demonstration(h, [(0.0, {}), (0.5, {}), (2.5, {"RS.theta": 90}),
                                      (4.0, {"RS.theta": 90}), (6.0, {"RS.theta": 0}),
                                      (7.0, {})], dt=DT)
    ctl = QPController(path, a1.dof_names, QPOptions(rate_limit=0.02),
                       BalanceOptions(**options), floating_base=True, absolute_model=a1)
    res = run_imitation(demo, C, a1, ctl, KinematicWorld(a1.lower, a1.upper, DT),
                        start=A1_STAND, fk="rigid", max_steps=400)
    feet = [f.split("+")[0] for f in res.summary["controller"]["feet"]]
    return res, a1, {name[:2]: k for k, name in enumerate(feet)}


def test_diagonal_feet_swing_together_over_the_line_between_the_other_two():
    import pinocchio as pin

    from bodymap.balance_scenarios import A1_STAND

    res, a1, foot = _diagonal_lift()
    a = res.arrays
    fr, rl = a["foot_phase"][1:, foot["FR"]], a["foot_phase"][1:, foot["RL"]]  # row 0: no step
    both = (fr == SWING) & (rl == SWING)
    assert both.sum() > 20  # up together, for a second or more
    assert np.flatnonzero(fr == SWING)[0] == np.flatnonzero(rl == SWING)[0]
    assert a["foot_lift"][1:][both][:, [foot["FR"], foot["RL"]]].min() > 0.0
    assert np.nanmax(a["foot_lift"][:, foot["FR"]]) > 0.03
    # the stance feet (FL, RR) where they stood (the kinematic world holds them): the CoM
    # stays within line_margin (0.03 m) of the line between them while the others swing
    data = a1.model.createData()
    pin.framesForwardKinematics(a1.model, data, a1.to_q(A1_STAND, np.r_[0, 0, 0, 0, 0, 0, 1.0]))
    p = [data.oMf[a1.frame_id(f"{leg}_toe")].translation[:2] for leg in ("FL", "RR")]
    d = p[1] - p[0]
    n = np.array([-d[1], d[0]]) / np.hypot(*d)
    off = np.abs((a["com_xy"][1:][both] - p[0]) @ n)
    assert off.max() <= 0.03 + 1e-6
    assert res.summary["converged"] and np.all(a["qp_status"][1:] >= 0)


def test_without_line_support_only_one_of_the_diagonal_feet_lifts():
    res, _, foot = _diagonal_lift(line_margin=0.0)
    a = res.arrays
    fr, rl = a["foot_phase"][1:, foot["FR"]], a["foot_phase"][1:, foot["RL"]]  # row 0: no step
    assert not np.any((fr == SWING) & (rl == SWING))
    assert np.any(fr == SWING) or np.any(rl == SWING)


def _shoved_diagonal(shove: float) -> list[tuple[int, int]]:
    """FR and RL of the a1 (PyBullet) wanted up throughout; at step 8 a sideways shove on
    the trunk; then the subgoal lets them down (step 50) and lifts them again (step 80).
    The (FR, RL) phases of every step."""
    import pybullet as p

    from bodymap.balance_scenarios import A1_STAND, DT
    from bodymap.robot import Robot, pybullet_data_path
    from bodymap.sim.rig import PyBulletRig

    path = pybullet_data_path("a1/a1.urdf")
    a1 = Robot.from_urdf(path, floating_base=True)
    names = list(a1.dof_names)
    up = A1_STAND.copy()
    for leg in ("FR", "RL"):  # calves folded: both feet wanted up
        up[names.index(f"{leg}_lower_joint")] = -2.2
    eps = np.zeros(len(names))
    eps[[names.index("FR_lower_joint"), names.index("RL_lower_joint")]] = 1.0
    ctl = QPController(path, a1.dof_names, QPOptions(rate_limit=0.02), floating_base=True,
                       absolute_model=a1)
    zero = np.zeros(len(names))
    phases = []
    with PyBulletRig(path, a1.dof_names, fixed_base=False, control_dt=DT,
                     rest_state=A1_STAND) as rig:
        s = rig.reset(A1_STAND).state
        ctl.reset(a1.dof_names, eps, dt=DT, physics=True, start=A1_STAND)
        fr, rl = ctl.foot_index("FR_toe"), ctl.foot_index("RL_toe")
        for k in range(130):
            goal = A1_STAND if 50 <= k < 80 else up
            cmd = ctl.command(s, goal, zero, base=rig.base)
            phases.append((int(ctl.info["foot_phase"][fr]), int(ctl.info["foot_phase"][rl])))
            if k == 8 and shove:  # on the trunk, sideways, for one physics substep
                p.applyExternalForce(rig.world.robot_id, -1, (0.0, shove, 0.0), (0.0, 0.0, 0.0),
                                     p.LINK_FRAME, physicsClientId=rig.world.client_id)
            s = rig.apply(cmd).state
    return phases


def test_feet_in_the_air_are_put_down_when_the_com_leaves_the_support():
    up, down = (SWING, SWING), (STANCE, STANCE)
    calm = _shoved_diagonal(0.0)
    shoved = _shoved_diagonal(3000.0)
    assert calm[:8] == shoved[:8] and calm[8] == up  # the same run up to the shove
    assert all(ph == up for ph in calm[8:15])  # unshoved, the pair stays up a while
    landed = next(k for k in range(9, 50) if shoved[k] == down)
    assert landed <= 14  # shoved: put down together within a few steps
    assert all(ph == down for ph in shoved[landed:50])  # wanted up, but kept down
    assert up in shoved[80:]  # let down, then wanted again: up they go
