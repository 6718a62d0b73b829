"""Checks shared by the atlas and packing tests: an atlas's validity (gutter included)
measured independently of the packer, random charts, rotations."""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.spatial import Delaunay

from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.uv_raster import coverage

#: Supersampling of the independent gutter check (texel touched = any subsample covered).
SUPERSAMPLE = 2


def touched_texels(atlas) -> np.ndarray:
    """Chart id per texel (-1 empty), from supersampled coverage, independent of the
    packer; raises if two charts touch one texel."""
    res, ss = atlas.resolution, SUPERSAMPLE
    label = np.full((res, res), -1, dtype=np.int64)
    uv, fuv = atlas.mesh.UV, atlas.mesh.FUV
    for c in range(atlas.n_charts):
        tri = fuv[atlas.chart == c]
        pts = uv[np.unique(tri)] * res
        lo = np.maximum(np.floor(pts.min(axis=0)).astype(int) - 1, 0)
        hi = np.minimum(np.ceil(pts.max(axis=0)).astype(int) + 1, res)
        shape = ((hi[1] - lo[1]) * ss, (hi[0] - lo[0]) * ss)
        cov = coverage((uv * res - lo) * ss, tri, shape) > 0
        cov = cov.reshape(shape[0] // ss, ss, shape[1] // ss, ss).any(axis=(1, 3))
        window = label[lo[1]:hi[1], lo[0]:hi[0]]
        assert not (cov & (window >= 0)).any(), f"chart {c} shares texels with another chart"
        window[cov] = c
    return label


def assert_valid_atlas(atlas, mesh):
    """Same mesh, every face in a chart, UVs finite in [0, 1], CCW, no overlap, gutter."""
    out = atlas.mesh
    np.testing.assert_array_equal(out.V, mesh.V)
    np.testing.assert_array_equal(out.F, mesh.F)
    assert np.isfinite(out.UV).all()
    assert out.UV.min() >= 0.0 and out.UV.max() <= 1.0
    assert atlas.chart.shape == (mesh.n_faces,)
    assert atlas.chart.min() == 0 and atlas.chart.max() == atlas.n_charts - 1
    assert um.folded_faces(out.V, out.F, out.UV, out.FUV).size == 0
    assert um.clockwise_faces(out.UV, out.FUV).size == 0
    assert um.overlap_area(out.UV, out.FUV, atlas.resolution) == 0.0
    label = touched_texels(atlas)
    # Another chart within Chebyshev distance g of a touched texel shows up as a different
    # extreme label in the (2g+1)^2 window around it.
    size = 2 * atlas.gutter + 1
    high = ndimage.maximum_filter(label, size=size, mode="constant", cval=-1)
    low = ndimage.minimum_filter(np.where(label >= 0, label, atlas.n_charts), size=size,
                                 mode="constant", cval=atlas.n_charts)
    touched = label >= 0
    assert (high[touched] == label[touched]).all(), f"charts closer than {atlas.gutter} texels"
    assert (low[touched] == label[touched]).all(), f"charts closer than {atlas.gutter} texels"


def random_chart(seed: int, n: int = 14):
    """A Delaunay triangulation of random points, counter-clockwise, (uv, tris)."""
    rng = np.random.default_rng(seed)
    uv = rng.uniform(0.0, 1.0, (n, 2)) * [3.0, 1.7]
    tris = Delaunay(uv).simplices.astype(np.int64)
    flip = um.signed_uv_areas(uv, tris) < 0
    tris[flip] = tris[flip][:, ::-1]
    return uv, tris


def rotation(angle: float) -> np.ndarray:
    """The rotation by ``angle`` radians counter-clockwise, (2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])
