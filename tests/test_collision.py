"""bodymap.collision on real URDFs (G1 and Go2 from example-robot-data, the a1 from
pybullet_data), checked against coal called directly and against PyBullet."""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

from bodymap.collision import CollisionModel
from bodymap.robots import load_imitator


@functools.cache
def _model(name: str) -> tuple[object, CollisionModel]:
    im = load_imitator(name)
    return im, CollisionModel(im.model, im.standing)


class _Bullet:
    """The same robot in PyBullet (DIRECT), posed like the model."""

    def __init__(self, im: object) -> None:
        self.cid = p.connect(p.DIRECT)
        self.id = p.loadURDF(str(im.urdf), [0, 0, 0], [0, 0, 0, 1], useFixedBase=True,
                             physicsClientId=self.cid)
        info = [p.getJointInfo(self.id, j, physicsClientId=self.cid)
                for j in range(p.getNumJoints(self.id, physicsClientId=self.cid))]
        self.link = {p.getBodyInfo(self.id, physicsClientId=self.cid)[0].decode(): -1}
        self.link.update({j[12].decode(): j[0] for j in info})
        self.movable = [j[0] for j in info if j[2] != p.JOINT_FIXED]
        self.local = p.getDynamicsInfo(self.id, -1, physicsClientId=self.cid)[3:5]

    def pose(self, state: np.ndarray, base: np.ndarray) -> None:
        pos, orn = p.multiplyTransforms(base[:3], base[3:], *self.local)
        p.resetBasePositionAndOrientation(self.id, pos, orn, physicsClientId=self.cid)
        for j, v in zip(self.movable, state):
            p.resetJointState(self.id, j, float(v), physicsClientId=self.cid)

    def aabb_bottom(self, link: str) -> float:
        return p.getAABB(self.id, self.link[link], physicsClientId=self.cid)[0][2]

    def distance(self, a: str, b: str) -> float:
        cp = p.getClosestPoints(self.id, self.id, 1.0, self.link[a], self.link[b],
                                physicsClientId=self.cid)
        return min(c[8] for c in cp)

    def close(self) -> None:
        p.disconnect(self.cid)


