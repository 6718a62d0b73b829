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
    n = V.shape[0]
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    # Equal positions have equal bits once -0.0 became 0.0 (+ 0.0 does that). A stable
    # sort of the bits (exact: no hashing, whose collisions are common on symmetric
    # shapes, where sign flips cancel) puts each position's first vertex first in its run.
    bits = np.ascontiguousarray(V + 0.0, dtype=np.float64).view(np.uint64)
    order = np.lexsort((bits[:, 2], bits[:, 1], bits[:, 0]))
    s = bits[order]
    starts = np.ones(n, bool)
    starts[1:] = (s[1:] != s[:-1]).any(axis=1)
    group = np.cumsum(starts) - 1
    first = order[starts]
    inverse = np.empty(n, np.int64)
    inverse[order] = group
    # Number the distinct positions in the order they first appear in the file.
    by_appearance = np.argsort(first, kind="stable")
    rank = np.empty_like(by_appearance)
    rank[by_appearance] = np.arange(by_appearance.size)
    return first[by_appearance], rank[inverse]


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
