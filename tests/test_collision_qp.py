"""Self-collision and ground constraints in the QP: their rows against finite differences,
and retargets onto the G1 and the Go2 that keep the links apart and above the ground
(checked with CollisionModel, independently of the constraints)."""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.cli import build_parser, options_from_args
from bodymap.collision import CollisionModel
from bodymap.control.collision_step import CollisionStep
from bodymap.control.constraints import StepKinematics
from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import QPController
from bodymap.control.step_kinematics import RigKinematics
from bodymap.errors import ConfigError
from bodymap.retarget import Retargeter
from bodymap.retarget.motion import shipped_clips
from bodymap.robot import Robot
from bodymap.robots import load_imitator
from bodymap.run.options import ControllerOptions, RunOptions, WorldOptions

MARGIN = QPOptions().collision_margin


@functools.cache
def _checker(name: str) -> tuple[object, CollisionModel]:
    im = load_imitator(name)
    return im, CollisionModel(im.model, im.standing)


def _retarget(name: str, clip: str, *, balance: bool = True, **qp: object) -> object:
    opt = RunOptions(WorldOptions(free_base=True), ControllerOptions("qp", **qp),
                     BalanceOptions(enabled=balance), allow_limit_targets=True)
    return Retargeter(name, options=opt).run(shipped_clips()[f"humanoid3d_{clip}.txt"])


def _configurations(im: object, run: object) -> list[np.ndarray]:
    base = run.base[:, [0, 1, 2, 4, 5, 6, 3]]  # wxyz -> xyzw
    return [im.model.to_q(s, b) for s, b in zip(run.joints, base)]


# ---------------------------------------------------------------------------- rows
def test_rows_are_the_first_order_change_of_distances_and_heights() -> None:
    im = load_imitator("g1")
    robot = Robot.from_urdf(im.urdf, floating_base=True)
    kin = RigKinematics(robot.model, robot._pin_ids, True)
    step = CollisionStep(robot, self_collision=True, ground=True, margin=MARGIN,
                         clearance=0.0)
    step.start(im.standing)
    s = robot.state({"left_hip_roll_joint": -0.2, "right_hip_roll_joint": 0.2,
                     "left_shoulder_roll_joint": -0.3, "left_elbow_joint": 0.3},
                    base=im.standing)
    base = np.array([0.0, 0.0, 0.75, 0.0, 0.05, 0.0, 1.0])
    base[3:] /= np.linalg.norm(base[3:])
    ctx = StepKinematics(robot.nv, np.zeros(robot.n_dofs))
    kin.compute(ctx, s, base)
    step.compute(ctx, kin, s)
    d0 = step.last_distances
    points, joints = step.last_lowest
    assert len(d0.distance) == step.pair_rows and len(joints) > 4
    assert np.all(np.isinf(ctx.collision_h[len(d0.distance):]))
    G, Gg = ctx.collision_G.copy(), ctx.ground_G.copy()
    shapes = {ln: step.model.geometry.link.count(ln) for ln in step.model.links}
    smooth = np.array([d > 1e-3 and shapes[a] == shapes[b] == 1
                       for (a, b), d in zip(d0.pairs, d0.distance)])
    assert smooth.sum() >= 5
    # every row is n^T (J_b(p_b) - J_a(p_a)), negated, with Pinocchio's own point Jacobians
    for r in range(len(d0.distance)):
        row = np.zeros(robot.nv)
        for j, p, sign in ((d0.joint_b[r], d0.point_b[r], 1), (d0.joint_a[r], d0.point_a[r], -1)):
            Jj = pin.getJointJacobian(robot.model, kin.data, int(j), pin.LOCAL_WORLD_ALIGNED)
            arm = p - kin.data.oMi[int(j)].translation
            row += sign * d0.normal[r] @ (Jj[:3] - pin.skew(arm) @ Jj[3:])
        np.testing.assert_allclose(G[r], -row, atol=1e-12)
    rng = np.random.default_rng(0)
    eps = 1e-4  # (GJK's tolerance is 1e-6: central differences well above it)
    q0 = kin.q.copy()
    local = [kin.data.oMi[int(j)].actInv(p) for j, p in zip(joints, points)]
    data = robot.model.createData()
    for _ in range(3):
        x = rng.normal(size=robot.nv)
        x /= np.linalg.norm(x)
        dd, zz = [], []
        for sign in (1, -1):
            q1 = pin.integrate(robot.model, q0, sign * eps * x)
            dd.append(step.model.distances(q1).distance[d0.index])
            pin.forwardKinematics(robot.model, data, q1)
            zz.append(np.array([data.oMi[int(j)].act(p)[2] for j, p in zip(joints, local)]))
        rate = (dd[0] - dd[1]) / (2 * eps)
        # smooth pairs only: apart, one shape each (a link pair's minimum over several shape
        # pairs, or EPA's depth inside, has kinks); GJK's tolerance leaves ~1e-2 of noise
        np.testing.assert_allclose(rate[smooth], (-G[:len(rate)] @ x)[smooth], atol=1e-2)
        np.testing.assert_allclose((zz[0] - zz[1]) / (2 * eps), -Gg[:len(joints)] @ x,
                                   atol=1e-6)
    np.testing.assert_allclose(ctx.collision_h[:len(d0.distance)], d0.distance - MARGIN)
    np.testing.assert_allclose(ctx.ground_h[:len(joints)], points[:, 2])


