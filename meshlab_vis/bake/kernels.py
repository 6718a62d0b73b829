"""Compiled per-sample loops of the baker (numba, compiled once and cached on disk).

The baker handles about ten million texel samples at 2048^2 x 4; every numpy pass over
them costs milliseconds, and the per-sample work between two ray casts is a dozen
passes. These loops do that work in one pass each, without temporaries, and release the
GIL, so the baker's worker threads run them on all cores. Each kernel is the loop form
of a numpy expression kept beside it in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def interpolate(W, face, bary, p, n, t4):  # pragma: no cover - compiled
    """Barycentric interpolation of per-corner attributes.

    W : (m, 3, 10) float32 per face corner: position (3), normal (3), tangent (4);
    face (k,) int, bary (k, 3) float32. Writes p (k, 3), n (k, 3), t4 (k, 4) float32.
    """
    for i in range(face.shape[0]):
        f = face[i]
        b0, b1, b2 = bary[i, 0], bary[i, 1], bary[i, 2]
        for c in range(3):
            p[i, c] = b0 * W[f, 0, c] + b1 * W[f, 1, c] + b2 * W[f, 2, c]
            n[i, c] = b0 * W[f, 0, 3 + c] + b1 * W[f, 1, 3 + c] + b2 * W[f, 2, 3 + c]
        for c in range(4):
            t4[i, c] = b0 * W[f, 0, 6 + c] + b1 * W[f, 1, 6 + c] + b2 * W[f, 2, 6 + c]


@njit(cache=True, nogil=True)
def shade_normals(corner_n, face, u, v, T, B, N, nh, ts):  # pragma: no cover - compiled
    """The high mesh's unit interpolated normal at each hit and its tangent-space form.

    corner_n : (M, 3, 3) float32 vertex normals per face corner; face (k,) int (-1: no
    hit, face 0 is used), u, v (k,) float32 barycentrics of the hit; T, B, N (k, 3)
    float32 frames. Writes nh (k, 3) and ts (k, 3) = (nh . T, nh . B, nh . N).
    """
    for i in range(face.shape[0]):
        f = max(face[i], 0)
        w1, w2 = u[i], v[i]
        w0 = 1.0 - w1 - w2
        x = w0 * corner_n[f, 0, 0] + w1 * corner_n[f, 1, 0] + w2 * corner_n[f, 2, 0]
        y = w0 * corner_n[f, 0, 1] + w1 * corner_n[f, 1, 1] + w2 * corner_n[f, 2, 1]
        z = w0 * corner_n[f, 0, 2] + w1 * corner_n[f, 1, 2] + w2 * corner_n[f, 2, 2]
        inv = 1.0 / max(np.sqrt(x * x + y * y + z * z), 1e-30)
        x, y, z = x * inv, y * inv, z * inv
        nh[i, 0], nh[i, 1], nh[i, 2] = x, y, z
        ts[i, 0] = x * T[i, 0] + y * T[i, 1] + z * T[i, 2]
        ts[i, 1] = x * B[i, 0] + y * B[i, 1] + z * B[i, 2]
        ts[i, 2] = x * N[i, 0] + y * N[i, 1] + z * N[i, 2]


@njit(cache=True, nogil=True)
def fragment_frames(n, t4, T, B, N):  # pragma: no cover - compiled
    """``tangents.fragment_frame`` (the shader's TBN) as one loop: N = normalize(n),
    T = normalize(t - N (N . t)), B = sign(w) cross(N, T), float32.

    n (k, 3), t4 (k, 4); writes T, B, N (k, 3). Returns the number of samples whose
    tangent is parallel to the normal (T left zero there: the caller completes them
    with ``fragment_frame``, which picks a perpendicular).
    """
    bad = 0
    for i in range(n.shape[0]):
        nx, ny, nz = n[i, 0], n[i, 1], n[i, 2]
        inv = np.float32(1.0) / max(np.sqrt(nx * nx + ny * ny + nz * nz), np.float32(1e-30))
        nx, ny, nz = nx * inv, ny * inv, nz * inv
        tx, ty, tz = t4[i, 0], t4[i, 1], t4[i, 2]
        d = tx * nx + ty * ny + tz * nz
        tx, ty, tz = tx - d * nx, ty - d * ny, tz - d * nz
        length = np.sqrt(tx * tx + ty * ty + tz * tz)
        if length > np.float32(1e-30):
            tx, ty, tz = tx / length, ty / length, tz / length
        else:
            tx, ty, tz = np.float32(0.0), np.float32(0.0), np.float32(0.0)
            bad += 1
        s = np.float32(-1.0) if t4[i, 3] < 0.0 else np.float32(1.0)
        N[i, 0], N[i, 1], N[i, 2] = nx, ny, nz
        T[i, 0], T[i, 1], T[i, 2] = tx, ty, tz
        B[i, 0] = s * (ny * tz - nz * ty)
        B[i, 1] = s * (nz * tx - nx * tz)
        B[i, 2] = s * (nx * ty - ny * tx)
    return bad


@njit(cache=True, nogil=True)
def texel_means(texel, values, means, counts):  # pragma: no cover - compiled
    """Per-texel mean of sample values: texel (k,) int, values (k, c) float32; adds
    into means (t, c) and counts (t,) float32 (zero-initialized), then divides."""
    for i in range(texel.shape[0]):
        t = texel[i]
        counts[t] += 1.0
        for c in range(values.shape[1]):
            means[t, c] += values[i, c]
    for t in range(means.shape[0]):
        if counts[t] > 0.0:
            inv = np.float32(1.0) / counts[t]
            for c in range(means.shape[1]):
                means[t, c] *= inv
