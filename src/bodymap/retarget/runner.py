"""Retargeting runs: :class:`Retargeter` (one robot and map, many clips), :func:`retarget`
(one clip), :func:`prepare` and :func:`run_prepared` (read and check; run). The world and the
controller come from :mod:`bodymap.run.factory`, the loop is :mod:`bodymap.run.session`."""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.body import Body
from bodymap.correspondence import Correspondence
from bodymap.errors import (
    BodymapError,
    ConfigError,
    CorrespondenceError,
    MotionFileError,
)
from bodymap.motion.perception import (
    ClipPerception,
)
from bodymap.motion.skeleton import MotionClip
from bodymap.retarget.checks import check_map_drives, check_targets, target_limit_counts
from bodymap.retarget.files import Retargeting, _check_output
from bodymap.retarget.maps import _declared_demonstrator, _map_file, load_map, map_names
from bodymap.retarget.motion import _DEMONSTRATORS, marker_map_for, read_motion, see_clip
from bodymap.retarget.robot_table import robot_table
from bodymap.retarget.start import RunStart, run_start
from bodymap.retarget.summary import _summary
from bodymap.robot import Robot
from bodymap.robots import Imitator, load_imitator
from bodymap.run.factory import make_controller, make_world
from bodymap.run.options import RunOptions
from bodymap.run.recorder import RunResult
from bodymap.run.session import run_imitation
from bodymap.subgoals import SubgoalSource

#: Seconds the run may go on after the clip's last frame to reach its final pose.
DEFAULT_SETTLE = 1.0

#: Seconds after the clip's last frame without coming closer to the final pose that end a
#: run's settle early (kinematic world, finite settle): a balance controller that must first
#: shift its weight away from that pose to lift a foot for it would otherwise end the motion
#: in the middle of the shift (the a1 walk: the relative-state metric 0.19 rad at the clip's
#: end, 1.6 after 1 s of settle). With physics the settle runs on: a robot that tips over
#: after the clip (the a1 after ``humanoid3d_dance_a``) is then seen to fall.
SETTLE_PATIENCE = 0.2

#: Default joint speed cap [rad/s] of a free-standing robot retargeted with the QP and balance
#: (``rate_limit`` None). The balance is quasi-static (the centre of mass over the support,
#: no dynamics): joints swung at the URDF's limits (21 rad/s on the a1) whip the body about.
#: ``tools/survey_clips.py``, the 15 shipped clips onto the a1 in PyBullet: 11 tip it over
#: uncapped, 2 at 2.5 rad/s (1 at 2, 4 at 3; 1 at 2.5 with the limit margin below); the
#: walk's tracking RMS goes from 0.081 to 0.084 rad (0.221 standing still).
BALANCE_SPEED = 2.5

#: How far inside its limits [rad] the QP keeps each joint in PyBullet: a joint held at a
#: limit under load deflects past it (the built-in quadruped's lower legs, landing in the
#: walk: by up to 0.021 rad, against the 0.002 rad the joint-limit check allows).
PHYSICS_LIMIT_MARGIN = 0.025


# --------------------------------------------------------------------------- the run
def _physics_dt(dt: float, hz: float) -> float:
    k = max(1, round(dt * hz))
    return k / hz


def _rates(imitator: Imitator, dt: float) -> dict[str, float]:
    """Per-DOF cap [rad/step]: the velocity limit (URDF, or the exported body's) times dt."""
    model = imitator.model
    if isinstance(model, Body):
        from bodymap.urdf import joint_limits

        v = joint_limits(model).velocity
    else:
        v = model.velocity_limit
    return {n: float(x) * dt for n, x in zip(model.dof_names, v)}


def _name_warnings(C: Correspondence, im: Imitator) -> tuple[str, ...]:
    """A map for an imitator of another name, matched by its DOF names: a warning."""
    names = {im.name, getattr(im.model, "name", im.name)}
    if C.imitator is None or C.imitator in names:
        return ()
    shown = " / ".join(sorted(names))
    msg = (f"map {C.name!r} is for imitator {C.imitator!r}, not {shown}; its DOF names "
           "match, so it is used")
    return (msg,)


