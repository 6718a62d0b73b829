"""Rasterization, gutter filling and baking against analytic normals."""

import numpy as np
import pytest

from data_gen import displaced_plane, flat_plane
from meshlab_vis.bake.images import decode_normals, encode_normals, fill_gutter, pull_push
from meshlab_vis.bake.maps import bake_maps, check_resolution
from meshlab_vis.bake.raster import rasterize_uv, sample_offsets
from meshlab_vis.errors import BakeError, OptionError
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.io.images import load_map, save_map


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


def test_gutter_fill_on_row_bands_equals_one_band(monkeypatch):
    """Dilation and pull-push on all cores (row bands) give exactly the single-band
    result, on an image tall enough to be split."""
    from meshlab_vis.bake import images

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


def _sheets():
    """Three wavy sheets stacked in z (0, 0.05, 0.1 apart plus waves) and a scatter of
    small random triangles between them: many places with surfaces on both sides."""
    from meshlab_vis.mesh import as_mesh

    rng = np.random.default_rng(5)
    parts, offset = [], 0
    for z0 in (0.0, 0.05, 0.1):
        sheet, _ = displaced_plane(n=48, amplitude=0.01, waves=2)
        parts.append((sheet.V + [0.0, 0.0, z0], sheet.F + offset))
        offset += sheet.n_vertices
    centres = rng.uniform([-1, -1, -0.02], [1, 1, 0.12], size=(300, 3))
    tri = centres[:, None] + rng.normal(scale=0.02, size=(300, 3, 3))
    parts.append((tri.reshape(-1, 3), np.arange(900).reshape(300, 3) + offset))
    V = np.concatenate([p[0] for p in parts])
    F = np.concatenate([p[1] for p in parts])
    return as_mesh(V, F)


@pytest.mark.parametrize("compiled", [True, False])
def test_one_ray_first_equals_nearest_of_both_directions(compiled):
    """nearest_one_ray_first (either guess) finds what two rays from p find: the same
    face and signed distance, in all three of its cases (one ray, two, four); both as
    the compiled per-sample kernel tracing Embree's scene and through embreex's run."""
    from meshlab_vis.bake.maps import nearest_one_ray_first, nearest_two_rays

    mesh = _sheets()
    scene = RayScene(mesh.V, mesh.F)
    assert scene.handle is not None
    if not compiled:
        scene.handle = None
    rng = np.random.default_rng(6)
    k = 20000
    p = np.column_stack([rng.uniform(-0.9, 0.9, (k, 2)), rng.uniform(-0.03, 0.13, k)]).astype(np.float32)
    n = rng.normal(size=(k, 3)) * [0.3, 0.3, 1.0]
    n = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    reach = 0.06
    ref = nearest_two_rays(scene, p, n, reach)
    for side in (np.ones(k, np.float32), -np.ones(k, np.float32), rng.choice([-1.0, 1.0], k).astype(np.float32)):
        before = scene.rays_cast
        got = nearest_one_ray_first(scene, p, n, reach, side)
        rays = scene.rays_cast - before
        assert k < rays < 4 * k  # one ray where the guess holds, two or four where not
        assert np.array_equal(got.face >= 0, ref.face >= 0)
        same = got.face == ref.face
        # Different faces only where two hits are equally near (a shared edge or vertex).
        np.testing.assert_allclose(got.dist, ref.dist, atol=2e-6)
        assert same.mean() > 0.999
        hit = ref.face >= 0
        assert (ref.dist[hit] > 0).any() and (ref.dist[hit] < 0).any()
        np.testing.assert_allclose(got.u[same], ref.u[same], atol=1e-4)
    # Both sides within reach occur (the four-ray case): surfaces at both signs.
    up = nearest_two_rays(scene, p, n, reach, np.ones(k, np.float32))
    down = scene.intersect(p, -n, reach)
    assert ((up.face >= 0) & (scene.intersect(p, n, reach).hit) & down.hit).sum() > 100


def test_guessed_side_costs_one_ray_where_right():
    from meshlab_vis.bake.maps import nearest_one_ray_first

    high, _ = displaced_plane(n=64, amplitude=0.02, waves=2)
    scene = RayScene(high.V, high.F)
    rng = np.random.default_rng(1)
    p = np.column_stack([rng.uniform(-0.9, 0.9, (5000, 2)), np.zeros(5000)]).astype(np.float32)
    n = np.tile(np.float32([0, 0, 1]), (5000, 1))
    truth = scene.intersect(p, n, 0.1).hit  # the surface lies above p
    side = np.where(truth, 1.0, -1.0).astype(np.float32)
    before = scene.rays_cast
    got = nearest_one_ray_first(scene, p, n, 0.1, side)
    assert scene.rays_cast - before == 5000
    assert (got.face >= 0).all()
    # Signed distance on the right side (up to float32 rounding of the shifted origin).
    assert np.all(np.where(truth, got.dist > -1e-6, got.dist < 1e-6))


