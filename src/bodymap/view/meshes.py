"""A URDF robot's visual geometry for the HTML replay: one small triangle mesh per link.

Each ``<visual>`` of a link (a mesh file that trimesh reads, a box, a cylinder or a sphere)
is made a triangle mesh in the *link frame* (the visual's origin and a mesh's scale applied),
simplified by vertex clustering (:func:`cluster_vertices`: vertices merged on a grid of
``cells`` per longest extent, collapsed triangles dropped), and the link's visuals joined
into one :class:`LinkMesh`. A visual that cannot be read (a missing file, a format trimesh
does not know) is left out and named in :attr:`VisualMeshes.skipped`: the replay draws that
link as a line from its parent instead.

The file is read with yourdfpy (as :mod:`bodymap.urdf_reader` does, which leaves visuals out).
The simplified meshes are kept in the user's cache folder (``$BODYMAP_CACHE`` or
``~/.cache/bodymap``, ``view-meshes/``), keyed by the URDF's bytes, ``cells`` and each mesh
file's path, size and modification time: a robot's meshes are simplified once, not per run.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["LinkMesh", "VisualMeshes", "cluster_vertices", "visual_meshes"]

#: Grid cells along a visual's longest extent when it is simplified.
DEFAULT_CELLS = 20
#: Grey of a visual whose material gives no colour (RGBA, 0..1).
DEFAULT_RGBA = (0.72, 0.74, 0.78, 1.0)


@dataclass(frozen=True)
class LinkMesh:
    """The visual triangles of one link, in its frame.

    Attributes:
        link: The link name.
        vertices: (V, 3) float32 [m], link frame.
        faces: (F, 3) uint32 vertex indices.
        rgba: Colour of the link (its first visual's material, else :data:`DEFAULT_RGBA`).
    """

    link: str
    vertices: np.ndarray
    faces: np.ndarray
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class VisualMeshes:
    """A robot's link meshes (:func:`visual_meshes`)."""

    links: tuple[LinkMesh, ...]
    skipped: tuple[str, ...] = field(default_factory=tuple)

    @property
    def n_faces(self) -> int:
        return int(sum(len(m.faces) for m in self.links))


def cluster_vertices(vertices: np.ndarray, faces: np.ndarray, cells: int = DEFAULT_CELLS
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Simplify a triangle mesh by vertex clustering (deterministic).

    Vertices are binned on a cubic grid of ``cells`` cells along the mesh's longest extent;
    each bin's vertices become their mean; triangles with two corners in one bin are dropped,
    and so are repeated triangles.

    Returns:
        ``(vertices (V', 3) float32, faces (F', 3) uint32)``.
    """
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(v) == 0 or len(f) == 0:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)
    lo = v.min(0)
    h = max(float((v.max(0) - lo).max()) / max(int(cells), 1), 1e-9)
    keys = np.floor((v - lo) / h).astype(np.int64)
    span = int(keys.max()) + 1
    flat = (keys[:, 0] * span + keys[:, 1]) * span + keys[:, 2]  # one integer per cell
    _, inverse = np.unique(flat, return_inverse=True)
    inverse = inverse.reshape(-1)
    n = int(inverse.max()) + 1
    counts = np.bincount(inverse, minlength=n)
    out_v = np.column_stack([np.bincount(inverse, weights=v[:, i], minlength=n)
                             for i in range(3)]) / counts[:, None]
    g = inverse[f]
    keep = (g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 0] != g[:, 2])
    g = g[keep]
    if len(g):
        # a triangle and its rotations are one triangle: dedupe on the rotation that starts
        # at its smallest index (the winding kept)
        r = np.argmin(g, axis=1)
        rolled = np.stack([g[np.arange(len(g)), (r + k) % 3] for k in range(3)], axis=1)
        code = (rolled[:, 0] * n + rolled[:, 1]) * n + rolled[:, 2]
        _, first = np.unique(code, return_index=True)
        g = rolled[np.sort(first)]
    used = np.unique(g)
    remap = np.full(n, -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return out_v[used].astype(np.float32), remap[g].astype(np.uint32)


def _resolve(filename: str, urdf: Path) -> Path | None:
    """A mesh file as written (absolute, relative to the URDF, ``package://`` or ``file://``)."""
    name = filename
    for prefix in ("file://", "package://"):
        name = name.removeprefix(prefix)
    p = Path(name)
    if p.is_absolute():
        return p if p.exists() else None
    for base in (urdf.parent, *urdf.parent.parents):
        cand = base / p
        if cand.exists():
            return cand
        if filename.startswith("package://"):  # package://PKG/rel: PKG may be the folder
            parts = p.parts
            if len(parts) > 1 and (base / Path(*parts[1:])).exists():
                return base / Path(*parts[1:])
    return None


def _primitive(geometry: object) -> object | None:
    import trimesh

    if getattr(geometry, "box", None) is not None:
        return trimesh.creation.box(extents=np.asarray(geometry.box.size, dtype=float))
    if getattr(geometry, "cylinder", None) is not None:
        c = geometry.cylinder
        return trimesh.creation.cylinder(radius=float(c.radius), height=float(c.length),
                                         sections=16)
    if getattr(geometry, "sphere", None) is not None:
        return trimesh.creation.icosphere(subdivisions=1, radius=float(geometry.sphere.radius))
    return None


def _load_mesh(filename: str, urdf: Path) -> object | None:
    import trimesh

    path = _resolve(filename, urdf)
    if path is None:
        return None
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception:  # noqa: BLE001 - trimesh raises many kinds; the link is drawn as a line
        return None
    if not hasattr(mesh, "faces") or len(mesh.faces) == 0:
        return None
    return mesh


def _rgba(visual: object) -> tuple[float, float, float, float] | None:
    mat = getattr(visual, "material", None)
    color = getattr(mat, "color", None) if mat is not None else None
    rgba = getattr(color, "rgba", None) if color is not None else None
    if rgba is None:
        return None
    vals = tuple(float(x) for x in np.asarray(rgba, dtype=float).reshape(-1)[:4])
    return vals if len(vals) == 4 else None  # type: ignore[return-value]


#: Simplified meshes per (URDF file, modification time, size, cells): a process that writes
#: many runs of one robot reads its meshes once.
_CACHE: dict[tuple[str, int, int, int], VisualMeshes] = {}


def visual_meshes(urdf: str | os.PathLike[str], cells: int = DEFAULT_CELLS) -> VisualMeshes:
    """The visual meshes of every link of a URDF file, simplified (module doc); read once
    per file version and ``cells`` in a process.

    Args:
        urdf: The URDF file (mesh paths are resolved against its folder).
        cells: Grid cells per visual's longest extent (:func:`cluster_vertices`).
    """
    path = Path(urdf).resolve()
    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size, int(cells))
    if key not in _CACHE:
        if len(_CACHE) > 8:
            _CACHE.clear()
        _CACHE[key] = _read_meshes(path, int(cells))
    return _CACHE[key]


#: Bumped when the simplification changes: older cache files are then not read.
_CACHE_FORMAT = "bodymap-view-meshes/1"


def _cache_file(path: Path, cells: int, robot: object) -> Path | None:
    """The cache file of these meshes, or None (no cache folder)."""
    import hashlib

    from bodymap.robots import _cache_dir

    h = hashlib.sha256(f"{_CACHE_FORMAT}|{cells}|".encode())
    h.update(path.read_bytes())
    for ln in robot.links:
        for vis in ln.visuals:
            g = vis.geometry
            if g is not None and g.mesh is not None:
                f = _resolve(g.mesh.filename, path)
                st = f.stat() if f is not None else None
                h.update(f"|{f}|{st.st_size if st else -1}|{st.st_mtime_ns if st else -1}"
                         .encode())
    try:
        d = _cache_dir() / "view-meshes"
        d.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return d / f"{path.stem}-{h.hexdigest()[:16]}.npz"


def _load_cached(f: Path) -> VisualMeshes | None:
    try:
        with np.load(f, allow_pickle=False) as z:
            names = [str(n) for n in z["links"]]
            links = tuple(LinkMesh(n, z[f"v{i}"], z[f"f{i}"],
                                   tuple(float(x) for x in z[f"c{i}"]))  # type: ignore[arg-type]
                          for i, n in enumerate(names))
            return VisualMeshes(links, tuple(str(s) for s in z["skipped"]))
    except (OSError, KeyError, ValueError):
        return None


def _store(f: Path, meshes: VisualMeshes) -> None:
    from bodymap.fileio import write_with

    arrays: dict[str, np.ndarray] = {"links": np.array([m.link for m in meshes.links]),
                                     "skipped": np.array(meshes.skipped, dtype=str)}
    for i, m in enumerate(meshes.links):
        arrays[f"v{i}"], arrays[f"f{i}"] = m.vertices, m.faces
        arrays[f"c{i}"] = np.array(m.rgba)
    try:
        write_with(f, lambda fh: np.savez(fh, **arrays))
    except OSError:
        pass  # a cache that cannot be written is only slower


def _read_meshes(path: Path, cells: int) -> VisualMeshes:
    import yourdfpy

    robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                               build_collision_scene_graph=False,
                               load_collision_meshes=False).robot
    cached = _cache_file(path, cells, robot)
    if cached is not None and cached.is_file():
        found = _load_cached(cached)
        if found is not None:
            return found
    out = _simplify(path, cells, robot)
    if cached is not None:
        _store(cached, out)
    return out


def _simplify(path: Path, cells: int, robot: object) -> VisualMeshes:
    links: list[LinkMesh] = []
    skipped: list[str] = []
    for ln in robot.links:
        verts: list[np.ndarray] = []
        tris: list[np.ndarray] = []
        rgba: tuple[float, float, float, float] | None = None
        count = 0
        for vis in ln.visuals:
            g = vis.geometry
            if g is None:
                continue
            mesh = None
            if g.mesh is not None:
                mesh = _load_mesh(g.mesh.filename, path)
                if mesh is None:
                    skipped.append(f"{ln.name}: {g.mesh.filename}")
                    continue
                if g.mesh.scale is not None:
                    mesh.apply_scale(np.broadcast_to(np.asarray(g.mesh.scale, float), 3))
            else:
                mesh = _primitive(g)
                if mesh is None:
                    continue
            v, f = cluster_vertices(mesh.vertices, mesh.faces, cells)
            if len(f) == 0:
                continue
            T = np.eye(4) if vis.origin is None else np.asarray(vis.origin, dtype=float)
            v = (v.astype(float) @ T[:3, :3].T + T[:3, 3]).astype(np.float32)
            verts.append(v)
            tris.append(f + count)
            count += len(v)
            rgba = rgba or _rgba(vis)
        if verts:
            links.append(LinkMesh(ln.name, np.concatenate(verts),
                                  np.concatenate(tris).astype(np.uint32),
                                  rgba or DEFAULT_RGBA))
    return VisualMeshes(tuple(links), tuple(skipped))
