"""Rasterization of a mesh's UV layout: which face covers each texel sample, and where.

Texel space: x = u * res, y = v * res; texel (row y, column x) has its centre at
(x + 0.5, y + 0.5). Arrays of maps are indexed ``[y, x]`` with y growing with v
(OpenGL's texture-memory order); :mod:`meshlab_vis.bake.images` flips rows when writing
image files, whose first row is the top (v = 1).

Which samples a face covers is ``geometry.uv_raster``'s (row spans of all faces at once,
one pass per sample offset, the barycentric fill rule); here a compiled loop expands
the spans into samples, listed tile by tile for coherent rays; no Python loop runs per
triangle or per texel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.uv_raster import TriangleSpans, barycentric_rule, triangle_spans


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


#: Which samples a face owns: barycentrics >= -1e-6, so none on a shared edge is lost.
SAMPLE_RULE = barycentric_rule(-1e-6)
#: Strictly inside a face (shrunk by 1e-4 in barycentrics), for overlap checks.
INTERIOR_RULE = barycentric_rule(1e-4)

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
    spans = [triangle_spans(tri, (ox, oy), (res, res), SAMPLE_RULE, one_owner=True) for ox, oy in offsets]
    sizes = [int(span.length.sum()) for span in spans]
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
    spans = triangle_spans(_texel_space(UV, FUV, res), (0.5, 0.5), (res, res), INTERIOR_RULE)
    texel, face, _, _ = _span_samples(spans, res)
    count = np.bincount(texel, minlength=res * res)
    return np.unique(face[count[texel] > 1]).astype(np.int64)


def _span_samples(spans: TriangleSpans, res: int, out=None):
    """Expand spans (barycentric rule) into their samples in texel-tile order (see
    ``UVSamples``): texel (k,) int32, face (k,) int32, bary (k, 3) float32 and the
    first sample of each band of ``TILE`` rows (bands + 1,) int64, written into ``out``
    (four such arrays) if given. Barycentrics are exact (float64) at each span's first
    sample and stepped in float32 along it (at most a span's length of steps: rounding
    stays near float32's epsilon)."""
    if out is None:
        k = int(spans.length.sum())
        out = (np.empty(k, np.int32), np.empty(k, np.int32), np.empty((k, 3), np.float32),
               np.empty((res + TILE - 1) // TILE + 1, np.int64))
    kernels.expand_spans(spans.face, spans.row, spans.first, spans.length, spans.bary_first, spans.bary_step,
                         res, TILE, *out)
    return out
