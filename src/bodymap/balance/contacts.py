"""Feet and their contact points: which links a rig stands on, where they touch the ground,
and where a subgoal would put them.

* **Candidates** (:func:`foot_contact_candidates`) come from a link's collision shapes in
  the URDF (read by :func:`bodymap.urdf_reader.read_urdf`): a sphere touches with its centre
  over the ground, a cylinder or capsule with the centres of its two ends (a lying cylinder
  touches along the segment between them, a standing one under one end), a box with its
  corners.
* **Feet** (:class:`FootContacts`): one foot per rigid body carrying foot links, with a
  Pinocchio frame at each candidate; of these only those within ``contact_tol`` of the foot's
  lowest one in the pose the robot stands in at the first step are kept
  (:meth:`FootContacts.select`): the tip of a leg that stands on its end, both ends of a
  lying foot, the four bottom corners of a flat sole. One point: a point foot (it may pivot,
  3 stance rows); several: a flat foot (6 rows).
* **Legs** (:class:`FootLegs`): which imitated DOFs move each foot (only those feet can be
  lifted by the subgoal) and which unimitated ones.
* **Predicted heights** (:class:`FootPrediction`): each foot's lowest contact point were the
  subgoal set on the pose the robot stood in at the first step.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bodymap.balance import _feet_kernels
from bodymap.balance.geometry import convex_hull
from bodymap.urdf_reader import read_urdf

__all__ = [
    "Foot",
    "FootContacts",
    "FootLegs",
    "FootPrediction",
    "foot_contact_candidates",
    "foot_contact_points",
    "mesh_vertices",
]


# ---------------------------------------------------------------------------- candidates
def foot_contact_points(urdf: str | Path, link: str, shapes_only: bool = False) -> np.ndarray:
    """Candidate contact points (k, 3) of a link in its frame [m]; see
    :func:`foot_contact_candidates` (which also gives how far below each the shape reaches)."""
    return foot_contact_candidates(urdf, link, shapes_only)[0]


def foot_contact_candidates(urdf: str | Path, link: str,
                            shapes_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Candidate contact points of a link, from its collision shapes, in the link frame [m].

    Sphere: its centre. Cylinder or capsule: the centres of its two ends. Box: its eight
    corners. Mesh (or no collision shape): the link origin (where a mesh reaches lowest, for
    standing a robot on the ground: :func:`mesh_vertices`). Pick the touching ones with
    :func:`bodymap.balance.geometry.lowest_points`.

    Args:
        urdf: The URDF file.
        link: The link's name.
        shapes_only: Give no point for a link without collision shapes (instead of its origin).

    Returns:
        ``(points (k, 3) in the link frame [m], reach (k,) [m])``: how far below a point the
        shape may touch (a sphere's or cylinder's radius, 0 for a box corner or an origin);
        k = 0 only with ``shapes_only``.

    Raises:
        RobotLoadError: unreadable file or no such link.
    """
    shapes = read_urdf(urdf).link(link).collisions
    points: list[np.ndarray] = []
    reach: list[float] = []
    for shape in shapes:
        xyz = shape.xyz
        if shape.kind == "sphere":
            points.append(xyz.copy())
            reach.append(shape.size[0])
        elif shape.kind in ("cylinder", "capsule"):
            radius, length = shape.size
            half = 0.5 * length
            axis = shape.rotation[:, 2]
            points += [xyz + axis * half, xyz - axis * half]
            reach += [radius] * 2
        elif shape.kind == "box":
            sx, sy, sz = 0.5 * np.array(shape.size)
            R = shape.rotation
            for cx in (-sx, sx):
                for cy in (-sy, sy):
                    for cz in (-sz, sz):
                        points.append(xyz + R @ np.array([cx, cy, cz]))
                        reach.append(0.0)
        else:  # mesh: no cheap skeleton; the link origin (its bottom: mesh_vertices)
            points.append(np.zeros(3))
            reach.append(0.0)
    if not points:
        if shapes_only:
            return np.zeros((0, 3)), np.zeros(0)
        points.append(np.zeros(3))
        reach.append(0.0)
    return np.array(points), np.array(reach)


def _mesh_file(urdf: Path, name: str) -> Path | None:
    """The file a URDF's mesh ``name`` refers to: absolute, relative to the URDF's folder,
    or ``package://PKG/...`` found in a folder named PKG above the URDF."""
    if name.startswith("package://"):
        pkg, _, rest = name.removeprefix("package://").partition("/")
        for d in urdf.resolve().parents:
            if d.name == pkg and (d / rest).is_file():
                return d / rest
            if (d / pkg / rest).is_file():
                return d / pkg / rest
        return None
    p = Path(name.removeprefix("file://"))
    p = p if p.is_absolute() else urdf.parent / p
    return p if p.is_file() else None


