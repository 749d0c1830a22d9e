"""The recorder of a run: each step's readings into arrays, and the run folder they make.

The session hands the recorder, per step ``k``, the subgoal it pursued, the command it sent,
the world's :class:`~bodymap.sim.observation.Observation` and the controller's report of the
step (its ``info``: named values such as ``qp_status`` or ``com_margin``). Row ``k`` of every
series is the situation after step ``k``; row 0 is the start (the reset's observation).

* ``imitator_state``, ``subgoal_state``, ``command``: (K, m), one row per step, row 0 the
  start (its subgoal the first one, its command the start state);
* the base pose each row observed: (K, 7) :attr:`RunResult.base` (position [m], quaternion
  xyzw; NaN rows where the world observed none), and as the series ``base_position`` (K, 3)
  and ``base_orientation`` (K, 4) from step 1 on (row 0 NaN, as every per-step series);
* where impersistence happens (:func:`impersistence`, from the rows above at the end of the
  run): ``velocity_saturated`` (K, m) bool, the DOFs whose commanded change was at the
  controller's per-step velocity bound, and ``subgoal_lead`` (K,) [rad], how far the
  demonstration's current target ran ahead of the pursued subgoal;
* per name, the controller's values and the world's extras: one row per step that reported
  the name; a series reported by every step gets row 0 padded (NaN, or 0 for integers), one
  reported now and then is kept as reported. A name both the controller and the observation
  report (a base pose the controller integrates itself) is the observation's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.control.step_record import StepRecord
from bodymap.correspondence import Correspondence
from bodymap.fileio import make_folder, run_folder, write_json, write_with
from bodymap.sim.observation import Observation

#: Names of the controller's step values that the observation's base pose supersedes.
_BASE_KEYS = ("base_position", "base_orientation")


@dataclass
class RunResult:
    """Everything a run recorded.

    Attributes:
        arrays: Named time series: ``t`` (K,), ``demonstrator_state`` (K, n),
            ``imitator_state`` (K, m), ``target_state`` (K, m), ``subgoal_state`` (K, m),
            ``command`` (K, m), the three ``metric_*`` (K,), and the world's and
            controller's per-step values (module doc).
        summary: The machine-readable summary (what ``summary.json`` holds).
        correspondence: The mapping used.
        demonstrator, imitator: The two bodies (models).
        fk: The run's forward kinematics (``"paper"`` or ``"rigid"``).
        extras: What the world said at the end (video file, physics rate, ...).
        base: (K, 7) the base pose observed at each row (position [m], quaternion xyzw;
            NaN rows: none observed), or None if the world never observed one.
        timing: Seconds spent in the controller's ``command`` (``controller_s``), the
            world's ``apply`` (``world_s``) and the whole loop (``loop_s``).
    """

    arrays: dict[str, np.ndarray]
    summary: dict[str, Any]
    correspondence: Correspondence
    demonstrator: Any = None
    imitator: Any = None
    fk: str = "paper"
    extras: dict[str, Any] = field(default_factory=dict)
    base: np.ndarray | None = None
    timing: dict[str, float] = field(default_factory=dict)

    def write(self, out: str | Path, figures: bool = True) -> Path:
        """Write the run folder ``out`` as a whole (:func:`bodymap.fileio.run_folder`: staged
        beside it, moved into place at the end, a previous run's files replaced as a set);
        return its path. ``figures``: the PNG figures and ``report.html``."""
        with run_folder(out) as tmp:
            self.write_into(tmp, figures=figures)
        return Path(out)

    def write_into(self, folder: str | Path, figures: bool = True, view: bool | None = None,
                   base: np.ndarray | None = None) -> Path:
        """Write the run's files into ``folder`` (created if absent), as they are: a part of
        a run folder being staged (:meth:`write` stages it). ``figures``: the PNG figures;
        ``view`` (default: as ``figures``): the replay page ``report.html``
        (:mod:`bodymap.view`); ``base``: (K, 7) base poses (quaternion xyzw) the figures and
        the page place the robot at where the run observed none."""
        out = make_folder(folder)
        arrays = dict(self.arrays)
        arrays["demonstrator_dofs"] = np.array(self.correspondence.rows)
        arrays["imitator_dofs"] = np.array(self.correspondence.columns)

        def save_npz(fh: Any) -> None:
            np.savez_compressed(fh, **arrays)

        write_with(out / "trace.npz", save_npz)
        self.correspondence.save(out / "correspondence.toml")
        if figures:
            from bodymap import plots

            plots.write_metrics_png(self, out / "metrics.png")
            plots.write_traces_png(self, out / "traces.png", base=base)
        write_json(out / "summary.json", self.summary)
        if figures if view is None else view:
            self.write_view(out, base)
        return out

    def write_view(self, folder: str | Path, base: np.ndarray | None = None) -> Path:
        """Write ``folder/report.html``, the replay page (:func:`bodymap.view.write_view`);
        ``base``: (K, 7) base poses (quaternion xyzw) where the run observed none."""
        from bodymap.view.folder import write_view

        return write_view(folder, self.arrays, self.summary, self.demonstrator, self.imitator,
                          self.fk, base)


class Recorder:
    """Preallocated rows for at most ``K`` rows (the start and ``K - 1`` steps) of ``m`` DOFs."""

    def __init__(self, K: int, m: int) -> None:
        self.state = np.empty((K, m))
        self.subgoal = np.empty((K, m))
        self.command = np.empty((K, m))
        self.base = np.full((K, 7), np.nan)
        self._any_base = False
        # per step that reported anything: (controller info copy, observation) in step order
        self._steps: list[tuple[Mapping[str, Any] | None, Observation]] = []

    def start(self, obs: Observation, subgoal: np.ndarray) -> None:
        """Row 0: the reset's observation, the first subgoal; the command is the start state."""
        self.state[0] = obs.state
        self.subgoal[0] = subgoal
        self.command[0] = obs.state
        if obs.base is not None:
            self.base[0] = obs.base
            self._any_base = True

    def place_start(self, base: np.ndarray | None) -> None:
        """Row 0's base pose where the world observed none (a free base without physics:
        where the controller placed it before its first step)."""
        if base is not None and not np.isfinite(self.base[0]).all():
            self.base[0] = base
            self._any_base = True

    def step(self, k: int, subgoal: np.ndarray, command: np.ndarray, obs: Observation,
             info: Mapping[str, Any] | None) -> None:
        """Row ``k``: what step ``k`` pursued, sent, observed and reported (``info``: a dict
        is copied, its controller may change it; a frozen record is kept as it is)."""
        self.state[k] = obs.state
        self.subgoal[k] = subgoal
        self.command[k] = command
        if obs.base is not None:
            self.base[k] = obs.base
            self._any_base = True
        if info or obs.extras or obs.base is not None:
            self._steps.append(((dict(info) if isinstance(info, dict) else info) if info
                                else None, obs))

    def arrays(self, n: int) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
        """The recorded series of the first ``n`` rows (the per-name ones included), and
        the (n, 7) base poses (None if no row observed one)."""
        out = {"imitator_state": self.state[:n].copy(), "subgoal_state": self.subgoal[:n].copy(),
               "command": self.command[:n].copy()}
        for key, vals in _series(self._steps).items():
            a = np.asarray(vals)
            pad = np.full((1, *a.shape[1:]), np.nan) if a.dtype.kind == "f" else np.zeros(
                (1, *a.shape[1:]), dtype=a.dtype)
            out[key] = np.concatenate([pad, a]) if len(a) == n - 1 else a
        return out, (self.base[:n].copy() if self._any_base else None)


#: A DOF is at its velocity bound when its commanded change is within this fraction of it.
SATURATION_RTOL = 1e-6


def impersistence(state: np.ndarray, command: np.ndarray, subgoal: np.ndarray,
                  target: np.ndarray, eps: np.ndarray, caps: np.ndarray | None
                  ) -> dict[str, np.ndarray]:
    """Where a run's imitator could not keep up, per row (row 0 is the start: none).

    Args:
        state: (K, m) the imitator's recorded states.
        command: (K, m) the commands sent (the next joint state the controller asked for).
        subgoal: (K, m) the subgoals pursued.
        target: (K, m) the induced target of the demonstration's current step.
        eps: (m,) the correspondence's DOF mask.
        caps: (m,) the controller's bound on each DOF's change per step [rad/step]
            (``inf``: none), or None (a controller without one: nothing saturates).

    Returns:
        ``velocity_saturated`` (K, m) bool: row ``k``'s command moved DOF ``j`` by at least
        ``(1 - SATURATION_RTOL) caps_j`` from the state of row ``k - 1``; ``subgoal_lead``
        (K,) [rad]: ``sum_j eps_j |target_kj - subgoal_kj|``, how far the demonstration ran
        ahead of the subgoal pursued (0 for reactive subgoals, which pursue the target).
    """
    K, m = state.shape
    sat = np.zeros((K, m), dtype=bool)
    if caps is not None and K > 1:
        c = np.asarray(caps, dtype=float)
        sat[1:] = np.abs(command[1:] - state[:-1]) >= (1.0 - SATURATION_RTOL) * c
    lead = np.abs(target - subgoal) @ np.asarray(eps, dtype=float)
    return {"velocity_saturated": sat, "subgoal_lead": lead}


def _observed(obs: Observation) -> dict[str, Any] | None:
    """The observation's per-step values by name: its extras, then its base pose."""
    if obs.base is None:
        return obs.extras
    d = dict(obs.extras) if obs.extras else {}
    d["base_position"], d["base_orientation"] = obs.base[:3], obs.base[3:]
    return d


def _same_keys(dicts: list[dict[str, Any] | None]) -> bool:
    """True if every entry is None, or every entry is a dict with the keys of the first."""
    if not dicts or dicts[0] is None:
        return all(d is None for d in dicts)
    keys = dicts[0].keys()
    return all(d is not None and d.keys() == keys for d in dicts)


def _series(steps: list[tuple[Mapping[str, Any] | None, Observation]]) -> dict[str, list[Any]]:
    """Per name, the values of the steps that reported it, in step order (the controller's
    before the world's within a step)."""
    worlds = [_observed(obs) for _, obs in steps]
    infos = []
    for (info, _), seen in zip(steps, worlds):
        if isinstance(info, StepRecord):
            info = info.as_dict()
        if info and seen and "base_position" in seen and "base_position" in info:
            info = {k: v for k, v in info.items() if k not in _BASE_KEYS}
        infos.append(info or None)
    first_info, first_world = (infos[0], worlds[0]) if steps else (None, None)
    if (_same_keys(infos) and _same_keys(worlds)
            and not (first_info and first_world and first_info.keys() & first_world.keys())):
        # the usual case: the controller and the world each report the same names at every
        # step (none of them both): one list per name, in the first step's order
        return {key: [d[key] for d in ds] for ds, first in ((infos, first_info),
                                                            (worlds, first_world))
                if first for key in first}
    series: dict[str, list[Any]] = {}
    for info, seen in zip(infos, worlds):
        for d in (info, seen):
            if d:
                for key, v in d.items():
                    series.setdefault(key, []).append(v)
    return series


def load_trace(path: str | Path) -> dict[str, np.ndarray]:
    """Read a ``trace.npz`` back into a dict of arrays."""
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def read_summary(path: str | Path) -> dict[str, Any]:
    """Read a ``summary.json`` back."""
    return json.loads(Path(path).read_text())


__all__ = ["SATURATION_RTOL", "Recorder", "RunResult", "impersistence", "load_trace",
           "read_summary"]
