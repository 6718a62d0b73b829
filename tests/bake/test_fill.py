"""From per-sample channels to maps (bake.fill): texel means, gutter, unit normals."""

import numpy as np

from data_gen import flat_plane
from meshlab_vis.bake.channels import ChannelLayout
from meshlab_vis.bake.fill import fill_maps, mean_per_texel, unit_vectors
from meshlab_vis.bake.images import image_pool
from meshlab_vis.bake.raster import rasterize_uv


def _half_plane_samples(res=40, samples=4):
    """The samples of a plane's left half of the atlas (the right half is gutter)."""
    plane = flat_plane(4)
    left = plane.FUV[plane.UV[plane.FUV][:, :, 0].max(axis=1) <= 0.5]
    return rasterize_uv(plane.UV, left, res, samples)


def test_texel_means_equal_bincount_means_on_row_bands():
    uvs = _half_plane_samples(res=203)
    rng = np.random.default_rng(3)
    values = rng.random((uvs.face.size, 2)).astype(np.float32)
    with image_pool() as pool:
        means, counts = mean_per_texel(uvs, values, pool)
    n = uvs.res * uvs.res
    np.testing.assert_array_equal(counts.ravel(), np.bincount(uvs.texel, minlength=n))
    for c in range(2):
        want = np.bincount(uvs.texel, values[:, c], minlength=n) / np.maximum(counts.ravel(), 1)
        np.testing.assert_allclose(means[..., c].ravel(), want, rtol=1e-6, atol=1e-7)


def test_unit_vectors_normalize_and_point_up_where_zero():
    v = np.zeros((3, 2, 3), np.float32)
    v[0, 0] = [3.0, 0.0, 4.0]
    out = unit_vectors(v)
    np.testing.assert_allclose(out[0, 0], [0.6, 0.0, 0.8], atol=1e-7)
    np.testing.assert_array_equal(out[1:].reshape(-1, 3), np.tile([0.0, 0.0, 1.0], (4, 1)))


def test_filled_maps_keep_chart_texels_and_fill_the_gutter():
    """Constant channels stay exactly constant everywhere after the fill (a constant
    field is its own dilation and pull-push); normals come out unit, AO and light
    clipped to [0, 1]; coverage is the sample fraction."""
    uvs = _half_plane_samples()
    layout = ChannelLayout.for_bake(object_space=True, ao=True, light=True)
    channels = np.empty((uvs.face.size, layout.width), np.float32)
    channels[:, layout.slice("normal_ts")] = [0.0, 0.0, 2.0]
    channels[:, layout.column("height")] = 0.25
    channels[:, layout.slice("normal_os")] = [0.0, 3.0, 0.0]
    channels[:, layout.column("ao")] = 1.5
    channels[:, layout.column("light")] = 0.5
    maps = fill_maps(uvs, channels, layout)
    np.testing.assert_allclose(maps.normal_ts, np.broadcast_to([0.0, 0.0, 1.0], maps.normal_ts.shape), atol=1e-6)
    np.testing.assert_allclose(maps.normal_os, np.broadcast_to([0.0, 1.0, 0.0], maps.normal_os.shape), atol=1e-6)
    np.testing.assert_allclose(maps.height, 0.25, atol=1e-6)
    assert maps.height.dtype == np.float32
    np.testing.assert_array_equal(maps.ao, 1.0)
    np.testing.assert_allclose(maps.light, 0.5, atol=1e-6)
    res = uvs.res
    assert maps.covered[:, : res // 2].all() and not maps.covered[:, res // 2 + 1:].any()
    np.testing.assert_array_equal(maps.coverage, uvs.coverage())
    bare = fill_maps(uvs, channels[:, :4], ChannelLayout.for_bake(object_space=False, ao=False, light=False))
    assert bare.normal_os is None and bare.ao is None and bare.light is None
    np.testing.assert_array_equal(bare.normal_ts, maps.normal_ts)
