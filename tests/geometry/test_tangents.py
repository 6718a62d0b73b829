"""Tangent frames against exact answers: UV axes, mirrored and rotated UVs, curved meshes."""

import numpy as np
import pytest

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.errors import MeshError
from meshlab_vis.geometry.tangents import compute_tangents, fragment_frame, perpendicular_frame


def test_tangents_of_plane_follow_uv_axes():
    plane = compute_tangents(flat_plane(3))
    t = plane.tangents.reshape(-1, 4)
    np.testing.assert_allclose(t[:, :3], np.tile([1.0, 0.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(t[:, 3], 1.0)


def test_mirrored_uvs_flip_handedness_and_rotated_uvs_rotate_tangent():
    plane = flat_plane(2)
    mirrored = compute_tangents(plane.replace(UV=plane.UV * [-1.0, 1.0] + [1.0, 0.0]))
    t = mirrored.tangents.reshape(-1, 4)
    np.testing.assert_allclose(t[:, :3], np.tile([-1.0, 0.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(t[:, 3], -1.0)
    # bitangent = w cross(N, T) = -1 * (z x -x) = +y: v still runs along +y.
    T, B, N = fragment_frame(mirrored.N[mirrored.F].reshape(-1, 3), t)
    np.testing.assert_allclose(B, np.tile([0.0, 1.0, 0.0], (len(B), 1)), atol=1e-12)
    # (u, v) -> (v, 1 - u): u now runs along +y, a rotation (w stays +1).
    rotated = compute_tangents(plane.replace(UV=plane.UV[:, ::-1].copy() * [1.0, -1.0] + [0.0, 1.0]))
    np.testing.assert_allclose(rotated.tangents.reshape(-1, 4)[:, :3], np.tile([0.0, 1.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(rotated.tangents[..., 3], 1.0)  # a rotation keeps w


def test_tangents_are_unit_and_orthogonal_on_curved_mesh():
    sphere, _ = displaced_sphere(subdivisions=3, amplitude=0.05)
    # A UV per corner from a spherical projection (per-face, so seams are everywhere).
    P = sphere.V[sphere.F].reshape(-1, 3)
    uv = np.column_stack([np.arctan2(P[:, 0], P[:, 2]) / (2 * np.pi) + 0.5, P[:, 1] * 0.5 + 0.5])
    mesh = compute_tangents(sphere.replace(UV=uv, FUV=np.arange(len(uv)).reshape(-1, 3)))
    t = mesh.tangents.reshape(-1, 4)
    n = mesh.N[mesh.F].reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-9)
    assert np.abs((t[:, :3] * n).sum(1)).max() < 1e-9
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def test_tangents_need_uvs():
    sphere, _ = displaced_sphere(subdivisions=1)
    with pytest.raises(MeshError, match="texture coordinates"):
        compute_tangents(sphere)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_perpendicular_frame_is_orthonormal_and_right_handed(dtype):
    rng = np.random.default_rng(8)
    n = rng.normal(size=(5000, 3))
    n[:4] = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0.9, 0.1, 0.0]]  # near and on the helper axes
    n = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(dtype)
    a, b = perpendicular_frame(n)
    assert a.dtype == dtype and b.dtype == dtype
    tol = 1e-6 if dtype == np.float32 else 1e-14
    for u in (a, b):
        np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0, atol=tol)
        np.testing.assert_allclose(np.sum(u * n, axis=1), 0.0, atol=tol)
    np.testing.assert_allclose(np.sum(a * b, axis=1), 0.0, atol=tol)
    np.testing.assert_allclose(np.cross(a, b), n, atol=4 * tol)  # (a, b, n) right-handed


def test_perpendicular_frame_picks_its_helper_axis_by_the_normal():
    a, b = perpendicular_frame(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]))
    np.testing.assert_array_equal(a, [[0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # x cross n, then y cross n
    np.testing.assert_array_equal(b, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    zero_a, zero_b = perpendicular_frame(np.zeros((1, 3)))
    np.testing.assert_array_equal(zero_a, 0.0)
    np.testing.assert_array_equal(zero_b, 0.0)
