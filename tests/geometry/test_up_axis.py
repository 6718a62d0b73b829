"""``geometry.up_axis``: the up axis from the file's conventions, from the model's base,
from the user; and the framing that follows it."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from data_gen import bunny_path
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.up_axis import axis_frame, base_scores, detect_up, up_from_file, up_from_shape
from meshlab_vis.io.read import load_mesh
from meshlab_vis.render.scene import framing

#: Rotations that stand a +Y-up model on each axis (its +y goes to that axis), turning
#: the Y-up view frame into ``axis_frame``'s.
Y_TO = {
    "y": np.eye(3),
    "z": np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),  # y -> z, z -> -y
    "x": np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]]),   # y -> x, z -> y, x -> z
}


def _box(lo, hi):
    box = trimesh.creation.box(bounds=np.array([lo, hi], dtype=float))
    return np.asarray(box.vertices, dtype=float), np.asarray(box.faces, dtype=np.int64)


def t_pose(axis: str = "z"):
    """A figure in a T pose (y up, then stood on ``axis``): cylinder legs with flat soles,
    an ellipsoid body and head, capsule arms far wider than the body: no flat back or
    plinth, only the soles face down."""
    parts = []
    for x in (-0.12, 0.12):  # legs, 0.9 tall, standing on y = 0
        leg = trimesh.creation.cylinder(radius=0.07, height=0.9, sections=24)
        leg.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
        leg.apply_translation([x, 0.45, 0.0])
        parts.append(leg)
    body = trimesh.creation.icosphere(subdivisions=3)
    body.apply_scale([0.25, 0.35, 0.13])
    body.apply_translation([0.0, 1.2, 0.0])
    arms = trimesh.creation.capsule(height=1.7, radius=0.05, count=[16, 16])
    arms.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    arms.apply_translation([0.0, 1.4, 0.0])
    head = trimesh.creation.icosphere(subdivisions=2)
    head.apply_scale(0.11)
    head.apply_translation([0.0, 1.68, 0.0])
    mesh = trimesh.util.concatenate(parts + [body, arms, head])
    return np.asarray(mesh.vertices, dtype=float) @ Y_TO[axis].T, np.asarray(mesh.faces, dtype=np.int64)


@pytest.fixture(scope="module")
def bunny():
    return load_mesh(bunny_path())


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_the_bunny_s_base_gives_its_up_axis_however_it_is_turned(bunny, axis):
    V = bunny.V @ Y_TO[axis].T
    found = up_from_shape(V, bunny.F)
    assert found is not None and found.axis == axis
    assert f"-{axis}" in found.reason


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_a_t_pose_figure_stands_on_its_soles(axis):
    V, F = t_pose(axis)
    scores = base_scores(V, F)
    k = "xyz".index(axis)
    assert scores[k] == scores.max() > 0
    assert up_from_shape(V, F).axis == axis


def test_no_clear_base_falls_back_to_y():
    V, F = _box([0, 0, 0], [1, 1, 1])  # a cube: three equal bases
    assert up_from_shape(V, F) is None
    found = detect_up(None, V, F)
    assert found.axis == "y" and "default" in found.reason


def test_file_conventions(tmp_path, bunny):
    stl = tmp_path / "part.stl"
    assert up_from_file(stl).axis == "z" and "STL" in up_from_file(stl).reason
    for name in ("asset.glb", "asset.gltf", "model.obj"):
        assert up_from_file(tmp_path / name).axis == "y"
    blender = tmp_path / "scan.ply"
    blender.write_bytes(b"ply\nformat ascii 1.0\ncomment Created in Blender version 4.1\nelement vertex 0\nend_header\n")
    assert up_from_file(blender).axis == "z"
    plain = tmp_path / "plain.ply"
    plain.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 0\nend_header\n")
    assert up_from_file(plain) is None and up_from_file(tmp_path / "missing.ply") is None
    # The convention comes before the shape: a Y-up bunny saved as STL is taken as Z-up.
    assert detect_up(stl, bunny.V, bunny.F).axis == "z"
    # A PLY without a generator is judged by its shape.
    assert detect_up(plain, bunny.V @ Y_TO["z"].T, bunny.F).axis == "z"


def test_given_axis_wins_and_bad_ones_are_refused(bunny):
    found = detect_up(bunny_path(), bunny.V, bunny.F, given="x")
    assert found.axis == "x" and "--up" in found.reason
    with pytest.raises(OptionError, match="use x, y or z"):
        detect_up(None, bunny.V, bunny.F, given="up")
    with pytest.raises(OptionError):
        axis_frame("-z")


@pytest.mark.parametrize("axis", ["x", "z"])
def test_a_turned_model_is_framed_as_the_upright_one_turned(bunny, axis):
    """The same model stood on another axis gets the same view: camera and light turned
    with it (so a Z-up model is seen from the side and above, not from below)."""
    R = Y_TO[axis]
    cam_y, light_y = framing(bunny.V, up="y")
    cam, light = framing(bunny.V @ R.T, up=axis)
    for a, b in ((cam.position, cam_y.position), (cam.focal_point, cam_y.focal_point),
                 (cam.view_up, cam_y.view_up), (light.position, light_y.position)):
        np.testing.assert_allclose(a, R @ np.asarray(b), atol=1e-9)


def test_frames_are_right_handed():
    for axis in "xyz":
        right, up, front = axis_frame(axis)
        np.testing.assert_allclose(np.cross(right, up), front)
        assert up["xyz".index(axis)] == 1.0
