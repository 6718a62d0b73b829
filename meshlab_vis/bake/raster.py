"""Rasterization of a mesh's UV layout: which face covers each texel sample, and where.

Texel space: x = u * res, y = v * res; texel (row y, column x) has its centre at
(x + 0.5, y + 0.5). Arrays of maps are indexed ``[y, x]`` with y growing with v
(OpenGL's texture-memory order); :mod:`meshlab_vis.bake.images` flips rows when writing
image files, whose first row is the top (v = 1).

Everything is vectorized over (face, texel in its bounding box) pairs, in chunks of
faces to bound memory; no Python loop runs per triangle or per texel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.errors import OptionError

#: Candidate (face, texel) pairs handled per chunk (memory ~ 100 bytes each per sample).
CHUNK_PAIRS = 2_000_000


def sample_offsets(samples: int, seed: int = 0) -> np.ndarray:
    """Stratified sample positions inside a texel, (samples, 2) float in [0, 1).

    ``samples`` must be a square (1, 4, 9, 16, ...); 1 is the texel centre, otherwise
    one seeded jittered point per cell of a sqrt(samples)^2 grid.
    """
    k = int(round(np.sqrt(samples)))
    if samples < 1 or k * k != samples:
        raise OptionError(f"--samples {samples}: use a square number of samples per texel (1, 4, 9, 16)")
    if samples == 1:
        return np.array([[0.5, 0.5]])
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="xy")
    cells = np.column_stack([i.ravel(), j.ravel()]).astype(np.float64)
    return (cells + rng.uniform(0.1, 0.9, size=cells.shape)) / k


@dataclass(frozen=True)
class UVSamples:
    """Covered texel samples, sorted by texel (coherent order for ray tracing).

    texel : (k,) int64 flat texel index y * res + x
    face : (k,) int64 covering face
    bary : (k, 3) float32 barycentric coordinates of the sample in that face (within
        1e-6 of the triangle)
    res : int, samples : int (per texel)
    """

    texel: np.ndarray
    face: np.ndarray
    bary: np.ndarray
    res: int
    samples: int

    def coverage(self) -> np.ndarray:
        """Fraction of each texel's samples covered by some face, (res, res) float."""
        counts = np.bincount(self.texel, minlength=self.res * self.res)
        return (counts / self.samples).reshape(self.res, self.res)


def _texel_space(UV: np.ndarray, FUV: np.ndarray, res: int):
    """UV triangles in texel space (m, 3, 2), their texel bounding boxes lo/hi (m, 2)
    and candidate counts (m,), and chunks of faces with ~CHUNK_PAIRS candidates each."""
    tri = UV[FUV] * res
    lo = np.clip(np.floor(tri.min(axis=1)).astype(np.int64), 0, res - 1)
    hi = np.clip(np.floor(tri.max(axis=1)).astype(np.int64), 0, res - 1)
    size = (hi - lo + 1).prod(axis=1)
    chunk_of_face = np.cumsum(size) // CHUNK_PAIRS
    chunks = np.split(np.arange(FUV.shape[0]), np.flatnonzero(np.diff(chunk_of_face)) + 1)
    return tri, lo, hi, size, chunks


def rasterize_uv(UV: np.ndarray, FUV: np.ndarray, res: int, samples: int = 1, seed: int = 0) -> UVSamples:
    """Find, for every sample of every texel, the face whose UV triangle contains it.

    UV : (k, 2) float in [0, 1], FUV : (m, 3) int. Samples on a shared edge go to one
    face; samples covered by overlapping faces go to one of them.
    """
    offsets = sample_offsets(samples, seed)
    tri, lo, hi, size, chunks = _texel_space(UV, FUV, res)
    owner = np.full(res * res * samples, -1, dtype=np.int32)
    bary_out = np.zeros((res * res * samples, 2), dtype=np.float32)
    for faces in chunks:
        for idx, face, b1, b2 in _inside_samples(tri, lo, hi, size, faces, offsets, res, -1e-6):
            owner[idx] = face
            bary_out[idx, 0] = b1
            bary_out[idx, 1] = b2
    covered = np.nonzero(owner >= 0)[0]
    bary = np.empty((covered.size, 3), np.float32)
    bary[:, 1:] = bary_out[covered]
    bary[:, 0] = 1.0 - bary[:, 1] - bary[:, 2]
    return UVSamples(
        texel=covered // samples, face=owner[covered].astype(np.int64), bary=bary, res=res, samples=samples
    )


def overlapping_faces(UV: np.ndarray, FUV: np.ndarray, res: int = 512) -> np.ndarray:
    """Faces whose UV triangle shares a texel centre with another face's, (k,) int sorted.

    Shared edges do not count: a texel centre must lie strictly inside both triangles.
    """
    tri, lo, hi, size, chunks = _texel_space(UV, FUV, res)
    count = np.zeros(res * res, np.int32)
    pairs_idx, pairs_face = [], []
    offsets = sample_offsets(1)
    for faces in chunks:
        for idx, face, _, _ in _inside_samples(tri, lo, hi, size, faces, offsets, res, 1e-4):
            np.add.at(count, idx, 1)
            pairs_idx.append(idx)
            pairs_face.append(face)
    if not pairs_idx:
        return np.zeros(0, np.int64)
    idx = np.concatenate(pairs_idx)
    face = np.concatenate(pairs_face)
    return np.unique(face[count[idx] > 1]).astype(np.int64)


def _barycentric_planes(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-face affine maps (x, y) -> (b1, b2): coefficients (m, 3) each, rows (A, B, C)
    with b = A x + B y + C; degenerate UV faces get NaN (never inside)."""
    a, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    inv = np.divide(1.0, det, out=np.full_like(det, np.nan), where=np.abs(det) > 1e-12)
    p1 = np.column_stack([e2[:, 1], -e2[:, 0], a[:, 1] * e2[:, 0] - a[:, 0] * e2[:, 1]]) * inv[:, None]
    p2 = np.column_stack([-e1[:, 1], e1[:, 0], a[:, 0] * e1[:, 1] - a[:, 1] * e1[:, 0]]) * inv[:, None]
    return p1, p2


def _inside_samples(tri, lo, hi, size, faces, offsets, res, eps):
    """Yield, per sample offset, the (sample index, face, b1, b2) of samples inside the
    given faces' UV triangles (``eps`` > 0 shrinks the triangles, < 0 grows them)."""
    counts = size[faces]
    face = np.repeat(faces, counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    width = hi[face, 0] - lo[face, 0] + 1
    x = lo[face, 0] + local % width
    y = lo[face, 1] + local // width
    p1, p2 = _barycentric_planes(tri[faces])
    p1 = np.repeat(p1.astype(np.float32), counts, axis=0)
    p2 = np.repeat(p2.astype(np.float32), counts, axis=0)
    xf, yf = x.astype(np.float32), y.astype(np.float32)
    base1 = p1[:, 0] * xf + p1[:, 1] * yf + p1[:, 2]
    base2 = p2[:, 0] * xf + p2[:, 1] * yf + p2[:, 2]
    texel = y * res + x
    eps = np.float32(eps)
    n_off = len(offsets)
    for s, (ox, oy) in enumerate(offsets.astype(np.float32)):
        b1 = base1 + p1[:, 0] * ox + p1[:, 1] * oy
        b2 = base2 + p2[:, 0] * ox + p2[:, 1] * oy
        inside = (b1 >= eps) & (b2 >= eps) & (b1 + b2 <= 1 - eps)
        yield texel[inside] * n_off + s, face[inside], b1[inside], b2[inside]
