"""What a model opens with in the viewer window: its LOD made at once (progress shown,
cancellable), its maps shown in the LOD + maps view, the whole model framed in views of
any shape, and the camera and ground on the model's up axis."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from data_gen import bunny_path
from meshlab_vis.defaults import FRAMING
from meshlab_vis.io.read import load_mesh
from meshlab_vis.render.scene import box_corners

pytestmark = pytest.mark.qt


def corner_reach(win) -> float:
    """How far out the model's bounding-box corners land in the views, through each shown
    view's own VTK camera and shape: the largest |x| or |y| in normalized device
    coordinates (1 = the edge)."""
    corners = box_corners(win.controller.high_bounds)
    reach = 0.0
    for view in win.row.views.values():
        if not view.isVisible():
            continue
        w, h = view.canvas.width(), view.canvas.height()
        m = view.renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(w / h, -1.0, 1.0)
        M = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        p = np.c_[corners, np.ones(8)] @ M.T
        reach = max(reach, float(np.abs(p[:, :2] / p[:, 3:]).max()))
    return reach


def test_opening_runs_the_pipeline_shows_the_maps_and_frames_the_model(qtbot, wait_for, window):
    win, c = window, window.controller
    stages = []
    c.job_progressed.connect(lambda stage, fraction, message: stages.append(stage))
    wait_for(win.lod_ready, lambda: c.open_path(bunny_path()), 120_000)  # no Run pressed
    assert {"load", "simplify", "bake"} <= set(stages)
    assert win.pipeline.bar.value() == 1000 and c.lod is not None
    assert win.shading.key() == "normal_map"
    assert c.up.axis == "y" and "OBJ" in c.up.reason
    # Tall narrow views (three side by side in 1200 px): every corner inside, with the margin.
    limit = 1.0 - 2.0 * FRAMING.margin
    assert win.row.aspect() < 1.0
    assert limit - 0.02 < corner_reach(win) <= limit + 1e-6
    # Fewer, wider views: the camera the window set follows their shape.
    win.view_count.setCurrentIndex(win.view_count.findData(1))
    qtbot.waitUntil(lambda: win.row.aspect() > 1.2, timeout=5000)
    qtbot.waitUntil(lambda: abs(corner_reach(win) - limit) < 0.02, timeout=5000)
    assert corner_reach(win) <= limit + 1e-6
    # A camera the user moved is left alone.
    win.row.camera.Zoom(2.0)
    moved = win.row.camera_state()
    win.view_count.setCurrentIndex(win.view_count.findData(3))
    qtbot.wait(200)
    assert win.row.camera_state() == moved
    win.frame_model()  # View > Frame the model
    assert corner_reach(win) <= limit + 1e-6
    assert c.errors == []


def test_a_picked_technique_stays_for_the_next_model(wait_for, window):
    win, c = window, window.controller
    win.choose_technique("phong")
    wait_for(win.lod_ready, lambda: c.open_path(bunny_path()), 120_000)
    assert win.shading.key() == "phong"


def test_a_z_up_model_stands_on_z_and_the_user_can_restand_it(wait_for, window, tmp_path):
    win, c = window, window.controller
    bunny = load_mesh(bunny_path())
    z_up = tmp_path / "bunny_z.ply"  # PLY: no convention, the base decides
    trimesh.Trimesh(bunny.V @ np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]).T, bunny.F,
                    process=False).export(z_up)
    wait_for(win.loaded, lambda: c.open_path(z_up), 60_000)
    assert c.up.axis == "z"
    assert np.allclose(win.row.camera.GetViewUp(), (0, 0, 1), atol=1e-6)
    assert np.allclose(c.ground.N[0], (0, 0, 1)) and c.ground.V[:, 2].max() < c.high_bounds[0, 2]
    # The camera is above the ground: the model is seen from above its base, not below.
    assert win.row.camera.GetPosition()[2] > c.high_bounds[0, 2]
    # The key light's cone covers the ground (the framed views show all of it lit).
    _, light = win._light()
    to_ground = c.ground.V - np.asarray(light.position)
    axis = np.subtract(light.focal_point, light.position)
    angles = np.degrees(np.arccos(to_ground @ axis / (np.linalg.norm(to_ground, axis=1) * np.linalg.norm(axis))))
    assert angles.max() < light.cone_angle
    win.up_combo.setCurrentIndex(win.up_combo.findData("y"))
    assert c.up.axis == "y" and np.allclose(win.row.camera.GetViewUp(), (0, 1, 0), atol=1e-6)
    assert np.allclose(c.ground.N[0], (0, 1, 0))
    c.cancel_job()
