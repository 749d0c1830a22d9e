"""Limb chains of a robot and of the demonstrator, and where each sits in its standing pose.

A **chain** is a maximal run of revolute joints between branch points of the kinematic tree
(the root, a link from which two or more branches with revolute joints leave) and an end
link. Fixed and prismatic joints (a gripper's fingers) pass through: they neither start nor
end a chain. The G1's tree gives five chains (two legs from the pelvis, the waist, two arms
from the torso), a quadruped's four legs, a Panda one arm. The paper humanoid gives six:
torso, head, two arms (children of the torso chain) and two legs.

Each chain carries **landmarks**: points along it, the ones its joints move. For the
demonstrator, the tips of its movable segments (elbow, wrist, hand; knee, ankle, sole) and,
for a leg, the toe; for a robot, points at the same fractions of the chain's length along
the polyline of its joint origins (each point fixed to the link it lies on), the toe of a
foot chain being the front of the foot's contact geometry.

Positions are in the root's frame with the robot at its standing pose (and the demonstrator
at :func:`reference_state`, limbs hanging, knees and elbows a little bent): x forward, y left,
z up (DESIGN.md section 4).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bodymap.body import Body

__all__ = ["Chain", "Landmark", "demonstrator_chains", "place_landmarks", "reference_state",
           "robot_chains", "side_of"]

#: |y| [m] below which a chain's base is on the body's centre line.
CENTRE_TOL = 0.02

#: The demonstrator pose the joint directions are read at [rad]: limbs hanging, the thighs
#: 0.15 forward with the knees bent 0.3 and the soles level (the ankle under the hip, as a
#: robot stands), the elbows bent 0.3: at a straight knee or elbow its bend moves nothing
#: towards the limb's root, so flexion could not be told from extension.
REFERENCE_BEND = {"LH.theta": -0.15, "LK.theta": 0.3, "LAn.theta": -0.15,
                  "RH.theta": 0.15, "RK.theta": -0.3, "RAn.theta": 0.15,
                  "LE.theta": -0.3, "RE.theta": 0.3}


@dataclass(frozen=True)
class Landmark:
    """A point along a chain: its arc-length fraction and how to compute it.

    Attributes:
        name: What it is (``"LK tip"``, ``"toe"``, ``"0.46 along"``).
        fraction: Arc-length fraction along the chain (0 base, 1 end; a toe may pass 1).
    """

    name: str
    fraction: float


@dataclass(frozen=True)
class Chain:
    """One limb chain.

    Attributes:
        name: For people: the demonstrator's segments (``"LS-LE-LW"``) or the robot's first
            and last joint.
        dofs: The DOF names the chain's joints carry, root first (a robot: its revolute
            joints; the demonstrator: ``SEG.theta`` / ``SEG.phi`` of its segments).
        base_link: The link (segment) it leaves from.
        end_link: The link (segment) it ends in (a foot, a hand, ...).
        parent: Index of the chain it leaves from (None: from the root).
        foot: The chain ends in a foot.
        base: (3,) base point [m], root frame, standing pose.
        end: (3,) end point [m] (a foot chain: its toe).
        length: Length of its polyline [m].
        landmarks: The points its DOFs are compared by.
        points: (K, 3) the landmarks' positions [m] in the pose.
        move: ``move(dof_index_in_chain, delta) -> (K, 3)`` the landmarks after moving one DOF
            by ``delta`` [rad] from the pose.
        end_frame: The link whose origin is the end point (a robot), or the segment whose tip
            it is (the demonstrator).
        anchors: A robot chain's polyline: ``(link, offset in the link frame)`` per point.
    """

    name: str
    dofs: tuple[str, ...]
    base_link: str
    end_link: str
    parent: int | None
    foot: bool
    base: np.ndarray
    end: np.ndarray
    length: float
    landmarks: tuple[Landmark, ...]
    points: np.ndarray
    move: Callable[..., np.ndarray] = field(repr=False, compare=False)
    end_frame: str = ""
    anchors: tuple[tuple[str, np.ndarray], ...] = field(default=(), repr=False, compare=False)

    @property
    def side(self) -> int:
        """+1 left, -1 right, 0 on the centre line (by the base's y)."""
        return side_of(float(self.base[1]))

    @property
    def direction(self) -> np.ndarray:
        """(3,) unit vector from base to end."""
        d = self.end - self.base
        n = float(np.linalg.norm(d))
        return d / n if n > 0 else np.zeros(3)


def side_of(y: float) -> int:
    return 0 if abs(y) < CENTRE_TOL else (1 if y > 0 else -1)


def reference_state(body: Body) -> np.ndarray:
    """The demonstrator pose its DOFs' directions are read at (:data:`REFERENCE_BEND` on
    the DOFs it has, the rest state elsewhere)."""
    s = body.rest_state()
    for name, v in REFERENCE_BEND.items():
        if name in body.dof_names:
            s[body.dof_index(name)] = v
    return np.clip(s, body.lower, body.upper)


def _arc(points: np.ndarray) -> np.ndarray:
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(seg)])


