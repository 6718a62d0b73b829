"""Small shapes whose exact surface normals are known in closed form.

Each builder returns ``(mesh, exact_normal)`` where ``exact_normal(points)`` maps
(k, 3) points on (or near) the surface to the (k, 3) analytic unit normals there.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from meshlab_vis.mesh import Mesh, as_mesh

NormalFn = Callable[[np.ndarray], np.ndarray]


def _grid(n: int, half: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A regular (n+1) x (n+1) grid over [-half, half]^2: xy (k, 2), faces (2n^2, 3), uv (k, 2)."""
    t = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(t, t, indexing="xy")
    xy = np.column_stack([x.ravel(), y.ravel()])
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    v00 = (j * (n + 1) + i).ravel()
    v10, v01, v11 = v00 + 1, v00 + n + 1, v00 + n + 2
    F = np.concatenate([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])])
    uv = (xy + half) / (2 * half)
    return xy, F, uv


def flat_plane(n: int = 1, half: float = 1.0) -> Mesh:
    """A flat square z = 0 over [-half, half]^2 with UVs = (x, y) mapped to [0, 1]^2.

    Its tangent is +x, bitangent +y, normal +z (handedness +1).
    """
    xy, F, uv = _grid(n, half)
    V = np.column_stack([xy, np.zeros(len(xy))])
    N = np.tile([0.0, 0.0, 1.0], (len(V), 1))
    return as_mesh(V, F, N=N, UV=uv, FUV=F.copy())


def displaced_plane(
    n: int = 256, half: float = 1.0, amplitude: float = 0.03, waves: float = 3.0
) -> tuple[Mesh, NormalFn]:
    """Height field z = a sin(k x) sin(k y), k = 2 pi waves / (2 half), over [-half, half]^2.

    Vertex normals are the exact analytic normals; UVs as in :func:`flat_plane`.
    """
    k = 2 * np.pi * waves / (2 * half)

    def height(xy):
        return amplitude * np.sin(k * xy[:, 0]) * np.sin(k * xy[:, 1])

    def exact_normal(points: np.ndarray) -> np.ndarray:
        x, y = points[:, 0], points[:, 1]
        dzdx = amplitude * k * np.cos(k * x) * np.sin(k * y)
        dzdy = amplitude * k * np.sin(k * x) * np.cos(k * y)
        nrm = np.column_stack([-dzdx, -dzdy, np.ones_like(x)])
        return nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

    xy, F, uv = _grid(n, half)
    V = np.column_stack([xy, height(xy)])
    mesh = as_mesh(V, F, N=exact_normal(V), UV=uv, FUV=F.copy())
    return mesh, exact_normal


def _icosphere(subdivisions: int) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    V = np.asarray(sphere.vertices, dtype=np.float64)
    return V / np.linalg.norm(V, axis=1, keepdims=True), np.asarray(sphere.faces, dtype=np.int64)


def displaced_sphere(
    subdivisions: int = 6, radius: float = 1.0, amplitude: float = 0.02, frequency: float = 6.0
) -> tuple[Mesh, NormalFn]:
    """Radial displacement r(d) = R + a sin(f dx) sin(f dy) sin(f dz) of the unit sphere.

    The exact normal of p(d) = r(d) d is normalize(r d - (I - d d^T) grad r(d)).
    """

    def r_and_grad(d):
        s = np.sin(frequency * d)
        c = np.cos(frequency * d)
        r = radius + amplitude * s[:, 0] * s[:, 1] * s[:, 2]
        grad = amplitude * frequency * np.column_stack(
            [c[:, 0] * s[:, 1] * s[:, 2], s[:, 0] * c[:, 1] * s[:, 2], s[:, 0] * s[:, 1] * c[:, 2]]
        )
        return r, grad

    def exact_normal(points: np.ndarray) -> np.ndarray:
        d = points / np.linalg.norm(points, axis=1, keepdims=True)
        r, grad = r_and_grad(d)
        tangential = grad - np.sum(grad * d, axis=1, keepdims=True) * d
        nrm = r[:, None] * d - tangential
        return nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

    d, F = _icosphere(subdivisions)
    r, _ = r_and_grad(d)
    V = r[:, None] * d
    return as_mesh(V, F, N=exact_normal(V)), exact_normal
