"""Simplification to a target face count (quadric edge collapse, optionally staged).

pymeshlab's quadric edge collapse (QEC) is the quality reference but takes about 85 s on
3.6M faces on two cores. Above ``SIMPLIFY.staged_above`` faces a fast quadric pass
(the ``fast-simplification`` package) first brings the mesh to about
``SIMPLIFY.staged_target`` faces; pymeshlab's QEC then finishes with its quality checks.
Vertex clustering would be faster still but merges the two sides of thin parts (ears)
into non-manifold edges that survive to the LOD. ``benchmarks/bench_pipeline.py``
compares the staged result with single-pass QEC (time and Hausdorff distance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.defaults import SIMPLIFY
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.mesh import Mesh, as_mesh
from meshlab_vis.progress import Progress, silent


@dataclass(frozen=True, eq=False)
class SimplifyResult:
    """The LOD (with area-weighted vertex normals) and how it was made."""

    mesh: Mesh
    staged: bool
    intermediate_faces: int


def fast_prepass(V: np.ndarray, F: np.ndarray, target_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Fast quadric pre-decimation (fast-simplification) to about ``target_faces`` faces.

    Returns V2 : (n2, 3) float64, F2 : (m2, 3) int64. A single-threaded C++ quadric
    collapser without pymeshlab's quality checks: ~10x faster, and at ~50k faces its
    output is an excellent start for the careful QEC pass.
    """
    import fast_simplification

    reduction = 1.0 - min(1.0, target_faces / max(F.shape[0], 1))
    V2, F2 = fast_simplification.simplify(
        np.ascontiguousarray(V, np.float32), np.ascontiguousarray(F, np.int32), target_reduction=reduction
    )
    return np.asarray(V2, np.float64), np.asarray(F2, np.int64)


def _qec(V: np.ndarray, F: np.ndarray, faces: int) -> tuple[np.ndarray, np.ndarray]:
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(V, F.astype(np.int32)))
    ms.meshing_remove_unreferenced_vertices()
    ms.meshing_remove_duplicate_faces()
    ms.meshing_repair_non_manifold_edges()
    ms.meshing_decimation_quadric_edge_collapse(
        targetfacenum=int(faces),
        qualitythr=0.5,
        preservenormal=True,
        preservetopology=False,
        optimalplacement=True,
        planarquadric=True,
        autoclean=True,
    )
    ms.meshing_remove_unreferenced_vertices()
    m = ms.current_mesh()
    return np.asarray(m.vertex_matrix(), np.float64), np.asarray(m.face_matrix(), np.int64)


def check_faces(faces: int, input_faces: int) -> None:
    """Raise :class:`OptionError` unless ``faces`` is a possible target for an input of
    ``input_faces`` triangles (at least 4, fewer than the input's)."""
    if faces < 4:
        raise OptionError(f"--faces {faces}: need at least 4 faces for a closed LOD")
    if faces >= input_faces:
        raise OptionError(
            f"--faces {faces}: the input has only {input_faces:,} faces; ask for fewer faces"
        )


def simplify(mesh: Mesh, *, faces: int, staged: bool | None = None, progress: Progress | None = None) -> SimplifyResult:
    """Simplify ``mesh`` to about ``faces`` triangles.

    Parameters
    ----------
    faces : int
        Target face count (at least 4). QEC stops within a few faces of it.
    staged : bool or None
        Force or forbid the fast pre-pass; ``None`` decides by size.

    Raises
    ------
    OptionError
        ``faces`` below 4 or not below the input's face count.
    """
    progress = progress or silent()
    check_faces(faces, mesh.n_faces)
    V, F = mesh.V, mesh.F
    if staged is None:
        staged = mesh.n_faces > SIMPLIFY.staged_above and faces < SIMPLIFY.staged_target // 4
    intermediate = mesh.n_faces
    if staged:
        progress.update(0.1, "fast quadric pre-pass")
        V, F = fast_prepass(V, F, SIMPLIFY.staged_target)
        intermediate = int(F.shape[0])
    progress.update(0.5, "quadric edge collapse")
    V2, F2 = _qec(V, F, faces)
    return SimplifyResult(
        mesh=as_mesh(V2, F2, N=vertex_normals(V2, F2)), staged=bool(staged), intermediate_faces=intermediate
    )
