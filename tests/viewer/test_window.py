"""The viewer window under a real X display (Xvfb): open (which runs the pipeline), switch
every technique and shadow mode, the panels' and the status bar's answers to the
controller's jobs, cancel, bad files, the restart from the disk cache, the default
technique, the framing and the up axis."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen import bunny_path
from meshlab_vis.pipeline.options import Options

pytestmark = pytest.mark.qt

#: Mean absolute RGB difference (0..255) above which two renders count as different.
CHANGED = 0.05


def _open(wait_for, win, path):
    wait_for(win.loaded, lambda: win.controller.open_path(path), 60_000)


def _open_and_run(wait_for, win, path):
    """Open ``path``: the window runs the pipeline at once; wait for its LOD."""
    wait_for(win.lod_ready, lambda: win.controller.open_path(path), 120_000)


def _run(wait_for, win):
    wait_for(win.lod_ready, win.run_pipeline)


def _images(win, keys=("high", "low", "mapped")) -> dict:
    out = {}
    for key in keys:
        view = win.row.views[key]
        view.render()
        out[key] = view.image().astype(np.int16)
    return out


def _not_blank(img) -> bool:
    return img.std() > 5 and (img < 200).any(axis=2).mean() > 0.02


def test_open_run_switch_every_technique_and_shadow_mode(qtbot, wait_for, window):
    from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES, default_material

    win, c = window, window.controller
    _open_and_run(wait_for, win, bunny_path())
    assert c.high.n_faces == 56172
    assert "56,172 triangles" in win.row.views["high"].info.text()
    assert win.windowTitle().endswith(bunny_path().name)
    assert c.lod.low.n_faces <= 200 and c.cache.ran[-1] == "bake"
    assert f"{c.lod.low.n_faces:,} triangles" in win.row.views["mapped"].info.text()
    assert "ms" in win.row.views["low"].info.text()
    assert win.pipeline.stage.text() == "done: ran simplify, hausdorff, atlas, tangents, bake"
    assert win.pipeline.bar.value() == 1000 and win.pipeline.run_button.isEnabled()
    # The maps are drawn when their tab is shown.
    assert win.maps.labels["normal"].pixmap().isNull()
    win.tabs.setCurrentWidget(win.maps)
    assert win.maps.labels["normal"].pixmap() is not None and not win.maps.labels["normal"].pixmap().isNull()
    assert f"{c.lod.atlas.n_charts} charts" in win.maps.summary.text()
    win.tabs.setCurrentIndex(0)
    imgs = _images(win)
    assert all(_not_blank(im) for im in imgs.values())

    # The LOD + maps view opened on the model's maps.
    assert win.shading.key() == default_material(c.high) == "normal_map"
    # Every material changes the LOD + maps view.
    win.shadows.select("none")
    previous = _images(win, ("mapped",))["mapped"]
    keys = list(MATERIALS)
    start = keys.index(win.shading.key()) + 1
    for key in keys[start:] + keys[:start]:
        win.shading.select(key)
        now = _images(win, ("mapped",))["mapped"]
        assert _not_blank(now), key
        assert np.abs(now - previous).mean() > CHANGED, f"material {key} did not change the image"
        previous = now

    # Every shadow mode renders in every view and changes it.
    win.shading.select("normal_map")
    win.shadows.forms["area_light"].set_values({"samples": 2, "resolution": 256})
    previous = _images(win)
    for key in list(SHADOW_TECHNIQUES)[1:] + ["none"]:
        win.shadows.select(key)
        now = _images(win)
        for view, img in now.items():
            assert _not_blank(img), (key, view)
            assert np.abs(img - previous[view]).mean() > CHANGED, f"shadows {key} did not change the {view} view"
        previous = now
    assert c.errors == []

    # A shadow-map knob and the light sliders re-render with the new values.
    win.shadows.select("pcf")
    before = _images(win, ("low",))["low"]
    win.shadows.elevation.set_value(25)
    with qtbot.waitSignal(win.shadows.light_moved, timeout=5000):
        pass
    after = _images(win, ("low",))["low"]
    assert np.abs(after - before).mean() > CHANGED
    win.shadows.show_depth.setChecked(True)
    assert not win.depth_inset.pixmap().isNull()
    win.shadows.select("shadow_volume")
    assert "stencil" in win.depth_inset.text()
    assert c.errors == []


def test_cancel_a_run(qtbot, wait_for, window):
    win, c = window, window.controller
    win.pipeline.set_options(Options(faces=300, res=1024, samples=16))

    def cancel_in_bake(stage, fraction, message):
        if stage == "bake" and c.job is not None:
            assert not win.pipeline.run_button.isEnabled() and win.pipeline.cancel_button.isEnabled()
            win.pipeline.cancel_button.click()

    c.job_progressed.connect(cancel_in_bake)
    with qtbot.waitSignal(c.job_cancelled, timeout=120_000):
        assert c.open_path(bunny_path())  # the run it starts is cancelled in its bake
    qtbot.waitUntil(lambda: c.job is None, timeout=30_000)
    assert c.lod is None and win.pipeline.run_button.isEnabled() and not win.pipeline.cancel_button.isEnabled()
    assert "cancelled" in win.statusBar().currentMessage() and win.pipeline.stage.text() == "cancelled"
    # The window still works: a smaller run goes through (the cached stages are reused).
    c.job_progressed.disconnect(cancel_in_bake)
    win.pipeline.set_options(Options(faces=300, res=64, samples=1))
    _run(wait_for, win)
    assert c.lod is not None


def test_bad_file_shows_error_and_window_stays_usable(wait_for, window, tmp_path):
    win, c = window, window.controller
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    (message,) = wait_for(c.job_failed, lambda: c.open_path(bad), 30_000)
    assert "broken.obj" in message or "face" in message
    assert c.errors == [message] and win.statusBar().currentMessage() == f"error: {message}"
    assert win.isVisible() and c.high is None
    wait_for(c.job_failed, lambda: c.open_path(tmp_path / "missing.ply"), 30_000)
    assert "no such file" in c.errors[-1]
    assert not win.run_pipeline()  # nothing loaded: an error, not a crash
    assert "open a mesh first" in c.errors[-1] and "open a mesh first" in win.statusBar().currentMessage()
    assert not win.save_report(tmp_path / "report")  # nothing to compare either
    assert "run the pipeline first" in win.statusBar().currentMessage() and not (tmp_path / "report").exists()
    _open(wait_for, win, bunny_path())
    assert c.high is not None and win.recent_files() == [str(bunny_path())]


def test_restart_draws_the_lod_from_the_disk_cache_without_running_a_stage(wait_for, make_window, tmp_path):
    from meshlab_vis.pipeline.disk_cache import DiskCache
    from meshlab_vis.pipeline.stages import LOD_STAGES

    def start():
        return make_window(DiskCache(tmp_path / "cache"))

    first = start()
    _open_and_run(wait_for, first, bunny_path())
    assert first.controller.cache.ran == list(LOD_STAGES) and first.controller.cache.loaded == []
    before = _images(first, ("low", "mapped"))
    first.close()

    again = start()
    c = again.controller
    # No Run: every stage is on disk.
    wait_for(again.lod_ready, lambda: c.open_path(bunny_path()), 60_000)
    assert c.cache.ran == [] and c.cache.loaded == list(LOD_STAGES)
    assert not c.high.V.flags.writeable  # the model came from the disk cache too
    assert c.high.n_faces == 56172 and c.lod.low.n_faces == first.controller.lod.low.n_faces
    assert again.pipeline.stage.text() == "done: ran nothing (cached); read from disk: " + ", ".join(LOD_STAGES)
    after = _images(again, ("low", "mapped"))
    for key in ("low", "mapped"):
        assert np.abs(after[key] - before[key]).mean() < CHANGED, key
    assert c.errors == []
    again.close()


def test_each_view_is_lit_by_its_technique_s_lights_only(wait_for, window):
    win = window
    _open_and_run(wait_for, win, bunny_path())
    win.shadows.forms["area_light"].set_values({"samples": 3, "resolution": 256})
    for key, lights in (("none", 1), ("pcss", 1), ("area_light", 3), ("none", 1)):
        win.shadows.select(key)
        for view in win.row.views.values():
            assert view.renderer.GetLights().GetNumberOfItems() == lights, (key, view.key)
    assert win.controller.errors == []


def test_settings_are_restored_by_the_next_window(make_window):
    first = make_window()
    first.pipeline.set_options(Options(faces=321, method="lscm", res=128, samples=4, gutter=3))
    first.shading.select("phong")
    first.shadows.select("pcss")
    first.shadows.forms["pcss"].set_values({"light_size": 7.5})
    first.view_count.setCurrentIndex(first.view_count.findData(2))
    first.close()  # saves the settings
    stored = first.settings
    assert (int(stored.value("faces")), stored.value("method"), int(stored.value("res"))) == (321, "lscm", 128)

    again = make_window()  # the same settings file; make_window then sets the small options
    # The shading technique is the model's default when one opens, not restored.
    assert again.shadows.key() == "pcss"
    assert again.shadows.knobs()["light_size"] == 7.5
    assert again.view_count.currentData() == 2
    assert [v.isVisibleTo(again) for v in again.row.views.values()] == [True, True, False]
    again.close()
