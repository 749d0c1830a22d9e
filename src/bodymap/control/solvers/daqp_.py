"""daqp's dual active-set solver, called through its own Python API (``daqp.Model``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from bodymap.control.qp import QPProblem
from bodymap.control.solvers.base import (
    FAILED,
    INFEASIBLE,
    MAX_ITER,
    SOLVED,
    UNBOUNDED,
    QPSolver,
    _import,
    _Raw,
)
from bodymap.errors import ConfigError

__all__ = ["DAQPSolver", "daqp_model", "daqp_senses"]

_DAQP_STATUS = {
    1: SOLVED,
    2: SOLVED,  # "soft optimal": only daqp's own soft constraints, which are not used here
    -1: INFEASIBLE,
    -3: UNBOUNDED,
    -4: MAX_ITER,
}


def daqp_model(daqp: Any, problem: QPProblem, settings: dict[str, Any] | None) -> tuple[Any, int]:
    """A daqp ``Model`` set up on ``problem``'s layout (rows flagged equality get sense 5).

    Returns ``(model, exitflag)``; a negative flag means the set-up failed.
    """
    model = daqp.Model()
    if settings:
        s = model.settings
        s.update(settings)
        model.settings = s
    flag, _ = model.setup(problem.P, problem.q, problem.A, problem.hi, problem.lo,
                          daqp_senses(problem))
    return model, int(flag)


def daqp_senses(problem: QPProblem) -> np.ndarray:
    """daqp's constraint senses of a problem before any solve: 5 (equality, always active)
    for rows flagged equality, 0 (inactive inequality) for the bounds and the other rows.
    Handed to ``Model.update`` they also clear the working set of the solves before."""
    N = problem.n_var
    sense = np.zeros(N + problem.m, dtype=np.intc)
    sense[N:][problem.equality] = 5
    return sense


class DAQPSolver(QPSolver):
    """daqp's dual active-set solver through ``daqp.Model``, kept across steps.

    Set-up once per problem layout; then only the changed arrays are passed to
    ``Model.update`` and the previous active set warm-starts the solve.

    Settings: any key of ``daqp.Model().settings`` (``primal_tol``, ``iter_limit``, ...).
    """

    name = "daqp"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        daqp = _import("daqp", "daqp")
        valid = set(daqp.Model().settings)
        unknown = set(self.settings) - valid
        if unknown:
            raise ConfigError(f"unknown daqp settings {sorted(unknown)}; valid: {sorted(valid)}")
        self._daqp = daqp
        self.reset()

    def reset(self) -> None:
        self._model: Any = None
        self._key: int | None = None

    def _after_failure(self) -> None:
        self.reset()  # the warm active set of a failed solve is no good

    def _solve(self, problem: QPProblem) -> _Raw:
        N = problem.n_var
        if self._model is None or self._key != problem.key:
            model, flag = daqp_model(self._daqp, problem, self.settings)
            if flag < 0:
                self.reset()
                return _Raw(FAILED, message=f"daqp setup exitflag {flag}")
            self._model, self._key = model, problem.key
            self._versions = (problem.P_version, problem.A_version)
        else:
            kw: dict[str, Any] = {"f": problem.q, "bupper": problem.hi, "blower": problem.lo}
            if problem.P_version != self._versions[0]:
                kw["H"] = problem.P
            if problem.A_version != self._versions[1]:
                kw["A"] = problem.A
            self._versions = (problem.P_version, problem.A_version)
            flag = self._model.update(**kw)
            if flag is not None and flag < 0:
                self.reset()
                return _Raw(FAILED, message=f"daqp update exitflag {flag}")
        x, _, exitflag, info = self._model.solve()
        status = _DAQP_STATUS.get(int(exitflag), FAILED)
        lam = np.asarray(info.get("lam"), dtype=float)
        return _Raw(
            status,
            z=np.asarray(x, dtype=float),
            y=lam if lam.size == N + problem.m else None,
            iterations=int(info.get("iterations", 0)),
            message=f"daqp exitflag {exitflag}",
        )

