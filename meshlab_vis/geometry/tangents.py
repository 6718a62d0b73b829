"""Per-corner tangent frames in the MikkTSpace manner.

For each face the UV derivatives give a tangent dP/du and the UV orientation (the sign
of the UV triangle's area, which becomes the handedness w). At each corner the face
tangent is projected onto the plane of the corner's shading normal and normalized; the
corners that share a vertex, a UV vertex and an orientation (one "wedge") average these
with corner-angle weights and are normalized again. Corners on different sides of a UV
seam or of a mirror line are never averaged together.

The frame a shader and the baker reconstruct from interpolated values is
:func:`fragment_frame` (one definition, mirrored in ``render/shaders``), so what the
baker encodes is exactly what the shader decodes.
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.mesh import Mesh


def _normalize(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors along the last axis (dtype kept) and where that was possible."""
    length = np.sqrt(np.einsum("...i,...i->...", a, a))[..., None]
    ok = length[..., 0] > 1e-30
    out = a / np.where(ok[..., None], length, 1.0)
    out[~ok] = 0.0
    return out, ok


def perpendicular_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing each unit vector of ``n`` to an orthonormal frame.

    n : (k, 3) float. Returns a, b : (k, 3) of ``n``'s dtype, with (a, b, n)
    right-handed: a = normalize(h x n), where the helper axis h is +x unless n lies
    within about 26 degrees of it (|n_x| >= 0.9: then +y), and b = n x a. Zero where n
    is zero.
    """
    axes = np.eye(3, dtype=n.dtype)
    helper = np.where(np.abs(n[:, :1]) < 0.9, axes[:1], axes[1:2])
    a, _ = _normalize(np.cross(helper, n))
    return a, np.cross(n, a)


def face_uv_frames(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray):
    """Per-face dP/du, dP/dv and UV orientation.

    Returns
    -------
    dpdu, dpdv : (m, 3) float
    sign : (m,) float, +1 where the UV triangle is counter-clockwise, -1 where mirrored,
        0 where it is degenerate (zero UV area).
    """
    p0, p1, p2 = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    t0, t1, t2 = UV[FUV[:, 0]], UV[FUV[:, 1]], UV[FUV[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    scale = np.divide(1.0, det, out=np.zeros_like(det), where=np.abs(det) > 1e-20)
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * scale[:, None]
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * scale[:, None]
    sign = np.sign(det) * (np.abs(det) > 1e-20)
    return dpdu, dpdv, sign


def corner_angles(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Interior angle at each corner, (m, 3) float radians."""
    P = V[F]
    out = np.empty(F.shape)
    for c in range(3):
        a, _ = _normalize(P[:, (c + 1) % 3] - P[:, c])
        b, _ = _normalize(P[:, (c + 2) % 3] - P[:, c])
        out[:, c] = np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))
    return out


def compute_tangents(mesh: Mesh) -> Mesh:
    """Return ``mesh`` with per-corner ``tangents`` (m, 3, 4): unit xyz, w = +-1.

    Needs ``mesh.N`` (vertex normals) and UVs.

    Raises
    ------
    MeshError
        The mesh has no UVs or no normals.
    """
    if not mesh.has_uv:
        raise MeshError("tangent frames need texture coordinates; parametrize the mesh first")
    if mesh.N is None:
        raise MeshError("tangent frames need vertex normals")
    V, F, N = mesh.V, mesh.F, mesh.N
    m = F.shape[0]
    dpdu, _, sign = face_uv_frames(V, F, mesh.UV, mesh.FUV)
    degenerate = sign == 0
    # Mirrored charts: w = -1; a degenerate face takes +1 (its tangent comes from its wedge).
    w_face = np.where(degenerate, 1.0, sign)

    n_corner = N[F].reshape(-1, 3)  # (3m, 3)
    t_face = np.repeat(dpdu, 3, axis=0)
    t_proj = t_face - np.sum(t_face * n_corner, axis=1, keepdims=True) * n_corner
    t_unit, ok = _normalize(t_proj)
    weight = corner_angles(V, F).ravel() * ok * np.repeat(~degenerate, 3)

    # Wedge key: (vertex, uv vertex, handedness).
    key = np.stack([F.ravel(), mesh.FUV.ravel(), np.repeat(w_face > 0, 3).astype(np.int64)], axis=1)
    _, group = np.unique(key, axis=0, return_inverse=True)
    group = group.ravel()
    n_groups = int(group.max()) + 1
    acc = np.column_stack(
        [np.bincount(group, weights=t_unit[:, a] * weight, minlength=n_groups) for a in range(3)]
    )
    t = acc[group]
    # Re-project (the wedge's corners share one normal, but be exact) and normalize.
    t = t - np.sum(t * n_corner, axis=1, keepdims=True) * n_corner
    t, good = _normalize(t)
    if not good.all():
        t[~good] = perpendicular_frame(n_corner[~good].astype(np.float64))[0]
    tangents = np.concatenate([t, np.repeat(w_face, 3)[:, None]], axis=1).reshape(m, 3, 4)
    return mesh.replace(tangents=tangents)


def fragment_frame(n: np.ndarray, t4: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The TBN a fragment builds from interpolated normal and tangent (as the shader does).

    n : (k, 3) interpolated normal, t4 : (k, 4) interpolated tangent with w.
    Returns unit T, B, N, each (k, 3) of the input's dtype: N = normalize(n),
    T = normalize(t - N (N . t)), B = sign(w) * cross(N, T).
    """
    # Written out component-wise: this runs per texel sample in the baker (millions).
    N = n / np.maximum(np.sqrt((n * n).sum(axis=1)), 1e-30)[:, None]
    t = t4[:, :3]
    T = t - (t * N).sum(axis=1)[:, None] * N
    length = np.sqrt((T * T).sum(axis=1))
    ok = length > 1e-30
    T /= np.where(ok, length, 1.0)[:, None]
    if not ok.all():
        # Completed in float64 (exact products of the inputs), then rounded to T's dtype.
        T[~ok] = perpendicular_frame(N[~ok].astype(np.float64))[0].astype(T.dtype)
    B = np.empty_like(N)
    B[:, 0] = N[:, 1] * T[:, 2] - N[:, 2] * T[:, 1]
    B[:, 1] = N[:, 2] * T[:, 0] - N[:, 0] * T[:, 2]
    B[:, 2] = N[:, 0] * T[:, 1] - N[:, 1] * T[:, 0]
    B[t4[:, 3] < 0.0] *= -1.0
    return T, B, N
