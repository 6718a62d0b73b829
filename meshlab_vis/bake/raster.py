"""Rasterization of a mesh's UV layout: which face covers each texel sample, and where.

Texel space: x = u * res, y = v * res; texel (row y, column x) has its centre at
(x + 0.5, y + 0.5). Arrays of maps are indexed ``[y, x]`` with y growing with v
(OpenGL's texture-memory order); :mod:`meshlab_vis.bake.images` flips rows when writing
image files, whose first row is the top (v = 1).

Everything is vectorized over the row spans of all faces at once (one pass per sample
offset): span ends are computed exactly per (face, row), so the work follows the
covered samples, not the faces' bounding boxes, and a compiled loop expands the spans
into samples, listed tile by tile; no Python loop runs per triangle or per texel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.errors import OptionError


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


#: Side of the texel tiles whose samples are listed together (rays of one tile, traced
#: one after another, reuse the BVH nodes in cache: about a tenth faster than rows).
TILE = 8


@dataclass(frozen=True)
class UVSamples:
    """Covered texel samples in texel-tile order: all samples of the first sample
    offset, then those of the next offset, and so on; within an offset, ``TILE`` x
    ``TILE`` texel tiles band by band (a band is ``TILE`` texel rows, from v = 0 up),
    tiles left to right, scanline order inside a tile. Consecutive samples are
    neighbouring texels (coherent order for ray tracing); each (texel, offset) appears
    at most once.

    texel : (k,) int32 flat texel index y * res + x
    face : (k,) int32 covering face
    bary : (k, 3) float32 barycentric coordinates of the sample in that face (within
        1e-6 of the triangle)
    res : int, samples : int (per texel)
    offset_start : (samples + 1,) int64; the samples of offset s are
        ``[offset_start[s], offset_start[s + 1])``
    band_start : (samples, bands + 1) int64; the samples of offset s in texel rows
        ``[b TILE, (b + 1) TILE)`` are ``[band_start[s, b], band_start[s, b + 1])``
    """

    texel: np.ndarray
    face: np.ndarray
    bary: np.ndarray
    res: int
    samples: int
    offset_start: np.ndarray
    band_start: np.ndarray

    def coverage(self) -> np.ndarray:
        """Fraction of each texel's samples covered by some face, (res, res) float."""
        counts = np.bincount(self.texel, minlength=self.res * self.res)
        return (counts / self.samples).reshape(self.res, self.res)


def _texel_space(UV: np.ndarray, FUV: np.ndarray, res: int) -> np.ndarray:
    """UV triangles in texel space, (m, 3, 2) float64."""
    return np.asarray(UV, np.float64)[FUV] * res