@functools.lru_cache(maxsize=256)
def _mesh_file_vertices(path: Path) -> np.ndarray:
    try:
        import coal

        v = np.asarray(coal.MeshLoader().load(str(path)).vertices(), dtype=float)
    except Exception:  # noqa: BLE001 - a mesh coal cannot read: none
        return np.zeros((0, 3))
    v.setflags(write=False)
    return v


def mesh_vertices(urdf: str | Path, link: str) -> np.ndarray:
    """The vertices (k, 3) of a link's collision meshes in the link frame [m] (read with coal,
    unscaled), for where a mesh foot (the Go2's) reaches lowest; (0, 3) for a link without
    meshes or with files coal cannot read."""
    out = [np.zeros((0, 3))]
    for shape in read_urdf(urdf).link(link).collisions:
        if shape.kind == "mesh":
            path = _mesh_file(Path(urdf), shape.filename)
            if path is not None:
                out.append(_mesh_file_vertices(path) @ shape.rotation.T + shape.xyz)
    return np.concatenate(out)


# ---------------------------------------------------------------------------- feet
@dataclass
class Foot:
    """A foot of the rig: its links and its contact frames (chosen at the first step)."""

    links: tuple[str, ...]
    body_frame: int
    contact_frames: list[int]
    rows: int  # 3: point foot (one contact point), 6: flat foot
    hold_frame: int  # the frame whose Jacobian the stance rows use
    candidates: list[tuple[int, float]] = field(default_factory=list)  # (frame, reach)


