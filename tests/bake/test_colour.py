"""The basecolor bake against closed-form colour, its alpha rule and material factors."""

import numpy as np
import pytest

from data_gen.analytic import flat_plane
from data_gen.colour import coloured_plane, texel_truth
from meshlab_vis.bake.colour import mip_pyramid
from meshlab_vis.bake.maps import bake_maps
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.io.srgb import decode_rgba8, linear_to_srgb, srgb_to_linear
from meshlab_vis.mesh import as_material

RES = 256


def ciede2000(linear_a, linear_b):
    """Per-texel CIEDE2000 of two linear RGB images, each quantized to 8-bit sRGB first
    (the PNG the bake writes)."""
    from skimage.color import deltaE_ciede2000, rgb2lab

    a = np.round(linear_to_srgb(linear_a) * 255) / 255
    return deltaE_ciede2000(rgb2lab(a), rgb2lab(linear_to_srgb(linear_b)))


@pytest.fixture(scope="module")
def low():
    return compute_tangents(flat_plane(1))


@pytest.fixture(scope="module")
def truth():
    return texel_truth(RES)


@pytest.mark.parametrize("source", ["vertex", "texture"])
def test_basecolor_matches_the_texel_area_average(low, truth, source):
    high = coloured_plane(512, source=source, texture_res=1024)
    result = bake_maps(high, low, res=RES, samples=4, cage=0.1, basecolor=True, object_space=False)
    assert result.basecolor.shape == (RES, RES, 3)  # no alpha below 1 anywhere
    de = ciede2000(result.basecolor, truth)
    assert de.mean() <= 0.5 and np.percentile(de, 99) <= 3.0, (de.mean(), np.percentile(de, 99))


def test_a_texture_much_finer_than_the_bake_is_averaged_not_aliased(low, truth):
    """A 4096^2 texture onto a 256^2 bake: 16 x 16 source texels per baked texel, 4 samples
    each; bilinear lookups alone would alias, the mip level picked from the footprint
    does not."""
    high = coloured_plane(64, source="texture", texture_res=4096)
    result = bake_maps(high, low, res=RES, samples=4, cage=0.1, basecolor=True, object_space=False)
    de = ciede2000(result.basecolor, truth)
    assert de.mean() <= 0.5 and np.percentile(de, 99) <= 3.0, (de.mean(), np.percentile(de, 99))


def test_alpha_and_per_face_material_factors(low):
    high = flat_plane(8)
    half = (high.V[high.F].mean(axis=1)[:, 0] > 0).astype(np.int32)  # x > 0: material 1
    texture = np.full((4, 4, 4), 255, np.uint8)
    texture[..., 3] = 128
    mats = (as_material("red", base_color=(1.0, 0.0, 0.0)),
            as_material("blue", base_color=(0.0, 0.0, 1.0, 1.0), texture=texture))
    high = high.replace(materials=mats, face_material=half, N=np.tile([0.0, 0.0, 1.0], (high.n_vertices, 1)))
    result = bake_maps(high, low, res=32, samples=1, cage=0.1, basecolor=True, object_space=False)
    assert result.basecolor.shape == (32, 32, 4)  # alpha: the texture has alpha < 1
    left, right = result.basecolor[:, :12].reshape(-1, 4), result.basecolor[:, 20:].reshape(-1, 4)
    np.testing.assert_allclose(left, np.broadcast_to([1.0, 0.0, 0.0, 1.0], left.shape), atol=1e-5)
    np.testing.assert_allclose(right, np.broadcast_to([0.0, 0.0, 1.0, 128 / 255], right.shape), atol=1e-5)