def test_options_are_checked() -> None:
    with pytest.raises(ConfigError, match="collision_margin"):
        QPOptions(collision_margin=-0.01)
    with pytest.raises(ConfigError, match="--ground"):
        ControllerOptions("paper", ground=True)
    im = load_imitator("panda")
    with pytest.raises(ConfigError, match="free-standing"):
        QPController(im.urdf, im.model.dof_names, QPOptions(ground=True))
    args = build_parser().parse_args([
        "retarget", "clip.txt", "--robot", "g1", "--out", "o", "--controller", "qp",
        "--self-collision", "--collision-margin", "0.01", "--ground"])
    c = options_from_args(args).run.controller
    assert (c.self_collision, c.collision_margin, c.ground) == (True, 0.01, True)
    assert QPOptions(**{k: v for k, v in c.qp_given().items()}).ground is True
    plain = options_from_args(build_parser().parse_args(
        ["retarget", "clip.txt", "--robot", "g1", "--out", "o", "--controller", "qp"]))
    assert plain.run.controller == ControllerOptions("qp")  # off unless asked for


# ---------------------------------------------------------------------------- retargets
def test_self_collision_keeps_the_g1_punch_apart() -> None:
    im, cm = _checker("g1")
    free = _retarget("g1", "punch")
    closest = min(cm.distances(q).closest()[1] for q in _configurations(im, free))
    assert closest < -MARGIN  # the punch drives a hand into the torso without the rows
    kept = _retarget("g1", "punch", self_collision=True)
    qs = _configurations(im, kept)
    assert len(qs) == kept.summary["steps"] + 1  # every step
    closest = min(cm.distances(q).closest()[1] for q in qs)
    assert closest >= -MARGIN / 2
    assert im.model.within_limits(kept.joints, 1e-9)


@pytest.mark.parametrize("name", ["g1", "go2"])
@pytest.mark.parametrize("clip", ["walk", "backflip", "cartwheel", "roll"])
def test_ground_keeps_every_link_above_it(name: str, clip: str) -> None:
    im, cm = _checker(name)
    run = _retarget(name, clip, ground=True)
    qs = _configurations(im, run)
    lowest = min(cm.lowest_points(q).z.min() for q in qs)
    assert lowest >= -0.005
    assert im.model.within_limits(run.joints, 1e-9)


@pytest.mark.parametrize("name, clip, balance", [("go2", "backflip", True),
                                                 ("g1", "backflip", False)])
def test_ground_on_clips_that_go_through_it(name: str, clip: str, balance: bool) -> None:
    im, cm = _checker(name)
    through = _retarget(name, clip, balance=balance)
    assert min(cm.lowest_points(q).z.min() for q in _configurations(im, through)) < -0.01
    kept = _retarget(name, clip, balance=balance, ground=True)
    assert min(cm.lowest_points(q).z.min() for q in _configurations(im, kept)) >= -0.005
