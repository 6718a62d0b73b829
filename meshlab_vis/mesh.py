"""The Mesh type, validation at the boundary, and file I/O.

Files are read with trimesh (pure Python/numpy readers: a malformed file raises an
exception instead of crashing the process, as some native readers do) after a sniff of
the file itself; every array is then validated by :func:`as_mesh` before any native
library sees it.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import DEGENERATE_AREA_REL, MAX_FACES, MAX_FILE_BYTES
from meshlab_vis.errors import MeshError

SUPPORTED_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".npz")


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh with optional per-vertex normals and per-corner attributes.

    Attributes
    ----------
    V : (n, 3) float64
        Vertex positions.
    F : (m, 3) int64
        Triangle vertex indices, counter-clockwise seen from outside.
    N : (n, 3) float64 or None
        Unit vertex normals (shading normals).
    UV : (k, 2) float64 or None
        Texture coordinates, indexed per corner by ``FUV``.
    FUV : (m, 3) int64 or None
        Per-corner indices into ``UV`` (seams split UV vertices, not positions).
    tangents : (m, 3, 4) float64 or None
        Per-corner tangent xyz and handedness w = +-1 (bitangent = w * cross(N, T)).
    """

    V: np.ndarray
    F: np.ndarray
    N: np.ndarray | None = None
    UV: np.ndarray | None = None
    FUV: np.ndarray | None = None
    tangents: np.ndarray | None = None

    @property
    def n_vertices(self) -> int:
        return int(self.V.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.F.shape[0])

    @property
    def has_uv(self) -> bool:
        return self.UV is not None and self.FUV is not None

    def replace(self, **changes) -> "Mesh":
        """A copy with some fields replaced (validated again)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        fields.update(changes)
        return as_mesh(**fields)

    def bbox_diagonal(self) -> float:
        return float(np.linalg.norm(self.V.max(axis=0) - self.V.min(axis=0)))


def _finite_or_raise(name: str, a: np.ndarray) -> None:
    bad = ~np.isfinite(a)
    if bad.any():
        rows = np.unique(np.nonzero(bad)[0])
        raise MeshError(
            f"{name} has {rows.size} entries with NaN or infinite values (first at row "
            f"{int(rows[0])}); repair or remove them before loading the mesh"
        )


def as_mesh(V, F, N=None, UV=None, FUV=None, tangents=None) -> Mesh:
    """Validate arrays and build a :class:`Mesh` (the single conversion point).

    Raises
    ------
    MeshError
        Wrong shapes, NaN/inf, out-of-range indices, no faces, too many faces.
    """
    try:
        V = np.ascontiguousarray(V, dtype=np.float64)
        F = np.asarray(F)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"vertex or face array is not numeric: {exc}") from None
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {V.shape}")
    if F.size == 0:
        raise MeshError("the mesh has no faces; a triangle mesh is needed (is this a point cloud?)")
    if F.ndim != 2 or F.shape[1] != 3:
        raise MeshError(
            f"faces must be triangles with shape (m, 3), got {F.shape}; triangulate the mesh first"
        )
    if not np.issubdtype(F.dtype, np.integer):
        if not np.all(np.mod(F, 1) == 0):
            raise MeshError("face indices must be integers")
    F = np.ascontiguousarray(F, dtype=np.int64)
    if F.shape[0] > MAX_FACES:
        raise MeshError(
            f"the mesh has {F.shape[0]:,} faces, more than the supported {MAX_FACES:,}; "
            "decimate it first"
        )
    if V.shape[0] == 0:
        raise MeshError("the mesh has faces but no vertices")
    _finite_or_raise("vertex array", V)
    lo, hi = int(F.min()), int(F.max())
    if lo < 0 or hi >= V.shape[0]:
        bad = np.nonzero((F < 0).any(1) | (F >= V.shape[0]).any(1))[0]
        raise MeshError(
            f"{bad.size} faces reference vertices outside 0..{V.shape[0] - 1} (first: face "
            f"{int(bad[0])} -> {F[bad[0]].tolist()}); the file is corrupt or truncated"
        )
    if N is not None:
        N = np.ascontiguousarray(N, dtype=np.float64)
        if N.shape != V.shape:
            raise MeshError(f"normals must have shape {V.shape}, got {N.shape}")
        _finite_or_raise("normal array", N)
    if (UV is None) != (FUV is None):
        raise MeshError("UV and FUV must be given together")
    if UV is not None:
        UV = np.ascontiguousarray(UV, dtype=np.float64)
        FUV = np.ascontiguousarray(FUV, dtype=np.int64)
        if UV.ndim != 2 or UV.shape[1] != 2:
            raise MeshError(f"UV must have shape (k, 2), got {UV.shape}")
        if FUV.shape != F.shape:
            raise MeshError(f"FUV must have shape {F.shape}, got {FUV.shape}")
        _finite_or_raise("UV array", UV)
        if FUV.min() < 0 or FUV.max() >= UV.shape[0]:
            raise MeshError("FUV references texture coordinates out of range")
    if tangents is not None:
        tangents = np.ascontiguousarray(tangents, dtype=np.float64)
        if tangents.shape != (F.shape[0], 3, 4):
            raise MeshError(f"tangents must have shape {(F.shape[0], 3, 4)}, got {tangents.shape}")
        _finite_or_raise("tangent array", tangents.reshape(-1, 4))
    return Mesh(V=V, F=F, N=N, UV=UV, FUV=FUV, tangents=tangents)


# --------------------------------------------------------------------------- loading


def _sniff(path: Path) -> str:
    """Check the file exists, is not empty or huge, and has a known format; return suffix."""
    if not path.exists():
        raise MeshError(f"{path}: no such file")
    if path.is_dir():
        raise MeshError(f"{path}: is a directory, not a mesh file")
    suffix = path.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise MeshError(
            f"{path}: unsupported format '{suffix or '(none)'}'; use one of "
            + ", ".join(s.lstrip(".").upper() for s in SUPPORTED_SUFFIXES)
        )
    size = path.stat().st_size
    if size == 0:
        raise MeshError(f"{path}: the file is empty")
    if size > MAX_FILE_BYTES:
        raise MeshError(f"{path}: {size / 1024**3:.1f} GiB is larger than the supported 4 GiB")
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError as exc:
        raise MeshError(f"{path}: cannot be read ({exc.strerror})") from None
    if suffix == ".ply" and not head.startswith(b"ply"):
        raise MeshError(f"{path}: not a PLY file (it does not start with 'ply')")
    if suffix == ".off" and not head.lstrip().upper().startswith((b"OFF", b"NOFF", b"COFF", b"CNOFF")):
        raise MeshError(f"{path}: not an OFF file (it does not start with 'OFF')")
    if suffix == ".stl" and not head.lstrip().startswith(b"solid"):
        # Binary STL: the size must match the triangle count exactly.
        if size < 84:
            raise MeshError(f"{path}: truncated binary STL ({size} bytes, the header alone is 84)")
        count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
        if size != 84 + 50 * count:
            raise MeshError(
                f"{path}: binary STL declares {count:,} triangles ({84 + 50 * count:,} bytes) "
                f"but the file has {size:,} bytes; it is truncated or not an STL file"
            )
    if suffix in (".obj", ".off") and b"\x00" in head:
        raise MeshError(f"{path}: binary data in a text {suffix[1:].upper()} file")
    return suffix


def _load_npz(path: Path) -> Mesh:
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception as exc:  # zipfile / pickle / value errors from a corrupt archive
        raise MeshError(f"{path}: not a readable .npz mesh ({exc})") from None
    if "V" not in arrays or "F" not in arrays:
        raise MeshError(f"{path}: a mesh .npz needs arrays 'V' and 'F', found {sorted(arrays)}")
    return as_mesh(**{k: arrays.get(k) for k in ("V", "F", "N", "UV", "FUV", "tangents")})


def load_mesh(path: str | os.PathLike) -> Mesh:
    """Read an OBJ, PLY, STL, OFF or mesh ``.npz`` file and validate it.

    Polygons are triangulated (fan). Raises :class:`MeshError` with the reason for any
    unreadable, empty, non-triangle, non-finite or out-of-range input.
    """
    path = Path(path)
    suffix = _sniff(path)
    if suffix == ".npz":
        return _load_npz(path)
    import trimesh  # deferred: import cost only when a file is read

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(str(path), file_type=suffix[1:], process=False, force="mesh")
    except MeshError:
        raise
    except Exception as exc:  # trimesh raises many exception types for malformed input
        raise MeshError(f"{path}: cannot parse as {suffix[1:].upper()} ({type(exc).__name__}: {exc})") from None
    faces = getattr(loaded, "faces", None)
    verts = getattr(loaded, "vertices", None)
    if faces is None or verts is None or len(faces) == 0:
        raise MeshError(f"{path}: contains no triangles (a point cloud or lines only?); a triangle mesh is needed")
    V, F = np.asarray(verts), np.asarray(faces)
    uv = getattr(getattr(loaded, "visual", None), "uv", None)
    try:
        if uv is not None and len(uv) == len(V) and np.isfinite(np.asarray(uv, float)).all():
            # trimesh splits vertices along UV seams; weld positions back so shading
            # normals stay smooth across seams, and keep the UVs per corner.
            welded, remap = np.unique(np.asarray(V, np.float64), axis=0, return_inverse=True)
            F_int = np.asarray(F, np.int64)
            return as_mesh(welded, remap.ravel()[F_int], UV=np.asarray(uv, np.float64), FUV=F_int)
        return as_mesh(V, F)
    except MeshError as exc:
        raise MeshError(f"{path}: {exc}") from None


def save_npz(mesh: Mesh, path: str | os.PathLike) -> None:
    """Write the mesh and its attributes to ``path`` (``.npz``, uncompressed for speed)."""
    arrays = {k: getattr(mesh, k) for k in ("V", "F", "N", "UV", "FUV", "tangents")}
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})


# --------------------------------------------------------------------------- statistics


def face_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Triangle areas, (m,) float."""
    e1 = V[F[:, 1]] - V[F[:, 0]]
    e2 = V[F[:, 2]] - V[F[:, 0]]
    # The cross product by components: np.cross costs more than the arithmetic on the
    # small charts an atlas checks many times.
    x = e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1]
    y = e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2]
    z = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    return 0.5 * np.sqrt(x * x + y * y + z * z)


