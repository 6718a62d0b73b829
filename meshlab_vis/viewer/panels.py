"""Side panels: pipeline options, shading technique, shadows and light.

The shading and shadow panels are generated from the registries in
:mod:`meshlab_vis.viewer.techniques`: each technique's knobs become sliders or drop-down
lists. Every panel emits one ``changed`` signal, delayed while a slider is moving
(``VIEWER.slider_delay_ms``) so a drag becomes one update.
"""

from __future__ import annotations

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QSlider,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from meshlab_vis.defaults import DEMO, VIEWER
from meshlab_vis.geometry.atlas import ATLAS_METHODS
from meshlab_vis.pipeline.options import Options
from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES, Knob

#: The pipeline panel's start values (``defaults.VIEWER``).
DEFAULT_OPTIONS = Options(faces=VIEWER.faces, res=VIEWER.res, samples=VIEWER.samples)


class MethodCombo(QComboBox):
    """The atlas methods of :func:`~meshlab_vis.geometry.atlas.build_atlas`
    (``ATLAS_METHODS``, ``"auto"`` first), each shown by its name."""

    def __init__(self, parent=None):
        super().__init__(parent)
        for m in ATLAS_METHODS:
            self.addItem(m, m)


class KnobSlider(QWidget):
    """A slider over ``[lo, hi]`` in steps of ``step`` with its value shown."""

    valueChanged = Signal()

    def __init__(self, knob: Knob, parent=None):
        super().__init__(parent)
        self.knob = knob
        self.steps = max(1, round((knob.hi - knob.lo) / knob.step))
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, self.steps)
        self.label = QLabel()
        self.label.setMinimumWidth(44)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.slider, 1)
        lay.addWidget(self.label)
        self.slider.valueChanged.connect(self._moved)
        self.set_value(knob.default)

    def value(self) -> float:
        v = self.knob.lo + self.slider.value() * self.knob.step
        return int(round(v)) if isinstance(self.knob.default, int) else round(v, 6)

    def set_value(self, v) -> None:
        self.slider.setValue(int(round((float(v) - self.knob.lo) / self.knob.step)))
        self._show()

    def _show(self):
        v = self.value()
        self.label.setText(f"{v}" if isinstance(v, int) else f"{v:.3g}")

    def _moved(self, _):
        self._show()
        self.valueChanged.emit()


class KnobForm(QWidget):
    """Widgets for a list of knobs; ``values()`` reads them, ``changed`` fires (delayed)."""

    changed = Signal()

    def __init__(self, knobs, parent=None):
        super().__init__(parent)
        self.widgets = {}
        form = QFormLayout(self)
        form.setContentsMargins(0, 0, 0, 0)
        self._delay = QTimer(self)
        self._delay.setSingleShot(True)
        self._delay.setInterval(VIEWER.slider_delay_ms)
        self._delay.timeout.connect(self.changed)
        for knob in knobs:
            if knob.choices:
                w = QComboBox()
                for c in knob.choices:
                    w.addItem(str(c), c)
                w.setCurrentIndex(list(knob.choices).index(knob.default))
                w.currentIndexChanged.connect(lambda *_: self.changed.emit())
            else:
                w = KnobSlider(knob)
                w.valueChanged.connect(self._delay.start)
            self.widgets[knob.key] = (knob, w)
            form.addRow(knob.label, w)

    def values(self) -> dict:
        out = {}
        for key, (knob, w) in self.widgets.items():
            out[key] = w.currentData() if knob.choices else w.value()
        return out

    def set_values(self, values: dict) -> None:
        for key, v in values.items():
            if key not in self.widgets:
                continue
            knob, w = self.widgets[key]
            w.blockSignals(True)
            if knob.choices:
                idx = next((i for i, c in enumerate(knob.choices) if str(c) == str(v)), None)
                if idx is not None:
                    w.setCurrentIndex(idx)
            else:
                w.set_value(v)
            w.blockSignals(False)


