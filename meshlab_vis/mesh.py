"""The Mesh type, its validation at the boundary (:func:`as_mesh`) and its statistics.

Files are read and written by :mod:`meshlab_vis.io`; every array a reader produces goes
through :func:`as_mesh` before any native library sees it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from meshlab_vis.defaults import DEGENERATE_AREA_REL, MAX_FACES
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
