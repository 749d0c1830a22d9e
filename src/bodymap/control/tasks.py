r"""The QP controller's cost terms, one small class each (as Pink's and mink's tasks).

Every term is a weighted residual ``r = J x - t`` of the step ``x`` (n,) (Pinocchio's
velocity order: the base's 6 entries first for a free-standing rig, then the joints):

=========================  =================================================  ===========
term                       target ``t``                                       ``J``
=========================  =================================================  ===========
:class:`RelativeStateTask` ``g (S_sub - S)`` at the mapped DOFs                selection
:class:`AbsoluteStateTask` ``T_k g (S_sub - S)``, or with the paper's          rows of T
                           absolute target ``g (S^abs_target - (T S + c))_k``
:class:`ActionTask`        ``A_target`` at the mapped DOFs                     selection
:class:`LevelTask`         the base's tilt back to upright                    base angular
:class:`PostureTask`       ``S_hold - S`` at the DOFs nobody imitates          selection
:class:`EffectTask`        ``g (abs_k - x_k)`` per effect pair ``k``           frame rows
=========================  =================================================  ===========

(``g`` the gain, ``S`` the imitator's relative state (m,), ``T`` (m, m) and ``c`` (m,) its
absolute matrix and offset; paper eqs. 3-7; ``abs_k`` the effect target of pair ``k`` and
``x_k`` its frame's world position, :mod:`bodymap.effects`.) The effect term's ``J`` (the
translation rows of its frames' Jacobians) changes every step: it is *varying*, and a layout
adds its ``J^T W J`` to the Hessian each step. The other terms' ``J`` and weights ``w`` are
constant for a task's life: the base class :class:`ConstantTask` computes the L2 Hessian ``J^T W J`` once,
and each subclass only says how its target follows the step (:meth:`ConstantTask.target`),
writing it in place into arrays allocated at set-up. What a step hands the terms is one
:class:`TaskContext` (the step's arrays, handed over by the controller); in the QP layer's
calls (``compute_residual(context)``) it is ``context.tasks``.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.control import _kernels
from bodymap.control.qp import Objective, QPTask, Residual
from bodymap.errors import ShapeError

__all__ = [
    "AbsoluteStateTask",
    "ActionTask",
    "ConstantTask",
    "EffectTask",
    "LevelTask",
    "PostureTask",
    "RelativeStateTask",
    "TaskContext",
]


class TaskContext:
    """What the cost terms read in one step (the step's arrays, handed over each step).

    Attributes:
        gain: fraction of the error to the subgoal removed per step (0, 1].
        state: (m,) the imitator's joint state [rad] ([m] for a prismatic joint).
        subgoal: (m,) the subgoal [rad].
        action: (m,) the induced target action of the step [rad].
        absolute_target: (m,) the paper's absolute target, or None (``T S_sub + c`` is meant).
        hold: (m,) the posture the DOFs nobody imitates hold [rad].
        base_rotation: (3, 3) the base's orientation in the world (a free-standing rig), or
            None.
        effect_target: (P, 3) the effect pairs' world targets [m], or None (the frames
            hold where they are).
    """

    __slots__ = ("absolute_target", "action", "base_rotation", "effect_target", "gain",
                 "hold", "state", "subgoal")

    def __init__(self, m: int, gain: float) -> None:
        self.gain = float(gain)
        self.state = self.subgoal = self.action = self.hold = np.zeros(m)
        self.absolute_target: np.ndarray | None = None
        self.base_rotation: np.ndarray | None = None
        self.effect_target: np.ndarray | None = None

    def update(self, state: np.ndarray, subgoal: np.ndarray, action: np.ndarray,
               hold: np.ndarray, absolute_target: np.ndarray | None = None,
               base_rotation: np.ndarray | None = None,
               effect_target: np.ndarray | None = None) -> TaskContext:
        """Hand this step's arrays over (not copied); returns self."""
        self.state, self.subgoal, self.action, self.hold = state, subgoal, action, hold
        self.absolute_target = absolute_target
        self.base_rotation = base_rotation
        self.effect_target = effect_target
        return self