class _Prepared:
    """Everything a run needs, read and checked; nothing written yet."""

    def __init__(self, clip: MotionClip, seen: ClipPerception, imitator: Imitator,
                 C: Correspondence, map_source: str, options: RunOptions, fk: str,
                 start: RunStart, limit_targets: dict[str, int] | None = None,
                 warnings: tuple[str, ...] = ()) -> None:
        self.clip, self.seen, self.imitator = clip, seen, imitator
        self.C, self.map_source, self.options, self.fk = C, map_source, options, fk
        self.start = start
        self.limit_targets = {} if limit_targets is None else limit_targets
        self.warnings = warnings


class Retargeter:
    """One robot and one map, any number of clips: the robot model, the map and the
    controller are loaded and checked once (:meth:`run` per clip).

    Args:
        robot: A built-in rig, a named robot or a URDF path
            (:func:`bodymap.robots.load_imitator`), or an :class:`~bodymap.robots.Imitator`.
        mapping: A correspondence file, a ready-made map's name, or a
            :class:`~bodymap.correspondence.Correspondence`; default the robot's own map.
        options: World, controller, balance, tolerance, ...
            (:class:`~bodymap.run.options.RunOptions`). The rate limit defaults to each
            joint's velocity limit times the step; the FK to ``"rigid"``.
        settle: A run stops this long [s] after the clip's last frame at the latest (or at
            ``options.max_steps``), or earlier once the final pose is reached within tol
            or (kinematic world) has come no closer for :data:`SETTLE_PATIENCE`.
            Default (None): :data:`DEFAULT_SETTLE` with reactive subgoals; no limit but
            ``max_steps`` with a subgoal memory (which pursues its subgoals after the clip).

    Raises:
        CorrespondenceError, UnknownNameError, ConfigError, RobotLoadError: bad inputs.
    """

    def __init__(self, robot: str | os.PathLike[str] | Imitator,
                 mapping: str | os.PathLike[str] | Correspondence | None = None,
                 options: RunOptions | None = None, *, settle: float | None = None) -> None:
        from bodymap.bodies import get_body

        opt = options or RunOptions()
        if settle is not None and not (settle >= 0 and math.isfinite(settle)):
            raise ConfigError(f"settle={settle!r}; expected a time >= 0 [s]")
        imitator = robot if isinstance(robot, Imitator) else load_imitator(
            robot, free_base=opt.world.free_base)
        spec = mapping if mapping is not None else imitator.default_map
        if spec is None:
            raise ConfigError(f"robot {imitator.name!r} has no ready-made map; give --map FILE "
                              f"(a correspondence file from the humanoid's DOFs to its joints; "
                              f"ready-made maps to copy from: {', '.join(map_names())})")
        demo_name = _declared_demonstrator(spec) or "humanoid"
        if demo_name not in _DEMONSTRATORS:
            raise CorrespondenceError(f"{_map_file(spec)}: demonstrator {demo_name!r}: a motion "
                                      f"clip is perceived as {' or '.join(_DEMONSTRATORS)} only")
        self.demonstrator = get_body(demo_name)
        table = robot_table(spec)
        self.correspondence, self.map_source = load_map(spec, self.demonstrator, imitator.model)
        check_map_drives(self.correspondence, self.map_source)
        self.warnings: tuple[str, ...] = _name_warnings(self.correspondence, imitator)
        if self.warnings:  # matched by its DOF names: the map's imitator name is not checked
            C = self.correspondence
            self.correspondence = Correspondence(C.matrix, C.rows, C.columns, C.demonstrator,
                                                 None, C.name, C.offset, C.effects)
        self.imitator, self.start = run_start(imitator, self.correspondence, self.demonstrator,
                                              table, opt.balance.contact_tol)
        self.options = opt
        self.fk = opt.fk or "rigid"
        self.settle = None if settle is None else float(settle)
        self._controllers: dict[float, Any] = {}

    def prepare(self, motion: str | os.PathLike[str] | MotionClip, *, bvh_up: str = "y",
                bvh_forward: str | None = None) -> _Prepared:
        """Read, check and perceive a clip (nothing run, nothing written)."""
        opt, body, C, fk = self.options, self.demonstrator, self.correspondence, self.fk
        clip = motion if isinstance(motion, MotionClip) else read_motion(
            motion, bvh_up=bvh_up, bvh_forward=bvh_forward)
        mm = marker_map_for(clip, body)
        seen = see_clip(clip, body, mm, fk=fk)
        if opt.world.kind == "pybullet":
            from bodymap.sim.rig import PHYSICS_HZ

            step = _physics_dt(seen.demonstration.dt, PHYSICS_HZ)
            if abs(step - seen.demonstration.dt) > 0.01 * step:
                seen = see_clip(clip, body, mm, fk=fk, dt=step)
            else:  # retime by < 1 % (e.g. 0.033332 s frames -> 8 physics steps of 1/240 s)
                seen = seen._replace(demonstration=dataclasses.replace(seen.demonstration,
                                                                       dt=step))
        targets = C.target_state(seen.demonstration.states)
        bad = np.argwhere(~np.isfinite(targets))
        if len(bad):
            k, j = bad[0]
            raise MotionFileError(f"{clip.source}: frame {k}: the target of {C.columns[j]} is "
                                  "not finite")
        im = self.imitator
        counts = target_limit_counts(C, targets, im.lower, im.upper)
        # with the effect term the joint targets are one term of several: the effects carry
        # the motion, the QP's box the limits (a warning, not a refusal)
        warned = check_targets(counts, len(targets), self.map_source, im.name,
                               opt.allow_limit_targets or _effect_term(opt, C))
        return _Prepared(clip, seen, im, C, self.map_source, opt, fk, self.start, counts,
                         (*self.warnings, *self.start.warnings, *warned))

    def controller(self, dt: float) -> Any:
        """The run's controller for step ``dt`` [s], built once (``reset`` starts each run)."""
        if dt not in self._controllers:
            job = _Prepared(None, None, self.imitator, self.correspondence,  # type: ignore[arg-type]
                            self.map_source, self.options, self.fk, self.start)
            self._controllers[dt] = _controller(job, dt)
        return self._controllers[dt]

    def run(self, motion: str | os.PathLike[str] | MotionClip,
            subgoals: SubgoalSource | None = None, *, out: str | os.PathLike[str] | None = None,
            figures: bool = True, bvh_up: str = "y", bvh_forward: str | None = None,
            progress: Callable[[int, int], None] | None = None,
            formats: Sequence[str] = (), links: Sequence[str] = ()) -> Retargeting:
        """Retarget one clip; write the run folder if ``out`` (checked before the run), with
        the exports ``formats`` (:meth:`Retargeting.write`)."""
        if out is not None:
            _check_output(Path(out))
        if links:
            from bodymap.exports.motion import check_links

            check_links(self.imitator.model, links)
        job = self.prepare(motion, bvh_up=bvh_up, bvh_forward=bvh_forward)
        settle = self.settle
        if settle is None:
            settle = DEFAULT_SETTLE if subgoals is None or subgoals.name == "reactive" else math.inf
        r = run_prepared(job, subgoals, settle=settle, progress=progress,
                         controller=self.controller(job.seen.demonstration.dt))
        if out is not None:
            r.write(out, figures=figures, formats=formats, links=links)
        return r