# ---------------------------------------------------------------------------- demonstrator
def demonstrator_chains(body: Body) -> list[Chain]:
    """The movable chains of a paper body, in segment order (module doc)."""
    segs = body.segments
    movable = [s.is_movable("theta") or s.is_movable("phi") for s in segs]
    children: dict[int, list[int]] = {i: [] for i in range(len(segs))}
    for i, p in enumerate(body.parent_index):
        if p >= 0:
            children[p].append(i)

    def active(i: int) -> bool:
        return movable[i] or any(active(c) for c in children[i])

    state = reference_state(body)
    pts = body.fk_rigid(state)
    feet = set(body.feet)
    chains: list[Chain] = []

    def walk(i: int, current: list[int] | None, parent: int | None) -> None:
        if movable[i]:
            if current is None:
                current = []
            current.append(i)
        branches = [c for c in children[i] if active(c)]
        if current is not None and (len(branches) != 1 or not branches):
            k = _close_demo(body, current, parent, pts, state, feet, chains)
            current, parent = None, k
            for c in branches:
                walk(c, None, parent)
            return
        for c in branches:
            walk(c, current if len(branches) == 1 else None, parent)

    walk(0, None, None)
    return chains


def _close_demo(body: Body, segs: list[int], parent: int | None, pts: Any, state: np.ndarray,
                feet: set[str], chains: list[Chain]) -> int:
    names = [body.segments[i].name for i in segs]
    last = segs[-1]
    sub = _subtree(body, last)
    foot_segs = [f for f in body.feet if body.segment_index(f) in sub]
    dofs = tuple(d for n in names for d in (f"{n}.theta", f"{n}.phi") if d in body.dof_names)
    marks = [(f"{n} tip", body.segment_index(n)) for n in names]
    if foot_segs:  # the toe: the foot segment pointing most forward
        toe = max(foot_segs, key=lambda f: pts.tip[body.segment_index(f)][0])
        marks.append((f"{toe} tip", body.segment_index(toe)))
    idx = [k for _, k in marks]
    base = pts.base[segs[0]].copy()
    points = pts.tip[idx].copy()
    arc = _arc(np.vstack([base, points]))
    total = float(arc[-1]) if arc[-1] > 0 else 1.0
    landmarks = tuple(Landmark(n, float(a / total)) for (n, _), a in zip(marks, arc[1:]))
    dof_idx = [body.dof_index(d) for d in dofs]

    def move(k: int, delta: float) -> np.ndarray:
        s = state.copy()
        s[dof_idx[k]] += delta
        return body.fk_rigid(s).tip[idx]

    chains.append(Chain("-".join(names), dofs, body.segments[segs[0]].parent or "",
                        body.segments[last].name, parent, bool(foot_segs), base,
                        points[-1].copy(), total, landmarks, points, move,
                        body.segments[idx[-1]].name))
    return len(chains) - 1


def _subtree(body: Body, i: int) -> set[int]:
    out, todo = set(), [i]
    while todo:
        k = todo.pop()
        out.add(k)
        todo += [j for j, p in enumerate(body.parent_index) if p == k]
    return out


