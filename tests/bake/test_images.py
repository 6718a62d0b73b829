"""Gutter filling and normal encoding (bake.images)."""

import numpy as np
import pytest

from meshlab_vis.bake import images
from meshlab_vis.bake.images import decode_normals, dilate, encode_normals, fill_gutter, pull_push
from meshlab_vis.io.images import load_map, save_map


def test_pull_push_fills_everything_and_keeps_known_texels():
    rng = np.random.default_rng(0)
    values = rng.random((64, 64, 2))
    known = rng.random((64, 64)) < 0.05
    out = pull_push(values, known.astype(float))
    assert np.isfinite(out).all()
    np.testing.assert_allclose(out[known], values[known])
    # A constant field is reproduced exactly everywhere.
    const = pull_push(np.full((33, 47, 1), 0.25), known[:33, :47].astype(float))
    np.testing.assert_allclose(const, 0.25)
    filled = fill_gutter(np.full((16, 16, 3), 0.5), known[:16, :16], 2)
    np.testing.assert_allclose(filled, 0.5)


def test_normal_encoding_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    n = rng.normal(size=(32, 32, 3))
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    rgb = encode_normals(n)
    np.testing.assert_allclose(decode_normals(rgb), n, atol=1e-12)
    save_map(tmp_path / "n.png", rgb, bits=16)
    back = decode_normals(load_map(tmp_path / "n.png"))
    assert np.degrees(np.arccos(np.clip((back * n).sum(2), -1, 1))).max() < 0.01
    dx = encode_normals(n, green="directx")
    np.testing.assert_allclose(dx[..., 1], 1.0 - rgb[..., 1])


def test_dilation_grows_rings_with_neighbour_means():
    values = np.zeros((7, 7, 1))
    filled = np.zeros((7, 7), bool)
    values[3, 1], filled[3, 1] = 2.0, True
    values[3, 3], filled[3, 3] = 4.0, True
    out, grown = dilate(values, filled, 1)
    assert grown.sum() == 15  # two 3x3 blocks sharing a column: 3 rows x 5 columns
    assert out[3, 2, 0] == pytest.approx(3.0)  # between both: their mean
    assert out[2, 0, 0] == pytest.approx(2.0) and out[4, 4, 0] == pytest.approx(4.0)
    out2, grown2 = dilate(values, filled, 2)
    assert grown2[3, 5] and not grown2[3, 6]


def test_gutter_fill_on_row_bands_equals_one_band(monkeypatch):
    """Dilation and pull-push on all cores (row bands) give exactly the single-band
    result, on an image tall enough to be split."""
    rng = np.random.default_rng(7)
    h, w = 203, 150
    values = rng.random((h, w, 4)).astype(np.float32)
    yy, xx = np.mgrid[:h, :w]
    known = ((xx - 70) ** 2 + (yy - 90) ** 2 < 50**2) | (rng.random((h, w)) < 0.01)
    with images.image_pool() as pool:
        banded = fill_gutter(values, known, 3, pool=pool)
    monkeypatch.setattr(images, "PARALLEL_ROWS", 10**9)
    serial = fill_gutter(values, known, 3)
    np.testing.assert_array_equal(banded, serial)
    np.testing.assert_array_equal(serial[known], values[known])
    assert np.isfinite(serial).all()