class ConstantTask(QPTask):
    """A cost term with constant Jacobian ``J`` (k, n) and weights ``w`` (k,).

    The target ``t`` (k,) is written in place by :meth:`target` (a subclass's formula) into
    :attr:`t`, which a layout may rebind to a view of a stacked vector (:meth:`bind`).
    The L2 objective is ``0.5 (J x - t)^T W (J x - t)``: ``H = J^T W J`` (computed once),
    ``c = -J^T W t``.

    Args:
        J: (k, n) constant Jacobian.
        w: weight of every row (>= 0), or (k,) weights.
        norm: ``"l2"`` or ``"l1"``.
        name: label (the QP's block name).
    """

    def __init__(self, J: np.ndarray, w: float | np.ndarray, *, norm: str, name: str) -> None:
        J = np.array(J, dtype=float, ndmin=2)
        super().__init__(J.shape[0], norm=norm, name=name)
        self.J = J
        self.w = np.array(np.broadcast_to(np.asarray(w, dtype=float), (self.size,)))
        self.t = np.zeros(self.size)
        self.WJT = np.ascontiguousarray((self.w[:, None] * J).T)  # (n, k) = J^T W
        self._H = J.T @ (self.w[:, None] * J)  # (n, n), constant

    def bind(self, out: np.ndarray) -> None:
        """Write the targets into ``out`` (k,) from now on (a view the layout stacks)."""
        if out.shape != (self.size,):
            raise ShapeError(f"{self.name}: target view {out.shape}; expected ({self.size},)")
        self.t = out

    @abstractmethod
    def target(self, ctx: TaskContext) -> np.ndarray:
        """Write this step's target into :attr:`t` (k,) and return it."""

    def compute_residual(self, context: Any) -> Residual:
        """``Residual(J (k, n), t (k,), w (k,))`` of a step: ``context.tasks`` is its
        :class:`TaskContext` (``context``: the QP's context, e.g. the controller's
        :class:`~bodymap.control.constraints.StepKinematics`)."""
        return Residual(self.J, self.target(context.tasks), self.w)

    def compute_qp_objective(self, context: Any) -> Objective:
        t = self.target(context.tasks)
        return Objective(self._H, -(self.WJT @ t), 0.5 * float(t @ (self.w * t)))


def _selection(n: int, columns: np.ndarray) -> np.ndarray:
    """(len(columns), n) rows of the identity picking the entries ``columns`` of ``x``."""
    S = np.zeros((len(columns), n))
    S[np.arange(len(columns)), columns] = 1.0
    return S


class RelativeStateTask(ConstantTask):
    """The induced relative-state metric: the mapped DOFs move ``g (S_sub - S)``.

    Args:
        n: size of ``x``.
        mapped: (k,) indices (run order) of the DOFs with eps != 0.
        columns: (k,) their entries in ``x``.
        w: (k,) or scalar weights; norm, name: as :class:`ConstantTask`.
    """

    def __init__(self, n: int, mapped: np.ndarray, columns: np.ndarray,
                 w: float | np.ndarray, *, norm: str, name: str = "relative_state") -> None:
        super().__init__(_selection(n, columns), w, norm=norm, name=name)
        self.mapped = np.asarray(mapped, dtype=np.intp)

    def target(self, ctx: TaskContext) -> np.ndarray:
        _kernels.gather_difference(ctx.subgoal, ctx.state, self.mapped, ctx.gain, self.t)
        return self.t


class AbsoluteStateTask(ConstantTask):
    """The induced absolute-state metric ``T S + c`` on the mapped rows ``T_k`` (k, m).

    Target: ``T_k g (S_sub - S)`` (the absolute state at the relative subgoal), or, given the
    paper's absolute target (:attr:`TaskContext.absolute_target`),
    ``g (S^abs_target_k - (T_k S + c_k))``.

    Args:
        n: size of ``x``.
        mapped: (k,) the DOFs with eps != 0 (run order).
        T: (m, m) absolute matrix; c: (m,) absolute offset (run order).
        columns_of_dof: (m,) each DOF's entry in ``x``.
        w: (k,) or scalar weights; norm, name: as :class:`ConstantTask`.
    """

    def __init__(self, n: int, mapped: np.ndarray, T: np.ndarray, c: np.ndarray,
                 columns_of_dof: np.ndarray, w: float | np.ndarray, *, norm: str,
                 name: str = "absolute_state") -> None:
        mapped = np.asarray(mapped, dtype=np.intp)
        Tk = np.ascontiguousarray(np.asarray(T, dtype=float)[mapped])
        J = np.zeros((len(mapped), n))
        J[:, columns_of_dof] = Tk
        super().__init__(J, w, norm=norm, name=name)
        self.mapped = mapped
        self.T = Tk
        self.c = np.asarray(c, dtype=float)[mapped].copy()
        self._error = np.zeros(self.T.shape[1])
        self._buf = np.zeros(len(mapped))

    def target(self, ctx: TaskContext) -> np.ndarray:
        t = self.t
        if ctx.absolute_target is None:
            e = self._error
            np.subtract(ctx.subgoal, ctx.state, out=e)
            e *= ctx.gain
            return np.dot(self.T, e, out=t)
        np.dot(self.T, ctx.state, out=t)
        t += self.c
        _kernels.gather(ctx.absolute_target, self.mapped, self._buf)
        np.subtract(self._buf, t, out=t)
        t *= ctx.gain
        return t


