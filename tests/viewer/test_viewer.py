"""The desktop viewer under a real X display (Xvfb): open, run, switch every technique
and shadow mode, cancel, bad files, the scripted screenshot.

These tests need a display. Without one they fail (never skip): run them with
``make test`` or ``xvfb-run -a -s "-screen 0 1920x1080x24" python -m pytest tests/test_viewer.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from data_gen import bunny_path

pytestmark = pytest.mark.qt

#: Mean absolute RGB difference (0..255) above which two renders count as different.
CHANGED = 0.05
SMALL = dict(faces=200, res=64, samples=1)


@pytest.fixture(scope="session", autouse=True)
def needs_display():
    # Session scope: it must run before pytest-qt's session-wide QApplication, which
    # aborts the whole process when there is no display.
    if not os.environ.get("DISPLAY"):
        pytest.fail("the viewer tests need an X display and DISPLAY is not set: run them under Xvfb, "
                    "e.g. `make test` or `xvfb-run -a -s \"-screen 0 1920x1080x24\" "
                    ".venv/bin/python -m pytest tests/test_viewer.py`")
    if os.environ.get("QT_QPA_PLATFORM", "").startswith("offscreen"):
        pytest.fail("QT_QPA_PLATFORM=offscreen gives Qt no OpenGL context: unset it and use Xvfb")


def _window(qtbot, tmp_path, disk_cache=None):
    """A shown window with its settings in ``tmp_path`` and the small pipeline options."""
    from PySide6.QtCore import QSettings

    from meshlab_vis.pipeline.options import Options
    from meshlab_vis.viewer.window import MainWindow

    win = MainWindow(settings=QSettings(str(tmp_path / "viewer.ini"), QSettings.IniFormat), quiet_errors=True,
                     disk_cache=disk_cache)
    win.resize(1200, 520)
    win.pipeline.set_options(Options(**SMALL))
    qtbot.addWidget(win)
    win.show()
    qtbot.waitExposed(win)
    return win


@pytest.fixture
def window(qtbot, tmp_path):
    win = _window(qtbot, tmp_path)
    yield win
    win.close()


def _open(qtbot, win, path, timeout=60_000):
    with qtbot.waitSignal(win.loaded, timeout=timeout):
        assert win.open_path(path)


def _run(qtbot, win, timeout=120_000):
    with qtbot.waitSignal(win.lod_ready, timeout=timeout):
        assert win.run_pipeline()


def _images(win, keys=("high", "low", "mapped")) -> dict:
    out = {}
    for key in keys:
        view = win.row.views[key]
        view.render()
        out[key] = view.image().astype(np.int16)
    return out


def _not_blank(img) -> bool:
    return img.std() > 5 and (img < 200).any(axis=2).mean() > 0.02


def test_open_run_switch_every_technique_and_shadow_mode(qtbot, window):
    from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES

    win = window
    _open(qtbot, win, bunny_path())
    assert win.high.n_faces == 56172
    assert "56,172 triangles" in win.row.views["high"].info.text()
    _run(qtbot, win)
    assert win.lod.low.n_faces <= SMALL["faces"] and win.cache.ran[-1] == "bake"
    assert f"{win.lod.low.n_faces:,} triangles" in win.row.views["mapped"].info.text()
    assert "ms" in win.row.views["low"].info.text()
    # The maps are drawn when their tab is shown.
    assert win.maps.labels["normal"].pixmap().isNull()
    win.tabs.setCurrentWidget(win.maps)
    assert win.maps.labels["normal"].pixmap() is not None and not win.maps.labels["normal"].pixmap().isNull()
    win.tabs.setCurrentIndex(0)
    imgs = _images(win)
    assert all(_not_blank(im) for im in imgs.values())

    # Every material changes the LOD + maps view.
    win.shadows.select("none")
    previous = _images(win, ("mapped",))["mapped"]
    for key in list(MATERIALS)[1:] + list(MATERIALS)[:1]:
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
    assert win.errors == []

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
    assert win.errors == []


def test_slider_reruns_only_the_stages_downstream(qtbot, window):
    from meshlab_vis.pipeline.options import Options

    win = window
    _open(qtbot, win, bunny_path())
    _run(qtbot, win)
    assert win.cache.ran == ["simplify", "hausdorff", "atlas", "tangents", "bake"]
    win.pipeline.set_options(Options(**{**SMALL, "samples": 4}))
    _run(qtbot, win)
    assert win.cache.ran == ["bake"]
    win.pipeline.set_options(Options(**{**SMALL, "samples": 4, "res": 128}))
    _run(qtbot, win)
    assert win.cache.ran == ["atlas", "tangents", "bake"]
    win.pipeline.set_options(Options(**SMALL))
    _run(qtbot, win)
    assert win.cache.ran == []


def test_cancel_a_run(qtbot, window):
    from meshlab_vis.pipeline.options import Options

    win = window
    _open(qtbot, win, bunny_path())
    win.pipeline.set_options(Options(faces=300, res=1024, samples=16))

    def cancel_in_bake(stage, fraction, message):
        if stage == "bake" and win.job is not None:
            win.cancel_job()

    win.pipeline.bar.valueChanged.connect(lambda *_: None)
    with qtbot.waitSignal(win.job_cancelled, timeout=120_000):
        assert win.run_pipeline()
        win.job.progressed.connect(cancel_in_bake)
    qtbot.waitUntil(lambda: win.job is None, timeout=30_000)
    assert win.lod is None and win.pipeline.run_button.isEnabled()
    assert "cancelled" in win.statusBar().currentMessage()
    # The window still works: a smaller run goes through (the cached stages are reused).
    win.pipeline.set_options(Options(faces=300, res=64, samples=1))
    _run(qtbot, win)
    assert win.lod is not None


def test_bad_file_shows_error_and_window_stays_usable(qtbot, window, tmp_path):
    win = window
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with qtbot.waitSignal(win.job_failed, timeout=30_000) as blocker:
        assert win.open_path(bad)
    message = blocker.args[0]
    assert "broken.obj" in message or "face" in message
    assert win.errors and "error" in win.statusBar().currentMessage()
    assert win.isVisible() and win.high is None
    with qtbot.waitSignal(win.job_failed, timeout=30_000):
        win.open_path(tmp_path / "missing.ply")
    assert "no such file" in win.errors[-1]
    win.run_pipeline()  # nothing loaded: an error, not a crash
    assert "open a mesh first" in win.errors[-1]
    _open(qtbot, win, bunny_path())
    assert win.high is not None and str(bunny_path()) in win.recent_files()


def test_screenshot_command_writes_the_window(tmp_path):
    import imageio.v3 as iio

    out = tmp_path / "shot.png"
    cmd = [sys.executable, "-m", "meshlab_vis.cli", "view", str(bunny_path()), "--screenshot", str(out),
           "--faces", "200", "--res", "64", "--technique", "normal_map", "--shadows", "pcf", "--size", "1200x520"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    img = iio.imread(out)[..., :3].astype(np.int16)
    assert img.shape[0] >= 480 and img.shape[1] >= 1100
    # The three views share the right part of the window: each third must show the model.
    h, w, _ = img.shape
    views = img[int(0.2 * h):int(0.9 * h), int(0.3 * w):]
    thirds = np.array_split(views, 3, axis=1)
    for third in thirds:
        assert _not_blank(third)


def test_missing_display_is_an_error_with_advice(monkeypatch):
    from meshlab_vis.cli import main

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", "--screenshot", "x.png"]) == 2


def test_linked_camera_redraws_lod_views_at_once_and_the_original_later(qtbot, window, monkeypatch):
    from meshlab_vis.defaults import VIEWER
    from meshlab_vis.viewer import views as views_module

    # The bunny is cheap enough to redraw at once: count it as expensive, as the default
    # model would be.
    monkeypatch.setattr(views_module, "CHEAP_TRIANGLES", 10_000)
    win = window
    _open(qtbot, win, bunny_path())
    _run(qtbot, win)
    win.shadows.select("shadow_map")
    views = win.row.views
    before = {k: v.frames for k, v in views.items()}
    bakes = {k: v.live.technique.bakes for k, v in views.items()}
    for _ in range(3):  # a drag in the LOD view
        views["low"].renderer.GetActiveCamera().Azimuth(5.0)
        views["low"].render()
    assert views["mapped"].frames - before["mapped"] == 3
    assert views["high"].frames == before["high"]  # not while the camera moves
    qtbot.waitUntil(lambda: views["high"].frames > before["high"], timeout=VIEWER.linked_redraw_ms + 5000)
    # Only the camera moved: every shadow map was baked once, on the first frame.
    assert {k: v.live.technique.bakes for k, v in views.items()} == bakes
    assert win.errors == []


def test_save_comparison_report(qtbot, window, tmp_path):
    import json

    from meshlab_vis.report.demo import DEMO_FILES

    win = window
    win.save_report(tmp_path / "early")  # nothing to compare yet: an error, no files
    assert "run the pipeline first" in win.errors[-1] and not (tmp_path / "early").exists()
    win.errors.clear()
    _open(qtbot, win, bunny_path())
    _run(qtbot, win)
    out = tmp_path / "report"
    with qtbot.waitSignal(win.report_saved, timeout=120_000) as blocker:
        assert win.save_report(out)
    assert blocker.args[0] == out
    for name in DEMO_FILES:
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("flip", "ssim"):
        assert set(metrics[key]) == {"low", "mapped"} and all(0.0 <= v <= 1.0 for v in metrics[key].values())
    assert metrics["low_faces"] == win.lod.low.n_faces and metrics["high_faces"] == 56172
    assert "render high" in metrics["timings_s"] and "compare" in metrics["timings_s"]
    assert win.errors == []


def test_disk_cache_round_trips_and_forgets_what_it_cannot_read(tmp_path):
    from meshlab_vis.mesh import as_mesh
    from meshlab_vis.pipeline.disk_cache import DiskCache

    cache = DiskCache(tmp_path / "cache", keep=2)
    mesh = as_mesh(np.eye(3), np.array([[0, 1, 2]]), N=np.eye(3))
    assert cache.get_mesh(("a", 1, 2)) is None
    cache.put_mesh(("a", 1, 2), mesh)
    back = cache.get_mesh(("a", 1, 2))
    assert np.array_equal(back.V, mesh.V) and np.array_equal(back.F, mesh.F) and np.array_equal(back.N, mesh.N)
    assert not back.V.flags.writeable  # memory-mapped, read only
    assert cache.get_mesh(("a", 1, 3)) is None  # another file version

    assert not cache.has("bake", ("k", 1)) and cache.get("bake", ("k", 1)) is None
    cache.put("bake", ("k", 1), {"x": np.arange(4)})
    assert cache.has("bake", ("k", 1)) and np.array_equal(cache.get("bake", ("k", 1))["x"], np.arange(4))
    # A truncated entry is missing (and removed), not an error.
    entry = next((tmp_path / "cache").glob("bake-*.pkl"))
    entry.write_bytes(entry.read_bytes()[:10])
    assert cache.get("bake", ("k", 1)) is None and not entry.exists()
    # At most ``keep`` entries per kind, the least recently used go first.
    for i in range(4):
        cache.put("atlas", ("k", i), i)
    assert len(list((tmp_path / "cache").glob("atlas-*.pkl"))) == 2
    assert cache.get("atlas", ("k", 3)) == 3 and cache.get("atlas", ("k", 0)) is None


def test_restart_draws_the_lod_from_the_disk_cache_without_running_a_stage(qtbot, tmp_path):
    from meshlab_vis.pipeline.disk_cache import DiskCache
    from meshlab_vis.pipeline.stages import LOD_STAGES

    def start():
        return _window(qtbot, tmp_path, DiskCache(tmp_path / "cache"))

    first = start()
    _open(qtbot, first, bunny_path())
    _run(qtbot, first)
    assert first.cache.ran == list(LOD_STAGES) and first.cache.loaded == []
    before = _images(first, ("low", "mapped"))
    first.close()

    again = start()
    with qtbot.waitSignal(again.lod_ready, timeout=60_000):  # no Run: every stage is on disk
        assert again.open_path(bunny_path())
    assert again.cache.ran == [] and again.cache.loaded == list(LOD_STAGES)
    assert not again.high.V.flags.writeable  # the model came from the disk cache too
    assert again.high.n_faces == 56172 and again.lod.low.n_faces == first.lod.low.n_faces
    after = _images(again, ("low", "mapped"))
    for key in ("low", "mapped"):
        assert np.abs(after[key] - before[key]).mean() < CHANGED, key
    assert again.errors == []


def test_each_view_is_lit_by_its_technique_s_lights_only(qtbot, window):
    win = window
    _open(qtbot, win, bunny_path())
    _run(qtbot, win)
    win.shadows.forms["area_light"].set_values({"samples": 3, "resolution": 256})
    for key, lights in (("none", 1), ("pcss", 1), ("area_light", 3), ("none", 1)):
        win.shadows.select(key)
        for view in win.row.views.values():
            assert view.renderer.GetLights().GetNumberOfItems() == lights, (key, view.key)
    assert win.errors == []