def prepare(motion: str | os.PathLike[str] | MotionClip, robot: str | os.PathLike[str] | Imitator,
            mapping: str | os.PathLike[str] | Correspondence | None = None,
            options: RunOptions | None = None, *, bvh_up: str = "y",
            bvh_forward: str | None = None) -> _Prepared:
    """Read and check every input of a run (module doc); raise before anything is run."""
    return Retargeter(robot, mapping, options).prepare(motion, bvh_up=bvh_up,
                                                        bvh_forward=bvh_forward)


def _world(job: _Prepared, dt: float) -> Any:
    im, opt = job.imitator, job.options
    # The demonstrator's ghost is only worth its cost (posing 28 joints every step, ~3x the
    # rest of the framework's work per step) when someone watches: with a video.
    ghost = opt.world.video is not None
    # a free robot spawns at the height the kinematic world stands it at (standing_base)
    rig = ({"base_height": job.start.base_height}
           if im.floating_base and job.start.feet and opt.world.kind == "pybullet" else {})
    return make_world(opt.world, im.model, dt, urdf=im.urdf, free_base=im.floating_base,
                      demonstrator=job.seen.demonstration.body if ghost else None,
                      rest_state=im.standing, **rig)


def _controller(job: _Prepared, dt: float) -> Any:
    im, opt = job.imitator, job.options
    if opt.controller.kind == "paper":
        return make_controller(opt.controller, opt.balance, im.model, rate=_rates(im, dt))
    if im.floating_base and opt.balance.active(im.floating_base):
        rate = BALANCE_SPEED * dt  # quasi-static balance: see BALANCE_SPEED
    else:
        rate = math.inf  # the URDF's velocity limits only
    physics = opt.world.kind == "pybullet"
    balance = dataclasses.replace(opt.balance, enabled=opt.balance.active(im.floating_base),
                                  move_threshold=math.inf)
    if _follows_contacts(job) and not physics:
        # the feet keep the demonstrator's timing; the kinematic world records the CoM's
        # margin rather than holding the CoM back over one foot (a human walk's CoM is
        # over no foot for long: its balance is dynamic)
        # (and a foot the demonstrator puts down is put down at once: its whole drift from
        # the ground is corrected in the step)
        rate = math.inf
        balance = dataclasses.replace(balance, com_support=False, foot_gain=1.0)
    return make_controller(
        opt.controller,
        # a clip's targets never pass through the standing pose: feet go up when the
        # subgoal lifts them, not when it moves them from the start
        balance,
        im.model, rate=rate, urdf=im.urdf, floating_base=im.floating_base,
        effects=job.C.effects, limit_margin=PHYSICS_LIMIT_MARGIN if physics else 0.0)


