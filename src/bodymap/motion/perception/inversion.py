"""Segment directions -> a body's relative state: the FK of the run inverted.

Given, per frame, the world **direction** (base -> tip, any length) of some movable
segments, :func:`perceive` inverts the forward kinematics of the run (DESIGN.md §4) and
returns the relative state; :func:`body_directions` is the other way round.

Inversion, one segment at a time from the root down, using the already recovered ancestors:

* ``fk="paper"`` (additive angles): the direction ``d`` gives the absolute angles
  ``Theta = atan2(d_y, d_x)``, ``Phi = atan2(d_z, hypot(d_x, d_y))``; the relative angles are
  those minus the parent's absolute angles (fixed angles included).
* ``fk="rigid"`` (the URDF chain): ``d`` is expressed in the parent's frame ``R_p``
  (:meth:`Body.frames_rigid` semantics, fixed segments' constant rotations included) and
  ``theta = atan2(d_y, d_x)``, ``phi = asin(d_z)``.

How a direction's two angle pairs are chosen, at poles and out of reach:
:mod:`~bodymap.motion.perception.frames`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from bodymap.body import FK, Body
from bodymap.errors import ConfigError, ShapeError, UnknownNameError
from bodymap.motion.perception.frames import _perceive_frames
from bodymap.motion.perception.results import Perception
from bodymap.motion.perception.rigid import _perceive_rigid

__all__ = ["body_directions", "perceive"]


def _check_fk(fk: str) -> None:
    if fk not in ("paper", "rigid"):
        raise UnknownNameError("forward kinematics", str(fk), ("paper", "rigid"))


def _directions_array(
    body: Body, directions: Mapping[str, np.ndarray]
) -> tuple[tuple[int, ...], np.ndarray]:
    """Perceived segment indices in body order and unit directions (T, k, 3) (0 if zero)."""
    if not directions:
        raise ConfigError("perceive needs the direction of at least one segment")
    idx: dict[int, np.ndarray] = {}
    n_frames = None
    for name, d in directions.items():
        i = body.segment_index(name)
        seg = body.segments[i]
        if not (seg.is_movable("theta") or seg.is_movable("phi")):
            movable = [
                s.name for s in body.segments if s.is_movable("theta") or s.is_movable("phi")
            ]
            raise ConfigError(
                f"segment {name!r} of body {body.name!r} has no DOF and cannot be "
                f"perceived; segments with DOFs: {', '.join(movable)}"
            )
        a = np.asarray(d, dtype=float)
        if a.ndim == 1:
            a = a[None]
        if a.ndim != 2 or a.shape[1] != 3:
            raise ShapeError(
                f"direction of {name!r} has shape {np.shape(d)}; expected (T, 3) "
                "or (3,) [any length, base -> tip]"
            )
        if not np.all(np.isfinite(a)):
            raise ConfigError(f"direction of {name!r} has non-finite values")
        if n_frames is None:
            n_frames = a.shape[0]
        elif a.shape[0] != n_frames:
            raise ShapeError(
                f"direction of {name!r} has {a.shape[0]} frames; the others have {n_frames}"
            )
        idx[i] = a
    order = tuple(i for i in body.order if i in idx)
    stack = np.stack([idx[i] for i in order], axis=1)  # (T, k, 3)
    norm = np.linalg.norm(stack, axis=-1, keepdims=True)
    unit = np.divide(stack, norm, out=np.zeros_like(stack), where=norm > 0.0)
    return order, unit


def perceive(
    body: Body,
    directions: Mapping[str, np.ndarray],
    fk: FK = "paper",
    initial: np.ndarray | None = None,
) -> Perception:
    """Relative states of ``body`` whose segments point along ``directions`` (FK inverted).

    Args:
        body: The demonstrator's body.
        directions: ``{segment name: (T, 3) or (3,)}`` world direction of each perceived
            segment, base -> tip, any (varying) length; segments with DOFs only. Segments not
            given stay at their rest angles.
        fk: The run's forward kinematics, ``"paper"`` or ``"rigid"`` (DESIGN.md §4).
        initial: (n,) the state taken as "previous" for frame 0 (default: rest). Among
            equivalent in-range angles the one nearest the previous frame is chosen.

    Returns:
        :class:`Perception` ``(states (T, n) [rad], info)``. The states are always inside
        the body's ranges; ``info`` reports clipped DOFs, held angles and residuals.

    With ``fk="rigid"`` the frames and segments whose angles are forced (one in-range pair,
    no pole, no clipping) are computed for all frames at once and only the rest frame by
    frame (:mod:`~bodymap.motion.perception.rigid`); the result is the same.

    Raises:
        UnknownNameError: a segment or FK name that does not exist.
        ConfigError: a fixed segment given, non-finite values, no directions.
        ShapeError: directions of the wrong shape or differing frame counts.
    """
    _check_fk(fk)
    perceived, unit = _directions_array(body, directions)
    prev = body.rest_state() if initial is None else body.check_state(initial, "initial").copy()
    if prev.shape != (body.n_dofs,):
        raise ShapeError(f"initial has shape {prev.shape}; expected ({body.n_dofs},)")
    return _perceive_unit(body, perceived, unit, fk, prev)


def _perceive_unit(
    body: Body, perceived: tuple[int, ...], unit: np.ndarray, fk: str, prev: np.ndarray
) -> Perception:
    """:func:`perceive` of checked unit directions (T, k, 3) of the ``perceived`` segments
    (body order), from the state ``prev`` (n,) before frame 0."""
    if fk == "rigid":
        fast = _perceive_rigid(body, perceived, unit, prev)
        if fast is not None:
            return fast
    return _perceive_frames(body, perceived, unit, fk, prev)


def body_directions(
    body: Body, states: np.ndarray, fk: FK = "paper", segments: Iterable[str] | None = None
) -> dict[str, np.ndarray]:
    """``{segment: (T, 3)}`` unit directions base -> tip of ``body``'s segments under ``fk``.

    The inverse of :func:`perceive` (for segments with a DOF and a non-zero length, or the
    ``segments`` named). ``states`` is (T, n) or (n,).
    """
    _check_fk(fk)
    s = np.atleast_2d(body.check_state(states))
    if segments is None:
        names = [
            x.name
            for x in body.segments
            if x.length > 0 and (x.is_movable("theta") or x.is_movable("phi"))
        ]
    else:
        names = list(segments)
    idx = [body.segment_index(n) for n in names]
    out = np.empty((len(s), len(idx), 3))
    for f, st in enumerate(s):
        if fk == "paper":
            base, tip = body.fk_paper(st)
            d = tip[idx] - base[idx]
            out[f] = d / np.linalg.norm(d, axis=-1, keepdims=True)
        else:
            R, _ = body.frames_rigid(st)
            out[f] = R[idx, :, 0]
    return {n: out[:, c] for c, n in enumerate(names)}
