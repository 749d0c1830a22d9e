"""A first correspondence for a robot no one has mapped, from its URDF alone.

:func:`propose_map` does, in order:

1. **Chains** (:mod:`bodymap.mapping.chains`): the robot's limb chains from its kinematic
   tree, placed by its standing pose (side by y, place along the body by x + z, feet, length),
   and the demonstrator's.
2. **Limbs**: an assignment (``scipy.optimize.linear_sum_assignment``) of robot chains to
   demonstrator chains on a cost of side, place, feet, tree depth, joint count and length
   (:func:`chain_cost`); a pair dearer than :data:`MAX_CHAIN_COST` is left unmapped.
3. **Joints**: within each pair, an assignment of robot joints to demonstrator DOFs by how
   they move the limb's landmarks (:mod:`bodymap.mapping.motions`): similarity of the
   patterns at least :data:`MIN_SIMILARITY`. The sign: for two folding joints (a knee, an
   elbow) folding maps to folding; otherwise the landmarks' velocities must point the same
   way. Each sign is then checked by finite differences: the demonstrator DOF moved by
   +delta and the robot joint by weight * delta move the limb's end the same way
   (cosine > 0), or fold it alike.
4. **Gait rules** for a robot with more feet than the demonstrator (a quadruped): an arm
   that drives a leg gives it only its swing (its first segment's fore-aft DOF; its
   abduction is the arm hanging clear of the body, not a step), and the leg's knee follows
   the knee of the demonstrator's leg on the other side, the one that swings with that arm
   in a walk (a trot's diagonal pairs). A quadruped's knee weight is the share of a walk's
   knee flexion that lifts its foot 15 % of its leg (:func:`bodymap.mapping.crouch.knee_weight`;
   on the a1 the hand-written 0.3). A quadruped given by its URDF whose legs are straight
   stands on bent legs (:mod:`bodymap.mapping.crouch`).
5. **Offset**: the robot's standing pose (a named robot's; a free URDF's found by
   :func:`bodymap.standing.find_standing`), so that the demonstrator at rest lands on it.
6. **Effects**: each mapped chain's end paired with the demonstrator point of its limb
   (EFFECTS.md).

The result is a :class:`Proposal`; :func:`bodymap.mapping.writer.proposal_toml` writes it as
a commented map file.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bodymap.bodies import get_body
from bodymap.body import Body
from bodymap.correspondence import Correspondence
from bodymap.effects import parse_effects
from bodymap.errors import CorrespondenceError
from bodymap.mapping.chains import Chain, demonstrator_chains, place_landmarks, robot_chains
from bodymap.mapping.motions import DofMotion, chain_motions, direction_dot, similarity

__all__ = [
    "MAX_CHAIN_COST",
    "MIN_SIMILARITY",
    "ChainPair",
    "EffectProposal",
    "JointPair",
    "Proposal",
    "chain_cost",
    "propose_map",
]

#: A robot chain and a demonstrator chain dearer than this are not paired.
MAX_CHAIN_COST = 2.5

#: Two DOFs are paired only if their landmark patterns' dot product reaches this.
MIN_SIMILARITY = 0.6

#: |fold| from which a DOF counts as folding its limb (a knee, an elbow).
FOLD = 0.1

#: How far [rad] a joint that is straight at the standing pose is bent, towards the middle of
#: its range, to tell its flexion from its extension.
PROBE = 0.3

#: Demonstrator segments shorter than this [m] are not an effect point's segment (a hand, an
#: ankle: the clips carry no wrists, and the ankle's tip is on the foot).
EFFECT_MIN_SEGMENT = 0.2


@dataclass(frozen=True)
class ChainPair:
    """A robot chain driven by a demonstrator chain, and why.

    Attributes:
        robot: Index into :attr:`Proposal.robot_chains`.
        demo: Index into :attr:`Proposal.demo_chains`.
        cost: The assignment's cost, and its parts (``terms``).
    """

    robot: int
    demo: int
    cost: float
    terms: dict[str, float]


@dataclass(frozen=True)
class JointPair:
    """One weight of the proposed matrix.

    Attributes:
        row: Demonstrator DOF.
        column: Robot joint.
        weight: The weight.
        similarity: Dot product of the two landmark patterns.
        sign_from: ``"fold"`` or ``"direction"`` (or a gait rule).
        check: The finite-difference check's cosine (> 0: the sign holds).
        note: For a person.
    """

    row: str
    column: str
    weight: float
    similarity: float
    sign_from: str
    check: float
    note: str = ""


@dataclass(frozen=True)
class EffectProposal:
    """An ``[[effects]]`` entry (EFFECTS.md)."""

    point: str
    frame: str
    weight: float = 1.0
    contact: str | None = None


@dataclass
class Proposal:
    """A proposed map and everything that went into it.

    Attributes:
        robot_name, demonstrator: Names.
        robot_chains, demo_chains: The chains found.
        chains: The chain pairs.
        joints: The weights.
        unmapped: ``{robot joint: why}`` for every revolute joint without a weight.
        offset: ``{robot joint: standing value}`` (non-zero values).
        standing_source: Where the standing pose came from.
        effects: The effect pairs.
        feet: The robot's feet (declared in the map for a robot given by its path).
        correspondence: The map, conformed to the two bodies.
    """

    robot_name: str
    demonstrator: str
    robot_chains: list[Chain]
    demo_chains: list[Chain]
    chains: list[ChainPair]
    joints: list[JointPair]
    unmapped: dict[str, str]
    offset: dict[str, float]
    standing_source: str
    effects: list[EffectProposal]
    feet: tuple[str, ...]
    correspondence: Correspondence
    kind: str = "urdf"
    notes: list[str] = field(default_factory=list)


# ---------------------------------------------------------------------------- limbs
def _places(chains: list[Chain]) -> np.ndarray:
    """Each chain's place along its body, 0..1: x + z of its base, scaled to the span."""
    u = np.array([c.base[0] + c.base[2] for c in chains])
    span = float(np.ptp(u)) if len(u) else 0.0
    return (u - u.min()) / span if span > 1e-6 else np.full(len(u), 0.5)