def _effect_term(options: RunOptions, C: Correspondence) -> bool:
    """The run's QP has an effect term (an effect weight > 0 and the map's effect pairs)."""
    opt = options.controller
    w = opt.weights if opt.weights is not None else (1.0, 0.0, 0.0, 0.0)
    return opt.kind == "qp" and len(w) == 4 and w[3] > 0 and bool(C.effects)


def _follows_contacts(job: _Prepared) -> bool:
    """The QP's effect term is on and the map's effects follow the demonstrator's contacts."""
    return (_effect_term(job.options, job.C)
            and any(p.contact is not None for p in job.C.effects))


def _effect_targets(job: _Prepared) -> Any:
    """The run's effect targets (the map's effect pairs on a URDF robot), else None."""
    im = job.imitator
    if not job.C.effects or not isinstance(im.model, Robot):
        return None
    from bodymap.effects.targets import effect_targets

    return effect_targets(job.C.effects, job.seen.demonstration, im.model, job.start.pose,
                          job.start.base if im.floating_base else None, job.seen.placement)


def run_prepared(job: _Prepared, subgoals: SubgoalSource | None = None, *,
                 settle: float = DEFAULT_SETTLE,
                 progress: Callable[[int, int], None] | None = None,
                 controller: Any = None) -> Retargeting:
    r"""Run a :func:`prepare`\ d retargeting (in memory; nothing written); ``controller``
    (default: a new one) is reset at the start of the run."""
    if not settle >= 0:
        raise ConfigError(f"settle={settle!r}; expected a time >= 0 [s]")
    demo = job.seen.demonstration
    dt = demo.dt
    im, opt = job.imitator, job.options
    T = demo.n_steps
    max_steps = opt.max_steps if math.isinf(settle) else min(
        opt.max_steps, T - 1 + max(1, math.ceil(settle / dt - 1e-9)))
    world = _world(job, dt)
    try:
        controller = controller if controller is not None else _controller(job, dt)
        t0 = time.perf_counter()
        res = run_imitation(demo, job.C, im.model, controller, world, subgoals, tol=opt.tol,
                            max_steps=max_steps, start=im.standing, name=demo.name, fk=job.fk,
                            patience=None if math.isinf(settle) or opt.world.kind == "pybullet"
                            else max(1, math.ceil(SETTLE_PATIENCE / dt - 1e-9)),
                            progress=progress, on_step=getattr(world, "on_step", None),
                            effects=_effect_targets(job))
        loop_time = time.perf_counter() - t0
        finish = getattr(world, "finish", None)
        if finish is not None:
            res.extras.update(finish() or {})
    finally:
        world.close()
    a = res.arrays
    K = len(a["t"])
    joints = a["imitator_state"]
    base = _base_poses(job, res, K)
    if not (np.all(np.isfinite(joints)) and np.all(np.isfinite(base))):
        k = int(np.argwhere(~(np.isfinite(joints).all(1) & np.isfinite(base).all(1)))[0, 0])
        raise BodymapError(f"retargeting {job.clip.source} onto {im.name}: the run produced "
                           f"non-finite joint or base values at step {k}; nothing written")
    out = Retargeting(res, im, job.seen.info, a["t"].copy(), joints.copy(), base,
                      job.clip.loop, job.map_source, job.clip.source)
    res.summary["retarget"] = _summary(job, out, loop_time, T)
    res.summary["world_options"] = opt.summary()
    return out


