"""Control: the QP layer (building and solving one step's QP) and the controllers on top.

The QP layer knows nothing about robots: :mod:`bodymap.control.qp` assembles a problem of
fixed size from tasks and constraints, :mod:`bodymap.control.solvers` solves it.
"""

from bodymap.control.qp import (
    Box,
    BoxConstraint,
    Constraint,
    Equality,
    EqualityConstraint,
    InequalityConstraint,
    KKTResiduals,
    LinearEquality,
    LinearInequality,
    LinearTask,
    Objective,
    QPConstraint,
    QPProblem,
    QPTask,
    Residual,
    StandardForm,
    VariableBounds,
)
from bodymap.control.solvers import (
    DEFAULT_SOLVER,
    QPSolution,
    QPSolver,
    available_solvers,
    make_solver,
)

__all__ = [
    "DEFAULT_SOLVER",
    "Box",
    "BoxConstraint",
    "Constraint",
    "Equality",
    "EqualityConstraint",
    "InequalityConstraint",
    "KKTResiduals",
    "LinearEquality",
    "LinearInequality",
    "LinearTask",
    "Objective",
    "QPConstraint",
    "QPProblem",
    "QPSolution",
    "QPSolver",
    "QPTask",
    "Residual",
    "StandardForm",
    "VariableBounds",
    "available_solvers",
    "make_solver",
]
