"""Rasterization, gutter filling and baking against analytic normals."""

import numpy as np
import pytest

from data_gen import displaced_plane, flat_plane
from meshlab_vis.bake.images import decode_normals, encode_normals, fill_gutter, load_map, pull_push, save_map
from meshlab_vis.bake.maps import bake_maps, check_resolution
from meshlab_vis.bake.raster import rasterize_uv, sample_offsets
from meshlab_vis.bake.rays import RayScene
from meshlab_vis.errors import BakeError, OptionError
from meshlab_vis.geometry.tangents import compute_tangents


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


def test_baked_plane_normals_match_analytic_normals():
    high, exact = displaced_plane(n=384, amplitude=0.03, waves=3)
    low = compute_tangents(flat_plane(4))
    res = 256
    result = bake_maps(high, low, res=res, samples=4, cage=0.1)
    c = (np.arange(res) + 0.5) / res * 2 - 1
    X, Y = np.meshgrid(c, c, indexing="xy")
    truth = exact(np.column_stack([X.ravel(), Y.ravel(), np.zeros(res * res)])).reshape(res, res, 3)
    angle = np.degrees(np.arccos(np.clip((truth * result.normal_ts).sum(-1), -1, 1)))
    assert angle.mean() < 0.1 and np.percentile(angle, 99) < 0.5
    height = 0.03 * np.sin(3 * np.pi * X) * np.sin(3 * np.pi * Y)
    assert np.abs(result.height - height).max() < 2e-4
    assert result.stats["miss_texels"] == 0
    assert result.stats["coverage"] == 1.0
    # Flat plane: tangent space == object space.
    np.testing.assert_allclose(result.normal_ts, result.normal_os, atol=1e-5)


def test_bake_of_rotated_uvs_is_consistent():
    """Rotating the UV layout rotates the tangent frame; decoding gives the same normals."""
    high, _ = displaced_plane(n=256, amplitude=0.03, waves=2)
    low = flat_plane(4)
    rot = compute_tangents(low.replace(UV=low.UV[:, ::-1] * [1.0, -1.0] + [0.0, 1.0]))
    result = bake_maps(high, rot, res=128, samples=1, cage=0.1)
    # Texel (y, x) of the rotated layout sits at u' = (x+.5)/res = v, v' = 1 - u.
    ts = result.normal_ts
    # tangent = +y, bitangent = w cross(N, T) = z x y = -x: object = (-b, t, n)
    obj = np.stack([-ts[..., 1], ts[..., 0], ts[..., 2]], axis=-1)
    np.testing.assert_allclose(obj, result.normal_os, atol=1e-5)


def test_meshes_that_do_not_overlap_are_refused():
    high, _ = displaced_plane(n=32)
    far = high.replace(V=high.V + [0.0, 0.0, 5.0])
    low = compute_tangents(flat_plane(2))
    with pytest.raises(BakeError, match="do not overlap"):
        bake_maps(far, low, res=64, samples=1, cage=0.1)


def test_absurd_sizes_are_refused_with_memory():
    with pytest.raises(OptionError, match="between"):
        check_resolution(100000)
    with pytest.raises(OptionError, match="GiB"):
        check_resolution(16384, 16)
    check_resolution(1000, 4)  # not a power of two: fine


def test_ray_scene_hits_and_limits():
    plane = flat_plane(1)
    scene = RayScene(plane.V, plane.F)
    o = np.array([[0.2, 0.3, 1.0], [0.2, 0.3, 1.0], [5.0, 5.0, 1.0]])
    d = np.tile([0.0, 0.0, -1.0], (3, 1))
    hits = scene.intersect(o, d, np.array([2.0, 0.5, 2.0]))
    assert hits.hit.tolist() == [True, False, False]
    assert hits.t[0] == pytest.approx(1.0)
    assert scene.occluded(o, d, np.array([2.0, 0.5, 2.0])).tolist() == [True, False, False]


def _two_planes(h):
    floor = flat_plane(8, half=1.0)
    ceiling = flat_plane(8, half=30.0)
    V = np.concatenate([floor.V, ceiling.V + [0.0, 0.0, h]])
    F = np.concatenate([floor.F, ceiling.F[:, ::-1] + floor.n_vertices])  # ceiling faces down
    N = np.concatenate([floor.N, -ceiling.N])
    from meshlab_vis.mesh import as_mesh

    return as_mesh(V, F, N=N)


