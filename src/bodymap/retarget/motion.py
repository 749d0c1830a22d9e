"""Motion files and how they are seen: reading a clip, marker maps, perception."""

from __future__ import annotations

import os
from pathlib import Path

from bodymap.body import Body
from bodymap.errors import (
    ConfigError,
    MotionFileError,
)
from bodymap.motion.perception import (
    ClipPerception,
    Marker,
    MarkerMap,
    clip_to_demonstration,
    deepmimic_humanoid_map,
    deepmimic_v_map,
)
from bodymap.motion.skeleton import MotionClip

_DEMONSTRATORS = ("humanoid", "v")


# --------------------------------------------------------------------------- motion files
_MOTION_SUFFIXES = (".txt", ".json", ".bvh")
_SHIPPED = "data/motions"  # the DeepMimic clips' folder in pybullet_data


def shipped_clips() -> dict[str, Path]:
    """The motion clips shipped with ``pybullet_data`` (its ``data/motions`` folder, the
    DeepMimic humanoid's clips), by file name (``humanoid3d_walk.txt``), sorted; empty if
    pybullet_data is missing."""
    try:
        import pybullet_data  # lazy: only needed to find the files
    except ImportError:
        return {}
    folder = Path(pybullet_data.getDataPath()) / _SHIPPED
    if not folder.is_dir():
        return {}
    return {f.name: f for f in sorted(folder.iterdir())
            if f.suffix.lower() in _MOTION_SUFFIXES and f.is_file()}


def motion_path(path: str | os.PathLike[str]) -> Path:
    """The motion file ``path`` names: the file itself if it exists, else the clip of that
    file name shipped with ``pybullet_data`` (``humanoid3d_walk.txt``, or without its
    suffix, ``humanoid3d_walk``), so that the README's commands work from any folder.

    Raises:
        MotionFileError: ``path`` is neither a file nor a shipped clip (the message quotes
            it as given and lists the shipped clips), or it is a folder.
    """
    p = Path(path)
    if p.is_file():
        return p
    if p.exists():
        raise MotionFileError(f"{os.fspath(path)}: not a file")
    if p.parent == Path("."):  # a bare name: perhaps a shipped clip
        clips = shipped_clips()
        found = clips.get(p.name) or next(
            (f for n, f in clips.items() if Path(n).stem == p.name), None)
        if found is not None:
            return found
        names = ", ".join(clips) if clips else "none (pybullet_data is not installed)"
        raise MotionFileError(f"{os.fspath(path)}: motion file does not exist, and no clip of "
                              f"that name is shipped with pybullet_data; shipped clips: {names}")
    raise MotionFileError(f"{os.fspath(path)}: motion file does not exist")


def read_motion(path: str | os.PathLike[str], *, bvh_up: str = "y",
                bvh_forward: str | None = None) -> MotionClip:
    """A motion file as a :class:`MotionClip`: DeepMimic (``.txt``, ``.json``) or BVH (``.bvh``).

    ``path`` is a file, or the name of a clip shipped with ``pybullet_data`` (see
    :func:`motion_path`).

    Raises:
        MotionFileError: neither a file nor a shipped clip (lists the shipped clips), a unreadable, malformed or truncated file, or non-finite
            values; the message names the file and the place (line, frame, field).
    """
    p = motion_path(path)
    suffix = p.suffix.lower()
    if suffix == ".bvh":
        from bodymap.motion.bvh import read_bvh

        return read_bvh(p, up=bvh_up, forward=bvh_forward)
    if suffix in (".txt", ".json"):
        from bodymap.motion.deepmimic import read_deepmimic

        return read_deepmimic(p)
    raise MotionFileError(f"{p}: unknown motion file type {p.suffix!r}; expected a DeepMimic "
                          "clip (.txt, .json) or a BVH file (.bvh)")


# --------------------------------------------------------------------------- marker maps
def _norm(name: str) -> str:
    base = name.replace("|", ":").rsplit(":", 1)[-1]
    return "".join(c for c in base.lower() if c.isalnum())


# Candidate joint names (normalised: lower case, alphanumerics only, namespace dropped) in
# order of preference. {s}: "left"/"right", {c}: "l"/"r". CMU/Mixamo, Poser, and generic.
_BVH_NAMES: dict[str, tuple[str, ...]] = {
    "root": ("hips", "pelvis", "root", "hip"),
    "neck": ("neck", "neck1", "lowerneck"),
    "head": ("headend", "headtop", "head"),
    "shoulder": ("{s}arm", "{s}upperarm", "{c}shldr", "{c}upperarm", "{c}uparm", "{c}humerus",
                 "{s}shoulder", "{c}shoulder"),
    "elbow": ("{s}forearm", "{s}lowerarm", "{c}forearm", "{c}lowerarm", "{c}elbow",
              "{s}elbow", "{c}radius"),
    "wrist": ("{s}hand", "{c}hand", "{c}wrist", "{s}wrist"),
    "hip": ("{s}upleg", "{s}upperleg", "{s}thigh", "{c}thigh", "{c}upleg", "{c}femur",
            "{s}hip", "{c}hip"),
    "knee": ("{s}leg", "{s}lowerleg", "{s}shin", "{c}shin", "{c}lowerleg", "{c}tibia",
             "{s}knee", "{c}knee", "{c}leg"),
    "ankle": ("{s}foot", "{c}foot", "{s}ankle", "{c}ankle"),
}


