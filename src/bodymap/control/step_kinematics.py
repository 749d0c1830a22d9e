"""The kinematics of one QP step: the rig's Pinocchio model seen through the run's DOFs.

:class:`RigKinematics` knows where each of the run's DOFs sits in Pinocchio's configuration
``q`` and in the step ``x`` (velocity order), writes a joint state and a base pose into a
configuration, computes one step's kinematics into the
:class:`~bodymap.control.constraints.StepKinematics` the constraints read (the joint
entries of ``x``; for a free-standing rig the frames, the CoM and its Jacobian) and, in the
kinematic world, integrates the base.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.control import _kernels
from bodymap.control.constraints import StepKinematics

__all__ = ["RigKinematics"]


class RigKinematics:
    """A rig's Pinocchio model through the run's DOFs (module doc).

    Args:
        model: The Pinocchio model (with every frame the run needs already added: its data
            are created here).
        pin_ids: (m,) the Pinocchio joint of each of the run's DOFs.
        floating_base: The model has a free-flyer base (its 7 entries of ``q`` and 6 of
            ``x`` come first).

    Attributes:
        model, data: The model and the data each step's kinematics are computed in.
        data_pred: Second data, for predictions on another configuration.
        q: (nq,) the configuration of the current step.
        v_of_dof, q_of_dof: (m,) each DOF's index in ``x`` and in ``q``.
        dof_of_vj: (m,) the DOF of each joint entry of ``x`` (in velocity order).
        any_continuous: Some DOF is a continuous joint (two entries of ``q``: cos, sin).
        frames: A mounted rig's :meth:`compute` also computes the frames' placements and
            Jacobians (a free-standing rig's always does).
    """

    def __init__(self, model: Any, pin_ids: np.ndarray, floating_base: bool) -> None:
        self.model = model
        self.floating_base = bool(floating_base)
        self.nv = model.nv
        self.n_dofs = m = len(pin_ids)
        joints = [model.joints[int(j)] for j in pin_ids]
        self.v_of_dof = np.array([j.idx_v for j in joints], dtype=np.intp)
        self.q_of_dof = np.array([j.idx_q for j in joints], dtype=np.intp)
        self._continuous = np.array([j.nq == 2 for j in joints], dtype=bool)
        self.any_continuous = bool(self._continuous.any())
        self.dof_of_vj = np.argsort(self.v_of_dof)
        first_q = 7 if floating_base else 0
        # our DOFs fill q (after the base) in order: state -> q is one slice
        self._contiguous = (not self.any_continuous
                            and np.array_equal(self.q_of_dof, np.arange(first_q, first_q + m)))
        self.data = model.createData()
        self.data_pred = model.createData()
        self.q = pin.neutral(model)
        self._joint_q = np.zeros(m)  # the joints in velocity order (a step's)
        self.frames = False  # a mounted rig's steps compute the frames too (effect terms)

    def start(self) -> None:
        """A run starts: the configuration forgets the last run's."""
        self.q = pin.neutral(self.model)

    def fill_q(self, state: np.ndarray, base: np.ndarray | None,
               q: np.ndarray | None = None) -> None:
        """Write a state (m,) and a base pose (7,) into a configuration (default :attr:`q`)."""
        if q is None:
            q = self.q
        if self._contiguous:
            q[self.q_of_dof[0]:self.q_of_dof[0] + self.n_dofs] = state
        elif not self.any_continuous:
            q[self.q_of_dof] = state
        else:
            c = self._continuous
            q[self.q_of_dof[~c]] = state[~c]
            q[self.q_of_dof[c]] = np.cos(state[c])
            q[self.q_of_dof[c] + 1] = np.sin(state[c])
        if base is not None:
            q[:7] = base

    def fill_state(self) -> Any:
        """``fill(state, q)`` writing a state into another configuration for a model with
        continuous joints (None otherwise: a plain index write does)."""
        if not self.any_continuous:
            return None
        return lambda s, q: self.fill_q(s, None, q)

    def forward(self, state: np.ndarray, base: np.ndarray | None) -> None:
        """The frame placements of a state and a base pose (into :attr:`q` and :attr:`data`)."""
        self.fill_q(state, base)
        pin.framesForwardKinematics(self.model, self.data, self.q)

    def com_height(self) -> float:
        """Height of the CoM in the configuration :attr:`q` [m]."""
        pin.centerOfMass(self.model, self.data, self.q)
        return float(self.data.com[0][2])

    def compute(self, ctx: StepKinematics, state: np.ndarray,
                base: np.ndarray | None) -> StepKinematics:
        """This step's joint entries into ``ctx`` and, for a free-standing rig, Pinocchio's
        kinematics of ``state`` and ``base`` (7,): the frames, the CoM and its Jacobian."""
        if self.floating_base and not self.any_continuous:
            # the base pose and the joints into q, the joints in velocity order (one call)
            ctx.joint_q = self._joint_q
            _kernels.set_configuration(state, base, self.q_of_dof, self.dof_of_vj, self.q,
                                       self._joint_q)
        elif self._contiguous:
            ctx.joint_q = state
        else:
            ctx.joint_q = state[self.dof_of_vj]
        if self.floating_base:
            model, data = self.model, self.data
            if self.any_continuous:
                self.fill_q(state, base)
            pin.computeJointJacobians(model, data, self.q)
            pin.updateFramePlacements(model, data)
            ctx.com_jacobian = pin.jacobianCenterOfMass(model, data, False)
            ctx.com = data.com[0]
        elif self.frames:  # a mounted rig whose frames some cost term reads
            self.fill_q(state, None)
            pin.computeJointJacobians(self.model, self.data, self.q)
            pin.updateFramePlacements(self.model, self.data)
        return ctx

    def frame_jacobian(self, frame: int) -> np.ndarray:
        """(6, nv) the LOCAL_WORLD_ALIGNED Jacobian of a frame (after :meth:`compute`)."""
        return pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)

    def integrate(self, x: np.ndarray) -> np.ndarray:
        """Move the configuration by the step ``x`` (nv,); the base pose (7,) it reaches."""
        self.q = pin.integrate(self.model, self.q, x)
        return self.q[:7].copy()

    @property
    def base_rotation(self) -> np.ndarray:
        """(3, 3) the base's orientation (after :meth:`compute`)."""
        return self.data.oMi[1].rotation
