"""MeshLab's Voronoi atlas (pymeshlab) as an alternative chart layout.

MeshLab returns a new mesh with the faces (and vertices) in its own order and one UV per
face corner. This module maps that back onto the input's faces and corners and reads the
charts off the UVs: two faces are in one chart where they share both UV corners of their
common edge. :func:`meshlab_vis.geometry.atlas.build_atlas` then checks every chart,
re-unfolds any that folds or overlaps, and packs them with its own gutter.

The filter runs in a fresh interpreter each time (:mod:`meshlab_vis.geometry.voronoi_run`):
in one process its random seeds would depend on how often it ran before.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from meshlab_vis.errors import MeshError
from meshlab_vis.geometry.charts import FaceGraph


def _match_faces(V: np.ndarray, F: np.ndarray, V2: np.ndarray, F2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each input face, MeshLab's face and the permutation of its corners.

    Returns
    -------
    face : (m,) int64
        Index into ``F2`` of the same triangle.
    corner : (m, 3) int64
        ``corner[f, i]`` is the slot of ``F2[face[f]]`` holding vertex ``F[f, i]``.
    """
    from scipy.spatial import cKDTree

    dist, vmap = cKDTree(V).query(V2)
    # MeshLab keeps positions in single precision: allow its rounding, nothing more.
    if dist.size and dist.max() > 1e-6 * max(np.ptp(V, axis=0).max(), 1e-300):
        raise MeshError("MeshLab's Voronoi atlas moved vertices; use another method")
    G = vmap[F2]
    key_in = np.sort(F, axis=1)
    key_out = np.sort(G, axis=1)
    order_in = np.lexsort(key_in.T[::-1])
    order_out = np.lexsort(key_out.T[::-1])
    if not np.array_equal(key_in[order_in], key_out[order_out]):
        raise MeshError("MeshLab's Voronoi atlas changed the faces; use another method")
    face = np.empty(F.shape[0], dtype=np.int64)
    face[order_in] = order_out
    match = G[face][:, None, :] == F[:, :, None]  # (m, 3 input corners, 3 MeshLab slots)
    return face, match.argmax(axis=2)


def voronoi_charts(V: np.ndarray, F: np.ndarray, graph: FaceGraph, regions: int) -> tuple[np.ndarray, np.ndarray]:
    """Run MeshLab's Voronoi atlas and read its charts and UVs in the input's order.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    graph : FaceGraph
        Face adjacency of the input (charts never cross a non-graph edge).
    regions : int
        Number of Voronoi regions MeshLab starts from.

    Returns
    -------
    chart : (m,) int64
        Chart id per face (0..c-1).
    corner_uv : (m, 3, 2) float
        MeshLab's UV at every corner of every input face.
    """
    V2, F2, wedge = _run_filter(V, F, regions)
    face, corner = _match_faces(V, F, V2, F2)
    wedge = wedge.reshape(-1, 3, 2)
    corner_uv = np.take_along_axis(wedge[face], corner[:, :, None], axis=1)
    # Glued where both ends of the shared edge carry the same UV in the two faces.
    uv_of = corner_uv.reshape(-1, 2)
    same = np.all(np.isclose(uv_of[graph.corners[:, :, 0]], uv_of[graph.corners[:, :, 1]],
                             rtol=0.0, atol=1e-9), axis=(1, 2))
    pairs = graph.pairs[same]
    m = F.shape[0]
    glue = sp.coo_matrix((np.ones(pairs.shape[0]), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    chart = csgraph.connected_components(glue, directed=False)[1].astype(np.int64)
    return chart, corner_uv


def _run_filter(V: np.ndarray, F: np.ndarray, regions: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MeshLab's Voronoi atlas of ``V, F`` run in a fresh interpreter
    (:mod:`meshlab_vis.geometry.voronoi_run`): its vertices (n2, 3), faces (m2, 3) and
    the UV of every face corner (3 m2, 2) float.

    Raises
    ------
    MeshError
        The filter failed or returned no texture coordinates.
    """
    script = Path(__file__).with_name("voronoi_run.py")
    with tempfile.TemporaryDirectory() as folder:
        source, target = Path(folder) / "mesh.npz", Path(folder) / "atlas.npz"
        np.savez(source, V=np.asarray(V, dtype=np.float64), F=np.asarray(F, dtype=np.int32),
                 regions=int(regions))
        done = subprocess.run([sys.executable, str(script), str(source), str(target)],
                              capture_output=True, text=True, check=False)
        if done.returncode != 0 or not target.exists():
            raise MeshError(f"MeshLab's Voronoi atlas failed: {done.stderr.strip()[-2000:]}")
        with np.load(target) as out:
            if "error" in out:
                raise MeshError(str(out["error"]))
            return out["V"], out["F"], np.asarray(out["wedge"], dtype=np.float64)