class PipelinePanel(QGroupBox):
    """Target faces, parametrization, map resolution, samples, gutter; Run / Cancel."""

    run_requested = Signal()
    cancel_requested = Signal()

    def __init__(self, parent=None):
        super().__init__("Pipeline", parent)
        self.faces = QSpinBox()
        self.faces.setRange(*VIEWER.faces_range)
        self.faces.setSingleStep(VIEWER.faces_step)
        self.faces.setValue(VIEWER.faces)
        self.method = MethodCombo()
        self.res = QComboBox()
        for r in VIEWER.map_resolutions:
            self.res.addItem(f"{r} px", r)
        self.res.setCurrentIndex(VIEWER.map_resolutions.index(VIEWER.res))
        self.samples = QComboBox()
        for s in VIEWER.bake_samples:
            self.samples.addItem(f"{s} per texel", s)
        self.samples.setCurrentIndex(VIEWER.bake_samples.index(VIEWER.samples))
        self.gutter = QSpinBox()
        self.gutter.setRange(*VIEWER.gutter_range)
        self.gutter.setValue(DEMO.gutter)
        self.run_button = QPushButton("Run")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.bar = QProgressBar()
        self.bar.setRange(0, 1000)
        self.bar.setValue(0)
        self.stage = QLabel("")
        self.stage.setWordWrap(True)
        form = QFormLayout()
        form.addRow("target faces", self.faces)
        form.addRow("parametrization", self.method)
        form.addRow("map resolution", self.res)
        form.addRow("bake samples", self.samples)
        form.addRow("gutter (texels)", self.gutter)
        buttons = QHBoxLayout()
        buttons.addWidget(self.run_button)
        buttons.addWidget(self.cancel_button)
        lay = QVBoxLayout(self)
        lay.addLayout(form)
        lay.addLayout(buttons)
        lay.addWidget(self.bar)
        lay.addWidget(self.stage)
        self.run_button.clicked.connect(self.run_requested)
        self.cancel_button.clicked.connect(self.cancel_requested)

    def options(self) -> Options:
        return Options(faces=self.faces.value(), method=self.method.currentData(), res=self.res.currentData(),
                       samples=self.samples.currentData(), gutter=self.gutter.value())

    def set_options(self, o: Options) -> None:
        self.faces.setValue(int(o.faces))
        for combo, value, fmt in ((self.method, o.method, "{}"), (self.res, o.res, "{} px"),
                                  (self.samples, o.samples, "{} per texel")):
            idx = combo.findData(value)
            if idx < 0:  # a value from the command line or the settings that the list lacks
                combo.addItem(fmt.format(value), value)
                idx = combo.count() - 1
            combo.setCurrentIndex(idx)
        self.gutter.setValue(int(o.gutter))

    def set_running(self, running: bool) -> None:
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)

    def show_progress(self, stage: str, fraction: float, message: str) -> None:
        self.bar.setValue(int(1000 * max(0.0, min(1.0, fraction))))
        self.stage.setText(f"{stage}: {message}" if message else stage)


class _RegistryPanel(QGroupBox):
    """A drop-down list of a registry's entries and the current entry's knobs."""

    changed = Signal()

    def __init__(self, title: str, registry: dict, parent=None):
        super().__init__(title, parent)
        self.registry = registry
        self.combo = QComboBox()
        for key, entry in registry.items():
            self.combo.addItem(entry.label, key)
        self.forms = {}
        self.lay = QVBoxLayout(self)
        self.lay.addWidget(self.combo)
        for key, entry in registry.items():
            form = KnobForm(entry.knobs)
            form.changed.connect(self.changed)
            form.setVisible(False)
            self.forms[key] = form
            self.lay.addWidget(form)
        self.note = QLabel("")
        self.note.setWordWrap(True)
        self.note.setStyleSheet("color: #555")
        self.lay.addWidget(self.note)
        self.combo.currentIndexChanged.connect(self._switched)
        self._switched()

    def _switched(self, *_):
        for key, form in self.forms.items():
            form.setVisible(key == self.key())
        self.changed.emit()

    def key(self) -> str:
        return self.combo.currentData()

    def entry(self):
        return self.registry[self.key()]

    def knobs(self) -> dict:
        return self.forms[self.key()].values()

    def select(self, key: str) -> None:
        idx = self.combo.findData(key)
        if idx < 0:
            raise KeyError(key)
        self.combo.setCurrentIndex(idx)

    def all_knobs(self) -> dict:
        return {key: form.values() for key, form in self.forms.items()}

    def set_all_knobs(self, values: dict) -> None:
        for key, v in values.items():
            if key in self.forms and isinstance(v, dict):
                self.forms[key].set_values(v)


class ShadingPanel(_RegistryPanel):
    """The LOD + maps view's material (registry ``MATERIALS``)."""

    def __init__(self, parent=None):
        super().__init__("Shading (LOD + maps view)", MATERIALS, parent)


class ShadowsPanel(_RegistryPanel):
    """Shadow technique (registry ``SHADOW_TECHNIQUES``), light direction, depth inset."""

    light_moved = Signal()

    def __init__(self, parent=None):
        super().__init__("Shadows and light", SHADOW_TECHNIQUES, parent)
        self.azimuth = KnobSlider(Knob("azimuth", "light azimuth", *VIEWER.light_azimuth))
        self.elevation = KnobSlider(Knob("elevation", "light elevation", *VIEWER.light_elevation))
        self.show_depth = QCheckBox("show shadow map (depth from the light)")
        form = QFormLayout()
        form.addRow("light azimuth", self.azimuth)
        form.addRow("light elevation", self.elevation)
        self.lay.insertLayout(self.lay.count() - 1, form)
        self.lay.insertWidget(self.lay.count() - 1, self.show_depth)
        self._delay = QTimer(self)
        self._delay.setSingleShot(True)
        self._delay.setInterval(VIEWER.slider_delay_ms)
        self._delay.timeout.connect(self.light_moved)
        self.azimuth.valueChanged.connect(self._delay.start)
        self.elevation.valueChanged.connect(self._delay.start)

    def light_angles(self) -> tuple[float, float]:
        return float(self.azimuth.value()), float(self.elevation.value())
