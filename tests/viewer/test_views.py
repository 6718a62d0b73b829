"""Render views and their row: triangles and frame times shown, one shared camera, cheap
views redrawn at once and expensive ones once the camera rests, each shadow map baked
once while only the camera moves."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen.scenes import icosphere
from meshlab_vis.defaults import VIEWER
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.render.live_shadows import ground_plane
from meshlab_vis.render.materials import PhongMaterial
from meshlab_vis.render.scene import framing
from meshlab_vis.render.shadow_scene import SceneMesh
from meshlab_vis.render.shadows import ShadowMap
from meshlab_vis.viewer import views as views_module
from meshlab_vis.viewer.views import ViewRow

pytestmark = pytest.mark.qt

SPECS = (("high", "Original"), ("low", "LOD"), ("mapped", "LOD + maps"))


def _sphere(subdivisions):
    m = icosphere(subdivisions)
    return m.replace(N=vertex_normals(m.V, m.F))


@pytest.fixture
def row(qtbot):
    row = ViewRow(SPECS)
    row.resize(900, 320)
    qtbot.addWidget(row)
    row.show()
    qtbot.waitExposed(row)
    yield row
    for view in row.views.values():
        view.close_canvas()


def _show(row, meshes: dict, technique=ShadowMap):
    bounds = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    camera, key = framing(bounds)
    ground = ground_plane(bounds)
    for name, mesh in meshes.items():
        items = [(mesh, PhongMaterial(), SceneMesh("model", mesh)),
                 (ground, PhongMaterial(), SceneMesh("ground", ground, casts=False))]
        row.views[name].show_scene(items, technique(resolution=256), key.uniform_cone(), camera=camera)
    row.render_all()


def test_a_view_shows_its_triangles_and_frame_time_and_forgets_them(row):
    _show(row, {"low": _sphere(1)})
    view = row.views["low"]
    assert view.triangles == 80 and view.frames >= 1
    assert view.info.text().startswith("80 triangles | frame ") and "fps" in view.info.text()
    image = view.image()
    assert image.dtype == np.uint8 and image.shape == (view.canvas.height(), view.canvas.width(), 3)
    assert image.std() > 5  # the sphere and its shadow on white
    view.clear()
    assert view.triangles == 0 and view.info.text() == "no model"
    row.set_count(1)
    assert [v.isVisibleTo(row) for v in row.views.values()] == [True, False, False]


def test_linked_camera_redraws_cheap_views_at_once_and_the_expensive_one_later(qtbot, row, monkeypatch):
    assert views_module.CHEAP_TRIANGLES == VIEWER.cheap_triangles
    # A 5120-triangle sphere counts as expensive here, as the default model's original does.
    monkeypatch.setattr(views_module, "CHEAP_TRIANGLES", 1000)
    low = _sphere(1)
    _show(row, {"high": _sphere(4), "low": low, "mapped": low})
    views = row.views
    assert all(v.renderer.GetActiveCamera() is row.camera for v in views.values())
    before = {k: v.frames for k, v in views.items()}
    bakes = {k: v.live.technique.bakes for k, v in views.items()}
    for _ in range(3):  # a drag in the LOD view
        views["low"].renderer.GetActiveCamera().Azimuth(5.0)
        views["low"].render()
    assert views["mapped"].frames - before["mapped"] == 3
    assert views["high"].frames == before["high"]  # not while the camera moves
    qtbot.waitUntil(lambda: views["high"].frames > before["high"], timeout=VIEWER.linked_redraw_ms + 5000)
    assert views["high"].frames == before["high"] + 1  # once, when it rests
    # Only the camera moved: every shadow map was baked once, on the first frame.
    assert {k: v.live.technique.bakes for k, v in views.items()} == bakes
