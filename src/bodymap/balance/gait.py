"""The foot-phase planner: which feet are held, unloading, in the air, landing, recovering.

Each foot has a phase: *stance* (held, in the support polygon), *unloading* (still held, out
of the polygon) and *swing* (free). Given a step's kinematics (the contact points, the CoM,
the feet's lift above their ground and where the subgoal would put them), the planner
(:class:`GaitPlanner`) advances the phases; each change gives a frozen
:class:`GaitDecision`, which the QP consumes (held feet, stance feet, quiet feet, the
polygon's points, the layout key).

A foot is *wanted up* while the subgoal, set on the pose the robot stood in at the start,
puts it more than ``lift_height`` above the lowest foot (down again below half of that), or
moves it more than ``move_threshold`` from where it stood. When the wanted set changes, the
feet wanted up are taken highest first, each only if the feet left on the ground still
support the CoM with the margin: a polygon with inradius above ``margin``, or a line (two
point feet: a trot's diagonal pair) that the CoM is already near, within ``margin +
line_margin``. Those feet are unloaded together: the CoM is brought inside the remaining
support (a polygon: ``unload_depth`` of the way to its deepest point), meanwhile the legs
they carry do not imitate (they are *quiet*), then they are released. A foot lands, and is
held again, once it is no longer wanted up and back on the ground. Should the CoM leave the
support of the feet on the ground, every foot in the air is put down at once and goes up
again only once the subgoal has let it down. The options are those of
:class:`bodymap.balance.options.BalanceOptions`.

Feet that follow the demonstrator's contacts (:meth:`GaitPlanner.follow`: a map's effect
pairs name whose contact each robot foot follows, :mod:`bodymap.effects`) keep the
demonstrator's timing instead: such a foot lifts as soon as its label is off (no weight
shift is waited for: keeping the CoM over what is left of the support is then the balance
constraints' work, bringing it back along their profile) and is held again, where it is put
down, as soon as its label is on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from bodymap.balance import _feet_kernels, _geometry_kernels
from bodymap.balance.options import BalanceOptions

__all__ = [
    "PHASE_NAMES",
    "STANCE",
    "SWING",
    "UNLOADING",
    "GaitDecision",
    "GaitPlanner",
    "line_width",
]

# foot phases (recorded per step as ``foot_phase``)
SWING, UNLOADING, STANCE = 0, 1, 2
PHASE_NAMES = {SWING: "swing", UNLOADING: "unloading", STANCE: "stance"}


class HeightPredictor(Protocol):
    """Where the subgoal would put the feet (:class:`bodymap.balance.contacts.FootPrediction`)."""

    track_moves: bool
    moved: np.ndarray

    def heights(self, subgoal: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True, eq=False)
class GaitDecision:
    """What the QP of a step is built on, for one combination of foot phases.

    Attributes:
        phases: (n_feet,) each foot's phase.
        held: The feet held on the ground (stance and unloading).
        stance: The feet whose contact points span the support polygon.
        quiet: The held feet the subgoal wants up (their legs' imitated DOFs do not imitate).
        polygon_rows: (k,) the rows of the contact points that span the polygon.
        air_points: The contact points (rows) of the feet in the air (kept above the ground).
        held_mask: (n_feet,) the held feet (read-only).
        phase_array: (n_feet,) int8 the phases, as recorded (read-only).
        stance_bytes: The stance feet's mask (n_feet,) bool as bytes (compared every step).
        unloading: Some foot is unloading.
        line_width: Half-width [m] of the band a line support of the stance feet stands for.
    """

    phases: tuple[int, ...]
    held: tuple[int, ...]
    stance: tuple[int, ...]
    quiet: tuple[int, ...]
    polygon_rows: np.ndarray
    air_points: tuple[int, ...]
    held_mask: np.ndarray
    phase_array: np.ndarray
    stance_bytes: bytes
    unloading: bool
    line_width: float

    @property
    def key(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """The QP layout this decision needs: ``(held, quiet)``."""
        return (self.held, self.quiet)


def line_width(options: BalanceOptions, n_feet: int) -> float:
    """Half-width [m] of the band a line support of ``n_feet`` feet stands for (0: none; a
    single foot's line never counts)."""
    if options.line_margin > 0 and n_feet > 1:
        return options.margin + options.line_margin
    return 0.0


def _member(a: np.ndarray, values: Sequence[int]) -> np.ndarray:
    """``np.isin(a, values)`` for a few small integers (np.isin costs ~15 us a call here)."""
    v = set(values)
    return np.fromiter((int(x) in v for x in a), dtype=bool, count=len(a))


class GaitPlanner:
    """The feet's phases of one rig, advanced step by step (module doc).

    Args:
        options: The balance options (margins, heights, tolerances).
        owner: (k,) the foot of each contact point.
        affected: (n_feet,) which feet some imitated DOF moves (only those may be lifted).
        foot_eps: Per foot, the imitated DOFs (indices) that move it (compared with the
            subgoal before a foot lands).
        eps_idx: The imitated DOFs (a new subgoal is one that changes them).
    """

    def __init__(self, options: BalanceOptions, owner: np.ndarray, affected: Sequence[bool],
                 foot_eps: Sequence[np.ndarray], eps_idx: np.ndarray) -> None:
        self.options = options
        self.margin = options.margin
        self._owner = owner
        self._n = len(affected)
        self._affected = list(affected)
        self._foot_eps = list(foot_eps)
        self._eps_idx = eps_idx
        self._decisions: dict[tuple[int, ...], GaitDecision] = {}
        self._points: dict[tuple[int, ...], np.ndarray] = {}
        self._predict: HeightPredictor | None = None
        self.phases = [STANCE] * self._n
        self.landed: list[int] = []
        self.unload_margin = self.margin
        self.decision: GaitDecision | None = None
        self._want = [False] * self._n
        self._want_height = [0.0] * self._n
        self._grounded = [False] * self._n
        self._lift_key: Any = None
        self._key_stale = True
        self._last_sub = b""
        self._labels: list[int] = [-1] * self._n
        self._follows = False
        self._last_contact = b""

    def follow(self, labels: Sequence[int]) -> None:
        """Which contact label each foot follows (n_feet,): an index into the ``contact``
        array :meth:`advance` is given, -1 for a foot the subgoal's heights decide."""
        if len(labels) != self._n:
            raise ValueError(f"{len(labels)} contact labels for {self._n} feet")
        self._labels = [int(v) for v in labels]
        self._follows = any(v >= 0 for v in self._labels)

    @property
    def lifts(self) -> bool:
        """Some foot may be lifted (by the subgoal, or by a contact label it follows)."""
        return any(self._affected) or any(v >= 0 for v in self._labels)

    @property
    def com_margin(self) -> float:
        """The margin [m] the CoM keeps inside the polygon this step (the unloading margin
        while a foot unloads)."""
        return self.unload_margin if self.decision.unloading else self.margin

    def start(self, heights: np.ndarray, ground: float,
              predict: HeightPredictor | None = None) -> GaitDecision:
        """A run's first step: feet within ``contact_tol`` of the ``ground`` [m] (their
        ``heights`` (n_feet,) [m]) stand, the others swing; nothing is wanted up."""
        tol = self.options.contact_tol
        self.phases = [STANCE if heights[i] <= ground + tol else SWING for i in range(self._n)]
        self._predict = predict
        self._want = [False] * self._n
        self._want_height = [0.0] * self._n
        self._grounded = [False] * self._n
        self._lift_key = None
        self._key_stale = True
        self._last_sub = b""
        self._last_contact = b""
        self.unload_margin = self.margin
        self.landed = []
        return self.decide()

    def decide(self) -> GaitDecision:
        """The decision of the phases as they are now (after a change)."""
        phases = tuple(self.phases)
        d = self._decisions.get(phases)
        if d is None:
            d = self._decisions[phases] = self._decision_of(phases)
        quiet = tuple(i for i in d.held if self._want[i])
        if quiet != d.quiet:
            d = GaitDecision(d.phases, d.held, d.stance, quiet, d.polygon_rows, d.air_points,
                             d.held_mask, d.phase_array, d.stance_bytes, d.unloading,
                             d.line_width)
        self.decision = d
        self._key_stale = True
        return d

    def _decision_of(self, phases: tuple[int, ...]) -> GaitDecision:
        n = self._n
        held = tuple(i for i in range(n) if phases[i] != SWING)
        stance = tuple(i for i in range(n) if phases[i] == STANCE)
        owner = self._owner
        held_mask = _member(np.arange(n), held)
        held_mask.setflags(write=False)
        phase_array = np.array(phases, dtype=np.int8)
        phase_array.setflags(write=False)  # recorded every step, never changed
        return GaitDecision(
            phases, held, stance, (), np.flatnonzero(_member(owner, stance)),
            tuple(int(k) for k in np.flatnonzero(~_member(owner, held))), held_mask,
            phase_array, _member(np.arange(n), stance).tobytes(), UNLOADING in phases,
            line_width(self.options, len(stance)))

    def advance(self, state: np.ndarray, subgoal: np.ndarray, support: float,
                com_xy: np.ndarray, pts: np.ndarray, lift: np.ndarray,
                contact: np.ndarray | None = None) -> bool:
        """Advance the feet's phases by one step; True if a phase, or which held feet are
        wanted up, changed (then :meth:`decide`). The feet that landed (to be held where
        they are put down) are :attr:`landed`.

        Args:
            state: (m,) the joint state [rad].
            subgoal: (m,) the subgoal [rad].
            support: The CoM's signed distance to the stance feet's polygon [m].
            com_xy: (2,) the CoM over the ground [m].
            pts: (k, 3) the contact points [m].
            lift: (n_feet,) each foot's height above its ground [m].
            contact: (F,) bool the demonstrator's contact labels of this step (the feet
                that :meth:`follow` them are wanted up while theirs is off), or None.
        """
        if self.landed:
            self.landed = []
        opt = self.options
        changed = False
        held = self.decision.held
        sub = subgoal[self._eps_idx].tobytes()
        if sub != self._last_sub:
            self._last_sub = sub
            z = self._predict.heights(subgoal).tolist()
            low = min(z)
            above = [h - low for h in z]
            # wanted up above lift_height, down again below half of it (no chatter); plain
            # floats and bools: a few feet, numpy's per-call cost would dominate
            up, down = opt.lift_height, 0.5 * opt.lift_height
            want = [a and h > (down if w else up)
                    for a, h, w in zip(self._affected, above, self._want)]
            if self._predict.track_moves:
                thr = opt.move_threshold
                want = [w or (a and m > thr)
                        for w, a, m in zip(want, self._affected, self._predict.moved.tolist())]
            self._want_height = above
            if contact is not None:
                want = self._labelled(want, contact)
            changed = self._set_want(want, held)
        elif contact is not None and contact.tobytes() != self._last_contact:
            changed = self._set_want(self._labelled(list(self._want), contact), held)
        phases, want, grounded = self.phases, self._want, self._grounded
        if self._follows:
            changed |= self._follow_labels()
        if self._key_stale:  # the wants or a phase changed since the key was made
            self._key_stale = False
            ground = tuple(i for i in range(self._n) if phases[i] != SWING)
            key = (ground, tuple(i for i in ground if want[i] and not grounded[i]))
        else:
            key = self._lift_key
        if key != self._lift_key:
            self._lift_key = key
            return self._choose(key, pts, com_xy) or changed
        if self.decision.unloading and support >= self.unload_margin - opt.release_tol:
            for i in range(self._n):
                if phases[i] == UNLOADING:
                    phases[i] = SWING
            return True
        if len(held) == self._n:
            return changed
        if support < -self.margin:
            # the CoM has left the support of the feet on the ground (physics does not always
            # do what the step planned): every foot in the air is put down at once, and
            # lifted again only once the subgoal has let it down
            for i in range(self._n):
                if phases[i] == SWING and self._labels[i] < 0:
                    phases[i] = STANCE
                    self.landed.append(i)
                    grounded[i] = True
            return True
        tol = opt.contact_tol
        for i in range(self._n):
            if phases[i] == SWING and not want[i] and lift[i] <= tol and self._labels[i] < 0:
                # land once its leg is where the subgoal wants it, or once it is down on the
                # ground (which then keeps the leg from getting there)
                k = self._foot_eps[i]
                if (not len(k) or lift[i] <= 0.25 * tol
                        or _feet_kernels.largest_gap(subgoal, state, k) <= opt.land_tol):
                    phases[i] = STANCE
                    self.landed.append(i)
                    changed = True
        return changed

    def _follow_labels(self) -> bool:
        """The feet that follow a label: lifted as soon as it is off (the demonstrator's
        timing; no weight shift is waited for), held again as soon as it is on (anchored on
        the ground below where the foot is, levelled: the held foot's correction puts it
        down within a few steps). True if a phase changed."""
        changed = False
        phases = self.phases
        for i, f in enumerate(self._labels):
            if f < 0:
                continue
            if self._want[i] and phases[i] != SWING:
                phases[i] = SWING
                changed = True
            elif not self._want[i] and phases[i] == SWING:
                phases[i] = STANCE
                self.landed.append(i)
                changed = True
        if changed:
            self._key_stale = True
        return changed

    def _labelled(self, want: list[bool], contact: np.ndarray) -> list[bool]:
        """``want`` with the feet that follow a label wanted up while it is off."""
        self._last_contact = contact.tobytes()
        return [w if f < 0 else not bool(contact[f]) for w, f in zip(want, self._labels)]

    def _set_want(self, want: list[bool], held: tuple[int, ...]) -> bool:
        """Take a new set of feet wanted up; True if the held feet wanted up changed."""
        if want == self._want:  # (most new subgoals change no foot's want)
            return False
        # a foot put down early may go again once unwanted
        self._grounded = [g and w for g, w in zip(self._grounded, want)]
        self._want = want
        self._key_stale = True
        return tuple(i for i in held if want[i]) != self.decision.quiet

    def _choose(self, key: tuple[tuple[int, ...], tuple[int, ...]], pts: np.ndarray,
                com_xy: np.ndarray) -> bool:
        """Which of the feet wanted up (``key[1]``) can go: the highest wanted first, each
        only if the feet left on the ground (of ``key[0]``) still support a CoM with the
        margin; those unload, the others stand. True if a phase changed."""
        ground, wanted = key
        chosen: list[int] = []
        cap, line = 0.0, False
        h = self._want_height
        for i in sorted(wanted, key=lambda i: -h[i]):
            c, on_line = self.capacity(
                tuple(j for j in ground if j != i and j not in chosen), pts, com_xy)
            if c > self.margin:
                chosen.append(i)
                cap, line = c, on_line
        changed = False
        phases = self.phases
        for i in ground:
            phase = UNLOADING if i in chosen else STANCE
            changed |= phases[i] != phase
            phases[i] = phase
        if chosen:
            # shift the weight well inside a smaller polygon, not just to its edge: the
            # lifted legs' swing then has room either way (a line support is dynamic:
            # anywhere in its band is as good)
            self.unload_margin = (self.margin if line
                                  else max(self.margin, self.options.unload_depth * cap))
        return changed

    def capacity(self, feet: tuple[int, ...], pts: np.ndarray,
                 com_xy: np.ndarray) -> tuple[float, bool]:
        """``(inradius [m], is a line)`` of the support the feet on the ground ``feet`` would
        give; the inradius is 0 for a line support the CoM is not over already (a weight
        shift onto a line is a shift to the edge of the polygon of all feet: the diagonal of
        a trot passes through the middle, the line of the two front feet does not)."""
        if not feet:
            return 0.0, True
        rows = self._points.get(feet)
        if rows is None:
            rows = self._points[feet] = np.flatnonzero(_member(self._owner, feet))
        return _geometry_kernels.capacity(
            np.ascontiguousarray(pts[rows, :2]), 1e-9, line_width(self.options, len(feet)),
            float(com_xy[0]), float(com_xy[1]))