def edge_topology(F: np.ndarray) -> dict:
    """Counts of boundary and non-manifold edges of a triangle array.

    Returns a dict with ``edges``, ``boundary_edges`` (used by one face) and
    ``nonmanifold_edges`` (used by more than two faces).
    """
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return {
        "edges": int(counts.size),
        "boundary_edges": int((counts == 1).sum()),
        "nonmanifold_edges": int((counts > 2).sum()),
    }


def mesh_stats(mesh: Mesh) -> dict:
    """Statistics and soft problems of a valid mesh (what ``meshlab-vis info`` prints)."""
    V, F = mesh.V, mesh.F
    areas = face_areas(V, F)
    diag = mesh.bbox_diagonal()
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    degenerate = areas <= DEGENERATE_AREA_REL * max(diag, 1e-300) ** 2
    used = np.zeros(V.shape[0], bool)
    used[F.ravel()] = True
    topo = edge_topology(F)
    stats = {
        "vertices": mesh.n_vertices,
        "faces": mesh.n_faces,
        "bbox_min": V.min(0).tolist(),
        "bbox_max": V.max(0).tolist(),
        "bbox_diagonal": diag,
        "surface_area": float(areas.sum()),
        "degenerate_faces": int((degenerate | repeated).sum()),
        "unreferenced_vertices": int((~used).sum()),
        **topo,
        "closed": topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0,
        "euler_characteristic": int(used.sum() - topo["edges"] + F.shape[0]),
        "has_uv": mesh.has_uv,
    }
    return stats