class FootContacts:
    """The feet of a rig and their contact points, as Pinocchio frames of its model.

    Args:
        robot: The rig (:class:`bodymap.robot.Robot`); frames are added to its model, so the
            model's data must be created after this.
        urdf_path: Its URDF (the collision shapes).
        links: Foot links; links fixed to the same body make one foot.

    Attributes (after :meth:`select`):
        feet: The feet.
        frames: (k,) the contact frames, foot after foot.
        owner: (k,) the foot of each contact point.
        reach: (k,) how far below each contact point its shape reaches (a sphere's radius) [m].
        starts: (n_feet,) the first contact point of each foot.
    """

    def __init__(self, robot: Any, urdf_path: str | Path, links: Sequence[str]) -> None:
        self.feet: list[Foot] = []
        self.frames: list[int] = []
        self.owner = np.zeros(0, dtype=int)
        self.reach = np.zeros(0)
        self.starts = np.zeros(0, dtype=np.intp)
        self._M: list[Any] = []
        self.meshes: list[tuple[int, np.ndarray]] = []  # (frame of a foot link, its vertices)
        self.pred_M: list[Any] = []
        self.hold_M: list[Any] = []
        self._add_frames(robot, Path(urdf_path), tuple(links))

    def _add_frames(self, robot: Any, urdf_path: Path, links: tuple[str, ...]) -> None:
        """One foot per rigid body carrying foot links (a humanoid's toe and heel segments
        hang from the same ankle joint: one foot), with a Pinocchio frame at each candidate
        contact point (:func:`foot_contact_candidates`) of every link of that body (Talos's
        sole link has no shape, the ankle link it is fixed to carries the sole's box). Which
        candidates touch is decided at the first step, in the pose the robot stands in
        (:meth:`select`)."""
        model = robot.model
        groups: dict[int, list[str]] = {}
        for link in links:
            groups.setdefault(model.frames[robot.frame_id(link)].parentJoint, []).append(link)
        for joint, members in groups.items():
            body = [f.name for f in model.frames
                    if f.type == pin.FrameType.BODY and f.parentJoint == joint]
            cands = []  # (frame id, reach)
            for link in [*members, *(b for b in body if b not in members)]:
                fid = robot.frame_id(link)
                frame = model.frames[fid]
                pts, reach = foot_contact_candidates(urdf_path, link,
                                                     shapes_only=link not in members)
                for i, (pt, r) in enumerate(zip(pts, reach)):
                    placement = frame.placement * pin.SE3(np.eye(3), pt)
                    cf = pin.Frame(f"{link}__contact{i}", frame.parentJoint, fid, placement,
                                   pin.FrameType.OP_FRAME)
                    cands.append((model.addFrame(cf, False), float(r)))
            for link in members:
                v = mesh_vertices(urdf_path, link)
                if len(v):
                    self.meshes.append((robot.frame_id(link), v))
            body_frame = robot.frame_id(members[0])
            foot = Foot(tuple(members), body_frame, [c[0] for c in cands], 3, body_frame)
            foot.candidates = cands
            self.feet.append(foot)

    def select(self, data: Any, data_pred: Any, contact_tol: float) -> None:
        """Keep, per foot, the candidates that reach within ``contact_tol`` [m] of its lowest
        one in the configuration ``data`` holds (its frame placements computed); a foot with
        one left is a point foot (3 rows, it may pivot), with more a flat one (6 rows).
        ``data_pred`` is the data the predicted heights are computed in."""
        for foot in self.feet:
            bottom = np.array([data.oMf[f].translation[2] - r for f, r in foot.candidates])
            keep = np.flatnonzero(bottom <= bottom.min() + contact_tol)
            if len(keep) > 2:  # only the corners of the foot's own hull matter
                xy = np.array([data.oMf[foot.candidates[k][0]].translation[:2] for k in keep])
                keep = keep[np.sort(convex_hull(xy, tol=1e-6))]
            foot.contact_frames = [foot.candidates[k][0] for k in keep]
            foot.rows = 3 if len(keep) == 1 else 6
            foot.hold_frame = foot.contact_frames[0] if foot.rows == 3 else foot.body_frame
        self.frames = [f for foot in self.feet for f in foot.contact_frames]
        self.owner = np.array([i for i, foot in enumerate(self.feet)
                               for _ in foot.contact_frames], dtype=int)
        self.reach = np.array([dict(foot.candidates)[f] for foot in self.feet
                               for f in foot.contact_frames])
        # references into the data (Pinocchio updates them in place)
        self._M = [data.oMf[f] for f in self.frames]
        self.pred_M = [data_pred.oMf[f] for f in self.frames]
        self.hold_M = [data.oMf[f.hold_frame] for f in self.feet]
        counts = [len(f.contact_frames) for f in self.feet]
        self.starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)

    def points(self) -> np.ndarray:
        """World positions (k, 3) of every contact point [m] (after the frame placements)."""
        return np.array([M.translation for M in self._M])

    def bottom(self, data: Any) -> float:
        """Lowest point [m] of the feet's contact geometry in the configuration ``data``
        holds (after :meth:`select`): the contact points less their shapes' reach, and the
        vertices of the foot links' meshes (:func:`mesh_vertices`); the rule of
        :func:`bodymap.standing.standing_base`."""
        z = float((self.points()[:, 2] - self.reach).min())
        for fid, v in self.meshes:
            M = data.oMf[fid]
            z = min(z, float((v @ M.rotation[2]).min() + M.translation[2]))
        return z

    def heights(self, points: np.ndarray) -> np.ndarray:
        """Lowest contact point of each foot (n_feet,) [m] (a foot's points are contiguous)."""
        return np.minimum.reduceat(points[:, 2], self.starts)

    def legs(self, model: Any, v_of_dof: np.ndarray, eps_idx: np.ndarray,
             rest_idx: np.ndarray) -> FootLegs:
        """Which DOFs move each foot: the imitated ones ``eps_idx`` (only feet some of them
        move can be lifted by the subgoal) and the unimitated ones ``rest_idx``
        (``v_of_dof`` (m,): the velocity index of each DOF)."""
        eps_joints: set[int] = set()
        jid_of_v = {model.joints[j].idx_v: j for j in range(1, model.njoints)}
        for k in eps_idx:
            eps_joints.add(jid_of_v[int(v_of_dof[k])])
        dof_of_joint = {int(jid_of_v[int(v_of_dof[k])]): int(k) for k in eps_idx}
        foot_eps = []
        for foot in self.feet:
            j = model.frames[foot.body_frame].parentJoint
            mine = []
            while j > 0:
                if j in eps_joints:
                    mine.append(dof_of_joint[j])
                j = model.parents[j]
            foot_eps.append(np.array(sorted(mine), dtype=np.intp))
        affected = tuple(bool(len(k)) for k in foot_eps)
        # the foot (index) each DOF with eps = 0 moves, -1 for none
        dof_of_v = {int(v): k for k, v in enumerate(v_of_dof)}
        rest_foot = np.full(len(rest_idx), -1)
        pos = {int(k): a for a, k in enumerate(rest_idx)}
        for i, foot in enumerate(self.feet):
            j = model.frames[foot.body_frame].parentJoint
            while j > 0:
                k = dof_of_v.get(int(model.joints[j].idx_v))
                if k is not None and k in pos:
                    rest_foot[pos[k]] = i
                j = model.parents[j]
        return FootLegs(affected, foot_eps, rest_foot)


