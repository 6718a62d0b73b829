"""Face and vertex normals (vectorized; no per-triangle Python loops)."""

from __future__ import annotations

import numpy as np


def face_normals(V: np.ndarray, F: np.ndarray, *, unit: bool = True) -> np.ndarray:
    """Face normals, (m, 3) float. With ``unit=False`` the length is twice the area."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    if unit:
        length = np.linalg.norm(n, axis=1, keepdims=True)
        n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    return n


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals, (n, 3) float.

    Vertices used by no face (or only by degenerate faces) get (0, 0, 1).
    """
    fn = face_normals(V, F, unit=False)  # area-weighted
    out = np.empty_like(V)
    idx = F.ravel()
    for axis in range(3):  # three bincounts are much faster than np.add.at
        out[:, axis] = np.bincount(idx, weights=np.repeat(fn[:, axis], 3), minlength=V.shape[0])
    length = np.linalg.norm(out, axis=1, keepdims=True)
    good = length[:, 0] > 0
    out[good] /= length[good]
    out[~good] = (0.0, 0.0, 1.0)
    return out
