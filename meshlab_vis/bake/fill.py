"""From per-sample channels to maps: texel means, gutter fill, unit normals.

Samples are averaged per texel, then the gutter is filled (dilation + pull-push) so no
background bleeds into charts at any mip level: one fill for all channels at once.
Normals are renormalized, AO and light clipped to [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.bake.channels import ChannelLayout
from meshlab_vis.bake.images import by_rows, fill_gutter, image_pool
from meshlab_vis.bake.raster import TILE, UVSamples
from meshlab_vis.defaults import BAKE


@dataclass(frozen=True, eq=False)
class FilledMaps:
    """Maps indexed ``[y, x]``, (res, res[, 3]) float32: ``normal_ts``, ``normal_os``
    (unit; None if not baked), ``height``, ``ao`` and ``light`` (None if not baked),
    ``basecolor`` (res, res, 4) linear RGBA in [0, 1] (None if not baked);
    ``coverage`` the fraction of each texel's samples inside a chart (float) and
    ``covered`` where that is not zero (bool)."""

    normal_ts: np.ndarray
    normal_os: np.ndarray | None
    height: np.ndarray
    ao: np.ndarray | None
    light: np.ndarray | None
    basecolor: np.ndarray | None
    coverage: np.ndarray
    covered: np.ndarray


def fill_maps(uvs: UVSamples, channels: np.ndarray, layout: ChannelLayout) -> FilledMaps:
    """The maps of per-sample ``channels`` (k, layout width) float32 of the samples
    ``uvs``, gutters filled over ``BAKE.dilate_texels`` texels then by pull-push."""
    with image_pool() as pool:
        means, counts = mean_per_texel(uvs, channels, pool)
        coverage = counts / uvs.samples
        covered = counts > 0
        stacked = fill_gutter(means, covered, BAKE.dilate_texels, pool=pool, overwrite=True)
        normal_ts = unit_vectors(stacked[..., layout.slice("normal_ts")], pool)
        normal_os = unit_vectors(stacked[..., layout.slice("normal_os")], pool) if "normal_os" in layout else None

    def clipped(name):
        return np.clip(stacked[..., layout.column(name)], 0, 1) if name in layout else None

    basecolor = np.clip(stacked[..., layout.slice("basecolor")], 0, 1) if "basecolor" in layout else None
    return FilledMaps(normal_ts=normal_ts, normal_os=normal_os,
                      height=stacked[..., layout.column("height")].astype(np.float32),
                      ao=clipped("ao"), light=clipped("light"), basecolor=basecolor, coverage=coverage,
                      covered=covered)


def mean_per_texel(uvs: UVSamples, values: np.ndarray, pool=None) -> tuple[np.ndarray, np.ndarray]:
    """Mean of sample values (k, c) per texel, (res, res, c) float32 (zero where
    uncovered), and the samples per texel (res, res) float32; bands of texel rows run on
    ``pool``'s threads (the samples of a band of tile rows are one index range per
    offset)."""
    res = uvs.res
    means = np.zeros((res * res, values.shape[1]), np.float32)
    counts = np.zeros(res * res, np.float32)

    def bands(b0, b1):
        t0, t1 = min(b0 * TILE, res) * res, min(b1 * TILE, res) * res
        starts, stops = (np.ascontiguousarray(uvs.band_start[:, b]) for b in (b0, b1))
        kernels.texel_means(uvs.texel, values, starts, stops, t0, t1, means, counts)

    by_rows(bands, uvs.band_start.shape[1] - 1, pool=pool)
    return means.reshape(res, res, values.shape[1]), counts.reshape(res, res)


def unit_vectors(v: np.ndarray, pool=None) -> np.ndarray:
    """Unit vectors along v (h, w, 3) float32, (h, w, 3) float32; +z where v is zero."""
    out = np.empty(v.shape, np.float32)
    by_rows(kernels.unit_rows, v.shape[0], v, out, pool=pool)
    return out
