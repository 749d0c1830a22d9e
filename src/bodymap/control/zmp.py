r"""Dynamic balance on the step (``BalanceOptions.model = "zmp"``): the zero-moment point of
the linear inverted pendulum inside the support polygon, and the CoM's vertical
acceleration bounded.

The CoM ``c`` (3,) moves by ``d = J_c x`` in the step of ``dt``; with ``v0`` its velocity
over the previous step (:class:`CoMHistory`: the difference of the last two CoM positions,
measured in physics, planned in the kinematic world), its acceleration is
``a = (d / dt - v0) / dt`` and the pendulum's ZMP at the end of the step, with
``h`` the CoM's height above the ground and ``k = h / (g dt^2)``,

.. math::

    p = c + d_{xy} - \frac{h}{g} a_{xy} = c + (1 - k) J_{xy} x + k\,dt\,v_{0,xy}

— linear in ``x``; the centroidal angular momentum ``L = A_L x / dt`` (Pinocchio's
centroidal map, its angular rows; ``L_0`` the last step's) moves it by
``S \dot L / (m g)`` (``S`` = [[0, -1, 0], [1, 0, 0]], ``\dot L = (A_L x / dt - L_0) / dt``),
so that a fast swing of the arms counts as it does on the feet. :class:`ZMPRows` keeps
that ZMP inside the support of the held feet shrunk by the margin, one row per edge
(``N_i`` outward normal, ``b_i`` offset):

.. math::

    N_i \big((1 - k) J_{xy} + \tfrac{1}{m g dt^2} S A_L\big) x \le b_i - \text{margin}
    - N_i c - k\,dt\,N_i v_{0,xy} + \tfrac{1}{m g dt} N_i S L_0

the capture point ``c + v / \omega`` at the end of the step (``\omega = \sqrt{g / h}``,
``v = J x / dt``) inside the same polygon (a state from which the pendulum can stop),
the yaw moment ``|\dot L_z|`` within ``yaw_moment * m g`` (what friction under the feet
can hold),
and the vertical acceleration within ``+-a_z`` (two rows on ``J_z x``), which keeps the
pendulum's ``g + a_z`` near ``g`` (the linear model's assumption) and the legs from
dropping the body into its knees. Since ``k >> 1`` at control rates (0.7 m, 30 Hz: 64)
the rows bound the change of the CoM's velocity per step, by ``g / h`` times how deep the
ZMP may go: the CoM's acceleration is what the support can carry. The rows are soft
(slack at the problem's penalty): a ZMP outside after a push is brought back as fast as
the joints allow, the step is never infeasible because of them.

:func:`zmp_margin` is the same ZMP's signed distance to a polygon, which the controller
records per step (``zmp_margin`` in ``trace.npz``) from the CoM's recorded motion.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bodymap.balance.geometry import SupportPolygon
from bodymap.control.qp import Constraint, InequalityConstraint
from bodymap.errors import ShapeError

__all__ = ["GRAVITY", "STAND_TILT", "ZMP_TOL", "CoMHistory", "DynamicBalance", "JointAccelBox",
           "ZMPRows",
           "would_stand", "zmp_margin", "zmp_point"]

GRAVITY = 9.81  # [m/s^2]


class CoMHistory:
    """The CoM's motion of the last step (its velocity, the centroidal angular momentum) and
    its height, for the ZMP rows.

    The motion is the one planned (the last step's solution), not the one measured: in
    physics the measured CoM's velocity carries the contacts' bounces, which the rows would
    multiply by ``k`` (64 at 0.7 m and 30 Hz); the planned one is what the step's joints
    continue from.

    Args:
        dt: The control step [s].
        ground: The ground's height [m].
    """

    #: The support the ZMP stays in (every held foot's contact points; set by the
    #: controller to :attr:`bodymap.control.balance_step.BalanceStep.zmp_polygon`).
    polygon: SupportPolygon = SupportPolygon()

    def __init__(self, dt: float, ground: float) -> None:
        self.reset(dt, ground)

    def reset(self, dt: float, ground: float) -> None:
        """Start a run: step ``dt`` [s], ground height [m], no motion yet."""
        self.dt = float(dt)
        self.ground = float(ground)
        self.velocity = np.zeros(3)  # [m/s] the CoM's over the last step
        self.angular = np.zeros(3)  # [kg m^2/s] centroidal angular momentum of the last step
        self.angular_map: np.ndarray | None = None  # (3, n) this step's A_L
        self.kin: Any = None  # the step's kinematics (the centroidal map's)
        self.mass = 1.0  # [kg]
        self.height = 1.0  # [m] CoM above the ground

    def update(self, com: np.ndarray) -> None:
        """Take this step's CoM (3,) [m]: its height, and with :attr:`kin` (the step's
        kinematics, set by :class:`DynamicBalance`) Pinocchio's centroidal map."""
        self.height = max(float(com[2]) - self.ground, 1e-3)
        kin = self.kin
        if kin is not None:
            import pinocchio as pin

            self.angular_map = pin.computeCentroidalMap(kin.model, kin.data, kin.q)[3:]

    def advance(self, com_step: np.ndarray, angular: np.ndarray) -> None:
        """The step solved: the CoM moves by ``com_step`` (3,) [m], with centroidal angular
        momentum ``angular`` (3,) [kg m^2/s]."""
        np.multiply(com_step, 1.0 / self.dt, out=self.velocity)
        self.angular[...] = angular


