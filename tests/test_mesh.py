"""The mesh type's helpers."""

import numpy as np
import pytest

from meshlab_vis.mesh import as_mesh, bounds


def test_bounds_equal_numpys_and_keep_the_dtype():
    rng = np.random.default_rng(1)
    for points in (rng.normal(size=(1000, 3)), rng.normal(size=(7, 2)).astype(np.float32), np.ones((1, 3))):
        lo, hi = bounds(points)
        assert lo.dtype == points.dtype and hi.dtype == points.dtype
        np.testing.assert_array_equal(lo, points.min(axis=0))
        np.testing.assert_array_equal(hi, points.max(axis=0))
    with pytest.raises(ValueError):
        bounds(np.zeros((0, 3)))


def test_bbox_diagonal():
    mesh = as_mesh(np.array([[0, 0, 0], [3, 0, 0], [0, 4, 0]], float), np.array([[0, 1, 2]]))
    assert mesh.bbox_diagonal() == pytest.approx(5.0)
