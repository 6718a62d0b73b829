"""The Mesh's appearance fields: vertex colours, materials and per-face material index."""

import numpy as np
import pytest

from meshlab_vis import MeshError, as_material, as_mesh

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
F = np.array([[0, 1, 2], [1, 3, 2]])


def test_uint8_rgb_colours_become_float_rgba():
    mesh = as_mesh(V, F, colors=np.array([[255, 0, 0]] * 4, np.uint8))
    assert mesh.colors.dtype == np.float32 and mesh.colors.shape == (4, 4)
    np.testing.assert_allclose(mesh.colors[0], [1, 0, 0, 1])
    assert mesh.has_color and not mesh.has_texture


def test_uint16_colours_scale_by_their_range():
    mesh = as_mesh(V, F, colors=np.full((4, 4), 65535, np.uint16))
    np.testing.assert_allclose(mesh.colors, 1.0)


def test_material_texture_grey_becomes_rgba_and_needs_uv_to_count():
    mat = as_material("skin", (0.5, 0.5, 0.5), texture=np.full((2, 3), 7, np.uint8))
    assert mat.texture.shape == (2, 3, 4) and mat.texture[0, 0].tolist() == [7, 7, 7, 255]
    assert mat.base_color.tolist() == [0.5, 0.5, 0.5, 1.0]
    no_uv = as_mesh(V, F, materials=[mat])
    assert not no_uv.has_texture and no_uv.has_color  # grey base colour is colour
    with_uv = as_mesh(V, F, UV=V[:, :2], FUV=F, materials=[mat], face_material=[0, 0])
    assert with_uv.has_texture and with_uv.face_material.dtype == np.int32


def test_plain_white_material_is_not_colour():
    assert not as_mesh(V, F, materials=[as_material()]).has_color


def test_float_texture_is_quantized():
    mat = as_material(texture=np.ones((1, 1, 3)) * 0.5)
    assert mat.texture[0, 0].tolist() == [128, 128, 128, 255]


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"colors": np.ones((3, 3))}, "vertex colours must have shape"),
        ({"colors": np.full((4, 3), np.nan)}, "NaN"),
        ({"face_material": [0, 1]}, "outside 0..0"),
        ({"face_material": [0.0, 0.0]}, "integers"),
        ({"materials": ["red"]}, "Material objects"),
    ],
)
def test_bad_appearance_is_refused_by_name(kwargs, words):
    with pytest.raises(MeshError, match=words):
        as_mesh(V, F, **kwargs)


def test_replace_keeps_appearance():
    mesh = as_mesh(V, F, colors=np.ones((4, 3)), materials=[as_material("a")], face_material=[0, 0])
    again = mesh.replace(N=np.tile([0.0, 0.0, 1.0], (4, 1)))
    assert again.colors is not None and again.materials[0].name == "a"
    assert again.face_material.tolist() == [0, 0]
