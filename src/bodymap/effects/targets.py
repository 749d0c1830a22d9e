r"""Where each imitator frame should be: the effect targets of a run, computed once.

For pair ``k`` (demonstrator point ``a_k``, imitator frame ``b_k``, scale ``s_k``) at
demonstration step ``t``:

.. math::

    o^a_k(t) = R_z(\psi_a(t))^T (p^a_k(t) - r^a(t))              \quad\text{(heading frame)}

    rel_k(t) = o^b_k + s_k (o^a_k(t) - o^a_k(rest))

    r^b(t) = r^b(0) + s_r R_z(\psi_b(0) - \psi_a(0)) (r^a(t) - r^a(0)),
    \quad \psi_b(t) = \psi_b(0) + \psi_a(t) - \psi_a(0)

    abs_k(t) = r^b(t) + R_z(\psi_b(t))\, rel_k(t)

and, while the demonstrator foot a pair follows is in contact (its label,
:func:`~bodymap.effects.contacts.source_contacts`), ``abs_k``'s height is the frame's height
in the standing pose: a stance foot's target is on the ground, where the scaled demonstrator
foot is. The imitator starts standing with its feet together, the demonstrator perhaps in
mid-stride: the targets are moved on the ground (a constant shift, zero when no foot is in
contact at the start) so that the feet in contact at the start have their targets, on
average, where they stand.

``p^a`` are the demonstrator's points. From a clip, they are the clip's own markers (the
tip marker of each segment's marker pair, :class:`ClipPlacement`): what the human did, which
perception's ranges cannot clip. Without a clip, or for a point the clip has no marker of,
they come from the rigid-chain FK of the demonstrator's state (in its heading frame about its
root, :meth:`bodymap.body.Body.tips_rigid`). ``r^a``, ``\psi_a`` are its root position and
heading yaw in the world (a clip's; a paper scenario's demonstrator stands at the origin,
heading 0). The demonstrator's size is its root's height above its lowest foot: a clip's
human is the paper body scaled to it (its rest pose ``o^a(rest)`` and its limbs' lengths).
``o^b_k`` is frame ``b_k``'s offset from the imitator's root link in its heading frame in the
standing pose (the map's ``[offset]`` state, standing on the ground), so that the
demonstrator at rest asks for the imitator standing; ``s_k`` defaults to the ratio of the two
limbs' lengths (:func:`chain_scale`), ``s_r`` to the ratio of the roots' heights above the
ground (:func:`root_scale`): a robot half as tall travels half as far. A mounted imitator's
root does not travel (``s_r = 0``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bodymap.body import Body
from bodymap.effects.contacts import source_contacts
from bodymap.effects.pairs import FOOT_POINTS, ROOT, EffectPair, contact_names
from bodymap.errors import ConfigError, UnknownNameError

#: Steps before a demonstrator foot lands from which the frame that follows it is aimed at the
#: ground (the QP's frames lag their targets by about a step).
LANDING_LEAD = 2

__all__ = ["LANDING_LEAD", "EffectTargets", "chain_scale", "effect_targets", "root_scale", "yaw_of"]


def yaw_of(R: np.ndarray) -> float:
    """Heading yaw [rad] of a rotation (3, 3): the angle of its x axis in the ground plane."""
    return math.atan2(float(R[1, 0]), float(R[0, 0]))


def _rz(yaw: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotations about z by ``yaw`` (T,)."""
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.zeros((len(yaw), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def _segment_length(body: Body, point: str, rest: Any = None) -> float:
    """Length [m] of the demonstrator's limb to ``point``'s tip: the distances between the
    successive joints (bases of the movable segments) on the path from the root, and from
    the last to the tip (as :func:`_frame_chain_length` measures the imitator's); ``rest``:
    the body's rigid FK at rest, if already computed."""
    if point == ROOT:
        return 0.0
    pts = body.fk_rigid(body.rest_state()) if rest is None else rest
    i = body.segment_index(point)
    chain = [pts.tip[i]]
    while i >= 0:
        seg = body.segments[i]
        if seg.is_movable("theta") or seg.is_movable("phi"):
            chain.append(pts.base[i])
        i = body.parent_index[i]
    return float(sum(np.linalg.norm(a - b) for a, b in itertools.pairwise(chain)))


def _frame_chain_length(robot: Any, frame: str) -> float:
    """Length [m] of the imitator's limb to ``frame``: the joint placements on the path from
    the root, but the first joint's (where the limb is attached to the trunk), plus the
    frame's own placement."""
    model = robot.model
    f = model.frames[robot.frame_id(frame)]
    total = float(np.linalg.norm(f.placement.translation))
    j = int(f.parentJoint)
    path = []
    while j > 0:
        if model.joints[j].shortname() != "JointModelFreeFlyer":
            path.append(j)
        j = int(model.parents[j])
    for j in path[:-1]:  # path[-1]: the joint nearest the root (the limb's attachment)
        total += float(np.linalg.norm(model.jointPlacements[j].translation))
    return total


def chain_scale(body: Body, point: str, robot: Any, frame: str, rest: Any = None) -> float:
    """The default scale of a pair: the imitator limb's length over the demonstrator's
    (:func:`_frame_chain_length` / the movable segments to the point); 1 where either has
    no limb (a root, a frame on the trunk). ``rest``: the body's rigid FK at rest."""
    a, b = _segment_length(body, point, rest), _frame_chain_length(robot, frame)
    return b / a if a > 1e-9 and b > 1e-9 else 1.0


def root_scale(robot_root_height: float, demonstrator_root_height: float) -> float:
    """How far the imitator's root travels per metre of the demonstrator's: the ratio of
    the roots' heights above the ground when standing (0 if either is not above it)."""
    if robot_root_height <= 1e-6 or demonstrator_root_height <= 1e-6:
        return 0.0
    return robot_root_height / demonstrator_root_height


@dataclass(frozen=True, eq=False)
class EffectTargets:
    """The effect targets of one run (module doc), T demonstration steps, P pairs.

    Attributes:
        pairs: The pairs (P,).
        weights, scales: (P,) each pair's weight and scale ``s_k``.
        offsets: (P, 3) ``o^b_k``, the frames' offsets in the standing pose [m].
        relative: (T, P, 3) ``rel_k(t)`` (imitator heading frame, about its root) [m].
        absolute: (T, P, 3) ``abs_k(t)`` (world) [m].
        root: (T, 3) ``r^b(t)`` [m]; heading: (T,) ``psi_b(t)`` [rad].
        root_scale: ``s_r``.
        contact_names: (F,) the demonstrator foot points whose contact is labelled.
        contact: (T, F) bool, the labels (:func:`~bodymap.effects.contacts.source_contacts`).
        pair_contact: (P,) index into ``contact_names`` of the label each pair follows, -1
            for none.
        source: (T, P, 3) the demonstrator's points in the world (unscaled) [m].
        source_heading: (T,) the demonstrator's heading yaw ``psi_a`` [rad].
        base: (7,) the base pose the imitator stands on at the start (a free-standing
            robot; the pose of the rows of a run whose world observed no base), or None.
    """

    pairs: tuple[EffectPair, ...]
    weights: np.ndarray
    scales: np.ndarray
    offsets: np.ndarray
    relative: np.ndarray
    absolute: np.ndarray
    root: np.ndarray
    heading: np.ndarray
    root_scale: float
    contact_names: tuple[str, ...]
    contact: np.ndarray
    pair_contact: np.ndarray
    source: np.ndarray
    source_heading: np.ndarray
    base: np.ndarray | None = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.pairs)

    @property
    def frames(self) -> tuple[str, ...]:
        return tuple(p.frame for p in self.pairs)

    def __len__(self) -> int:
        return len(self.pairs)

    def arrays(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """The trace's arrays at the demonstration steps ``idx`` (EFFECTS.md's keys)."""
        return {
            "effect_names": np.array(self.names),
            "effect_target": self.absolute[idx],
            "effect_root_target": self.root[idx],
            "effect_heading_target": self.heading[idx],
            "contact_names": np.array(self.contact_names),
            "contact_source": self.contact[idx],
            "effect_source": self.source[idx],
            "effect_source_heading": self.source_heading[idx],
        }


def _points(body: Body, tips: np.ndarray, pairs: Sequence[EffectPair]) -> np.ndarray:
    """(T, P, 3) the pairs' demonstrator points from the body's tips (T, n_seg, 3)."""
    out = np.zeros((tips.shape[0], len(pairs), 3))
    for k, p in enumerate(pairs):
        if p.point != ROOT:
            out[:, k] = tips[:, body.segment_index(p.point)]
    return out


def effect_targets(pairs: Sequence[EffectPair], demonstration: Any, robot: Any,
                   standing_state: np.ndarray, standing_base: np.ndarray | None,
                   placement: Any = None, contact_options: dict[str, float] | None = None
                   ) -> EffectTargets:
    """The run's :class:`EffectTargets` (module doc).

    Args:
        pairs: The map's effect pairs.
        demonstration: The demonstration (its body, states (T, n) and dt).
        robot: The imitator (:class:`bodymap.robot.Robot`).
        standing_state: (m,) the imitator's standing pose, in the robot's own DOF order.
        standing_base: (7,) its base pose standing on the ground (a free-standing robot), or
            None (a mounted one: its root does not travel).
        placement: The clip's :class:`~bodymap.motion.perception.clips.ClipPlacement`, or
            None (the demonstrator stands at the origin, heading 0).
        contact_options: Keyword arguments of :func:`source_contacts`.

    Raises:
        UnknownNameError: a point the demonstrator body has no segment of, or a frame the
            imitator has no link of (lists the valid names).
        ConfigError: a contact label that is not a foot point.
    """
    body: Body = demonstration.body
    pairs = tuple(pairs)
    for p in pairs:
        if p.point != ROOT and p.point not in body.segment_names:
            raise UnknownNameError(f"effect point of {body.name!r}", p.point,
                                   (ROOT, *body.segment_names))
        robot.frame_id(p.frame)  # raises UnknownNameError with the links
        if p.contact is not None and p.contact not in body.segment_names:
            raise ConfigError(f"effect {p.name}: contact {p.contact!r} is no segment of "
                              f"{body.name!r}; expected one of its feet "
                              f"({', '.join(f for f in FOOT_POINTS if f in body.segment_names)})")
    states = np.asarray(demonstration.states, dtype=float)
    T, P = len(states), len(pairs)
    rest_tips = body.tips_rigid(body.rest_state())
    feet_rest = [rest_tips[0, body.segment_index(f)] for f in FOOT_POINTS
                 if f in body.segment_names]
    body_height = -min(float(f[2]) for f in feet_rest) if feet_rest else 0.0
    # the demonstrator: where it is, how tall (its root above its lowest foot), its points
    if placement is not None:
        r_a, psi_a = np.asarray(placement.root, dtype=float), np.asarray(placement.heading)
        feet = [placement.tips[f] for f in FOOT_POINTS if f in placement.tips]
        ground = min(float(f[:, 2].min()) for f in feet) if feet else 0.0
        demo_height = float(r_a[0, 2]) - ground
    else:
        r_a, psi_a = np.zeros((T, 3)), np.zeros(T)
        demo_height = body_height
    size = demo_height / body_height if demo_height > 1e-6 and body_height > 1e-6 else 1.0
    o_a = size * _points(body, body.tips_rigid(states), pairs)
    if placement is not None:  # the clip's own markers where it has them: nothing clipped
        turn_a = _rz(psi_a)
        for k, p in enumerate(pairs):
            if p.point in placement.tips:
                o_a[:, k] = np.einsum("tji,tj->ti", turn_a, placement.tips[p.point] - r_a)
    o_a_rest = size * _points(body, rest_tips, pairs)[0]
    # the imitator standing
    floating = standing_base is not None and bool(getattr(robot, "floating_base", False))
    robot.update(np.asarray(standing_state, dtype=float), standing_base if floating else None)
    root_id = robot.frame_id(robot.root_link)
    r0 = robot.frame_position(root_id)
    psi0 = yaw_of(robot.frame_rotation(root_id))
    Rz0 = _rz(np.array([psi0]))[0]
    offsets = np.array([Rz0.T @ (robot.frame_position(p.frame) - r0) for p in pairs]
                       ).reshape(P, 3)
    rest_fk = body.fk_rigid(body.rest_state())
    scales = np.array([p.scale if p.scale is not None else
                       chain_scale(body, p.point, robot, p.frame, rest_fk) / size
                       for p in pairs])
    relative = offsets[None] + scales[None, :, None] * (o_a - o_a_rest[None])
    source = r_a[:, None, :] + np.einsum("tij,tpj->tpi", _rz(psi_a), o_a)
    s_r = root_scale(float(r0[2]), demo_height) if floating else 0.0
    turn = _rz(np.array([psi0 - psi_a[0]]))[0]
    root = r0[None] + s_r * (r_a - r_a[0]) @ turn.T
    heading = psi0 + (psi_a - psi_a[0])
    absolute = root[:, None, :] + np.einsum("tij,tpj->tpi", _rz(heading), relative)
    # the contact labels of the demonstrator's feet
    names = contact_names(pairs)
    if names:
        if placement is not None and all(n in placement.tips for n in names):
            foot_points = np.stack([placement.tips[n] for n in names], axis=1)
        else:  # the body's own tips, placed at the root
            foot_points = r_a[:, None, :] + np.einsum(
                "tij,tpj->tpi", _rz(psi_a),
                size * _points(body, body.tips_rigid(states), [EffectPair(n, "") for n in names]))
        contact = source_contacts(foot_points, float(demonstration.dt),
                                  **(contact_options or {}))
    else:
        contact = np.zeros((T, 0), dtype=bool)
    pair_contact = np.array([-1 if p.contact is None else names.index(p.contact) for p in pairs],
                            dtype=np.intp)
    # the imitator starts standing where the demonstrator's feet on the ground are: the
    # targets move so that those feet's start targets are, on average, where they stand
    stance0 = [k for k in np.flatnonzero(pair_contact >= 0) if contact[0, pair_contact[k]]]
    if floating and stance0:
        shift = np.zeros(3)
        shift[:2] = np.mean([r0[:2] + (Rz0 @ offsets[k])[:2] - absolute[0, k, :2]
                             for k in stance0], axis=0)
        root = root + shift
        absolute = absolute + shift
    # while its demonstrator foot is in contact a frame is on the ground: at the height it
    # stands at (the ground of the standing pose is z = 0)
    # (and from LANDING_LEAD steps before it lands: the frame lags its target by a step or
    # two, and is then down when the label comes on)
    for k in np.flatnonzero(pair_contact >= 0):
        on = contact[:, pair_contact[k]].copy()
        for lead in range(1, LANDING_LEAD + 1):
            on[:-lead] |= contact[lead:, pair_contact[k]]
        absolute[on, k, 2] = r0[2] + offsets[k, 2]
    weights = np.array([p.weight for p in pairs], dtype=float)
    return EffectTargets(pairs, weights, scales, offsets, relative, absolute, root, heading,
                         s_r, names, contact, pair_contact, source, psi_a,
                         None if not floating else np.asarray(standing_base, dtype=float))
