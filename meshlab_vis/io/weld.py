"""Welding a triangle soup by exact vertex position (STL, glTF, or any file on request)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.mesh import Mesh, as_mesh


@dataclass(frozen=True)
class Weld:
    """What a weld did: vertices before and after."""

    before: int
    after: int

    def describe(self) -> str:
        return f"welded {self.before:,} -> {self.after:,} vertices (by exact position)"


def weld_map(V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices with exactly equal positions.

    Parameters
    ----------
    V : (n, 3) float64, finite

    Returns
    -------
    keep : (k,) int64
        The first vertex of each distinct position, in file order.
    remap : (n,) int64
        For every input vertex, its index into ``keep``.
    """
    # + 0.0 turns -0.0 into 0.0, so both compare equal as bytes.
    rows = np.ascontiguousarray(V + 0.0).view(np.dtype((np.void, V.dtype.itemsize * 3))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # distinct positions in order of appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return first[order], rank[inverse.ravel()]


def weld_mesh(mesh: Mesh) -> tuple[Mesh, Weld]:
    """The mesh with vertices of equal position merged; per-vertex data (normals,
    colours) come from the first vertex of each position, per-corner UVs are kept (a
    per-vertex UV becomes per corner, so seams stay seams)."""
    keep, remap = weld_map(mesh.V)
    if keep.size == mesh.n_vertices:
        return mesh, Weld(mesh.n_vertices, mesh.n_vertices)
    welded = as_mesh(
        mesh.V[keep], remap[mesh.F],
        N=None if mesh.N is None else mesh.N[keep],
        UV=mesh.UV, FUV=mesh.FUV,
        tangents=mesh.tangents,
        colors=None if mesh.colors is None else mesh.colors[keep],
        materials=mesh.materials, face_material=mesh.face_material,
    )
    return welded, Weld(mesh.n_vertices, welded.n_vertices)