def save_obj(mesh: Mesh, path: str | os.PathLike, *, mtllib: str | None = None, material: str | None = None) -> None:
    """Write a Wavefront OBJ with positions, vertex normals and per-corner UVs.

    Faces are written as ``f v/vt/vn`` (1-based) so UV seams survive. ``mtllib`` and
    ``material`` reference a companion ``.mtl``. The caller is responsible for atomicity
    (``report`` writes into a staging directory).
    """
    with open(path, "w", encoding="ascii") as fh:
        fh.write("# written by meshlab_vis\n")
        if mtllib:
            fh.write(f"mtllib {mtllib}\n")
        np.savetxt(fh, mesh.V, fmt="v %.8g %.8g %.8g")
        if mesh.has_uv:
            np.savetxt(fh, mesh.UV, fmt="vt %.8g %.8g")
        if mesh.N is not None:
            np.savetxt(fh, mesh.N, fmt="vn %.6g %.6g %.6g")
        if material:
            fh.write(f"usemtl {material}\n")
        F = mesh.F + 1
        if mesh.has_uv and mesh.N is not None:
            idx = np.stack([F, mesh.FUV + 1, F], axis=2).reshape(-1, 9)
            np.savetxt(fh, idx, fmt="f %d/%d/%d %d/%d/%d %d/%d/%d")
        elif mesh.has_uv:
            idx = np.stack([F, mesh.FUV + 1], axis=2).reshape(-1, 6)
            np.savetxt(fh, idx, fmt="f %d/%d %d/%d %d/%d")
        elif mesh.N is not None:
            idx = np.stack([F, F], axis=2).reshape(-1, 6)
            np.savetxt(fh, idx, fmt="f %d//%d %d//%d %d//%d")
        else:
            np.savetxt(fh, F, fmt="f %d %d %d")
