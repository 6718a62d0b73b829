"""Texel samples of a UV layout (bake.raster) against exact areas and a per-sample test."""

import numpy as np
import pytest

from data_gen import flat_plane
from meshlab_vis.bake.raster import overlapping_faces, rasterize_uv, sample_offsets
from meshlab_vis.errors import OptionError


def test_rasterized_triangle_area_matches_exactly():
    UV = np.array([[0.1, 0.1], [0.9, 0.2], [0.3, 0.8]])
    F = np.array([[0, 1, 2]])
    area = 0.5 * abs((UV[1, 0] - UV[0, 0]) * (UV[2, 1] - UV[0, 1]) - (UV[2, 0] - UV[0, 0]) * (UV[1, 1] - UV[0, 1]))
    s = rasterize_uv(UV, F, 512, 16)
    assert s.coverage().sum() / 512**2 == pytest.approx(area, rel=2e-3)
    # Barycentrics reproduce the sample positions.
    pts = s.bary @ UV
    assert pts.min() >= 0.1 - 1e-6 and pts.max() <= 0.9 + 1e-6


def test_shared_edges_lose_no_samples():
    plane = flat_plane(7)
    s = rasterize_uv(plane.UV, plane.FUV, 100, 4)
    assert s.coverage().min() == 1.0
    assert s.face.size == 100 * 100 * 4  # each sample owned once


def test_sample_offsets_are_stratified():
    off = sample_offsets(16, seed=3)
    cells = np.floor(off * 4).astype(int)
    assert len({tuple(c) for c in cells}) == 16
    with pytest.raises(OptionError, match="square number"):
        sample_offsets(5)


def test_overlapping_uv_faces_are_named():
    plane = flat_plane(2)
    assert overlapping_faces(plane.UV, plane.FUV, 64).size == 0
    # Move face 0's UVs onto face 5's.
    FUV = plane.FUV.copy()
    UV = np.concatenate([plane.UV, plane.UV[plane.FUV[5]]])
    FUV[0] = [len(plane.UV), len(plane.UV) + 1, len(plane.UV) + 2]
    assert overlapping_faces(UV, FUV, 64).tolist() == [0, 5]


def test_raster_spans_match_a_per_sample_test():
    """Every sample inside a triangle (brute force over all samples) is found once, in
    scanline order per offset, with its barycentrics."""
    rng = np.random.default_rng(3)
    UV = rng.uniform(0.05, 0.95, (60, 2))
    F = rng.integers(0, 60, (25, 3))
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    res, S = 61, 4  # odd size, overlapping faces
    s = rasterize_uv(UV, F, res, S)
    off = sample_offsets(S)
    assert s.offset_start[-1] == s.face.size and len(s.offset_start) == S + 1
    for k in range(S):
        a, b = s.offset_start[k], s.offset_start[k + 1]
        # Tile order (8 x 8 tiles band by band, scanline inside a tile), each texel once.
        tx, ty = s.texel[a:b] % res, s.texel[a:b] // res
        key = ((ty // 8) * 8 + tx // 8) * res * res + s.texel[a:b]
        assert (np.diff(key) > 0).all()
        bands = s.band_start[k]
        assert bands[0] == a and bands[-1] == b
        for band in range(len(bands) - 1):
            assert (ty[bands[band] - a:bands[band + 1] - a] // 8 == band).all()
        x, y = np.meshgrid(np.arange(res) + off[k, 0], np.arange(res) + off[k, 1], indexing="xy")
        pts = np.column_stack([x.ravel(), y.ravel()])
        tri = UV[F] * res
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        rel = pts[:, None, :] - tri[None, :, 0]
        b1 = (rel[..., 0] * e2[:, 1] - rel[..., 1] * e2[:, 0]) / det
        b2 = (e1[:, 0] * rel[..., 1] - e1[:, 1] * rel[..., 0]) / det
        inside = (b1 > 1e-5) & (b2 > 1e-5) & (b1 + b2 < 1 - 1e-5)
        clear = (b1 < -1e-5) | (b2 < -1e-5) | (b1 + b2 > 1 + 1e-5)
        sure_in = np.flatnonzero(inside.any(axis=1))
        sure_out = np.flatnonzero(clear.all(axis=1))
        got = s.texel[a:b]
        assert np.isin(sure_in, got).all() and not np.isin(sure_out, got).any()
        # Barycentrics reproduce the sample positions.
        pos = np.einsum("kc,kcd->kd", s.bary[a:b].astype(float), tri[s.face[a:b]])
        np.testing.assert_allclose(pos, pts[got], atol=1e-3)