# ---------------------------------------------------------------------------- robot
def robot_chains(robot: Any, pose: np.ndarray) -> list[Chain]:
    """The revolute chains of a :class:`bodymap.robot.Robot` at ``pose`` (m,) [rad].

    Landmarks are placed later, per demonstrator chain (:func:`place_landmarks`); here each
    chain's landmarks are its polyline's points (its joint origins, then its end point).
    """
    from bodymap.urdf_reader import read_urdf_tree

    tree = read_urdf_tree(robot.path)
    kids: dict[str, list[Any]] = {}
    for j in tree.joints:
        kids.setdefault(j.parent, []).append(j)
    dofset = set(robot.joint_names)

    def revolute(j: Any) -> bool:
        return j.type in ("revolute", "continuous") and j.name in dofset

    memo: dict[str, bool] = {}

    def active(link: str) -> bool:
        if link not in memo:
            memo[link] = any(revolute(j) or active(j.child) for j in kids.get(link, ()))
        return memo[link]

    robot.update(np.asarray(pose, dtype=float))
    feet = set(getattr(robot, "feet", ()) or ())
    chains: list[Chain] = []

    def walk(link: str, current: list[Any] | None, parent: int | None, start: str) -> None:
        branches = [j for j in kids.get(link, ()) if revolute(j) or active(j.child)]
        if current and len(branches) != 1:
            k = _close_robot(robot, pose, current, start, link, parent, feet, kids, chains)
            for j in branches:
                walk_joint(j, None, k, link)
            return
        for j in branches:
            walk_joint(j, current if len(branches) == 1 else None, parent,
                       start if len(branches) == 1 else link)

    def walk_joint(j: Any, current: list[Any] | None, parent: int | None, start: str) -> None:
        if revolute(j):
            current = [*(current or []), j]
        walk(j.child, current, parent, start)

    walk(tree.root, None, None, tree.root)
    return chains


def _fixed_descendants(link: str, kids: dict[str, list[Any]]) -> list[tuple[int, str]]:
    """``(depth, link)`` of every link fixed to ``link`` (through fixed or prismatic joints)."""
    out, todo = [], [(0, link)]
    while todo:
        d, k = todo.pop()
        out.append((d, k))
        todo += [(d + 1, j.child) for j in kids.get(k, ())
                 if j.type not in ("revolute", "continuous")]
    return out


def _close_robot(robot: Any, pose: np.ndarray, joints: list[Any], start: str, end_link: str,
                 parent: int | None, feet: set[str], kids: dict[str, list[Any]],
                 chains: list[Chain]) -> int:
    robot.update(np.asarray(pose, dtype=float))
    desc = _fixed_descendants(end_link, kids)
    foot = [f for _, f in desc if f in feet]
    base = robot.frame_position(joints[0].child).copy()
    sole: tuple[str, np.ndarray] | None = None
    if foot:
        end_frame = foot[0]
        end_offset = _toe_offset(robot, end_frame)
        sole = (end_frame, _sole_offset(robot, end_frame))
    else:  # the deepest link fixed to the end (a hand, a finger), the farthest of those
        end_frame = max(desc, key=lambda d: (d[0], float(np.linalg.norm(
            robot.frame_position(d[1]) - base))))[1]
        end_offset = np.zeros(3)
    # the polyline: each joint's origin (its child link's), then the end point
    anchors: list[tuple[str, np.ndarray]] = []
    for j in joints:
        p = robot.frame_position(j.child)
        if not anchors or np.linalg.norm(p - _point(robot, anchors[-1])) > 0.01:
            anchors.append((j.child, np.zeros(3)))
        else:  # the same place: keep the later link (it moves with more joints)
            anchors[-1] = (j.child, np.zeros(3))
    if sole is not None:  # a flat foot: the sole under the ankle, then the toe
        p = _point(robot, sole)
        if np.linalg.norm(p - _point(robot, anchors[-1])) > 0.01:
            anchors.append(sole)
    end = robot.frame_rotation(end_frame) @ end_offset + robot.frame_position(end_frame)
    if len(anchors) > 1 and np.linalg.norm(end - _point(robot, anchors[-1])) <= 0.01:
        anchors.pop()
    anchors.append((end_frame, end_offset))
    points = np.array([_point(robot, a) for a in anchors])
    arc = _arc(points)
    total = float(arc[-1]) if arc[-1] > 0 else 1.0
    dofs = tuple(robot.dof_names[robot.dof_index(j.name)] for j in joints)
    chain = Chain(f"{joints[0].name}..{joints[-1].name}" if len(joints) > 1 else joints[0].name,
                  dofs, start, end_link, parent, bool(foot), points[0].copy(),
                  points[-1].copy(), total,
                  tuple(Landmark(a[0], float(f / total)) for a, f in zip(anchors, arc)),
                  points, _robot_mover(robot, pose, dofs, anchors), end_frame, tuple(anchors))
    chains.append(chain)
    return len(chains) - 1


