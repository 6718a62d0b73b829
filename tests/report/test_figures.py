"""Pictures of maps: encodings against hand-computed values."""

import numpy as np

from meshlab_vis.bake.images import height_to_unit
from meshlab_vis.report.figures import (caption_height, coverage_image, downsample, height_map_image,
                                        labelled_row)


def test_height_encodings():
    h = np.array([[-0.5, 0.0], [0.25, 1.0]])
    np.testing.assert_allclose(height_to_unit(h), [[0.0, 1 / 3], [0.5, 1.0]])
    np.testing.assert_allclose(height_to_unit(h, symmetric=True), [[0.25, 0.5], [0.625, 1.0]])
    assert (height_to_unit(np.zeros((2, 2))) == 0.5).all()
    assert (height_to_unit(np.zeros((2, 2)), symmetric=True) == 0.5).all()
    grey = height_map_image(h)
    assert grey.shape == (2, 2, 3) and grey[1, 0, 0] == 64 and grey[0, 1, 0] == 255  # flipped: v up


def test_coverage_marks_misses_red_and_downsample_is_a_box_filter():
    rgb = coverage_image(np.array([[0.0, 1.0]]), np.array([[True, False]]))
    assert rgb[0, 0].tolist() == [220, 30, 30] and rgb[0, 1].tolist() == [255, 255, 255]
    image = np.arange(16, dtype=np.uint8).reshape(4, 4, 1)
    assert downsample(image, 2)[..., 0].tolist() == [[2, 4], [10, 12]]  # means 2.5, 4.5, ... rounded to even
    assert downsample(image, 4) is image


def test_labelled_row_adds_the_caption_strip():
    images = [np.zeros((100, 50, 3), np.uint8)] * 3
    row = labelled_row(images, ["a", "b", "c"], ["1", "2", "3"])
    assert row.shape == (100 + caption_height(100, True), 150, 3)
    assert labelled_row(images, ["a", "b", "c"]).shape[0] == 100 + caption_height(100, False)


def test_charts_of_points_take_the_nearest_lod_face_and_skip_the_background():
    from meshlab_vis.mesh import as_mesh
    from meshlab_vis.report.atlas_sequence import charts_of_points

    # Two triangles far apart, charts 3 and 7.
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [10, 0, 0], [11, 0, 0], [10, 1, 0]], float)
    low = as_mesh(V, np.array([[0, 1, 2], [3, 4, 5]]))
    points = np.array([[[0.2, 0.2, 0.0], [10.5, 0.2, 0.1]], [[np.nan] * 3, [9.0, 0.0, 0.0]]])
    assert charts_of_points(points, low, np.array([3, 7])).tolist() == [[3, 7], [-1, 7]]
