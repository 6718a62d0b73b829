"""``render.scene.framing``: every corner of the model's bounding box lands inside the
view with the margin, for any view shape, elongated models and each up axis; the camera
and the key light stand on the up axis. Projected with VTK's own camera matrices."""

from __future__ import annotations

import numpy as np
import pytest

from meshlab_vis.defaults import FRAMING
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.up_axis import axis_frame
from meshlab_vis.render import _vtk
from meshlab_vis.render.scene import box_corners, framing

#: Boxes (lo, hi): a cube, a T-pose figure (arms far wider than the body is deep), a tall
#: pole, a flat plate, a long beam off the origin.
SHAPES = {
    "cube": ([-1, -1, -1], [1, 1, 1]),
    "t_pose": ([-0.9, 0.0, -0.12], [0.9, 1.8, 0.12]),
    "pole": ([-0.05, -0.05, 0.0], [0.05, 0.05, 3.0]),
    "plate": ([-2.0, -1.0, 0.0], [2.0, 1.0, 0.001]),
    "beam": ([10.0, 5.0, -3.0], [30.0, 6.0, -2.0]),
}
ASPECTS = (0.45, 0.75, 1.0, 16 / 9, 3.0)


def ndc(camera, points: np.ndarray, aspect: float) -> np.ndarray:
    """Normalized device coordinates (x, y in [-1, 1] inside the view) of ``points``
    (k, 3) through the VTK camera of ``camera`` in a view of width / height ``aspect``."""
    vc = _vtk.vtkCamera()
    camera.apply(vc)
    m = vc.GetCompositeProjectionTransformMatrix(aspect, -1.0, 1.0)
    M = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
    h = np.c_[points, np.ones(len(points))] @ M.T
    assert (h[:, 3] > 0).all(), "a corner is behind the camera"
    return h[:, :3] / h[:, 3:]


@pytest.mark.parametrize("up", ["x", "y", "z"])
@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_every_bbox_corner_is_inside_the_view_with_the_margin(shape, up):
    lo, hi = (np.array(v, dtype=float) for v in SHAPES[shape])
    corners = box_corners(np.array([lo, hi]))
    limit = 1.0 - 2.0 * FRAMING.margin
    for aspect in ASPECTS:
        for azimuth, elevation in ((FRAMING.azimuth, FRAMING.elevation), (0.0, 0.0), (210.0, 60.0)):
            camera, _ = framing(corners, up=up, aspect=aspect, azimuth=azimuth, elevation=elevation)
            p = ndc(camera, corners, aspect)
            reach = np.abs(p[:, :2]).max(axis=0)
            assert reach.max() <= limit + 1e-9, (aspect, azimuth, reach)
            # Tight: the box touches the margin on one side (no needless shrinking).
            assert reach.max() >= limit - 1e-6, (aspect, azimuth, reach)
            near, far = camera.clipping_range
            depth = np.linalg.norm(corners - np.array(camera.position), axis=1)
            assert near <= depth.min() and depth.max() <= far


def test_narrow_views_keep_a_t_pose_s_arms_inside():
    """The viewer's three views side by side are taller than wide: a framing for a square
    view crops the arms there, the framing for the view's shape does not."""
    lo, hi = (np.array(v, dtype=float) for v in SHAPES["t_pose"])
    corners = box_corners(np.array([lo, hi]))
    square, _ = framing(corners, aspect=1.0)
    narrow, _ = framing(corners, aspect=0.5)
    assert np.abs(ndc(square, corners, 0.5)[:, 0]).max() > 1.0  # cut off
    assert np.abs(ndc(narrow, corners, 0.5)[:, 0]).max() <= 1.0 - 2.0 * FRAMING.margin + 1e-9


@pytest.mark.parametrize("up", ["x", "y", "z"])
def test_camera_and_key_light_stand_on_the_up_axis(up):
    k = "xyz".index(up)
    V = np.array([[-1.0, -2.0, 0.0], [3.0, 2.0, 1.0]])
    camera, light = framing(V, up=up)
    centre = V.mean(axis=0)
    assert np.allclose(camera.view_up, np.eye(3)[k])
    assert np.allclose(camera.focal_point, centre)
    # Both above the model's centre along the up axis, by their elevations.
    to_camera = np.subtract(camera.position, centre)
    to_light = np.subtract(light.position, centre)
    assert np.degrees(np.arcsin(to_camera[k] / np.linalg.norm(to_camera))) == pytest.approx(FRAMING.elevation)
    assert np.degrees(np.arcsin(to_light[k] / np.linalg.norm(to_light))) == pytest.approx(FRAMING.light_elevation)
    # Azimuth 0, elevation 0: the camera looks at the model's front (``axis_frame``).
    front = axis_frame(up)[2]
    level, _ = framing(V, up=up, azimuth=0.0, elevation=0.0)
    d = np.subtract(level.position, centre)
    assert np.allclose(d / np.linalg.norm(d), front)


def test_bad_view_shape_is_an_option_error():
    with pytest.raises(OptionError, match="aspect"):
        framing(np.eye(3), aspect=0.0)
    with pytest.raises(OptionError, match="--up"):
        framing(np.eye(3), up="w")
