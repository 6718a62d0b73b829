"""The maps tab and the image conversions: pixels land where they belong, the maps are
drawn when the tab shows."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from data_gen.analytic import flat_plane
from meshlab_vis.viewer.maps import MapsTab, to_pixmap, to_qimage

pytestmark = pytest.mark.qt


def test_to_qimage_keeps_every_pixel_row_0_at_the_top(qtbot):
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    qimage = to_qimage(image)
    assert (qimage.width(), qimage.height()) == (7, 5)
    back = np.array([[qimage.pixelColor(x, y).getRgb()[:3] for x in range(7)] for y in range(5)])
    assert np.array_equal(back, image)
    image[:] = 0  # the QImage is its own copy
    assert qimage.pixelColor(0, 0).getRgb()[:3] == tuple(back[0, 0])
    assert to_pixmap(back.astype(np.uint8)).size() == qimage.size()


def _lod(res=8):
    """A LOD-shaped result: a flat square (UVs = its coordinates) and 8 px maps."""
    normal_ts = np.zeros((res, res, 3))
    normal_ts[..., 2] = 1.0
    miss = np.zeros((res, res), bool)
    miss[0, 0] = True
    bake = SimpleNamespace(normal_ts=normal_ts, height=np.linspace(-1, 1, res * res).reshape(res, res),
                           coverage=np.ones((res, res)), miss=miss)
    return SimpleNamespace(low=flat_plane(2), bake=bake, atlas=SimpleNamespace(n_charts=1, method="lscm"),
                           hausdorff=SimpleNamespace(max=0.125))


def test_maps_are_drawn_when_the_tab_shows(qtbot):
    tab = MapsTab()
    qtbot.addWidget(tab)
    tab.show_lod(_lod())  # hidden: nothing drawn yet
    assert all(label.pixmap().isNull() for label in tab.labels.values())
    tab.show()
    qtbot.waitExposed(tab)
    for key, label in tab.labels.items():
        assert not label.pixmap().isNull(), key
    assert tab.labels["normal"].pixmap().width() == 8
    # The missed ray's texel is red in the coverage map (row 0 of a map is its bottom).
    coverage = tab.labels["coverage"].pixmap().toImage()
    assert coverage.pixelColor(0, 7).getRgb()[:3] == (220, 30, 30)
    assert coverage.pixelColor(1, 7).getRgb()[:3] == (255, 255, 255)
    assert tab.summary.text() == "1 charts (lscm), 8 px maps, Hausdorff max 0.125"