class ActionTask(ConstantTask):
    """The induced action metric: the mapped DOFs move by the target action ``A_target``.

    Args: as :class:`RelativeStateTask`.
    """

    def __init__(self, n: int, mapped: np.ndarray, columns: np.ndarray,
                 w: float | np.ndarray, *, norm: str, name: str = "action") -> None:
        super().__init__(_selection(n, columns), w, norm=norm, name=name)
        self.mapped = np.asarray(mapped, dtype=np.intp)

    def target(self, ctx: TaskContext) -> np.ndarray:
        _kernels.gather(ctx.action, self.mapped, self.t)
        return self.t


class LevelTask(ConstantTask):
    """Turn a free base back upright: its angular motion (base frame) is the rotation taking
    its z axis onto the world's, times the gain, ``R^T (g R_12, -g R_02, 0)`` [rad]
    (``R`` (3, 3) :attr:`TaskContext.base_rotation`). Always L2.

    Args:
        n: size of ``x`` (the base's angular entries are ``x[3:6]``).
        w: weight.
    """

    def __init__(self, n: int, w: float, *, name: str = "level") -> None:
        L = np.zeros((3, n))
        L[:, 3:6] = np.eye(3)
        super().__init__(L, w, norm="l2", name=name)

    def target(self, ctx: TaskContext) -> np.ndarray:
        (r00, r01, r02), (r10, r11, r12), _ = ctx.base_rotation.tolist()
        g = ctx.gain
        v0, v1 = g * r12, -g * r02
        t = self.t
        t[0] = v0 * r00 + v1 * r10
        t[1] = v0 * r01 + v1 * r11
        t[2] = v0 * r02 + v1 * r12
        return t


class PostureTask(ConstantTask):
    """The DOFs nobody imitates hold a posture: they move ``S_hold - S``. Always L2.

    Args:
        n: size of ``x``.
        rest: (k,) the DOFs with eps = 0 (run order); columns: (k,) their entries in ``x``.
        w: (k,) or scalar weights.
    """

    def __init__(self, n: int, rest: np.ndarray, columns: np.ndarray,
                 w: float | np.ndarray, *, name: str = "posture") -> None:
        super().__init__(_selection(n, columns), w, norm="l2", name=name)
        self.rest = np.asarray(rest, dtype=np.intp)

    def target(self, ctx: TaskContext) -> np.ndarray:
        _kernels.gather_difference(ctx.hold, ctx.state, self.rest, 1.0, self.t)
        return self.t


class EffectTask(QPTask):
    """The induced effect metric: each pair's frame moves ``g (abs_k - x_k)`` towards its
    world target [m] (``x_k`` its position now, :attr:`TaskContext.effect_target` the
    targets). Its rows are the translation rows of the frames' Jacobians (Pinocchio,
    LOCAL_WORLD_ALIGNED: world axes at the frame), recomputed every step from the step's
    kinematics: the task is *varying* (module doc). Always L2.

    Args:
        n: size of ``x``.
        frames: (P,) the pairs' Pinocchio frame ids.
        w: (P,) the pairs' weights (the effect weight times each pair's).
        model, data: The Pinocchio model and the data each step's kinematics are in (joint
            Jacobians and frame placements computed).
    """

    varying = True

    def __init__(self, n: int, frames: np.ndarray, w: np.ndarray, model: Any, data: Any, *,
                 name: str = "effect") -> None:
        P = len(frames)
        super().__init__(3 * P, norm="l2", name=name)
        self.frames = [int(f) for f in frames]
        self.w = np.repeat(np.asarray(w, dtype=float), 3)
        if self.w.shape != (3 * P,):
            raise ShapeError(f"{name}: {len(w)} weights for {P} frames")
        self.J = np.zeros((3 * P, n))
        self.t = np.zeros(3 * P)
        self._model, self._data = model, data
        self.enabled = True  # off: a zero objective (a layout's constant Hessian is built so)

    def fill(self, ctx: TaskContext) -> None:
        """This step's rows :attr:`J` (3P, n) and targets :attr:`t` (3P,)."""
        model, data, J, t = self._model, self._data, self.J, self.t
        target = ctx.effect_target
        g = ctx.gain
        for k, f in enumerate(self.frames):
            r = slice(3 * k, 3 * k + 3)
            J[r] = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
            if target is None:
                t[r] = 0.0
            else:
                np.subtract(target[k], data.oMf[f].translation, out=t[r])
                t[r] *= g

    def compute_residual(self, context: Any) -> Residual:
        self.fill(context.tasks)
        return Residual(self.J, self.t, self.w)

    def compute_qp_objective(self, context: Any) -> Objective:
        n = self.J.shape[1]
        if not self.enabled:
            return Objective(np.zeros((n, n)), np.zeros(n), 0.0)
        self.fill(context.tasks)
        WJ = self.w[:, None] * self.J
        return Objective(self.J.T @ WJ, -(WJ.T @ self.t), 0.5 * float(self.t @ (self.w * self.t)))
