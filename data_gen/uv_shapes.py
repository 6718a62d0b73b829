"""Small shapes whose ideal parametrization is known in closed form (UV tests).

- :func:`cut_cylinder`: an open cylinder cut along one generator. It is developable: its
  unrolling is an exact isometry onto a ``2 pi r`` by ``h`` rectangle (the polyhedral
  cylinder unrolls onto a ``n * chord`` by ``h`` one).
- :func:`closed_cylinder`: the same tube glued along the generator (an annulus: no single
  disk map exists, an atlas must cut it).
- :func:`hemisphere`: the upper half of an icosphere, a disk with positive curvature.
- :func:`disk_grid`: a large gently curved disk (timing of the disk unfoldings).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.mesh import Mesh, as_mesh


def _tube_faces(n_around: int, n_along: int, columns: int) -> np.ndarray:
    """Quads of a (n_along + 1) x columns vertex grid split into triangles, CCW from
    outside when the grid runs around +z counter-clockwise. With ``columns == n_around``
    the last column joins the first (closed tube); with ``n_around + 1`` it does not."""
    i, j = np.meshgrid(np.arange(n_around), np.arange(n_along), indexing="xy")
    v00 = (j * columns + i).ravel()
    v10 = (j * columns + (i + 1) % columns).ravel()
    v01 = v00 + columns
    v11 = v10 + columns
    return np.concatenate([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])])


def _cylinder(n_around: int, n_along: int, radius: float, height: float, cut: bool) -> Mesh:
    columns = n_around + 1 if cut else n_around
    t = 2.0 * np.pi * np.arange(columns) / n_around
    z = np.linspace(0.0, height, n_along + 1)
    tt, zz = np.meshgrid(t, z, indexing="xy")
    V = np.column_stack([radius * np.cos(tt.ravel()), radius * np.sin(tt.ravel()), zz.ravel()])
    return as_mesh(V, _tube_faces(n_around, n_along, columns))


def cut_cylinder(n_around: int = 24, n_along: int = 6, radius: float = 1.0,
                 height: float = 2.0) -> Mesh:
    """Open cylinder around z, cut along the generator at angle 0 (vertices duplicated
    there), so it is a topological disk. ``(n_along + 1) * (n_around + 1)`` vertices."""
    return _cylinder(n_around, n_along, radius, height, cut=True)


def closed_cylinder(n_around: int = 24, n_along: int = 6, radius: float = 1.0,
                    height: float = 2.0) -> Mesh:
    """Open cylinder around z without a cut (an annulus, two boundary loops)."""
    return _cylinder(n_around, n_along, radius, height, cut=False)


def hemisphere(subdivisions: int = 3) -> Mesh:
    """Faces of a unit icosphere whose centroid has z > 0, vertices compacted."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    V = np.asarray(sphere.vertices, dtype=np.float64)
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    F = np.asarray(sphere.faces, dtype=np.int64)
    F = F[V[F].mean(axis=1)[:, 2] > 0]
    used, F = np.unique(F, return_inverse=True)
    return as_mesh(V[used], F.reshape(-1, 3))


def disk_grid(n: int = 316, bump: float = 0.1) -> Mesh:
    """An n x n vertex grid over the unit square lifted to z = bump sin(3x) cos(2y): a
    disk of n^2 vertices (316 gives about 100k)."""
    t = np.linspace(0.0, 1.0, n)
    x, y = np.meshgrid(t, t, indexing="xy")
    V = np.column_stack([x.ravel(), y.ravel(), bump * np.sin(3 * x.ravel()) * np.cos(2 * y.ravel())])
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="xy")
    v00 = (j * n + i).ravel()
    F = np.concatenate([np.column_stack([v00, v00 + 1, v00 + n + 1]),
                        np.column_stack([v00, v00 + n + 1, v00 + n])])
    return as_mesh(V, F)