def _base_poses(job: _Prepared, res: RunResult, K: int) -> np.ndarray:
    """(K, 7) root pose per row, quaternion w first: the poses the world observed, else
    (nothing observed) the robot standing where it started."""
    xyzw = res.base if res.base is not None else np.tile(job.start.base, (K, 1))
    return np.column_stack([xyzw[:, :3], xyzw[:, 6:7], xyzw[:, 3:6]])


def retarget(motion: str | os.PathLike[str] | MotionClip, robot: str | os.PathLike[str] | Imitator,
             mapping: str | os.PathLike[str] | Correspondence | None = None,
             options: RunOptions | None = None, subgoals: SubgoalSource | None = None, *,
             out: str | os.PathLike[str] | None = None, figures: bool = True,
             settle: float | None = None, bvh_up: str = "y", bvh_forward: str | None = None,
             progress: Callable[[int, int], None] | None = None,
             formats: Sequence[str] = (), links: Sequence[str] = ()) -> Retargeting:
    """Retarget a motion file onto a robot (module doc); write the run folder if ``out``.

    Args:
        motion: A DeepMimic clip or BVH file (or a :class:`MotionClip`).
        robot: A built-in rig, a named robot or a URDF path (:func:`bodymap.robots.load_imitator`),
            or an :class:`~bodymap.robots.Imitator`.
        mapping: A correspondence file, a ready-made map's name, or a
            :class:`~bodymap.correspondence.Correspondence`; default the robot's own map.
        options: World (kind, free base, video), controller (kind, gain, rate limit, QP
            options), balance, tolerance, ... (:class:`~bodymap.run.options.RunOptions`).
            The rate limit defaults to each joint's velocity limit times the step. The FK
            defaults to ``"rigid"``.
        subgoals: Reactive (default) or a :class:`~bodymap.subgoals.SubgoalMemory`.
        out: The run folder; checked before the run, written after it.
        figures: Write ``metrics.png`` and ``traces.png``.
        formats, links: Export files to add to the folder (``csv``, ``npz``, ``pkl``:
            :mod:`bodymap.exports`) and the links whose positions they hold.
        settle: How long [s] the run may go on after the clip's last frame (see
            :class:`Retargeter`; default 1 s reactive, until done with a memory).

    Raises:
        MotionFileError, CorrespondenceError, UnknownNameError, ConfigError, RobotLoadError:
            bad inputs, before anything runs or is written.
    """
    if out is not None:
        _check_output(Path(out))
    return Retargeter(robot, mapping, options, settle=settle).run(
        motion, subgoals, out=out, figures=figures, bvh_up=bvh_up, bvh_forward=bvh_forward,
        progress=progress, formats=formats, links=links)



__all__ = ["BALANCE_SPEED", "DEFAULT_SETTLE", "PHYSICS_LIMIT_MARGIN", "SETTLE_PATIENCE",
           "Retargeter", "prepare", "retarget", "run_prepared"]
