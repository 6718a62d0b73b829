"""OBJ + MTL reading: polygons, negative indices, index 0, colours, materials, textures."""

import subprocess
import sys
import warnings

import numpy as np
import pytest
from PIL import Image

from meshlab_vis.errors import MeshError, MeshWarning
from meshlab_vis.io.mtl import map_file_name
from meshlab_vis.io.read import load_mesh

QUAD = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def write(path, text):
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def test_polygon_is_fan_triangulated_and_negative_indices_count_back(tmp_path):
    mesh = load_mesh(write(tmp_path / "p.obj", QUAD + "v 2 0.5 0\nf 1 2 5 3 4\nf -5 -4 -3\n"))
    assert mesh.F.tolist() == [[0, 1, 4], [0, 4, 2], [0, 2, 3], [0, 1, 2]]


def test_negative_index_is_relative_to_the_vertices_before_its_line(tmp_path):
    mesh = load_mesh(write(tmp_path / "r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                           "v 5 0 0\nv 5 1 0\nv 6 0 0\nf -3 -2 -1\n"))
    assert mesh.F.tolist() == [[0, 1, 2], [3, 4, 5]]


@pytest.mark.parametrize("face, line", [("f 0 1 2", 4), ("f 1/0 2/1 3/1", 5)])
def test_index_zero_is_refused_with_its_line(tmp_path, face, line):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + ("vt 0 0\n" if "/" in face else "") + face + "\n"
    with pytest.raises(MeshError, match=f"line {line}: .*index 0"):
        load_mesh(write(tmp_path / "z.obj", text))


def test_out_of_range_and_too_short_faces_name_their_line(tmp_path):
    with pytest.raises(MeshError, match="line 4: vertex index 4 refers to a vertex not defined"):
        load_mesh(write(tmp_path / "o.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"))
    with pytest.raises(MeshError, match="line 4: a face needs at least 3 corners"):
        load_mesh(write(tmp_path / "s.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"))


def test_bad_utf8_is_refused_with_its_line(tmp_path):
    with pytest.raises(MeshError, match="line 2 is not UTF-8"):
        load_mesh(write(tmp_path / "u.obj", b"v 0 0 0\n# caf\xe9\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))


def test_vertex_colours_rgb_and_0_255(tmp_path):
    mesh = load_mesh(write(tmp_path / "c.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n"))
    np.testing.assert_allclose(mesh.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 0.5, 1]])
    mesh = load_mesh(write(tmp_path / "b.obj", "v 0 0 0 255 0 0\nv 1 0 0\nv 0 1 0 0 0 51\nf 1 2 3\n"))
    np.testing.assert_allclose(mesh.colors, [[1, 0, 0, 1], [1, 1, 1, 1], [0, 0, 0.2, 1]], atol=1e-6)


def test_mixed_corner_forms_and_uv_per_corner(tmp_path):
    text = QUAD + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1//1 3//1 4//1\n"
    mesh = load_mesh(write(tmp_path / "m.obj", text))
    assert mesh.FUV[0].tolist() == [0, 1, 2]
    assert mesh.FUV[1].tolist() == [4, 4, 4] and mesh.UV[4].tolist() == [0, 0]  # no vt: (0, 0)


def _texture(path, rgb=(200, 100, 50)):
    Image.fromarray(np.tile(np.array(rgb, np.uint8), (4, 8, 1))).save(path)


def test_mtl_materials_with_spaces_options_and_face_material(tmp_path):
    (tmp_path / "tex dir").mkdir()
    _texture(tmp_path / "tex dir" / "my skin.png")
    write(tmp_path / "my lib.mtl",
          "# exporter comment\nnewmtl red\nKd 1 0 0\nd 0.5\n\n"
          "newmtl skin\nKd 0.8 0.8 0.8\nmap_Kd -s 1 1 1 -bm 0.5 tex dir/my skin.png\n")
    text = ("mtllib my lib.mtl\n" + QUAD + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "f 1 2 3\nusemtl skin\nf 1/1 3/3 4/4\nusemtl red\nf 1 2 4\nusemtl skin\nf 2 3 4\n")
    mesh = load_mesh(write(tmp_path / "m.obj", text))
    names = [m.name for m in mesh.materials]
    assert names == ["", "skin", "red"]  # faces before the first usemtl get a default material
    assert mesh.face_material.tolist() == [0, 1, 2, 1]
    red, skin = mesh.materials[2], mesh.materials[1]
    np.testing.assert_allclose(red.base_color, [1, 0, 0, 0.5])
    assert skin.texture.shape == (4, 8, 4) and skin.texture[0, 0].tolist() == [200, 100, 50, 255]
    assert mesh.has_texture and mesh.has_color


def test_backslash_paths_and_unknown_materials(tmp_path):
    _texture(tmp_path / "t.png")
    write(tmp_path / "w.mtl", "newmtl a\nmap_Kd C:\\Users\\someone\\t.png\n")
    mesh = load_mesh(write(tmp_path / "w.obj", "mtllib w.mtl\n" + QUAD + "usemtl a\nf 1 2 3\nusemtl nowhere\nf 1 3 4\n"))
    assert mesh.materials[0].texture is not None  # found by its base name next to the MTL
    assert mesh.materials[1].name == "nowhere" and mesh.materials[1].texture is None


def test_missing_texture_warns_by_name_and_loads(tmp_path):
    write(tmp_path / "g.mtl", "newmtl gone\nKd 0.2 0.4 0.6\nmap_Kd lost texture.png\n")
    with pytest.warns(MeshWarning, match="'lost texture.png' of MTL material 'gone' not found"):
        mesh = load_mesh(write(tmp_path / "g.obj", "mtllib g.mtl\n" + QUAD + "usemtl gone\nf 1 2 3\n"))
    assert mesh.materials[0].texture is None
    np.testing.assert_allclose(mesh.materials[0].base_color[:3], [0.2, 0.4, 0.6])


def test_missing_texture_is_one_warning_line_in_the_cli(tmp_path):
    write(tmp_path / "g.mtl", "newmtl gone\nmap_Kd lost.png\n")
    obj = write(tmp_path / "g.obj", "mtllib g.mtl\n" + QUAD + "usemtl gone\nf 1 2 3\n")
    run = subprocess.run([sys.executable, "-m", "meshlab_vis.cli", "info", str(obj)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("warning: texture file 'lost.png'"), run.stderr


def test_unreadable_texture_warns(tmp_path):
    write(tmp_path / "bad.png", b"not a png at all")
    write(tmp_path / "b.mtl", "newmtl x\nmap_Kd bad.png\n")
    with pytest.warns(MeshWarning, match="cannot be decoded"):
        load_mesh(write(tmp_path / "b.obj", "mtllib b.mtl\n" + QUAD + "usemtl x\nf 1 2 3\n"))


@pytest.mark.parametrize("rest, name", [
    ("tex.png", "tex.png"),
    ("my tex.png", "my tex.png"),
    ("-s 2 2 1 my tex.png", "my tex.png"),
    ("-o 0.5 tex.png", "tex.png"),
    ("-clamp on -blendu off a b.jpg", "a b.jpg"),
    ("-mm 0 1 t.png", "t.png"),
    ("-s 1 1", ""),
])
def test_map_file_name_skips_options(rest, name):
    assert map_file_name(rest) == name


def test_no_warning_for_a_plain_obj(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_mesh(write(tmp_path / "q.obj", QUAD + "f 1 2 3 4\n"))