@dataclass(frozen=True)
class FootLegs:
    """Which DOFs move each foot.

    Attributes:
        affected: (n_feet,) some imitated DOF moves the foot (so the subgoal may lift it).
        foot_eps: per foot, the imitated DOFs (indices) that move it.
        rest_foot: per unimitated DOF (in the order of the run's ``rest`` indices), the
            foot it moves, -1 for none.
    """

    affected: tuple[bool, ...]
    foot_eps: list[np.ndarray]
    rest_foot: np.ndarray

    @property
    def lifted(self) -> list[int]:
        """The feet the subgoal may lift (``affected``)."""
        return [i for i, a in enumerate(self.affected) if a]


class FootPrediction:
    """Where the subgoal would put each foot: its lowest contact point's height [m] (and how
    far its contact points move [m]) were the subgoal set on the robot as it stood at the
    first step (its imitated DOFs; the base and the other joints as they were); feet no
    imitated DOF moves keep their height of then.

    Measured on that reference pose and not on the current one: a planted leg whose joint
    target the QP meets by moving the body would otherwise never count as lifted.

    Args:
        model: The Pinocchio model (with the contact frames).
        data: Data of ``model`` kept for the prediction.
        contacts: The feet (:meth:`FootContacts.select` done, bound to ``data``).
        legs: Which DOFs move which foot.
        q: (nq,) the reference configuration (copied).
        state: (m,) the reference state (copied).
        eps_idx, lower, upper: The imitated DOFs and their limits (the subgoal is clipped).
        q_of_dof: (m,) each DOF's index in q.
        points: (k, 3) the contact points in the reference pose [m].
        track_moves: Also measure how far each foot moves (``moved``).
        fill: For a model with continuous joints, ``fill(state, q)`` writes a state into a
            configuration (None: only the imitated DOFs are written, clipped).
    """

    def __init__(self, model: Any, data: Any, contacts: FootContacts, legs: FootLegs,
                 q: np.ndarray, state: np.ndarray, eps_idx: np.ndarray, lower: np.ndarray,
                 upper: np.ndarray, q_of_dof: np.ndarray, points: np.ndarray,
                 track_moves: bool,
                 fill: Callable[[np.ndarray, np.ndarray], None] | None = None) -> None:
        self._model, self._data = model, data
        self._contacts = contacts
        self._q, self._s = q.copy(), state.copy()
        self._eps_idx, self._lower, self._upper = eps_idx, lower, upper
        self._q_of_dof = q_of_dof
        self._fill = fill
        self.ref_z = contacts.heights(points)
        self._ref_pts = points.copy()
        self.track_moves = track_moves
        self._lifted = legs.lifted
        self._affected_mask = np.array(legs.affected, dtype=bool)
        self.moved = np.zeros(len(contacts.feet))

    def heights(self, subgoal: np.ndarray) -> np.ndarray:
        """(n_feet,) the predicted heights [m]; with ``track_moves`` also ``moved`` written."""
        k = self._eps_idx
        q = self._q
        if self._fill is not None:
            s = self._s
            s[k] = np.minimum(np.maximum(subgoal[k], self._lower), self._upper)
            self._fill(s, q)
        else:  # only the imitated DOFs change (q holds the reference pose otherwise)
            _feet_kernels.set_clipped(subgoal, k, self._lower, self._upper, self._q_of_dof, q)
        model, data = self._model, self._data
        contacts = self._contacts
        if not self.track_moves:
            pin.framesForwardKinematics(model, data, q)
            z = np.empty(len(contacts.feet))
            _feet_kernels.foot_heights(np.array([M.translation for M in contacts.pred_M]),
                                       contacts.starts, self._affected_mask, self.ref_z, z)
            return z
        pin.forwardKinematics(model, data, q)
        z = self.ref_z.copy()
        update = pin.updateFramePlacement
        moved = self.moved
        ref = self._ref_pts
        for i in self._lifted:
            k0 = contacts.starts[i]
            for j, f in enumerate(contacts.feet[i].contact_frames):
                p = update(model, data, f).translation
                z[i] = min(z[i], p[2]) if j else p[2]
                d = p - ref[k0 + j]
                moved[i] = max(moved[i], math.sqrt(float(d @ d))) if j else math.sqrt(float(d @ d))
        return z