def _random_pose(im: object, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rob = im.model
    s = np.clip(im.standing + rng.uniform(-0.3, 0.3, rob.n_dofs), rob.lower, rob.upper)
    base = np.array([0.1, -0.2, 0.9, *p.getQuaternionFromEuler([0.3, -0.2, 0.5])])
    return s, base


# ---------------------------------------------------------------------------- pairs
@pytest.mark.parametrize("name", ["g1", "go2", "a1"])
def test_adjacent_and_welded_pairs_are_not_candidates(name: str) -> None:
    im, cm = _model(name)
    model = im.model.model
    body = dict(zip(cm.geometry.link, cm.geometry.joint))
    for a, b in cm.pairs:
        ja, jb = int(body[a]), int(body[b])
        assert ja != jb and model.parents[ja] != jb and model.parents[jb] != ja, (a, b)
    # every link pair is in exactly one of the three sets
    L = len(cm.links)
    ps = cm.pair_set
    every = set(ps.candidates) | set(ps.adjacent) | set(ps.touching)
    assert len(ps.candidates) + len(ps.adjacent) + len(ps.touching) == L * (L - 1) // 2
    assert len(every) == L * (L - 1) // 2


def test_g1_adjacent_examples() -> None:
    _, cm = _model("g1")
    adjacent = set(cm.pair_set.adjacent)
    assert ("left_knee_link", "left_ankle_pitch_link") in adjacent  # parent and child
    assert ("torso_link", "logo_link") in adjacent  # welded to the same body
    assert ("left_knee_link", "right_knee_link") in cm.pairs


def test_touching_pairs_touch_in_the_standing_pose() -> None:
    im, cm = _model("g1")
    full = CollisionModel(im.model, im.standing, pairs=type(cm.pair_set)(
        cm.pair_set.touching, (), ()))
    d = full.distances(im.model.to_q(im.standing))
    assert np.all(d.distance < 1e-3)
    # and the candidates do not touch there
    assert np.all(cm.distances(im.model.to_q(im.standing)).distance >= 1e-3)


def test_pairs_are_cached(tmp_path: object, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BODYMAP_CACHE", str(tmp_path))
    im = load_imitator("a1")
    a = CollisionModel(im.model, im.standing)
    assert list(tmp_path.glob("pairs-*.json"))  # type: ignore[attr-defined]
    b = CollisionModel(im.model, im.standing)
    assert a.pair_set == b.pair_set


# ---------------------------------------------------------------------------- distances
def test_crossed_legs_collide_on_the_expected_pairs() -> None:
    im, cm = _model("g1")
    rob = im.model
    s = rob.state({"left_hip_roll_joint": -0.35, "right_hip_roll_joint": 0.35},
                  base=im.standing)
    d = cm.distances(rob.to_q(s))
    by_pair = dict(zip(d.pairs, d.distance))
    assert by_pair[("left_knee_link", "right_knee_link")] < -0.05
    legs = ("hip", "knee", "ankle")
    for (a, b), dist in by_pair.items():
        left_leg = any(k in a for k in legs) and a.startswith("left")
        right_leg = any(k in b for k in legs) and b.startswith("right")
        if not (left_leg and right_leg):
            assert dist > 0, (a, b, dist)
    # standing: nothing collides
    assert cm.distances(rob.to_q(im.standing)).closest()[1] > 0


def test_witness_points_and_normal() -> None:
    im, cm = _model("g1")
    rob = im.model
    s = rob.state({"left_hip_roll_joint": -0.35, "right_hip_roll_joint": 0.35},
                  base=im.standing)
    d = cm.distances(rob.to_q(s))
    ok = np.isfinite(d.distance)
    gap = d.point_b[ok] - d.point_a[ok]
    np.testing.assert_allclose(gap, d.distance[ok, None] * d.normal[ok], atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(d.normal[ok], axis=1), 1.0, atol=1e-9)


def test_distances_agree_with_coal_on_the_shapes() -> None:
    """A pair's distance is coal.distance on the URDF's shapes (their sizes and origins as
    the file writes them) placed at the links' frames."""
    import coal

    from bodymap.urdf_reader import read_urdf

    im, cm = _model("a1")
    rob = im.model
    s, base = _random_pose(im, 3)
    d = cm.distances(rob.to_q(s, base))
    rob.update(s, base)
    urdf = read_urdf(rob.path)

    def shapes(link: str) -> list[tuple[object, object]]:
        out = []
        for sh in urdf.link(link).collisions:
            geom = {"box": lambda z: coal.Box(*z), "sphere": lambda z: coal.Sphere(z[0]),
                    "cylinder": lambda z: coal.Cylinder(z[0], z[1])}[sh.kind](sh.size)
            M = pin.SE3(rob.frame_rotation(link), rob.frame_position(link)) * pin.SE3(
                sh.rotation, sh.xyz)
            out.append((geom, coal.Transform3s(M.rotation, M.translation)))
        return out

    for (a, b), dist in zip(d.pairs, d.distance):
        best = min(coal.distance(ga, ta, gb, tb, coal.DistanceRequest(), coal.DistanceResult())
                   for ga, ta in shapes(a) for gb, tb in shapes(b))
        assert dist == pytest.approx(best, abs=1e-6), (a, b)
    assert len(d.pairs) > 100


@pytest.mark.parametrize("name", ["g1", "go2", "a1"])
def test_distances_agree_with_pybullet(name: str) -> None:
    im, cm = _model(name)
    bullet = _Bullet(im)
    try:
        for seed in (1, 2):
            s, base = _random_pose(im, seed)
            bullet.pose(s, base)
            d = cm.distances(im.model.to_q(s, base))
            for k in np.argsort(d.distance)[:12]:  # the closest pairs, colliding ones too
                a, b = d.pairs[k]
                # PyBullet keeps a collision margin (<= 2 mm here) around convex hulls
                assert d.distance[k] == pytest.approx(bullet.distance(a, b), abs=4e-3), (a, b)
    finally:
        bullet.close()


def test_broad_phase_keeps_every_close_pair() -> None:
    im, cm = _model("g1")
    rob = im.model
    s, base = _random_pose(im, 5)
    q = rob.to_q(s, base)
    full = cm.distances(q)
    fast = cm.distances(q, bound=0.05)
    near = full.distance < 0.05
    # (GJK stops within its tolerance, 1e-6, from where its last call left off)
    np.testing.assert_allclose(fast.distance[near], full.distance[near], atol=1e-5)
    assert np.all(fast.distance[~near] >= 0.05)  # evaluated and far, or left out (inf)
    assert np.isinf(fast.distance).sum() > len(cm.pairs) // 2
    # the bounds are lower bounds
    lb = cm.shape_bounds(q)
    gm, gd = cm.geometry_model, cm.geometry_data
    pin.computeDistances(gm, gd)
    exact = np.array([r.min_distance for r in gd.distanceResults])
    assert np.all(lb <= exact + 1e-9)


# ---------------------------------------------------------------------------- lowest points
@pytest.mark.parametrize("name", ["g1", "go2", "a1"])
def test_lowest_points_agree_with_pybullet_aabbs(name: str) -> None:
    im, cm = _model(name)
    rob = im.model
    bullet = _Bullet(im)
    try:
        # zero pose, base upright: links whose frames are axis-aligned have exact AABBs
        s, base = np.zeros(rob.n_dofs), np.array([0.1, -0.2, 0.9, 0, 0, 0, 1.0])
        bullet.pose(s, base)
        lp = cm.lowest_points(rob.to_q(s, base))
        rob.update(s, base)
        aligned = 0
        for ln, z in zip(lp.links, lp.z):
            R = rob.frame_rotation(ln)
            if np.allclose(np.abs(R), np.eye(3), atol=1e-9):
                # PyBullet's box is the shape's grown by its collision margin (<= 3 mm)
                assert 0 <= z - bullet.aabb_bottom(ln) <= 3.5e-3, ln
                aligned += 1
        assert aligned >= min(10, len(lp.links) // 2)
        # any pose: an AABB's bottom is never above the lowest point
        for seed in (1, 2):
            s, base = _random_pose(im, seed)
            bullet.pose(s, base)
            lp = cm.lowest_points(rob.to_q(s, base))
            for ln, z in zip(lp.links, lp.z):
                assert bullet.aabb_bottom(ln) <= z + 1e-9, ln
    finally:
        bullet.close()


def test_lowest_points_fast_path_and_points() -> None:
    im, cm = _model("go2")
    rob = im.model
    s, base = _random_pose(im, 4)
    q = rob.to_q(s, base)
    full = cm.lowest_points(q)
    assert full.exact.all()
    np.testing.assert_allclose(full.point[:, 2], full.z)
    low = full.z < full.z.min() + 0.1
    fast = cm.lowest_points(q, below=float(full.z.min()) + 0.1)
    np.testing.assert_array_equal(fast.z[fast.exact], full.z[fast.exact])
    assert fast.exact[low].all() and not fast.exact.all()
    assert np.all(fast.z <= full.z + 1e-12)  # the fast path's other values are lower bounds
    # a link's point moves with its joint: rigidly, in the joint's frame
    rob.update(s, base)
    data = rob.data
    for k in range(len(full.links)):
        M = data.oMi[int(full.joint[k])]
        local = M.actInv(full.point[k])
        geo = cm.geometry
        g = [i for i, ln in enumerate(geo.link) if ln == full.links[k]]
        pts = np.concatenate([geo.points[geo.start[i]:geo.start[i + 1]] for i in g])
        rad = np.concatenate([geo.radius[geo.start[i]:geo.start[i + 1]] for i in g])
        # the point is a shape point pushed down by its radius
        assert np.min(np.linalg.norm(pts - (local + M.rotation.T @ np.array(
            [0, 0, 1.0]) * rad[:, None]), axis=1)) < 1e-9 or np.min(
            np.linalg.norm(pts - local, axis=1)) < 1e-9
