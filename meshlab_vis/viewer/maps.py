"""The UV layout and baked maps tab, and the conversion of images to Qt's."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage, QPixmap
from PySide6.QtWidgets import QGridLayout, QLabel, QScrollArea, QVBoxLayout, QWidget

from meshlab_vis.defaults import VIEWER
from meshlab_vis.report.figures import (
    coverage_image,
    downsample,
    height_map_image,
    normal_map_image,
    uv_distortion_image,
)


def to_qimage(image: np.ndarray) -> QImage:
    """A QImage (own copy) of an (h, w, 3) uint8 image, row 0 at the top."""
    img = np.ascontiguousarray(image[..., :3])
    h, w, _ = img.shape
    return QImage(img.data, w, h, 3 * w, QImage.Format_RGB888).copy()


def to_pixmap(image: np.ndarray) -> QPixmap:
    """A QPixmap of an (h, w, 3) uint8 image, row 0 at the top."""
    return QPixmap.fromImage(to_qimage(image))


class MapsTab(QWidget):
    """The UV layout (coloured by stretch) and the baked maps as images."""

    NAMES = (("uv", "UV layout: L2 stretch (dark = none, bright = 2x or more)"), ("normal", "tangent-space normal map"),
             ("height", "height map"), ("coverage", "coverage (red: missed rays)"))

    def __init__(self, parent=None):
        super().__init__(parent)
        inner = QWidget()
        grid = QGridLayout(inner)
        self.labels = {}
        for i, (key, title) in enumerate(self.NAMES):
            box = QVBoxLayout()
            box.addWidget(QLabel(title))
            label = QLabel("run the pipeline to see this map")
            label.setAlignment(Qt.AlignCenter)
            label.setMinimumSize(256, 256)
            box.addWidget(label, 1)
            self.labels[key] = label
            grid.addLayout(box, i // 2, i % 2)
        self.summary = QLabel("")
        grid.addWidget(self.summary, 2, 0, 1, 2)
        scroll = QScrollArea()
        scroll.setWidget(inner)
        scroll.setWidgetResizable(True)
        lay = QVBoxLayout(self)
        lay.addWidget(scroll)
        self._pending = None  # a LOD whose maps are still to be drawn

    def show_lod(self, lod) -> None:
        """Show ``lod``'s maps, when the tab is on screen (building the pictures costs
        the better part of a second, more than the LOD views' first frames)."""
        self._pending = lod
        if self.isVisible():
            self._draw()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self._draw()

    def _draw(self) -> None:
        lod, self._pending = self._pending, None
        if lod is None:
            return

        side = VIEWER.map_preview
        images = {
            "uv": uv_distortion_image(lod.low, min(side, lod.bake.normal_ts.shape[0])),
            "normal": normal_map_image(lod.bake.normal_ts),
            "height": height_map_image(lod.bake.height),
            "coverage": coverage_image(lod.bake.coverage, lod.bake.miss),
        }
        for key, img in images.items():
            self.labels[key].setPixmap(to_pixmap(downsample(img, side)))
        self.summary.setText(
            f"{lod.atlas.n_charts} charts ({lod.atlas.method}), {lod.bake.normal_ts.shape[0]} px maps, "
            f"Hausdorff max {lod.hausdorff.max:.4g}")
