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


@dataclass(frozen=True, eq=False)
class Material:
    """One surface material: a base colour and an optional base-colour texture.

    Attributes
    ----------
    name : str
        The material's name in its file ("" when unnamed).
    base_color : (4,) float64
        Linear RGBA factor in [0, 1] (glTF ``baseColorFactor``, OBJ ``Kd`` with alpha ``d``);
        it multiplies the texture.
    texture : (h, w, 4) uint8 or None
        Base-colour texture, sRGB-encoded RGBA, row 0 at the top (v = 1).
    texture_source : str or None
        Where the texture came from (a file name or a glTF image name), for messages.
    """

    name: str = ""
    base_color: np.ndarray = dataclasses.field(default_factory=lambda: np.ones(4))
    texture: np.ndarray | None = None
    texture_source: str | None = None


def as_material(name="", base_color=(1.0, 1.0, 1.0, 1.0), texture=None, texture_source=None) -> Material:
    """Validate a material's colour (3 or 4 values in [0, 1]) and texture ((h, w), (h, w, 3)
    or (h, w, 4) of uint8, or floats in [0, 1]); MeshError otherwise."""
    color = np.asarray(base_color, np.float64).ravel()
    if color.size == 3:
        color = np.append(color, 1.0)
    if color.size != 4 or not np.isfinite(color).all():
        raise MeshError(f"material {name!r}: base colour needs 3 or 4 finite values, got {color.size}")
    color = np.clip(color, 0.0, 1.0)
    if texture is not None:
        texture = np.asarray(texture)
        if texture.ndim == 2:
            texture = texture[:, :, None]
        if texture.ndim != 3 or texture.shape[2] not in (1, 2, 3, 4) or min(texture.shape[:2]) < 1:
            raise MeshError(f"material {name!r}: texture must be an (h, w[, channels]) image, got {texture.shape}")
        if texture.dtype != np.uint8:
            t = np.asarray(texture, np.float64)
            if not np.isfinite(t).all():
                raise MeshError(f"material {name!r}: texture has NaN or infinite values")
            if np.issubdtype(texture.dtype, np.integer):
                t = t / max(float(np.iinfo(texture.dtype).max), 1.0)
            texture = np.round(np.clip(t, 0.0, 1.0) * 255.0).astype(np.uint8)
        channels = texture.shape[2]
        if channels == 1:
            texture = np.repeat(texture, 3, axis=2)
        elif channels == 2:  # grey + alpha
            texture = np.concatenate([np.repeat(texture[:, :, :1], 3, axis=2), texture[:, :, 1:]], axis=2)
        if texture.shape[2] == 3:
            texture = np.concatenate([texture, np.full(texture.shape[:2] + (1,), 255, np.uint8)], axis=2)
        texture = np.ascontiguousarray(texture)
    return Material(name=str(name), base_color=color, texture=texture, texture_source=texture_source)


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
    colors : (n, 4) float32 or None
        Per-vertex RGBA in [0, 1], sRGB-encoded as files store them (alpha linear).
    materials : tuple of Material
        The surface materials; empty when the file names none.
    face_material : (m,) int32 or None
        Index into ``materials`` of every face; None means material 0 for every face.
    """

    V: np.ndarray
    F: np.ndarray
    N: np.ndarray | None = None
    UV: np.ndarray | None = None
    FUV: np.ndarray | None = None
    tangents: np.ndarray | None = None
    colors: np.ndarray | None = None
    materials: tuple["Material", ...] = ()
    face_material: np.ndarray | None = None

    @property
    def n_vertices(self) -> int:
        return int(self.V.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.F.shape[0])

    @property
    def has_uv(self) -> bool:
        return self.UV is not None and self.FUV is not None

    @property
    def has_texture(self) -> bool:
        """True when a material has a base-colour texture and the mesh has UVs to read it."""
        return self.has_uv and any(m.texture is not None for m in self.materials)

    @property
    def has_color(self) -> bool:
        """True when the surface carries colour: vertex colours, a texture, or a material
        whose base colour is not plain white."""
        return (
            self.colors is not None
            or self.has_texture
            or any(not np.allclose(m.base_color[:3], 1.0) for m in self.materials)
        )

    def replace(self, **changes) -> "Mesh":
        """A copy with some fields replaced (validated again)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        fields.update(changes)
        return as_mesh(**fields)

    def bbox_diagonal(self) -> float:
        lo, hi = bounds(self.V)
        return float(np.linalg.norm(hi - lo))


