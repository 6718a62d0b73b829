"""Frame completion (geometry.tangents.perpendicular_frame)."""

import numpy as np
import pytest

from meshlab_vis.geometry.tangents import perpendicular_frame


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
