"""Surface-to-surface distances (Hausdorff) between a dense mesh and its LOD.

high -> low: exact point-to-triangle distances (libigl's AABB over the LOD, which is
small) from a subsample of the dense mesh's vertices.
low -> high: distances from points sampled on the LOD to the dense mesh's nearest
*vertex* (a k-d tree): an AABB over millions of triangles costs ~10 s, and on a dense
mesh the vertex distance overestimates the surface distance by at most its edge length,
which ``edge_bound`` reports. Below ``DISTANCE.exact_below`` faces (scans, game models)
that bound would be a large part of the distance, and an AABB over the dense mesh is
cheap: there both directions are exact point-to-triangle distances (``edge_bound`` 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.defaults import DISTANCE
from meshlab_vis.mesh import Mesh, face_areas


@dataclass(frozen=True)
class Hausdorff:
    """Distances in model units: ``max`` (symmetric Hausdorff), one-sided ``high_to_low``
    and ``low_to_high`` maxima, ``mean`` and ``rms`` over all samples, and ``edge_bound``
    (the dense mesh's mean edge length: the low -> high overestimate's bound; 0 where
    both directions are exact)."""

    max: float
    high_to_low: float
    low_to_high: float
    mean: float
    rms: float
    edge_bound: float

    def as_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


def sample_surface(mesh: Mesh, count: int, seed: int = 0) -> np.ndarray:
    """Area-uniform random points on the surface, (count, 3) float."""
    rng = np.random.default_rng(seed)
    areas = face_areas(mesh.V, mesh.F)
    faces = rng.choice(mesh.n_faces, size=count, p=areas / areas.sum())
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    b = np.column_stack([1 - s, s * (1 - r2), s * r2])
    return np.einsum("kc,kcd->kd", b, mesh.V[mesh.F[faces]])


class VertexTree:
    """A k-d tree over a dense mesh's vertices, built on its own thread from the moment
    it is made (scipy builds without the GIL): the chain starts it with the simplifiers,
    whose LOD the Hausdorff stage then measures against it (on the default model the
    build is about half the stage).

    ``tree()`` waits for it and returns the ``scipy.spatial.cKDTree``.
    """

    def __init__(self, V: np.ndarray):
        import threading

        from scipy.spatial import cKDTree

        self._tree = None
        self._error: BaseException | None = None

        def build():
            try:
                self._tree = cKDTree(V)
            except BaseException as exc:  # raised again in tree()
                self._error = exc

        self._thread = threading.Thread(target=build, name="vertex-tree", daemon=True)
        self._thread.start()

    def tree(self):
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._tree


def needs_vertex_tree(high: Mesh) -> bool:
    """Whether :func:`hausdorff` measures ``high`` with a :class:`VertexTree` (dense
    meshes; smaller ones get exact distances)."""
    return high.n_faces > DISTANCE.exact_below


def hausdorff(high: Mesh, low: Mesh, *, samples: int = DISTANCE.samples, low_samples: int = DISTANCE.low_samples,
              seed: int = 0, tree: VertexTree | None = None) -> Hausdorff:
    """Symmetric Hausdorff distance between ``high`` (dense) and ``low`` (an LOD).

    ``samples`` vertices of ``high`` are measured against ``low`` (cheap); ``low_samples``
    points on ``low`` against ``high`` (each k-d tree query visits the hundreds of dense
    vertices within the LOD's error, ~40 us each). ``tree``: a :class:`VertexTree` of
    ``high.V`` already started (else one is built here when ``high`` is dense).
    """
    import igl
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    take = rng.choice(high.n_vertices, size=min(samples, high.n_vertices), replace=False)
    d_hl, _, _ = igl.point_mesh_squared_distance(high.V[take], low.V, low.F)
    d_hl = np.sqrt(np.maximum(d_hl, 0.0))
    pts = sample_surface(low, low_samples, seed)
    if not needs_vertex_tree(high):
        d_lh, _, _ = igl.point_mesh_squared_distance(pts, high.V, high.F)
        d_lh = np.sqrt(np.maximum(d_lh, 0.0))
        edge = 0.0
    else:
        d_lh, _ = (tree.tree() if tree is not None else cKDTree(high.V)).query(pts, workers=-1)
        e = high.V[high.F[:, 1]] - high.V[high.F[:, 0]]
        edge = float(np.linalg.norm(e[:: max(1, high.n_faces // 100_000)], axis=1).mean())
    both = np.concatenate([d_hl, d_lh])
    return Hausdorff(
        max=float(both.max()),
        high_to_low=float(d_hl.max()),
        low_to_high=float(d_lh.max()),
        mean=float(both.mean()),
        rms=float(np.sqrt(np.mean(both**2))),
        edge_bound=edge,
    )
