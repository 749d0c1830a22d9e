"""Wiring of worlds and controllers for a run: kinematic or PyBullet, paper rule or QP.

``report.run_scenario`` handles the paper reproduction (paper controller, kinematic world)
itself and hands every other combination to :func:`run_scenario_extended`, which builds the
world (:func:`make_world`) and the controller (:func:`make_controller`) and runs the same
loop (:func:`bodymap.session.run_imitation`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from bodymap.control.paper import PaperController
from bodymap.run.recorder import RunResult
from bodymap.run.session import run_imitation
from bodymap.sim.kinematic import KinematicWorld
from bodymap.sim.urdf_file import urdf_for


def make_world(kind: str, imitator: Any, dt: float, options: Any, demonstrator: Any = None) -> Any:
    """The world of a run: ``"kinematic"`` or ``"pybullet"`` (a rig on a mount or free)."""
    if kind == "kinematic":
        return KinematicWorld(imitator.lower, imitator.upper, dt)
    from bodymap.sim.rig import PyBulletRig

    extra = options.extra
    return PyBulletRig(
        urdf_for(imitator),
        tuple(imitator.dof_names),
        fixed_base=not extra.get("free_base", False),
        control_dt=dt,
        demonstrator_urdf=None if demonstrator is None else urdf_for(demonstrator),
        demonstrator_dofs=None if demonstrator is None else tuple(demonstrator.dof_names),
        video=extra.get("video"),
    )


def make_controller(kind: str, options: Any, rate: float, imitator: Any, world: Any) -> Any:
    """The controller of a run: ``"paper"`` (Sec. VI-A) or ``"qp"``."""
    if kind == "paper":
        return PaperController(options.gain, rate)
    from bodymap.control.qp_controller import QPController

    extra = options.extra
    free = bool(extra.get("free_base", False))
    return QPController(
        urdf_for(imitator),
        tuple(imitator.dof_names),
        qp_options(options.gain, rate, extra),
        balance_options(extra),
        floating_base=free,
        absolute_model=imitator,
    )


def qp_options(gain: float, rate: Any, extra: Mapping[str, Any], **more: Any) -> Any:
    """The :class:`~bodymap.control.options.QPOptions` of a run: its gain and rate, the
    ``weights``, ``norm`` and ``solver`` of ``extra`` where given (else the defaults)."""
    from bodymap.control.options import QPOptions

    given = {k: extra[k] for k in ("weights", "norm", "solver") if extra.get(k) is not None}
    return QPOptions(gain=gain, rate_limit=rate, **given, **more)


def balance_options(extra: Mapping[str, Any], **more: Any) -> Any:
    """The :class:`~bodymap.balance.options.BalanceOptions` of a run: the ``margin`` and
    ``balance`` (on/off) of ``extra`` where given (else the defaults: on for a free base),
    and ``more``."""
    from bodymap.balance.options import BalanceOptions

    given = {name: extra[key] for key, name in (("margin", "margin"), ("balance", "enabled"))
             if extra.get(key) is not None}
    return BalanceOptions(**given, **more)


def run_scenario_extended(sc: Any, C: Any, demo: Any, imitator: Any, opt: Any, rate: float,
                          start: np.ndarray, subgoals: Any, progress: Any) -> RunResult:
    """Run a scenario in any world with any controller (see :func:`report.run_scenario`)."""
    from bodymap.report import annotate

    world = make_world(opt.world, imitator, demo.dt, opt, demo.body)
    try:
        controller = make_controller(opt.controller, opt, rate, imitator, world)
        fk = opt.fk or ("rigid" if opt.world == "pybullet" else "paper")
        result = run_imitation(demo, C, imitator, controller, world, subgoals, tol=opt.tol,
                               max_steps=opt.max_steps, start=start, name=sc.name, fk=fk,
                               progress=progress, on_step=getattr(world, "on_step", None))
        finish = getattr(world, "finish", None)
        if finish is not None:
            result.extras.update(finish() or {})
    finally:
        world.close()
    result.summary["world_options"] = {k: v for k, v in opt.extra.items()
                                       if isinstance(v, (int, float, str, bool, type(None)))}
    annotate(result, sc.tracked)
    return result


__all__ = ["balance_options", "make_controller", "make_world", "qp_options",
           "run_scenario_extended", "urdf_for"]