def test_ray_scene_shares_the_arrays_and_builds_in_the_background():
    """The scene reads the numpy arrays in place (not embreex's copy) and answers like
    a scene built from embreex's own copy."""
    from embreex import mesh_construction, rtcore_scene

    high, _ = displaced_plane(n=64, amplitude=0.05, waves=2)
    scene = RayScene(high.V, high.F)
    assert scene.shared
    scene.wait()
    assert scene.build_s > 0
    ref = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(ref, high.V.astype(np.float32), high.F.astype(np.int32))
    rng = np.random.default_rng(2)
    o = np.column_stack([rng.uniform(-1, 1, (2000, 2)), np.full(2000, 1.0)]).astype(np.float32)
    d = (rng.normal(size=(2000, 3)) * [0.2, 0.2, 1.0] - [0, 0, 3]).astype(np.float32)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    got = scene.intersect(o, d)
    want = ref.run(o, d, output=1)
    assert np.array_equal(got.face, want["primID"].astype(np.int64))
    np.testing.assert_allclose(got.t[got.hit], want["tfar"][got.hit], rtol=1e-6)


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


def test_kernels_match_their_numpy_forms():
    from meshlab_vis.bake import kernels
    from meshlab_vis.geometry.tangents import fragment_frame

    rng = np.random.default_rng(4)
    k = 1000
    n = rng.normal(size=(k, 3)).astype(np.float32)
    side = np.cross(n, rng.normal(size=(k, 3)))  # tangents well away from the normals
    t4 = np.concatenate([side + 0.3 * rng.normal(size=(k, 3)), rng.choice([-1.0, 1.0], (k, 1))], axis=1)
    t4 = t4.astype(np.float32)
    t4[:5, :3] = 0.0  # no tangent: the degenerate case
    T, B, N = (np.empty((k, 3), np.float32) for _ in range(3))
    assert kernels.fragment_frames(n, t4, T, B, N) == 5
    want = fragment_frame(n, t4)
    for got, ref in zip((T[5:], B[5:], N), (want[0][5:], want[1][5:], want[2])):
        np.testing.assert_allclose(got, ref, atol=1e-6)
    W = rng.normal(size=(7, 3, 10)).astype(np.float32)
    face = rng.integers(0, 7, k)
    bary = rng.dirichlet([1, 1, 1], k).astype(np.float32)
    p, nn, tt = (np.empty((k, c), np.float32) for c in (3, 3, 4))
    kernels.interpolate(W, face, bary, p, nn, tt)
    np.testing.assert_allclose(np.concatenate([p, nn, tt], axis=1), np.einsum("kc,kcd->kd", bary, W[face]), atol=1e-5)
    corner_n = rng.normal(size=(7, 3, 3)).astype(np.float32)
    u, v = bary[:, 1].copy(), bary[:, 2].copy()
    nh, ts = np.empty((k, 3), np.float32), np.empty((k, 3), np.float32)
    kernels.shade_normals(corner_n, face, u, v, T, B, N, nh, ts)
    ref = np.einsum("kc,kcd->kd", bary, corner_n[face])
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    np.testing.assert_allclose(nh, ref, atol=1e-5)
    np.testing.assert_allclose(ts, np.stack([(ref * T).sum(1), (ref * B).sum(1), (ref * N).sum(1)], 1), atol=1e-5)
    texel = rng.integers(0, 50, k)
    means, counts = np.zeros((60, 3), np.float32), np.zeros(60, np.float32)
    kernels.texel_means(texel, nh, np.array([0]), np.array([k]), 0, 60, means, counts)
    np.testing.assert_array_equal(counts, np.bincount(texel, minlength=60))
    for c in range(3):
        want_c = np.bincount(texel, nh[:, c], minlength=60) / np.maximum(counts, 1)
        np.testing.assert_allclose(means[:, c], want_c, atol=1e-5)


def test_closest_point_fallback_where_normal_rays_miss():
    """A patch just above a sphere's top whose normals turn to +x on one side: there the
    rays along +-N run above the sphere and miss; the fallback (nearest hit of rays in
    all directions) finds the sphere below, close to its closest point."""
    from data_gen import displaced_sphere

    sphere, exact = displaced_sphere(subdivisions=5, amplitude=0.0)
    patch = flat_plane(6, half=0.3)
    tilt = np.clip((patch.V[:, 0] - 0.05) / 0.1, 0.0, 1.0)[:, None]  # +z -> +x across x in [0.05, 0.15]
    N = (1 - tilt) * [0.0, 0.0, 1.0] + tilt * [1.0, 0.0, 0.0]
    low = compute_tangents(patch.replace(V=patch.V + [0.0, 0.0, 1.001], N=N / np.linalg.norm(N, axis=1, keepdims=True)))
    res = 32
    result = bake_maps(sphere, low, res=res, samples=1, cage=0.05)
    st = result.stats
    assert st["closest_point_samples"] > 0.1 * res * res and st["miss_texels"] == 0
    c = ((np.arange(res) + 0.5) / res * 2 - 1) * 0.3
    X, Y = np.meshgrid(c, c, indexing="xy")
    sideways = X > 0.2
    # The normal found is the sphere's near the point below (within the rays' spacing).
    truth = exact(np.column_stack([X[sideways], Y[sideways], np.sqrt(1 - X[sideways] ** 2 - Y[sideways] ** 2)]))
    angle = np.degrees(np.arccos(np.clip(np.sum(result.normal_os[sideways] * truth, axis=1), -1, 1)))
    assert angle.max() < 3.0