def _depth(chains: list[Chain], i: int) -> int:
    d, p = 0, chains[i].parent
    while p is not None:
        d, p = d + 1, chains[p].parent
    return d


def chain_cost(rc: Chain, dc: Chain, r_place: float, d_place: float, *, fixed_base: bool,
               more_feet: bool, length_ratio: float, r_depth: int, d_depth: int,
               d_has_children: bool) -> tuple[float, dict[str, float]]:
    """The cost of driving robot chain ``rc`` by demonstrator chain ``dc``, and its terms.

    Terms: ``side`` (0 same, 1 one on the centre line, 3 opposite sides), ``place`` (the
    difference of the two places along the bodies), ``feet`` (a robot leg driven by an arm:
    0.5 when the robot has more feet than the demonstrator, else 2; a robot arm by a leg: 2),
    ``depth`` (0.3 per level of the tree), ``joints`` (joint count against the segments'),
    ``length`` (|log| of the length ratio against the bodies' median ratio), ``mount`` (a
    mounted robot's chains are arms: 1 for any other demonstrator chain), ``hand`` (0.01 for
    the left arm: a centred arm is a right arm).
    """
    t: dict[str, float] = {}
    rs, ds = rc.side, dc.side
    t["side"] = 0.0 if rs == ds else (3.0 if rs * ds < 0 else 1.0)
    t["place"] = abs(r_place - d_place)
    if rc.foot and not dc.foot:
        t["feet"] = 0.5 if more_feet else 2.0
    elif dc.foot and not rc.foot:
        t["feet"] = 2.0
    else:
        t["feet"] = 0.0
    t["depth"] = 0.0 if more_feet else 0.3 * abs(r_depth - d_depth)
    nd = max(1, len(dc.dofs) // 2)
    t["joints"] = 0.2 * abs(len(rc.dofs) - 2 * nd) / max(len(rc.dofs), 2 * nd)
    t["length"] = 0.5 * abs(math.log(max(rc.length, 1e-6) / max(dc.length, 1e-6))
                            - math.log(length_ratio))
    arm = not dc.foot and not d_has_children and ds != 0
    t["mount"] = 1.0 if fixed_base and not arm else 0.0
    t["hand"] = 0.01 if (rs == 0 and ds > 0) else 0.0
    return float(sum(t.values())), t


def _pair_chains(rcs: list[Chain], dcs: list[Chain], fixed_base: bool) -> list[ChainPair]:
    from scipy.optimize import linear_sum_assignment

    rp, dp = _places(rcs), _places(dcs)
    more_feet = sum(c.foot for c in rcs) > sum(c.foot for c in dcs)
    ratio = float(np.median([c.length for c in rcs]) / np.median([c.length for c in dcs]))
    has_kids = [any(c.parent == i for c in dcs) for i in range(len(dcs))]
    cost = np.zeros((len(rcs), len(dcs)))
    terms: dict[tuple[int, int], dict[str, float]] = {}
    for i, rc in enumerate(rcs):
        for j, dc in enumerate(dcs):
            cost[i, j], terms[i, j] = chain_cost(
                rc, dc, float(rp[i]), float(dp[j]), fixed_base=fixed_base, more_feet=more_feet,
                length_ratio=ratio, r_depth=_depth(rcs, i), d_depth=_depth(dcs, j),
                d_has_children=has_kids[j])
    rows, cols = linear_sum_assignment(cost)
    return [ChainPair(int(i), int(j), float(cost[i, j]), terms[i, j])
            for i, j in zip(rows, cols) if cost[i, j] <= MAX_CHAIN_COST]


# ---------------------------------------------------------------------------- joints
def _robot_motions(robot: Any, pose: np.ndarray, rc: Chain, dc: Chain) -> list[DofMotion]:
    """The robot chain's joints' motions, measured at the demonstrator chain's landmarks."""
    robot.update(np.asarray(pose, dtype=float))
    places = place_landmarks(robot, rc, [lm.fraction for lm in dc.landmarks])
    end = _fold_landmark(dc)
    out = chain_motions(rc, lambda k, d: rc.move(k, d, places), end=end)
    k_of = {d: k for k, d in enumerate(rc.dofs)}
    for i, m in enumerate(out):
        if abs(m.fold) < FOLD and m.moves:  # straight at the pose: bend it to see
            k = robot.dof_index(m.name)
            lo, hi = float(robot.lower[k]), float(robot.upper[k])
            q = float(pose[k])

            def reach(step: float, kk: int = k_of[m.name]) -> float:
                return float(np.linalg.norm(rc.move(kk, step, places)[end] - rc.base))

            # the way it folds more, within its range (a continuous joint: either way)
            ways = [s for s in (PROBE, -PROBE) if lo <= q + s <= hi] or [
                PROBE if (hi - q) >= (q - lo) else -PROBE]
            shrink = {s: reach(s) - reach(0.0) for s in ways}
            s = min(shrink, key=lambda w: shrink[w])
            if shrink[s] < -1e-4 * rc.length:  # it folds that way from here
                out[i] = dataclasses.replace(m, fold=-math.copysign(FOLD, s), probed=True)
    return out


def _fold_landmark(dc: Chain) -> int:
    """The landmark folds are measured at: the last but the toe of a leg, else the last."""
    return -2 if dc.foot and len(dc.landmarks) > 1 else -1


def _sign(a: DofMotion, b: DofMotion) -> tuple[float, str]:
    """Folding to folding for two bent joints; else the landmarks' directions (a nearly
    straight robot joint's folding is a guess: it decides only when the directions do not)."""
    dot = direction_dot(a, b)
    if abs(a.fold) >= FOLD and abs(b.fold) >= FOLD and (not b.probed or abs(dot) < 0.5):
        return math.copysign(1.0, a.fold * b.fold), "fold"
    return math.copysign(1.0, dot or 1.0), "direction"


def _check(a: DofMotion, b: DofMotion, w: float, how: str) -> float:
    """The finite-difference check of a weight: the end's velocities' cosine (direction), or
    the product of the two folds' signs (fold)."""
    if how == "fold":
        return float(np.sign(a.fold) * np.sign(b.fold * w))
    x, y = a.disp[-1], w * b.disp[-1]
    n = float(np.linalg.norm(x) * np.linalg.norm(y))
    if n < 1e-12:  # the end does not move: all the landmarks
        return math.copysign(1.0, w) * direction_dot(a, b)
    return float(x @ y / n)


def _pair_joints(dm: list[DofMotion], rm: list[DofMotion]
                 ) -> list[tuple[DofMotion, DofMotion, float]]:
    from scipy.optimize import linear_sum_assignment

    if not dm or not rm:
        return []
    sim = np.array([[similarity(a, b) if a.moves and b.moves else 0.0 for a in dm] for b in rm])
    rows, cols = linear_sum_assignment(-sim)
    return [(dm[j], rm[i], float(sim[i, j])) for i, j in zip(rows, cols)
            if sim[i, j] >= MIN_SIMILARITY]


# ---------------------------------------------------------------------------- the proposal
def _stands(path: str) -> bool:
    """A robot given by its path stands free if its lowest leaf links hang below its root
    (``bodymap inspect``'s guess: legs, not an arm's fingers)."""
    from bodymap.inspect_robot import _hang_axis
    from bodymap.robot import Robot

    probe = Robot.from_urdf(path, floating_base=True)
    return bool(probe.feet) and _hang_axis(probe) is not None


def propose_map(robot: str | Any, demonstrator: str | Body = "humanoid",
                name: str | None = None, free_base: bool | None = None) -> Proposal:
    """Propose a correspondence from ``demonstrator`` to ``robot`` (module doc).

    Args:
        robot: A named robot, a URDF path, or an :class:`~bodymap.robots.Imitator`.
        demonstrator: A built-in body name or a :class:`~bodymap.body.Body`.
        name: The map's name (default ``DEMONSTRATOR-ROBOT``).
        free_base: Stand the robot free (default: a named robot's own; a URDF path free if
            its lowest leaf links hang below its root, as ``bodymap inspect`` guesses).

    Raises:
        CorrespondenceError: the robot is a paper body, or nothing could be paired.
        RobotLoadError, UnknownNameError: the robot cannot be loaded.
    """
    from bodymap.robot import Robot
    from bodymap.robots import Imitator, load_imitator

    if isinstance(robot, Imitator):
        im = robot
    else:
        text = str(robot)
        if free_base is None and text not in _named():
            free_base = _stands(text)
        im = load_imitator(robot, free_base=free_base)
    if not isinstance(im.model, Robot):
        raise CorrespondenceError(f"robot {im.name!r} is a built-in paper body; it has its "
                                  f"ready-made map {im.default_map!r} (propose works on URDFs)")
    body = get_body(demonstrator) if isinstance(demonstrator, str) else demonstrator
    model = im.model
    pose, source = _standing_pose(im)
    rcs = robot_chains(model, pose)
    if im.kind == "urdf" and im.floating_base and sum(c.foot for c in rcs) >= 4:
        pose, source, rcs = _crouched(model, pose, source, rcs)
    dcs = demonstrator_chains(body)
    if not rcs:
        raise CorrespondenceError(f"robot {im.name!r} has no revolute joint chain to map")
    pairs = _pair_chains(rcs, dcs, fixed_base=not im.floating_base)
    more_feet = sum(c.foot for c in rcs) > sum(c.foot for c in dcs)
    joints: list[JointPair] = []
    notes: list[str] = []
    dropped: dict[str, str] = {}
    dmotions = {j: chain_motions(dcs[j], end=_fold_landmark(dcs[j])) for j in range(len(dcs))}
    for p in pairs:
        rc, dc = rcs[p.robot], dcs[p.demo]
        rm = _robot_motions(model, pose, rc, dc)
        matched = _pair_joints(dmotions[p.demo], rm)
        gait = more_feet and rc.foot and not dc.foot
        knee_scale = 1.0
        if rc.foot and more_feet:
            knee_scale = _knee_scale(model, pose, rc, dcs, p.demo)
        if gait:
            matched = _gait_rule(matched, dc, dcs, dmotions, model, pose, rc, rm, joints,
                                 knee_scale, dropped)
        for a, b, s in matched:
            w, how = _sign(a, b)
            if how == "fold" and rc.foot and more_feet:
                w *= knee_scale
            joints.append(JointPair(a.name, b.name, w, s, how, _check(a, b, w, how)))
    if not joints:
        raise CorrespondenceError(f"no joint of robot {im.name!r} moves a limb the way a "
                                  f"{body.name} DOF does; nothing to propose")
    mapped = {j.column for j in joints}
    unmapped = _unmapped(model, rcs, pairs, dcs, mapped)
    unmapped.update({k: v for k, v in dropped.items() if k not in mapped})
    offset = {n: float(v) for n, v in zip(model.dof_names, pose) if v != 0.0}
    C = Correspondence.from_weights(body, model, [(j.row, j.column, j.weight) for j in joints],
                                    name=name or f"{body.name}-{im.name}")
    effects = _effects(pairs, rcs, dcs, body, more_feet, mapped)
    C = Correspondence(C.matrix, C.rows, C.columns, body.name, im.name, C.name,
                       np.array([offset.get(c, 0.0) for c in C.columns]),
                       parse_effects([{"point": e.point, "frame": e.frame, "weight": e.weight,
                                       **({"contact": e.contact} if e.contact else {})}
                                      for e in effects], "the proposal"))
    return Proposal(im.name, body.name, rcs, dcs, pairs, joints, unmapped, offset, source,
                    effects, tuple(model.feet) if im.floating_base else (), C, im.kind, notes)


def _named() -> set[str]:
    from bodymap.robots import NAMED_ROBOTS

    return set(NAMED_ROBOTS)


def _standing_pose(im: Any) -> tuple[np.ndarray, str]:
    from bodymap.standing import FOUND_SOURCE, find_standing

    if im.kind == "named":
        return im.standing.copy(), f"the standing pose of the named robot {im.name}"
    if im.floating_base and im.model.feet:
        pose, report = find_standing(im.model, im.model.feet, im.standing)
        if report["converged"]:
            return pose, FOUND_SOURCE
    return im.standing.copy(), "the zero pose within the limits"


def _knee_scale(model: Any, pose: np.ndarray, rc: Chain, dcs: list[Chain], demo: int) -> float:
    """A quadruped knee's |weight| (:func:`bodymap.mapping.crouch.knee_weight`), rounded."""
    from bodymap.mapping.crouch import knee_weight

    leg = next((j for j, c in enumerate(dcs) if c.foot), demo)
    motions = _robot_motions(model, pose, rc, dcs[leg])
    folds = [(k, m) for k, m in enumerate(motions) if k > 0 and abs(m.fold) >= FOLD and m.moves]
    if not folds:
        return 1.0
    k, m = max(folds, key=lambda km: abs(km[1].fold))
    return round(knee_weight(model, pose, rc.dofs[k - 1], rc.dofs[k], rc.end_frame,
                             m.fold < 0), 2)


def _crouched(model: Any, pose: np.ndarray, source: str, rcs: list[Chain]
              ) -> tuple[np.ndarray, str, list[Chain]]:
    """A quadruped's standing pose on bent legs (:mod:`bodymap.mapping.crouch`), if its legs
    are straight and the crouch stands."""
    from bodymap.mapping.crouch import crouched_reference
    from bodymap.standing import find_standing

    ref = crouched_reference(model, pose, rcs)
    if ref is None:
        return pose, source, rcs
    found, report = find_standing(model, model.feet, ref)
    if not report["converged"]:
        return pose, source, rcs
    return (found, source + ", from a reference on bent legs (bodymap.mapping.crouch)",
            robot_chains(model, found))


def _gait_rule(matched: list[tuple[DofMotion, DofMotion, float]], dc: Chain, dcs: list[Chain],
               dmotions: dict[int, list[DofMotion]], model: Any, pose: np.ndarray, rc: Chain,
               rm: list[DofMotion], joints: list[JointPair], knee_scale: float,
               dropped: dict[str, str]) -> list[tuple[DofMotion, DofMotion, float]]:
    """An arm driving a leg (module doc, step 4): keep its swing, drive the knee from the
    other side's leg knee."""
    first = dc.dofs[:2]
    swing = [(a, b, s) for a, b, s in matched if a.name in first and _sagittal(a)]
    taken = {b.name for _, b, _ in swing}
    for a, b, _ in matched:
        if b.name not in taken:
            dropped[b.name] = (f"gait rule: {a.name} of an arm driving a leg is left out (only "
                               "the arm's swing drives it; an arm's abduction or bend is no step)")
    other = [j for j, c in enumerate(dcs) if c.foot and c.side == -dc.side]
    if other:
        knees = [m for m in dmotions[other[0]] if abs(m.fold) >= FOLD]
        leg = _robot_motions(model, pose, rc, dcs[other[0]])  # at the leg's landmarks
        folds = [b for b in leg if abs(b.fold) >= FOLD and b.moves and b.name not in taken]
        if knees and folds:
            k = max(knees, key=lambda m: m.speed)  # the knee, not the ankle
            b = max(folds, key=lambda m: abs(m.fold))
            sign, how = _sign(k, b)
            w = sign * knee_scale
            joints.append(JointPair(k.name, b.name, w, similarity(k, b), how,
                                    _check(k, b, w, how),
                                    f"gait: follows the knee of the leg that swings with "
                                    f"{dc.name} in a walk"))
    return swing


def _sagittal(m: DofMotion) -> bool:
    pat = m.pattern.reshape(-1, 2)
    return float(pat[:, 1].sum()) > float(pat[:, 0].sum())


def _unmapped(model: Any, rcs: list[Chain], pairs: list[ChainPair], dcs: list[Chain],
              mapped: set[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    paired = {p.robot: p for p in pairs}
    in_chain = set()
    for i, rc in enumerate(rcs):
        for d in rc.dofs:
            in_chain.add(d)
            if d in mapped:
                continue
            if i not in paired:
                out[d] = f"its chain {rc.name} has no demonstrator limb"
            else:
                out[d] = (f"no DOF of {dcs[paired[i].demo].name} moves the limb as it does "
                          "(a twist about the limb, or a DOF already taken)")
    for n, t in zip(model.dof_names, model.joint_types):
        if n not in in_chain and n not in mapped:
            out[n] = f"a {t} joint (only revolute joints are mapped)"
    return out


def _effects(pairs: list[ChainPair], rcs: list[Chain], dcs: list[Chain], body: Body,
             more_feet: bool, mapped: set[str]) -> list[EffectProposal]:
    out = []
    for p in pairs:
        rc, dc = rcs[p.robot], dcs[p.demo]
        if not any(d in mapped for d in rc.dofs):
            continue
        segs = [d.split(".")[0] for d in dc.dofs[::2]]
        long = [s for s in segs if body.segment(s).length >= EFFECT_MIN_SEGMENT]
        point = (long or segs)[-1]
        contact = None
        if rc.foot and not dc.foot and more_feet:
            legs = [c for c in dcs if c.foot and c.side == -dc.side]
            if legs:
                lsegs = [d.split(".")[0] for d in legs[0].dofs[::2]]
                contact = [s for s in lsegs if body.segment(s).length >= EFFECT_MIN_SEGMENT][-1]
        out.append(EffectProposal(point, rc.end_frame, 1.0, contact))
    return out
