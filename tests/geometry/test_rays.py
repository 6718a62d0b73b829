"""Batched ray casting (geometry.rays) and the compiled ray kernels (geometry.ray_kernels)."""

import numpy as np
import pytest

from data_gen import displaced_plane, flat_plane
from meshlab_vis.geometry.rays import RayScene


def test_ray_scene_hits_and_limits():
    plane = flat_plane(1)
    scene = RayScene(plane.V, plane.F)
    o = np.array([[0.2, 0.3, 1.0], [0.2, 0.3, 1.0], [5.0, 5.0, 1.0]])
    d = np.tile([0.0, 0.0, -1.0], (3, 1))
    hits = scene.intersect(o, d, np.array([2.0, 0.5, 2.0]))
    assert hits.hit.tolist() == [True, False, False]
    assert hits.t[0] == pytest.approx(1.0)
    assert scene.occluded(o, d, np.array([2.0, 0.5, 2.0])).tolist() == [True, False, False]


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


def test_compiled_ray_kernel_equals_embreex_tracing():
    """The compiled kernel tracing Embree's scene handle (ray_kernels.trace_rays) gives
    embreex's own answers for the same scene: faces, distances and barycentrics."""
    high, _ = displaced_plane(n=64, amplitude=0.05, waves=2)
    compiled, through_embreex = RayScene(high.V, high.F), RayScene(high.V, high.F)
    assert compiled.handle is not None
    through_embreex.handle = None
    rng = np.random.default_rng(9)
    o = np.column_stack([rng.uniform(-1.2, 1.2, (3000, 2)), rng.uniform(-0.5, 0.5, 3000)]).astype(np.float32)
    d = rng.normal(size=(3000, 3)).astype(np.float32)
    tfar = rng.uniform(0.0, 2.0, 3000).astype(np.float32)
    got, want = compiled.intersect(o, d, tfar), through_embreex.intersect(o, d, tfar)
    assert got.hit.any() and (~got.hit).any()
    np.testing.assert_array_equal(got.face, want.face)
    np.testing.assert_array_equal(got.t, want.t)
    np.testing.assert_array_equal(got.u[got.hit], want.u[got.hit])
    np.testing.assert_array_equal(got.v[got.hit], want.v[got.hit])