def bounds(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of ``points`` (n, k): its lowest and highest corner, (k,) each.

    Reduced one column at a time: numpy's ``min(axis=0)`` over an (n, 3) array walks rows
    of three and costs about 10x as much (0.09 s against 0.009 s for 1.8M points)."""
    points = np.asarray(points)
    if points.shape[0] == 0:
        raise ValueError("the bounds of no points")
    lo = np.array([points[:, j].min() for j in range(points.shape[1])], dtype=points.dtype)
    hi = np.array([points[:, j].max() for j in range(points.shape[1])], dtype=points.dtype)
    return lo, hi


def _finite_or_raise(name: str, a: np.ndarray) -> None:
    bad = ~np.isfinite(a)
    if bad.any():
        rows = np.unique(np.nonzero(bad)[0])
        raise MeshError(
            f"{name} has {rows.size} entries with NaN or infinite values (first at row "
            f"{int(rows[0])}); repair or remove them before loading the mesh"
        )


def as_mesh(
    V, F, N=None, UV=None, FUV=None, tangents=None, colors=None, materials=(), face_material=None
) -> Mesh:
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
    colors, materials, face_material = _appearance(V.shape[0], F.shape[0], colors, materials, face_material)
    return Mesh(
        V=V, F=F, N=N, UV=UV, FUV=FUV, tangents=tangents,
        colors=colors, materials=materials, face_material=face_material,
    )


def _appearance(n: int, m: int, colors, materials, face_material):
    """Validate vertex colours ((n, 3|4), uint8 or floats in [0, 1]), the materials and the
    per-face material index; return them in the Mesh's types."""
    if colors is not None:
        c = np.asarray(colors)
        if c.ndim != 2 or c.shape[0] != n or c.shape[1] not in (3, 4):
            raise MeshError(f"vertex colours must have shape ({n}, 3) or ({n}, 4), got {c.shape}")
        if np.issubdtype(c.dtype, np.integer):
            c = c / max(float(np.iinfo(c.dtype).max), 1.0)
        c = np.asarray(c, np.float32)
        _finite_or_raise("vertex colour array", c)
        if c.shape[1] == 3:
            c = np.concatenate([c, np.ones((n, 1), np.float32)], axis=1)
        colors = np.ascontiguousarray(np.clip(c, 0.0, 1.0))
    materials = tuple(materials or ())
    for mat in materials:
        if not isinstance(mat, Material):
            raise MeshError(f"materials must be Material objects (see as_material), got {type(mat).__name__}")
    if face_material is not None:
        fm = np.asarray(face_material)
        if fm.shape != (m,) or not np.issubdtype(fm.dtype, np.integer):
            raise MeshError(f"face_material must be ({m},) integers, got {fm.shape} {fm.dtype}")
        if m and (fm.min() < 0 or fm.max() >= max(len(materials), 1)):
            raise MeshError(f"face_material references materials outside 0..{max(len(materials), 1) - 1}")
        face_material = np.ascontiguousarray(fm, dtype=np.int32)
    return colors, materials, face_material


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
        "bbox_min": bounds(V)[0].tolist(),
        "bbox_max": bounds(V)[1].tolist(),
        "bbox_diagonal": diag,
        "surface_area": float(areas.sum()),
        "degenerate_faces": int((degenerate | repeated).sum()),
        "unreferenced_vertices": int((~used).sum()),
        **topo,
        "closed": topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0,
        "euler_characteristic": int(used.sum() - topo["edges"] + F.shape[0]),
        "has_uv": mesh.has_uv,
        "has_color": mesh.has_color,
    }
    return stats
