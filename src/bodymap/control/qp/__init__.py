r"""Quadratic programs for one control step, assembled once and refilled every step.

The decision vector is ``z = [x, s]``: ``x`` (n,) is the joint displacement of one step
(whatever the caller's variables are; this module knows nothing about robots) and ``s`` are
slack variables added by soft constraints and L1 tasks. The assembled problem is

.. math::

    \min_z \tfrac12 z^T P z + q^T z + \text{const}
    \quad\text{s.t.}\quad lb \le z \le ub, \quad l \le A z \le u

in one fixed layout: the number of variables, the number of rows and the sparsity pattern of
``P`` and ``A`` are decided when :class:`QPProblem` is built; :meth:`QPProblem.update` only
writes numbers into preallocated arrays. Solvers (see :mod:`bodymap.control.solvers`) can
therefore keep their factorisation and warm start between steps.

Pieces (following Pink's ``compute_qp_inequalities`` and mink's NamedTuples):

- a **task** (:class:`QPTask`) is a weighted residual ``r = J x - t`` minimised either in
  squared L2 (``0.5 * sum_j w_j r_j^2``, smooth) or exactly in L1 (``sum_j w_j |r_j|``, with
  one slack ``s_j >= |r_j|`` per row and a linear cost ``w_j s_j``);
- a **constraint** (:class:`InequalityConstraint`, :class:`EqualityConstraint`,
  :class:`BoxConstraint`) returns QP-ready pieces (:class:`Constraint`, :class:`Equality`,
  :class:`Box`) of a fixed size. A constraint may be **soft**: each of its rows gets a slack
  ``s >= 0`` with linear cost ``penalty * s`` (an exact penalty: when the hard version is
  feasible and ``penalty`` exceeds its largest Lagrange multiplier the slack is zero), so an
  infeasible step never crashes and the slack used is reported;
- a damping term ``0.5 * damping * ||x||^2`` (and ``0.5 * slack_damping * ||s||^2``) always
  keeps ``P`` positive definite.

Row layout of ``A`` (``m`` rows), in the order tasks then constraints were given:

==========================  =====================================  ============================
piece                       rows                                   slacks
==========================  =====================================  ============================
L2 task                     none (adds ``J^T W J`` to ``P``)       none
L1 task (k rows)            ``J x - s <= t``, ``J x + s >= t``     k, cost ``w``
hard inequality (k)         ``G x <= h``                           none
soft inequality (k)         ``G x - s <= h``                       k, cost ``penalty``
hard equality (k)           ``A x = b`` (``l = u = b``)            none
soft equality (k)           ``A x - s <= b``, ``A x + s >= b``     k, cost ``penalty``
hard box (n)                none (intersected into ``lb, ub``)     none
soft box (n)                ``x - s <= ub``, ``x + s >= lb``       n, cost ``penalty``
==========================  =====================================  ============================

Large linear costs (soft penalties, L1 weights) make the problem LP-like. Active-set solvers
(daqp, quadprog) do not mind; first-order ones do: OSQP needs ~10x the iterations with a
penalty of 1e3 and often hits its iteration limit on L1 tasks, and proxqp (through
qpsolvers) reports such problems primal infeasible. See ``tools/bench_qp_solvers.py``.
"""

from bodymap.control.qp.checks import KKTResiduals
from bodymap.control.qp.constraints import (
    BoxConstraint,
    EqualityConstraint,
    InequalityConstraint,
    LinearEquality,
    LinearInequality,
    QPConstraint,
    VariableBounds,
)
from bodymap.control.qp.pieces import Box, Constraint, Equality, Objective, Residual
from bodymap.control.qp.problem import QPProblem, SparseStructure, StandardForm
from bodymap.control.qp.tasks import LinearTask, QPTask

__all__ = [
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
    "QPTask",
    "Residual",
    "SparseStructure",
    "StandardForm",
    "VariableBounds",
]
