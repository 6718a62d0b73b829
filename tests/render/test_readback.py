"""The one readback: colours, alpha, depth, row order and tiles of a window."""

from __future__ import annotations

import numpy as np
import pytest

from meshlab_vis.render import _vtk
from meshlab_vis.render.readback import read_buffer

W, H = 40, 30
TOP = (1.0, 0.0, 0.0)
BOTTOM_LEFT = (0.0, 0.0, 1.0)
BOTTOM_RIGHT = (0.0, 1.0, 0.0)


@pytest.fixture
def window():
    """An off-screen window of three plain renderers: red above (rows 0..14 of the image),
    blue at the bottom left, green at the bottom right (viewports meet at whole pixels)."""
    win = _vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(0)
    win.SetSize(W, H)
    for color, viewport in ((TOP, (0.0, 0.5, 1.0, 1.0)), (BOTTOM_LEFT, (0.0, 0.0, 0.5, 0.5)),
                            (BOTTOM_RIGHT, (0.5, 0.0, 1.0, 0.5))):
        ren = _vtk.vtkRenderer()
        ren.SetBackground(*color)
        ren.SetViewport(*viewport)
        win.AddRenderer(ren)
    win.Render()
    yield win
    win.Finalize()


def _rgb(color) -> list:
    return [int(round(255 * c)) for c in color]


def test_colours_top_row_first(window):
    img = read_buffer(window)
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    assert (img[: H // 2] == _rgb(TOP)).all()
    assert (img[H // 2 :, : W // 2] == _rgb(BOTTOM_LEFT)).all()
    assert (img[H // 2 :, W // 2 :] == _rgb(BOTTOM_RIGHT)).all()


def test_alpha_and_depth(window):
    rgba = read_buffer(window, alpha=True)
    assert rgba.shape == (H, W, 4)
    np.testing.assert_array_equal(rgba[..., :3], read_buffer(window))
    depth = read_buffer(window, depth=True)
    assert depth.shape == (H, W) and depth.dtype == np.float32
    assert (depth == 1.0).all()  # nothing drawn: background everywhere


@pytest.mark.parametrize("region, color", [((0, 0, W // 2, H // 2), BOTTOM_LEFT),
                                           ((W // 2, 0, W // 2, H // 2), BOTTOM_RIGHT),
                                           ((5, H // 2, 20, 10), TOP)])
def test_a_region_is_one_tile(window, region, color):
    img = read_buffer(window, region=region)
    assert img.shape == (region[3], region[2], 3)
    assert (img == _rgb(color)).all()


def test_a_region_across_tiles_keeps_rows_and_columns(window):
    img = read_buffer(window, alpha=True, region=(W // 2 - 3, H // 2 - 2, 6, 4))
    assert img.shape == (4, 6, 4)
    assert (img[:2, :, :3] == _rgb(TOP)).all()
    assert (img[2:, :3, :3] == _rgb(BOTTOM_LEFT)).all()
    assert (img[2:, 3:, :3] == _rgb(BOTTOM_RIGHT)).all()


def test_rerender_draws_the_frame_again(window):
    window.GetRenderers().GetFirstRenderer().SetBackground(1.0, 1.0, 1.0)  # not drawn yet
    assert (read_buffer(window)[0, 0] == _rgb(TOP)).all()
    assert (read_buffer(window, rerender=True)[0, 0] == 255).all()