def zmp_point(com: np.ndarray, accel: np.ndarray, height: float) -> np.ndarray:
    """The linear inverted pendulum's ZMP (2,) [m]: ``c_xy - h / g * a_xy``."""
    return com[:2] - (height / GRAVITY) * accel[:2]


def zmp_margin(poly: SupportPolygon, com: np.ndarray, accel: np.ndarray, height: float) -> float:
    """Signed distance [m] of the pendulum's ZMP to ``poly`` (positive inside)."""
    return poly.signed_distance(zmp_point(com, accel, height))


class ZMPRows(InequalityConstraint):
    """The ZMP of the step inside the support polygon shrunk by the margin, and the CoM's
    vertical acceleration within ``+-accel_z`` (module doc). Soft by default.

    Args:
        size: The most edges a polygon can have (rows: ``2 size + 4``).
        history: The CoM's motion (:class:`CoMHistory`, updated by the controller before
            the rows are filled).
        accel_z: Largest vertical acceleration of the CoM [m/s^2] (> 0).
        yaw_moment: The yaw moment allowed, as a lever [m] times the weight (> 0).
    """

    def __init__(self, size: int, history: CoMHistory, accel_z: float, yaw_moment: float, *,
                 soft: bool = True, **kwargs: Any) -> None:
        super().__init__(2 * size + 4, soft=soft, **kwargs)
        self.edges = int(size)
        self.history = history
        self.accel_z = float(accel_z)
        self.yaw_moment = float(yaw_moment)
        # the ZMP and capture-point rows are divided by their coefficient of the CoM's step
        # (``|1 - k|``, ``1 + 1 / (omega dt)``: 64 and 9 at 0.7 m and 30 Hz): rows of unit
        # size, as the polygon's, which an active-set solver handles far better; their slack
        # is then in metres of the CoM's step
        self.zmp_scale = self.capture_scale = 1.0

    def compute_qp_inequalities(self, context: Any) -> Constraint:
        G, h = np.empty((self.size, context.n)), np.empty(self.size)
        self.fill(G, h, context)
        return Constraint(G, h)

    def fill(self, G_out: np.ndarray, h_out: np.ndarray, context: Any) -> None:
        hist = self.history
        hist.update(context.com)  # this step's height and centroidal map
        dt = hist.dt
        poly = hist.polygon
        k = poly.n_edges
        if k > self.edges:
            raise ShapeError(f"{self.name}: polygon has {k} edges, room for {self.edges}")
        J = context.com_jacobian
        c, v0 = context.com, hist.velocity
        kk = hist.height / (GRAVITY * dt * dt)
        e = self.edges
        AL, L0, mg = hist.angular_map, hist.angular, hist.mass * GRAVITY
        if k:
            N = poly.normals
            depth = poly.offsets - context.margin - N @ c[:2]
            NJ = N @ J[:2]
            # the ZMP; N S = (N_y, -N_x) applied to (L_x, L_y)
            NS = np.empty((k, 2))
            NS[:, 0], NS[:, 1] = N[:, 1], -N[:, 0]
            sz = self.zmp_scale = max(abs(1.0 - kk), 1.0)
            np.multiply(NJ, (1.0 - kk) / sz, out=G_out[:k])
            G_out[:k] += (NS / (mg * dt * dt * sz)) @ AL[:2]
            h_out[:k] = (depth - kk * dt * (N @ v0[:2]) + (NS @ L0[:2]) / (mg * dt)) / sz
            # the capture point c + v / omega at the end of the step
            sc = self.capture_scale = 1.0 + 1.0 / (math.sqrt(GRAVITY / hist.height) * dt)
            G_out[e:e + k] = NJ
            h_out[e:e + k] = depth / sc
        for a in (k, e + k):
            G_out[a:a + e - k] = 0.0
            h_out[a:a + e - k] = math.inf
        # vertical: -a dt^2 + v0 dt <= J_z x <= a dt^2 + v0 dt
        a = self.accel_z * dt * dt
        G_out[2 * e] = J[2]
        h_out[2 * e] = a + v0[2] * dt
        np.negative(J[2], out=G_out[2 * e + 1])
        h_out[2 * e + 1] = a - v0[2] * dt
        # yaw: |A_Lz x / dt - L0z| <= yaw_moment m g dt
        t = self.yaw_moment * mg * dt * dt
        G_out[2 * e + 2] = AL[2]
        h_out[2 * e + 2] = t + L0[2] * dt
        np.negative(AL[2], out=G_out[2 * e + 3])
        h_out[2 * e + 3] = t - L0[2] * dt


