"""Bakes against analytic normals, heights, occlusion and light (bake.maps)."""

import numpy as np
import pytest

from data_gen import displaced_plane, displaced_sphere, flat_plane
from meshlab_vis.bake.maps import bake_maps, check_inputs, check_resolution, default_cage
from meshlab_vis.bake.raster import rasterize_uv
from meshlab_vis.bake.shade import CornerData
from meshlab_vis.errors import BakeError, MeshError, OptionError
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.mesh import as_mesh
from meshlab_vis.render.light import Light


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


def _two_planes(h):
    floor = flat_plane(8, half=1.0)
    ceiling = flat_plane(8, half=30.0)
    V = np.concatenate([floor.V, ceiling.V + [0.0, 0.0, h]])
    F = np.concatenate([floor.F, ceiling.F[:, ::-1] + floor.n_vertices])  # ceiling faces down
    N = np.concatenate([floor.N, -ceiling.N])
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
    floor = flat_plane(8)
    H = 2.0
    res = 64
    lit = bake_maps(floor, compute_tangents(floor), res=res, samples=1, cage=0.05,
                    light=Light("point", position=(0.0, 0.0, H)))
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
                         light=Light("point", position=(0.0, 0.0, H)))
    inside = (np.abs(X) < 0.45) & (np.abs(Y) < 0.45)
    outside = (np.abs(X) > 0.55) | (np.abs(Y) > 0.55)
    assert shadowed.light[inside].max() == 0.0
    np.testing.assert_allclose(shadowed.light[outside], expected[outside], atol=2e-3)


def test_baked_sphere_normals_match_analytic_normals():
    """Displaced sphere onto its 600-face LOD with an atlas: object-space normals
    against the exact ones at every covered texel (the issue's bar: mean < 1 deg,
    p99 < 5 deg at 1024 x 4; here at 256 x 4 to stay quick)."""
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
    T, B, N = CornerData(low, high, high.N).frames(s.face, s.bary)
    ts = result.normal_ts.reshape(-1, 3)[s.texel]
    decoded = ts[:, :1] * T + ts[:, 1:2] * B + ts[:, 2:3] * N
    assert np.degrees(np.arccos(np.clip(np.sum(decoded * baked, axis=1), -1, 1))).mean() < 0.5


def test_closest_point_fallback_where_normal_rays_miss():
    """A patch just above a sphere's top whose normals turn to +x on one side: there the
    rays along +-N run above the sphere and miss; the fallback (nearest hit of rays in
    all directions) finds the sphere below, close to its closest point."""
    sphere, exact = displaced_sphere(subdivisions=5, amplitude=0.0)
    patch = flat_plane(6, half=0.3)
    tilt = np.clip((patch.V[:, 0] - 0.05) / 0.1, 0.0, 1.0)[:, None]  # +z -> +x across x in [0.05, 0.15]
    N = (1 - tilt) * [0.0, 0.0, 1.0] + tilt * [1.0, 0.0, 0.0]
    low = compute_tangents(patch.replace(V=patch.V + [0.0, 0.0, 1.001], N=N / np.linalg.norm(N, axis=1, keepdims=True)))
    res = 32
    result = bake_maps(sphere, low, res=res, samples=1, cage=0.05, rule="nearest")
    st = result.stats
    assert st["closest_point_samples"] > 0.1 * res * res and st["miss_texels"] == 0
    c = ((np.arange(res) + 0.5) / res * 2 - 1) * 0.3
    X, Y = np.meshgrid(c, c, indexing="xy")
    sideways = X > 0.2
    # The normal found is the sphere's near the point below (within the rays' spacing).
    truth = exact(np.column_stack([X[sideways], Y[sideways], np.sqrt(1 - X[sideways] ** 2 - Y[sideways] ** 2)]))
    angle = np.degrees(np.arccos(np.clip(np.sum(result.normal_os[sideways] * truth, axis=1), -1, 1)))
    assert angle.max() < 3.0


def test_inputs_are_checked_before_any_work():
    low = compute_tangents(flat_plane(2))
    check_inputs(low, 0.1, 64)
    with pytest.raises(MeshError, match="UVs, normals and tangents"):
        check_inputs(flat_plane(2), 0.1, 0)  # no tangents
    for cage in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(OptionError, match="cage distance"):
            check_inputs(low, cage, 0)
    for rays in (-1, 1025):
        with pytest.raises(OptionError, match="AO rays"):
            check_inputs(low, 0.1, rays)