def _point(robot: Any, anchor: tuple[str, np.ndarray]) -> np.ndarray:
    link, off = anchor
    return robot.frame_rotation(link) @ off + robot.frame_position(link)


def _toe_offset(robot: Any, foot: str) -> np.ndarray:
    """The front of a foot's contact geometry, in its frame (its origin for a point foot)."""
    from bodymap.balance.contacts import foot_contact_candidates, mesh_vertices

    pts, _ = foot_contact_candidates(robot.path, foot)
    v = mesh_vertices(robot.path, foot)
    allp = np.vstack([pts, v]) if len(v) else pts
    if not len(allp):
        return np.zeros(3)
    R = robot.frame_rotation(foot)
    world = allp @ R.T
    if float(np.ptp(world[:, 0])) <= 0.05:  # a point foot (a sphere): its centre
        return np.zeros(3)
    # a flat sole: its front edge on the foot's midline, at the sole's height
    front = world[int(np.argmax(world[:, 0]))].copy()
    front[1] = 0.0
    return R.T @ front


def _sole_offset(robot: Any, foot: str) -> np.ndarray:
    """The lowest point of a foot's contact geometry under its origin, in its frame."""
    from bodymap.balance.contacts import foot_contact_candidates, mesh_vertices

    pts, reach = foot_contact_candidates(robot.path, foot)
    v = mesh_vertices(robot.path, foot)
    R = robot.frame_rotation(foot)
    z = np.concatenate([(pts @ R.T)[:, 2] - reach, (v @ R.T)[:, 2] if len(v) else []])
    if not len(z):
        return np.zeros(3)
    return R.T @ np.array([0.0, 0.0, float(z.min())])


def _robot_mover(robot: Any, pose: np.ndarray, dofs: tuple[str, ...],
                 anchors: list[tuple[str, np.ndarray]]) -> Callable[..., np.ndarray]:
    idx = [robot.dof_index(d) for d in dofs]
    pose = np.asarray(pose, dtype=float)

    def move(k: int, delta: float, places: list[tuple[str, np.ndarray]] | None = None
             ) -> np.ndarray:
        q = pose.copy()
        q[idx[k]] += delta
        robot.update(q)
        return np.array([_point(robot, a) for a in (anchors if places is None else places)])

    return move


def place_landmarks(robot: Any, chain: Chain, fractions: Sequence[float]
                    ) -> list[tuple[str, np.ndarray]]:
    """Points fixed to a robot chain's links at ``fractions`` of its length along its
    polyline (robot at the chain's pose: call right after :func:`robot_chains` or a
    ``chain.move(0, 0.0)``); a fraction >= 1 is the chain's end point."""
    arc = np.array([lm.fraction for lm in chain.landmarks])
    out: list[tuple[str, np.ndarray]] = []
    for f in fractions:
        if f >= 1.0 - 1e-9:
            out.append(chain.anchors[-1])
            continue
        i = int(np.clip(np.searchsorted(arc, f, side="right") - 1, 0, len(arc) - 2))
        span = arc[i + 1] - arc[i]
        t = 0.0 if span <= 0 else (f - arc[i]) / span
        p = chain.points[i] + t * (chain.points[i + 1] - chain.points[i])
        link = chain.anchors[i][0]
        R, o = robot.frame_rotation(link), robot.frame_position(link)
        out.append((link, R.T @ (p - o)))
    return out