def _find(index: dict[str, str], key: str, side: str | None = None) -> str | None:
    for cand in _BVH_NAMES[key]:
        if side is not None:
            cand = cand.format(s="left" if side == "L" else "right", c=side.lower())
        if cand in index:
            return index[cand]
    return None


def bvh_marker_map(clip: MotionClip, body: Body) -> MarkerMap:
    """Clip joints -> segments of the paper humanoid or the "V", by the usual BVH names.

    Recognised: CMU / Mixamo (``Hips``, ``LeftUpLeg``, ``LeftLeg``, ``LeftFoot``, ``LeftArm``,
    ``LeftForeArm``, ``LeftHand``, ``Neck``, ``Head``; namespaces such as ``mixamorig:`` are
    dropped), Poser (``lThigh``, ``lShin``, ``lShldr``, ...) and generic names
    (``left_knee``, ``LeftElbow``, ...). Humanoid: ``torso`` root -> neck, ``head`` neck ->
    head (end site if any), ``LS`` shoulder -> elbow, ``LE`` elbow -> wrist, ``LH`` hip ->
    knee, ``LK`` knee -> ankle, R alike; ``LAn``/``RAn`` and the wrists stay at rest (a BVH
    foot points forward, the paper ankle segment down). "V": root -> wrists. Heading from
    the hips.

    Raises:
        MotionFileError: a joint the body needs is not found (names the file, the joints
            it has, and the names tried).
    """
    index: dict[str, str] = {}
    for n in clip.joint_names:
        index.setdefault(_norm(n), n)

    def need(key: str, side: str | None = None) -> str:
        found = _find(index, key, side)
        if found is None:
            tried = [c.format(s="left" if side == "L" else "right", c=(side or "").lower())
                     for c in _BVH_NAMES[key]]
            raise MotionFileError(
                f"{clip.source or 'clip'}: no joint for the {'' if side is None else side + ' '}"
                f"{key} (tried, ignoring case and '_': {', '.join(tried)}); the file's joints: "
                f"{', '.join(clip.joint_names)}")
        return found

    heading = (need("hip", "R"), need("hip", "L"))
    segs: dict[str, tuple[Marker, Marker]] = {}
    if body.name == "v":
        for s in ("L", "R"):
            segs[f"{s}A"] = (need("root"), need("wrist", s))
        return MarkerMap("bvh->v", segs, heading, "waist and hand markers; heading from the hips")
    segs["torso"] = (need("root"), need("neck"))
    head = _find(index, "head")
    if head is not None and head != segs["torso"][1]:
        segs["head"] = (segs["torso"][1], head)
    for s in ("L", "R"):
        segs[f"{s}S"] = (need("shoulder", s), need("elbow", s))
        segs[f"{s}E"] = (need("elbow", s), need("wrist", s))
        segs[f"{s}H"] = (need("hip", s), need("knee", s))
        segs[f"{s}K"] = (need("knee", s), need("ankle", s))
    return MarkerMap("bvh->humanoid", segs, heading,
                     "ankles and wrists at rest; directions in the pelvis heading frame")


def marker_map_for(clip: MotionClip, body: Body) -> MarkerMap:
    """The marker map that sees ``clip`` as ``body`` (the humanoid or the "V"): DeepMimic's
    if the clip has the DeepMimic joints, else :func:`bvh_marker_map`."""
    if body.name not in _DEMONSTRATORS:
        raise ConfigError(f"demonstrator {body.name!r}: a motion clip can be perceived as "
                          f"{' or '.join(_DEMONSTRATORS)} only")
    deepmimic = deepmimic_humanoid_map() if body.name == "humanoid" else deepmimic_v_map()
    if set(deepmimic.joints()) <= set(clip.joint_names):
        return deepmimic
    return bvh_marker_map(clip, body)


# --------------------------------------------------------------------------- perception
def see_clip(clip: MotionClip, body: Body, marker_map: MarkerMap, fk: str = "rigid",
             dt: float | None = None) -> ClipPerception:
    """:func:`bodymap.motion.perception.clip_to_demonstration` with the rigid FK by default
    (the FK of the URDF robots; module doc)."""
    return clip_to_demonstration(clip, body, marker_map, fk=fk, dt=dt)  # type: ignore[arg-type]



__all__ = ["bvh_marker_map", "marker_map_for", "motion_path", "read_motion", "see_clip",
           "shipped_clips"]