def rasterize_uv(UV: np.ndarray, FUV: np.ndarray, res: int, samples: int = 1, seed: int = 0) -> UVSamples:
    """Find, for every sample of every texel, the face whose UV triangle contains it.

    UV : (k, 2) float in [0, 1], FUV : (m, 3) int. Samples on a shared edge go to one
    face; samples covered by overlapping faces go to one of them.
    """
    offsets = sample_offsets(samples, seed)
    tri = _texel_space(UV, FUV, res)
    spans = [_spans(tri, ox, oy, res, -1e-6, unique=True) for ox, oy in offsets]
    sizes = [int(span[3].sum()) for span in spans]
    k = sum(sizes)
    texel, face, bary = np.empty(k, np.int32), np.empty(k, np.int32), np.empty((k, 3), np.float32)
    band_start = np.empty((samples, (res + TILE - 1) // TILE + 1), np.int64)
    at = 0
    for s, (span, size) in enumerate(zip(spans, sizes)):
        _span_samples(span, res, (texel[at:at + size], face[at:at + size], bary[at:at + size], band_start[s]))
        band_start[s] += at
        at += size
    return UVSamples(texel=texel, face=face, bary=bary, res=res, samples=samples,
                     offset_start=np.cumsum([0] + sizes), band_start=band_start)


def overlapping_faces(UV: np.ndarray, FUV: np.ndarray, res: int = 512) -> np.ndarray:
    """Faces whose UV triangle shares a texel centre with another face's, (k,) int sorted.

    Shared edges do not count: a texel centre must lie strictly inside both triangles.
    """
    texel, face, _, _ = _span_samples(_spans(_texel_space(UV, FUV, res), 0.5, 0.5, res, 1e-4, unique=False), res)
    count = np.bincount(texel, minlength=res * res)
    return np.unique(face[count[texel] > 1]).astype(np.int64)


def _barycentric_planes(tri: np.ndarray) -> np.ndarray:
    """Per-face affine maps (x, y) -> (b0, b1, b2): (m, 3, 3) float64 with
    ``b_k = P[:, k, 0] x + P[:, k, 1] y + P[:, k, 2]``; degenerate UV faces get NaN
    (never inside)."""
    a, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    inv = np.divide(1.0, det, out=np.full_like(det, np.nan), where=np.abs(det) > 1e-12)
    P = np.empty((tri.shape[0], 3, 3))
    P[:, 1] = np.column_stack([e2[:, 1], -e2[:, 0], a[:, 1] * e2[:, 0] - a[:, 0] * e2[:, 1]]) * inv[:, None]
    P[:, 2] = np.column_stack([-e1[:, 1], e1[:, 0], a[:, 0] * e1[:, 1] - a[:, 1] * e1[:, 0]]) * inv[:, None]
    P[:, 0] = -P[:, 1] - P[:, 2]
    P[:, 0, 2] += 1.0
    return P


def _spans(tri: np.ndarray, ox: float, oy: float, res: int, eps: float, *, unique: bool):
    """Row spans of the sample grid ``(i + ox, j + oy)`` inside each face's UV triangle.

    A sample is inside when all its barycentrics are >= ``eps`` (> 0 shrinks the
    triangles, < 0 grows them); each span's ends come from the exact (float64) crossing
    of the three edge lines with the row, so no sample in it needs testing. Spans are
    sorted by (row, first column); with ``unique`` a sample claimed by an earlier span
    of its row is cut from later ones (shared edges, overlapping faces: one owner).

    Returns per span: face (r,) int32, row j (r,), first column i0 (r,), length (r,),
    barycentrics (b1, b2) at the first sample (r, 2) float64 and their step per column
    (r, 2) float64.
    """
    P = _barycentric_planes(tri)
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    j0 = np.clip(np.ceil(lo[:, 1] - oy) - 1, 0, res - 1).astype(np.int64)
    j1 = np.clip(np.floor(hi[:, 1] - oy) + 1, 0, res - 1).astype(np.int64)
    rows = np.where(np.isfinite(P).all(axis=(1, 2)), j1 - j0 + 1, 0)
    face = np.repeat(np.arange(P.shape[0]), rows)
    j = j0[face] + (np.arange(face.size) - np.repeat(np.cumsum(rows) - rows, rows))
    y = j + oy
    A = P[face, :, 0]  # (r, 3): each b_k = A_k x + (B_k y + C_k)
    rest = P[face, :, 1] * y[:, None] + P[face, :, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (eps - rest) / A  # b_k >= eps  <=>  x >= bound (A > 0) or x <= bound (A < 0)
    left = np.max(np.where(A > 0, bound, -np.inf), axis=1)
    right = np.min(np.where(A < 0, bound, np.inf), axis=1)
    empty = np.any((A == 0) & (rest < eps), axis=1)
    first = np.clip(np.ceil(left - ox), 0, res).astype(np.int64)
    last = np.clip(np.floor(right - ox), -1, res - 1).astype(np.int64)
    keep = ~empty & (last >= first)
    face, j, first, last, A, rest = face[keep], j[keep], first[keep], last[keep], A[keep], rest[keep]
    order = np.lexsort((first, j))
    face, j, first, last, A, rest = face[order], j[order], first[order], last[order], A[order], rest[order]
    if unique and face.size:
        # Running maximum of the last column claimed so far in each row (rows ascend,
        # so row * (res + 1) + last only grows across rows).
        key = j * (res + 1) + last
        claimed = np.maximum.accumulate(key)
        prev = np.r_[-1, claimed[:-1]]
        same_row = prev >= j * (res + 1)
        first = np.where(same_row, np.maximum(first, prev - j * (res + 1) + 1), first)
    length = np.maximum(last - first + 1, 0)
    x0 = first + ox
    at0 = A[:, 1:] * x0[:, None] + rest[:, 1:]
    return face.astype(np.int32), j, first, length, at0, A[:, 1:]


def _span_samples(spans, res, out=None):
    """Expand spans (``_spans``' result) into their samples in texel-tile order (see
    ``UVSamples``): texel (k,) int32, face (k,) int32, bary (k, 3) float32 and the
    first sample of each band of ``TILE`` rows (bands + 1,) int64, written into ``out``
    (four such arrays) if given. Barycentrics are exact (float64) at each span's first
    sample and stepped in float32 along it (at most a span's length of steps: rounding
    stays near float32's epsilon)."""
    if out is None:
        k = int(spans[3].sum())
        out = (np.empty(k, np.int32), np.empty(k, np.int32), np.empty((k, 3), np.float32),
               np.empty((res + TILE - 1) // TILE + 1, np.int64))
    kernels.expand_spans(*spans, res, TILE, *out)
    return out