def test_vertex_colours_interpolate_in_linear_light(low):
    """Black and white vertices: the middle is half the light (sRGB 0.735), not sRGB 0.5."""
    high = flat_plane(1)
    x = high.V[:, 0]
    colours = np.where(x[:, None] > 0, 1.0, 0.0) * np.ones((1, 3))
    high = high.replace(colors=colours)
    result = bake_maps(high, low, res=16, samples=1, cage=0.1, basecolor=True, object_space=False)
    middle = result.basecolor[:, 7:9, 0]  # texel centres at u = 15/32 and 17/32
    np.testing.assert_allclose(middle.mean(), 0.5, atol=1e-4)


def test_srgb_curve_round_trips_and_has_its_fixed_points():
    x = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(linear_to_srgb(srgb_to_linear(x)), x, atol=1e-6)
    assert srgb_to_linear(0.5) == pytest.approx(0.21404, abs=1e-5)
    assert linear_to_srgb(0.5) == pytest.approx(0.73536, abs=1e-5)
    codes = np.arange(256, dtype=np.uint8)
    rgba = np.stack([codes, codes, codes, codes], axis=1)
    np.testing.assert_allclose(decode_rgba8(rgba)[:, 0], srgb_to_linear(codes / 255.0), atol=1e-7)


def test_mip_pyramid_keeps_the_mean_and_ends_at_one_texel():
    rng = np.random.default_rng(0)
    image = rng.random((16, 8, 4)).astype(np.float32)
    levels = mip_pyramid(image)
    assert [lv.shape[:2] for lv in levels] == [(16, 8), (8, 4), (4, 2), (2, 1), (1, 1)]
    np.testing.assert_allclose(levels[-1][0, 0], image.reshape(-1, 4).mean(axis=0), rtol=1e-5)


def test_srgb8_encoding_is_the_rounded_code_of_every_value():
    """The bucketed encoder (io.srgb.LINEAR_TO_SRGB8_START + one step) gives every value
    the number of half-way thresholds it reaches, at the thresholds too."""
    from meshlab_vis.bake import kernels
    from meshlab_vis.io.srgb import LINEAR_TO_SRGB8_START, LINEAR_TO_SRGB8_THRESHOLDS

    t = LINEAR_TO_SRGB8_THRESHOLDS
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.random(40_000), 0.01 * rng.random(40_000), t, np.nextafter(t, np.float32(-1)),
                        [0.0, -1.0, 1.0, 2.0, np.nan, 1e-30, 0.99999]]).astype(np.float32)
    x = np.resize(x, (-(-x.size // 4), 4))
    x[:, 3] = np.clip(np.nan_to_num(x[:, 3]), 0, 1)
    out = np.empty(x.shape, np.uint8)
    kernels.encode_srgb8(x, t, LINEAR_TO_SRGB8_START, out)
    want = np.searchsorted(t, np.nan_to_num(x[:, :3], nan=-1.0), side="right")
    np.testing.assert_array_equal(out[:, :3], want)
    curve = np.round(linear_to_srgb(np.nan_to_num(x[:, :3])) * 255)  # the curve itself, off by one at most
    assert np.abs(out[:, :3] - curve).max() <= 1 and (out[:20_000, :3] == curve[:20_000]).mean() > 0.999


def test_texture_levels_are_built_once_per_texture_and_hold_the_pyramid():
    from meshlab_vis.bake.colour import srgb8_pyramid, texture_levels

    rng = np.random.default_rng(3)
    texture = rng.integers(0, 256, (6, 5, 4), dtype=np.uint8)
    levels = texture_levels(texture)
    assert texture_levels(texture) is levels  # cached while the array lives
    pyramid = srgb8_pyramid(texture)
    assert [tuple(s) for s in levels.sizes[:, 1:]] == [(lv.shape[1], lv.shape[0]) for lv in pyramid]
    for (first, w, h), level in zip(levels.sizes, pyramid):
        words = levels.texels[first:first + w * h].reshape(h, w)
        for c in range(4):  # red in the low byte
            np.testing.assert_array_equal((words >> (8 * c)) & 255, level[..., c])
    assert not levels.has_alpha or (texture[..., 3] < 255).any()
    assert texture_levels(texture.copy()) is not levels