def test_ambient_occlusion_under_a_ceiling_is_h_over_d_squared():
    """Cosine-weighted rays of length D from a floor under a ceiling at height h escape
    when cos(theta) < h / D; P(cos >= c) = 1 - c^2, so AO = (h / D)^2."""
    h, D = 0.3, 0.6
    high = _two_planes(h)
    low = compute_tangents(flat_plane(2, half=1.0))
    result = bake_maps(high, low, res=32, samples=4, cage=0.05, ao_rays=256, ao_distance=D)
    centre = result.ao[8:24, 8:24]
    assert centre.mean() == pytest.approx((h / D) ** 2, abs=0.01)
    open_sky = bake_maps(high, low, res=16, samples=1, cage=0.05, ao_rays=64, ao_distance=0.25)
    np.testing.assert_allclose(open_sky.ao, 1.0)


def test_light_map_cosine_falloff_and_shadow():
    from meshlab_vis.bake.maps import BakeLight
    from meshlab_vis.mesh import as_mesh

    floor = flat_plane(8)
    H = 2.0
    res = 64
    lit = bake_maps(floor, compute_tangents(floor), res=res, samples=1, cage=0.05,
                    light=BakeLight(position=(0.0, 0.0, H)))
    c = (np.arange(res) + 0.5) / res * 2 - 1
    X, Y = np.meshgrid(c, c, indexing="xy")
    expected = H / np.sqrt(H**2 + X**2 + Y**2)
    np.testing.assert_allclose(lit.light, expected, atol=2e-3)
    # A small square occluder at z = 1 under the light casts a square shadow of twice
    # its size on the floor (similar triangles).
    occ = flat_plane(1, half=0.25)
    V = np.concatenate([floor.V, occ.V + [0.0, 0.0, 1.0]])
    F = np.concatenate([floor.F, occ.F + floor.n_vertices])
    scene_mesh = as_mesh(V, F, N=np.tile([0.0, 0.0, 1.0], (len(V), 1)))
    shadowed = bake_maps(scene_mesh, compute_tangents(floor), res=res, samples=1, cage=0.05,
                         light=BakeLight(position=(0.0, 0.0, H)))
    inside = (np.abs(X) < 0.45) & (np.abs(Y) < 0.45)
    outside = (np.abs(X) > 0.55) | (np.abs(Y) > 0.55)
    assert shadowed.light[inside].max() == 0.0
    np.testing.assert_allclose(shadowed.light[outside], expected[outside], atol=2e-3)


def test_overlapping_uv_faces_are_named():
    from meshlab_vis.bake.raster import overlapping_faces

    plane = flat_plane(2)
    assert overlapping_faces(plane.UV, plane.FUV, 64).size == 0
    # Move face 0's UVs onto face 5's.
    FUV = plane.FUV.copy()
    UV = np.concatenate([plane.UV, plane.UV[plane.FUV[5]]])
    FUV[0] = [len(plane.UV), len(plane.UV) + 1, len(plane.UV) + 2]
    assert overlapping_faces(UV, FUV, 64).tolist() == [0, 5]


def test_dilation_grows_rings_with_neighbour_means():
    from meshlab_vis.bake.images import dilate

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


def test_baked_sphere_normals_match_analytic_normals():
    """Displaced sphere onto its 600-face LOD with an atlas: object-space normals
    against the exact ones at every covered texel (the issue's bar: mean < 1 deg,
    p99 < 5 deg at 1024 x 4; here at 256 x 4 to stay quick)."""
    from data_gen import displaced_sphere
    from meshlab_vis.bake.maps import default_cage
    from meshlab_vis.geometry.atlas import build_atlas
    from meshlab_vis.geometry.distance import hausdorff
    from meshlab_vis.geometry.simplify import simplify

    high, exact = displaced_sphere(subdivisions=6, amplitude=0.03, frequency=7.0)
    low = compute_tangents(build_atlas(simplify(high, faces=600).mesh, resolution=256, gutter=2).mesh)
    res = 256
    result = bake_maps(high, low, res=res, samples=4, cage=default_cage(hausdorff(high, low).max, 2.0))
    s = rasterize_uv(low.UV, low.FUV, res, 1)
    p = np.einsum("kc,kcd->kd", s.bary.astype(float), low.V[low.F[s.face]])
    baked = result.normal_os.reshape(-1, 3)[s.texel]
    angle = np.degrees(np.arccos(np.clip(np.sum(baked * exact(p), axis=1), -1, 1)))
    assert angle.mean() < 1.0 and np.percentile(angle, 99) < 5.0
    assert result.stats["miss_texels"] == 0
    # The tangent-space map decodes to the same normals through the shader's frame.
    from meshlab_vis.bake.maps import _CornerData

    T, B, N = _CornerData(low, high, high.N).frames(s.face, s.bary)
    ts = result.normal_ts.reshape(-1, 3)[s.texel]
    decoded = ts[:, :1] * T + ts[:, 1:2] * B + ts[:, 2:3] * N
    assert np.degrees(np.arccos(np.clip(np.sum(decoded * baked, axis=1), -1, 1))).mean() < 0.5