class JointAccelBox:
    """The joints' accelerations bounded (balance model ``"zmp"``): each step's joint
    displacement within ``a_max dt^2`` of the last step's, intersected into the joint box.

    A position-controlled motor follows a target only as fast as its effort allows; a step
    that changes a joint's speed by more than its motor can give leaves it behind, and a
    loaded ankle left behind tilts its foot onto an edge. The last step's displacement is
    the one planned (as the CoM's, :class:`CoMHistory`).

    Args:
        accel: (n_joint,) largest joint acceleration [rad/s^2] (> 0; ``inf``: unbounded),
            in the order of the joint entries of ``x``.
        dt: The control step [s].
    """

    def __init__(self, accel: np.ndarray, dt: float) -> None:
        self.step = np.asarray(accel, dtype=float) * dt * dt  # [rad/step^2]
        self._dq = np.zeros(len(self.step))

    def reset(self) -> None:
        """Start a run (no motion yet)."""
        self._dq[...] = 0.0

    def advance(self, dq: np.ndarray) -> None:
        """The step solved: the joints move by ``dq`` (velocity order)."""
        self._dq[...] = dq

    def clamp(self, lb: np.ndarray, ub: np.ndarray) -> None:
        """Intersect the joint box ``lb, ub`` (written in place) with the acceleration
        bounds; where they do not meet (a limit ahead), the joint box wins."""
        lo = self._dq - self.step
        hi = self._dq + self.step
        np.maximum(lb, np.minimum(lo, ub), out=lb)
        np.minimum(ub, np.maximum(hi, lb), out=ub)


#: How far [m] the planned ZMP may leave the support and the motion still count as one
#: that would stand (the ZMP of a step is planned; its CoP in physics spreads).
ZMP_TOL = 0.01

#: The largest trunk tilt [rad] of a motion that would stand (steeper: a tumble planned).
STAND_TILT = math.radians(30.0)


def would_stand(zmp_margins: np.ndarray, max_tilt: float, fell: bool) -> dict[str, Any]:
    """The verdict of a run (balance model ``"zmp"``): whether its motion would stand in
    physics, from its steps' planned ZMP margins (k,) [m] and its largest tilt [rad].

    It would, if it did not fall where it ran, its ZMP never left the support by more than
    :data:`ZMP_TOL` and its trunk never tilted more than :data:`STAND_TILT`.
    """
    z = np.asarray(zmp_margins, dtype=float)
    z = z[np.isfinite(z)]
    worst = float(z.min()) if z.size else math.nan
    outside = int(np.count_nonzero(z < -ZMP_TOL))
    ok = (not fell) and outside == 0 and max_tilt <= STAND_TILT
    return {"would_stand": bool(ok), "min_zmp_margin_m": worst, "steps_zmp_outside": outside,
            "rule": f"no fall, the planned ZMP within {ZMP_TOL * 1000:.0f} mm of the support "
                    f"on every step, tilt <= {math.degrees(STAND_TILT):.0f} deg"}


class DynamicBalance:
    """The controller's part of the dynamic balance: the CoM's motion
    (:attr:`history`, read by :class:`ZMPRows`) and the joints' acceleration bounds
    (:attr:`accel`), started per run and advanced per step.

    Args:
        n_joints: Number of joints (the joint entries of ``x``).
        joint_accel: Their largest acceleration [rad/s^2].
    """

    def __init__(self, n_joints: int, joint_accel: float) -> None:
        self.history = CoMHistory(0.05, 0.0)
        self.accel = JointAccelBox(np.full(n_joints, joint_accel), 0.05)
        self._joint_accel = float(joint_accel)

    @classmethod
    def of(cls, options: Any, balance: bool, n_joints: int) -> DynamicBalance | None:
        """The dynamic balance of a controller with these balance options (None unless
        ``balance`` and ``options.model == "zmp"``)."""
        return cls(n_joints, options.joint_accel) if balance and options.model == "zmp" else None

    def start(self, dt: float, ground: float, polygon: SupportPolygon, kin: Any) -> None:
        """A run's first step: step ``dt`` [s], the ground's height [m], the held feet's
        support (updated in place by the feet's part of the step), the step's kinematics
        (a :class:`~bodymap.control.step_kinematics.RigKinematics`)."""
        import pinocchio as pin

        self.history.reset(dt, ground)
        self.history.polygon = polygon
        self.history.kin = kin
        self.history.mass = float(pin.computeTotalMass(kin.model))
        self.accel.step = np.full(len(self.accel.step), self._joint_accel) * dt * dt
        self.accel.reset()

    def finish(self, com: np.ndarray, com_jacobian: np.ndarray, x: np.ndarray,
               first: int) -> float:
        """The step ``x`` (n,) solved (its joints from entry ``first``): the next step
        continues from it; returns the signed distance [m] of its ZMP to the support."""
        hist = self.history
        dt = hist.dt
        d = com_jacobian @ x
        accel = (d / dt - hist.velocity) / dt
        L = hist.angular_map @ x / dt
        Ld = (L - hist.angular) / dt
        hist.advance(d, L)
        self.accel.advance(x[first:])
        p = zmp_point(com + d, accel, hist.height)
        p[0] -= Ld[1] / (hist.mass * GRAVITY)
        p[1] += Ld[0] / (hist.mass * GRAVITY)
        return hist.polygon.signed_distance(p)
