"""The side panels: the atlas methods listed, the pipeline options read and set, knob
sliders on their grid, delayed change signals, the registry panels."""

from __future__ import annotations

import pytest

from meshlab_vis.defaults import DEMO, VIEWER
from meshlab_vis.geometry.atlas import ATLAS_METHODS
from meshlab_vis.pipeline.options import Options
from meshlab_vis.viewer.panels import (
    DEFAULT_OPTIONS,
    KnobForm,
    KnobSlider,
    MethodCombo,
    PipelinePanel,
    ShadingPanel,
    ShadowsPanel,
)
from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES, Knob

pytestmark = pytest.mark.qt


def _items(combo) -> list:
    return [combo.itemData(i) for i in range(combo.count())]


def test_method_list_is_the_atlas_methods(qtbot):
    combo = MethodCombo()
    qtbot.addWidget(combo)
    assert _items(combo) == list(ATLAS_METHODS) and "pymeshlab-voronoi" in _items(combo)
    assert [combo.itemText(i) for i in range(combo.count())] == list(ATLAS_METHODS)
    assert combo.currentData() == "auto"


def test_pipeline_panel_starts_at_the_viewer_defaults_and_sets_any_options(qtbot):
    panel = PipelinePanel()
    qtbot.addWidget(panel)
    assert DEFAULT_OPTIONS == Options(faces=VIEWER.faces, res=VIEWER.res, samples=VIEWER.samples)
    assert panel.options() == Options(faces=VIEWER.faces, res=VIEWER.res, samples=VIEWER.samples,
                                      gutter=DEMO.gutter)
    assert (panel.faces.minimum(), panel.faces.maximum()) == VIEWER.faces_range
    assert (panel.gutter.minimum(), panel.gutter.maximum()) == VIEWER.gutter_range
    assert _items(panel.res) == list(VIEWER.map_resolutions)
    assert _items(panel.samples) == list(VIEWER.bake_samples)

    wanted = Options(faces=1234, method="slim", res=256, samples=9, gutter=6)
    panel.set_options(wanted)
    assert panel.options() == wanted
    # A value the list lacks (from the command line or old settings) is added to it.
    odd = Options(faces=300, method="harmonic", res=96, samples=25, gutter=2)
    panel.set_options(odd)
    assert panel.options() == odd
    assert panel.res.currentText() == "96 px" and panel.samples.currentText() == "25 per texel"
    panel.set_options(odd)
    assert panel.res.count() == len(VIEWER.map_resolutions) + 1  # added once


def test_pipeline_panel_buttons_and_progress(qtbot):
    panel = PipelinePanel()
    qtbot.addWidget(panel)
    assert panel.run_button.isEnabled() and not panel.cancel_button.isEnabled()
    panel.set_running(True)
    assert not panel.run_button.isEnabled() and panel.cancel_button.isEnabled()
    with qtbot.waitSignal(panel.cancel_requested, timeout=1000):
        panel.cancel_button.click()
    panel.set_running(False)
    with qtbot.waitSignal(panel.run_requested, timeout=1000):
        panel.run_button.click()
    for fraction, value in ((0.25, 250), (1.5, 1000), (-1.0, 0)):
        panel.show_progress("bake", fraction, "")
        assert panel.bar.value() == value
    assert panel.stage.text() == "bake"
    panel.show_progress("atlas", 0.5, "12 charts")
    assert panel.stage.text() == "atlas: 12 charts"


def test_knob_slider_snaps_to_its_grid(qtbot):
    slider = KnobSlider(Knob("size", "size", 5.0, 0.5, 25.0, 0.5))
    qtbot.addWidget(slider)
    assert slider.value() == 5.0 and slider.label.text() == "5"
    slider.set_value(7.3)  # the nearest step: 0.5 + 14 * 0.5
    assert slider.value() == 7.5 and slider.label.text() == "7.5"
    slider.set_value(100.0)  # past the end: the end
    assert slider.value() == 25.0
    whole = KnobSlider(Knob("samples", "samples", 4, 1, 24, 1))
    qtbot.addWidget(whole)
    whole.set_value(9.4)
    assert whole.value() == 9 and isinstance(whole.value(), int)


def test_knob_form_reads_sets_and_signals_once_per_drag(qtbot):
    knobs = (Knob("strength", "strength", 1.0, 0.0, 2.0, 0.05), Knob("kind", "kind", "b", choices=("a", "b")))
    form = KnobForm(knobs)
    qtbot.addWidget(form)
    assert form.values() == {"strength": 1.0, "kind": "b"}
    changed = []
    form.changed.connect(lambda: changed.append(True))
    form.set_values({"strength": 0.5, "kind": "a", "unknown": 3})  # setting is silent
    assert form.values() == {"strength": 0.5, "kind": "a"} and changed == []
    _, slider = form.widgets["strength"]
    with qtbot.waitSignal(form.changed, timeout=VIEWER.slider_delay_ms + 2000):
        for step in (12, 14, 16):  # a drag: three moves within the delay
            slider.slider.setValue(step)
    qtbot.wait(VIEWER.slider_delay_ms + 100)
    assert len(changed) == 1 and form.values()["strength"] == 0.8
    _, combo = form.widgets["kind"]
    combo.setCurrentIndex(1)  # a list applies at once
    assert len(changed) == 2


@pytest.mark.parametrize("panel_type, registry", [(ShadingPanel, MATERIALS), (ShadowsPanel, SHADOW_TECHNIQUES)])
def test_registry_panels_list_every_entry_with_its_knobs(qtbot, panel_type, registry):
    panel = panel_type()
    qtbot.addWidget(panel)
    assert _items(panel.combo) == list(registry) and panel.key() == list(registry)[0]
    for key in list(registry)[1:] + list(registry)[:1]:  # each a change
        entry = registry[key]
        with qtbot.waitSignal(panel.changed, timeout=1000):
            panel.select(key)
        assert panel.key() == key and panel.entry() is entry and panel.knobs() == entry.defaults()
        assert [k for k, form in panel.forms.items() if form.isVisibleTo(panel)] == [key]
    with pytest.raises(KeyError):
        panel.select("no such technique")
    values = panel.all_knobs()
    assert values == {key: entry.defaults() for key, entry in registry.items()}
    first = next(k for k, e in registry.items() if any(not knob.choices for knob in e.knobs))
    knob = next(k for k in registry[first].knobs if not k.choices)
    again = panel_type()
    qtbot.addWidget(again)
    again.set_all_knobs({first: {knob.key: knob.hi}, "no such technique": {"x": 1}})
    assert again.all_knobs()[first][knob.key] == knob.hi


def test_light_sliders_start_at_the_defaults_and_move_the_light_once(qtbot):
    panel = ShadowsPanel()
    qtbot.addWidget(panel)
    assert panel.light_angles() == (VIEWER.light_azimuth[0], VIEWER.light_elevation[0])
    lowest = VIEWER.light_elevation[1]
    panel.elevation.set_value(lowest - 10)  # below the range: its lowest
    assert panel.light_angles()[1] == lowest
    moved = []
    panel.light_moved.connect(lambda: moved.append(True))
    with qtbot.waitSignal(panel.light_moved, timeout=VIEWER.slider_delay_ms + 2000):
        panel.azimuth.slider.setValue(panel.azimuth.slider.value() + 10)
        panel.elevation.slider.setValue(panel.elevation.slider.value() + 10)
    qtbot.wait(VIEWER.slider_delay_ms + 100)
    assert len(moved) == 1
    assert panel.light_angles() == (VIEWER.light_azimuth[0] + 10, lowest + 10)
