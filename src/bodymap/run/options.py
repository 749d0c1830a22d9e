"""The options of a run, typed and frozen, each checked once (the error names the option).

One :class:`RunOptions` says how a run is done, whatever the command:

* :class:`WorldOptions`: kinematic integration or PyBullet physics, a free base, a video;
* :class:`ControllerOptions`: the paper's rule or the QP, its gain and rate cap, and the
  QP's metric weights, norm and solver (given ones; the rest are
  :class:`~bodymap.control.options.QPOptions`' defaults);
* :class:`~bodymap.balance.options.BalanceOptions`: whether and how a free-standing rig
  keeps its balance (composed as is);
* the run's tolerance, step cap, forward kinematics and start perturbation.

:class:`SubgoalOptions` (reactive or a memory) and :class:`OutputOptions` (the run folder,
figures) are the command line's other choices. :mod:`bodymap.run.factory` builds worlds,
controllers and subgoals from these; nothing else reads them apart. Every default is
written once, here or in the composed classes; the command line takes its defaults from
these classes. A bad value raises :class:`~bodymap.errors.ConfigError` naming the command
line's flag (``--gain 1.5: expected a fraction in (0, 1]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bodymap.balance.options import BalanceOptions
from bodymap.errors import ConfigError
from bodymap.limits import MAX_START_NOISE, MAX_STEPS

__all__ = ["ControllerOptions", "OutputOptions", "RunOptions", "SubgoalOptions",
           "WorldOptions"]

WORLDS = ("kinematic", "pybullet")
CONTROLLERS = ("paper", "qp")
GRANULARITIES = ("every", "keypoints", "end")


def _bad(flag: str, value: Any, expected: str) -> ConfigError:
    return ConfigError(f"{flag} {value!r}: expected {expected}")


@dataclass(frozen=True)
class WorldOptions:
    """The world of a run.

    Attributes:
        kind: ``"kinematic"`` (states applied within the ranges) or ``"pybullet"`` (physics:
            a rig on its mount, or free on its feet). ``--world``
        free_base: The imitator stands free on its feet (PyBullet) and has a floating base
            (the QP); None: the robot's own choice (a named robot, e.g. the a1, stands free;
            a paper body is mounted). ``--free-base``
        video: A ``.gif`` or ``.mp4`` path for an offscreen video (in the kinematic world:
            the run's poses replayed in PyBullet when it ends). ``--video``
        video_size: ``(width, height)`` of the video [px]. ``--video-size WxH``
        video_view: The camera's angle (:data:`bodymap.sim.video.VIEWS`). ``--video-view``
    """

    kind: str = "kinematic"
    free_base: bool | None = None
    video: str | None = None
    video_size: tuple[int, int] = (480, 360)
    video_view: str = "front"

    def __post_init__(self) -> None:
        if self.kind not in WORLDS:
            raise _bad("--world", self.kind, "'kinematic' or 'pybullet'")
        if self.free_base is not None:
            object.__setattr__(self, "free_base", bool(self.free_base))
        if self.video is not None:
            object.__setattr__(self, "video", str(self.video))
        size = tuple(self.video_size)
        if len(size) != 2 or not all(isinstance(v, int) and 8 <= v <= 4096 for v in size):
            raise _bad("--video-size", self.video_size, "WIDTHxHEIGHT, each 8..4096 px")
        object.__setattr__(self, "video_size", size)
        if self.video is not None:
            from bodymap.sim.video import VIEWS  # PyBullet's module: imported for a video only

            if self.video_view not in VIEWS:
                raise _bad("--video-view", self.video_view, " or ".join(map(repr, VIEWS)))


@dataclass(frozen=True)
class ControllerOptions:
    """The controller of a run.

    Attributes:
        kind: ``"paper"`` (Sec. VI-A: a fraction of the error per step, rate-capped) or
            ``"qp"`` (one QP per step: the induced metrics under joint limits, velocity
            bounds and balance). ``--controller``
        gain: Fraction of the error removed per step, (0, 1]. ``--gain``
        rate_limit: Cap per DOF [rad/step] (``inf``: none); None: the command's default
            (a scenario's own cap; retargeting: the URDF's velocity limits). ``--rate-limit``
        weights: QP: ``(relative, absolute, action[, effect])`` weights of the induced
            metrics; None: the QP's default. ``--weights``
        norm: QP: ``"l2"`` or ``"l1"``; None: the QP's default. ``--norm``
        solver: QP: the solver's name; None: the QP's default. ``--solver``
        self_collision: QP: keep the robot's links apart; None: the QP's default (off).
            ``--self-collision``
        collision_margin: QP: the distance kept between links [m]; None: the QP's default.
            ``--collision-margin``
        ground: QP: keep every link of a free-standing robot above the ground; None: the
            QP's default (off). ``--ground``

    ``weights``, ``norm``, ``solver`` and the collision options given with the paper's rule are an error naming the
    flag (they would be ignored).
    """

    kind: str = "paper"
    gain: float = 0.5
    rate_limit: float | None = None
    weights: tuple[float, ...] | None = None
    norm: str | None = None
    solver: str | None = None
    self_collision: bool | None = None
    collision_margin: float | None = None
    ground: bool | None = None

    def __post_init__(self) -> None:
        if self.kind not in CONTROLLERS:
            raise _bad("--controller", self.kind, "'paper' or 'qp'")
        if not (0 < self.gain <= 1):
            raise _bad("--gain", self.gain, "a fraction in (0, 1]")
        if self.rate_limit is not None and not (self.rate_limit > 0):
            raise _bad("--rate-limit", self.rate_limit, "a positive cap [rad/step] or inf")
        if self.weights is not None:
            object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        # the QP's own checks, once, with the flag named
        from bodymap.control.options import QPOptions

        for flag, key in (("--weights", "weights"), ("--norm", "norm"), ("--solver", "solver"),
                          ("--self-collision", "self_collision"),
                          ("--collision-margin", "collision_margin"), ("--ground", "ground")):
            value = getattr(self, key)
            if value is not None and self.kind != "qp":
                raise ConfigError(f"{flag} {value!r} applies to --controller qp only (the "
                                  f"{self.kind} controller has no {key})")
            if value is not None:
                try:
                    QPOptions(**{key: value})
                except ConfigError as e:
                    raise ConfigError(f"{flag} {value!r}: {e}") from None

    def qp_given(self) -> dict[str, Any]:
        """The QP options this run sets (``weights``, ``norm``, ``solver``, the collision
        options, where given)."""
        return {k: getattr(self, k) for k in ("weights", "norm", "solver", "self_collision",
                                              "collision_margin", "ground")
                if getattr(self, k) is not None}


@dataclass(frozen=True)
class RunOptions:
    """Options of a run (``bodymap run``, ``compare``, ``demo``, ``retarget``).

    ``world`` and ``controller`` may be given as a kind's name: ``RunOptions(world="pybullet",
    controller="qp")`` is ``RunOptions(WorldOptions("pybullet"), ControllerOptions("qp"))``.

    Attributes:
        world: :class:`WorldOptions`.
        controller: :class:`ControllerOptions`.
        balance: :class:`~bodymap.balance.options.BalanceOptions` (``--balance``,
            ``--margin``).
        max_steps: Step cap, at most :data:`~bodymap.limits.MAX_STEPS`. ``--max-steps``
        tol: Final tolerance on the induced relative-state L1 metric [rad]. ``--tol``
        fk: ``"paper"`` or ``"rigid"`` forward kinematics for the pictures and paths; None:
            the paper's in the kinematic world, the rigid chain in PyBullet (retargeting:
            the rigid chain). ``--fk``
        seed: With ``start_noise`` > 0, seeds a random perturbation of the imitator's
            start; an integer >= 0. ``--seed``
        start_noise: Std-dev [rad] of that perturbation (clipped to the ranges), at most
            :data:`~bodymap.limits.MAX_START_NOISE`. ``--start-noise``
        allow_limit_targets: Retargeting: run a map that targets some joint outside its
            limits on more than 5 % of a clip's frames (refused otherwise; the counts are in
            ``summary.json`` either way). ``--allow-limit-targets``
    """

    world: WorldOptions = field(default_factory=WorldOptions)
    controller: ControllerOptions = field(default_factory=ControllerOptions)
    balance: BalanceOptions = field(default_factory=BalanceOptions)
    max_steps: int = 5000
    tol: float = 1e-3
    fk: str | None = None
    seed: int = 0
    start_noise: float = 0.0
    allow_limit_targets: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.world, str):
            object.__setattr__(self, "world", WorldOptions(self.world))
        if isinstance(self.controller, str):
            object.__setattr__(self, "controller", ControllerOptions(self.controller))
        for name, cls in (("world", WorldOptions), ("controller", ControllerOptions),
                          ("balance", BalanceOptions)):
            if not isinstance(getattr(self, name), cls):
                raise ConfigError(f"{name}={getattr(self, name)!r}; expected a {cls.__name__}")
        if not 1 <= int(self.max_steps) <= MAX_STEPS:
            raise _bad("--max-steps", self.max_steps, f"an integer in 1..{MAX_STEPS}")
        if not (self.tol > 0 and math.isfinite(self.tol)):
            raise _bad("--tol", self.tol, "a positive tolerance [rad]")
        if self.fk not in (None, "paper", "rigid"):
            raise _bad("--fk", self.fk, "'paper' or 'rigid'")
        if not (0 <= self.start_noise <= MAX_START_NOISE):
            raise _bad("--start-noise", self.start_noise,
                       f"a std-dev in 0..{MAX_START_NOISE:.4g} [rad]")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise _bad("--seed", self.seed, "an integer >= 0 (the random generator's seed)")
        object.__setattr__(self, "max_steps", int(self.max_steps))

    def summary(self) -> dict[str, Any]:
        """The world and balance choices of the run (its summary's ``world_options``)."""
        out: dict[str, Any] = {"free_base": self.world.free_base, "video": self.world.video,
                               **({"video_size": list(self.world.video_size),
                                   "video_view": self.world.video_view}
                                  if self.world.video else {}),
                               "balance": self.balance.enabled, "margin": self.balance.margin}
        c = self.controller
        if c.kind == "qp":
            out.update({k: v for k, v in c.qp_given().items() if k != "weights"})
        return out


@dataclass(frozen=True)
class SubgoalOptions:
    """Where the subgoals come from (``bodymap run/compare/retarget --subgoals ...``).

    Attributes:
        kind: ``"reactive"`` (the paper's: the current induced target) or ``"memory"`` (a
            :class:`~bodymap.subgoals.SubgoalMemory`). ``--subgoals``
        granularity: How the demonstration is cut into subgoals: ``"every"``,
            ``"keypoints"`` or ``"end"``. ``--granularity``
        every: With ``"every"``: one subgoal per this many steps (>= 1). ``--every``
        threshold: With ``"keypoints"``: a key point once the target has moved this far on
            the induced L1 metric [rad] (> 0). ``--threshold``
        reach_tol: A subgoal is reached within this induced L1 distance [rad] (> 0).
            ``--reach-tol``
        memory_size: Most subgoals held at once (>= 2). ``--memory-size``
        deferred: Deferred imitation: start once the demonstration is over. ``--deferred``
        give_up: Give a subgoal up after this many steps without coming closer to it
            (None: never). ``--give-up``
    """

    kind: str = "reactive"
    granularity: str = "every"
    every: int = 1
    threshold: float = 0.1
    reach_tol: float = 0.02
    memory_size: int = 10_000
    deferred: bool = False
    give_up: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("reactive", "memory"):
            raise _bad("--subgoals", self.kind, "'reactive' or 'memory'")
        if self.granularity not in GRANULARITIES:
            raise _bad("--granularity", self.granularity, "'every', 'keypoints' or 'end'")
        if int(self.every) < 1:
            raise _bad("--every", self.every, "an integer >= 1 (demonstration steps)")
        for flag, v in (("--threshold", self.threshold), ("--reach-tol", self.reach_tol)):
            if not (v > 0 and math.isfinite(v)):
                raise _bad(flag, v, "a finite distance > 0 [rad]")
        if int(self.memory_size) < 2:
            raise _bad("--memory-size", self.memory_size, "an integer >= 2")
        if self.give_up is not None and int(self.give_up) < 1:
            raise _bad("--give-up", self.give_up, "an integer >= 1 (steps)")


@dataclass(frozen=True)
class OutputOptions:
    """Where a run goes.

    Attributes:
        out: The run folder (or report folder). ``--out``
        figures: Write the PNG figures (``--no-figures`` turns them off).
    """

    out: Path
    figures: bool = True

    def __post_init__(self) -> None:
        if str(self.out) == "":  # Path("") would be the current folder
            raise _bad("--out", "", "a folder's path, not an empty string")
        object.__setattr__(self, "out", Path(self.out))
