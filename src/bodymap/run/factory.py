"""The one place where a run's world, controller and subgoals are built from its options.

Every command goes through here: ``bodymap run`` / ``compare`` / ``demo``
(:func:`bodymap.report.run_scenario`), ``bodymap retarget`` (:mod:`bodymap.retarget.runner`)
and the balance scenarios (:func:`bodymap.balance_scenarios.run_balance`). What differs
between them (a scenario's own rate cap, the retargeter's joint-speed defaults, a balance
scenario's tuned balance options) is handed in as arguments; what the user chose comes in
as :mod:`bodymap.run.options`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.run.options import ControllerOptions, SubgoalOptions, WorldOptions
from bodymap.run.session import Controller, World
from bodymap.sim.urdf_file import urdf_for
from bodymap.subgoals import SubgoalSource

__all__ = ["make_controller", "make_subgoals", "make_world"]


def make_world(options: WorldOptions, model: Any, dt: float, *, urdf: str | Path | None = None,
               free_base: bool = False, demonstrator: Any = None,
               rest_state: Sequence[float] | None = None, **rig: Any) -> World:
    """The world of a run.

    Args:
        options: Which world (and its video).
        model: The imitator's model (a paper body or a URDF robot): its ranges and DOFs.
        dt: The control step [s].
        urdf: The imitator's URDF (default: the model's own, or the exported paper body).
        free_base: PyBullet: the rig stands free on its feet instead of on its mount.
        demonstrator: PyBullet: the demonstrator's model, replayed beside the rig as a ghost.
        rest_state: PyBullet: the rig's rest pose (m,) (default: zeros within the ranges).
        **rig: More :class:`~bodymap.sim.rig.PyBulletRig` options.
    """
    video = {} if options.video is None else {"video_size": options.video_size,
                                               "video_view": options.video_view}
    if options.kind == "kinematic":
        from bodymap.sim.kinematic import KinematicWorld

        world = KinematicWorld(model.lower, model.upper, dt)
        if options.video is None:
            return world
        from bodymap.sim.film import FilmedWorld

        # no pictures in this world: its poses are filmed in PyBullet when the run ends
        return FilmedWorld(world, options.video, **_rig_options(
            model, dt, urdf, free_base, demonstrator, rest_state, {**video, **rig}))
    from bodymap.sim.rig import PyBulletRig

    return PyBulletRig(video=options.video, **_rig_options(
        model, dt, urdf, free_base, demonstrator, rest_state, {**video, **rig}))


def _rig_options(model: Any, dt: float, urdf: str | Path | None, free_base: bool,
                 demonstrator: Any, rest_state: Sequence[float] | None,
                 rig: dict[str, Any]) -> dict[str, Any]:
    """The :class:`~bodymap.sim.rig.PyBulletRig` arguments of a run's imitator."""
    return {"urdf_path": urdf if urdf is not None else urdf_for(model),
            "dof_names": tuple(model.dof_names), "fixed_base": not free_base, "control_dt": dt,
            "demonstrator_urdf": None if demonstrator is None else urdf_for(demonstrator),
            "demonstrator_dofs": None if demonstrator is None else tuple(
                demonstrator.dof_names),
            "rest_state": rest_state, **rig}


def make_controller(options: ControllerOptions, balance: BalanceOptions, model: Any, *,
                    rate: float | Mapping[str, float], urdf: str | Path | None = None,
                    floating_base: bool = False, effects: tuple[Any, ...] = (),
                    **qp: Any) -> Controller:
    """The controller of a run.

    Args:
        options: Which controller, its gain, and the QP options the user gave.
        balance: The balance options (the QP with a floating base).
        model: The imitator's model (the QP's absolute-metric model).
        rate: The rate cap [rad/step]: one number (``inf``: none) or per DOF name; the
            command's default when ``options.rate_limit`` is None.
        urdf: The imitator's URDF (default: the model's own, or the exported paper body).
        floating_base: The QP's model has a free-flyer base (a free-standing imitator).
        effects: The map's effect pairs (the QP's effect term; the paper's rule has none).
        **qp: More :class:`~bodymap.control.options.QPOptions` fields (e.g. ``limit_margin``).
    """
    if options.rate_limit is not None:
        rate = options.rate_limit
    if options.kind == "paper":
        from bodymap.control.paper import PaperController

        return PaperController(options.gain, rate)
    from bodymap.control.options import QPOptions
    from bodymap.control.qp_controller import QPController

    return QPController(urdf if urdf is not None else urdf_for(model), tuple(model.dof_names),
                        QPOptions(gain=options.gain, rate_limit=rate,
                                  **{**options.qp_given(), **qp}),
                        balance, floating_base=floating_base, absolute_model=model,
                        effects=effects)


def make_subgoals(options: SubgoalOptions | None) -> SubgoalSource | None:
    """The subgoal source: None for reactive (the session's default), else a memory."""
    if options is None or options.kind == "reactive":
        return None
    from bodymap.subgoals import SubgoalMemory

    return SubgoalMemory(options.granularity, every=options.every,
                         threshold=options.threshold, reach_tol=options.reach_tol,
                         max_size=options.memory_size, deferred=options.deferred,
                    patience=options.give_up)


def balance_for(balance: BalanceOptions, **changes: Any) -> BalanceOptions:
    """``balance`` with ``changes`` (a command's own choices, e.g. ``move_threshold``)."""
    return replace(balance, **changes) if changes else balance


def start_state(model: Any, noise: float, seed: int) -> np.ndarray:
    """The imitator's rest state, perturbed by ``noise`` [rad] (std-dev, seeded; clipped)."""
    start = model.rest_state()
    if noise > 0:
        rng = np.random.default_rng(seed)
        start = model.clip(start + rng.normal(0, noise, model.n_dofs))
    return start


