"""PLY reading: list types, triangle strips, colours of each type, normals, UVs, both
byte orders, and counts checked against the file size."""

import numpy as np
import plyfile
import pytest
from PIL import Image

from meshlab_vis.errors import MeshError
from meshlab_vis.io.read import load_mesh

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 0]], np.float32)


def write_ply(path, vertex_fields, faces=None, strips=None, text=False, byte_order="<", comments=()):
    """A PLY file from numpy structured arrays (plyfile's writer)."""
    dtype = [(name, arr.dtype.str) for name, arr in vertex_fields.items()]
    vert = np.empty(len(next(iter(vertex_fields.values()))), dtype=dtype)
    for name, arr in vertex_fields.items():
        vert[name] = arr
    elements = [plyfile.PlyElement.describe(vert, "vertex")]
    for name, rows, list_type in [("face", faces, "i4"), ("tristrips", strips, "i4")]:
        if rows is not None:
            data = rows if isinstance(rows, tuple) else (rows, list_type)
            arr = np.empty(len(data[0]), dtype=[("vertex_indices", "O")])
            arr["vertex_indices"] = [np.asarray(r, dtype=data[1]) for r in data[0]]
            elements.append(plyfile.PlyElement.describe(arr, name, val_types={"vertex_indices": data[1]}))
    plyfile.PlyData(elements, text=text, byte_order=byte_order, comments=list(comments)).write(str(path))
    return path


def xyz(V=V):
    return {"x": V[:, 0], "y": V[:, 1], "z": V[:, 2]}


@pytest.mark.parametrize("text, order", [(True, "="), (False, "<"), (False, ">")])
@pytest.mark.parametrize("itype", ["u1", "i2", "u4", "i4"])
def test_faces_as_lists_of_any_integer_type_in_each_encoding(tmp_path, text, order, itype):
    path = write_ply(tmp_path / "f.ply", xyz(), faces=([[0, 1, 2], [1, 3, 2, 4]], itype), text=text, byte_order=order)
    mesh = load_mesh(path)
    assert mesh.F.tolist() == [[0, 1, 2], [1, 3, 2], [1, 2, 4]]


def test_triangle_fast_path_matches(tmp_path):
    path = write_ply(tmp_path / "t.ply", xyz(), faces=[[0, 1, 2], [1, 3, 2]])
    assert load_mesh(path).F.tolist() == [[0, 1, 2], [1, 3, 2]]


def test_tristrips_with_restarts_alternate_winding(tmp_path):
    # Strip 0 1 2 3 gives (0 1 2), (2 1 3); after the restart 2 3 4 gives (2 3 4).
    path = write_ply(tmp_path / "s.ply", xyz(), strips=[[0, 1, 2, 3, -1, 2, 3, 4]])
    mesh = load_mesh(path)
    assert mesh.F.tolist() == [[0, 1, 2], [2, 1, 3], [2, 3, 4]]
    # The first strip's two triangles face the same way (the quad 0 1 3 2, counter-clockwise).
    e1 = mesh.V[mesh.F[:2, 1]] - mesh.V[mesh.F[:2, 0]]
    e2 = mesh.V[mesh.F[:2, 2]] - mesh.V[mesh.F[:2, 0]]
    assert (np.cross(e1, e2)[:, 2] > 0).all()


def test_tristrips_drop_degenerate_joints(tmp_path):
    path = write_ply(tmp_path / "d.ply", xyz(), strips=[[0, 1, 2, 2, 3, 3, 4, 1]])
    mesh = load_mesh(path)
    assert all(len(set(f)) == 3 for f in mesh.F.tolist())


@pytest.mark.parametrize("names, dtype, scale", [
    (("red", "green", "blue"), "u1", 255.0),
    (("red", "green", "blue", "alpha"), "u1", 255.0),
    (("r", "g", "b"), "f4", 1.0),
    (("diffuse_red", "diffuse_green", "diffuse_blue"), "u1", 255.0),
    (("red", "green", "blue"), "u2", 65535.0),
    (("red", "green", "blue", "alpha"), "f8", 1.0),
])
def test_vertex_colours_of_each_type(tmp_path, names, dtype, scale):
    rng = np.random.default_rng(1)
    values = rng.uniform(0, 1, (len(V), len(names)))
    stored = (np.round(values * scale) if scale > 1 else values).astype(dtype)
    fields = xyz() | {n: stored[:, i] for i, n in enumerate(names)}
    mesh = load_mesh(write_ply(tmp_path / "c.ply", fields, faces=[[0, 1, 2]]))
    expect = np.ones((len(V), 4))
    expect[:, :len(names)] = stored / scale
    np.testing.assert_allclose(mesh.colors, expect, atol=1e-6)


def test_normals_and_texture_coordinates(tmp_path):
    for u, v in [("s", "t"), ("u", "v"), ("texture_u", "texture_v")]:
        uv = np.stack([V[:, 0] / 2, V[:, 1]], axis=1).astype(np.float32)
        fields = xyz() | {"nx": np.zeros(5, np.float32), "ny": np.zeros(5, np.float32), "nz": np.ones(5, np.float32),
                          u: uv[:, 0], v: uv[:, 1]}
        mesh = load_mesh(write_ply(tmp_path / f"{u}.ply", fields, faces=[[0, 1, 2]]))
        np.testing.assert_allclose(mesh.N[:, 2], 1.0)
        np.testing.assert_allclose(mesh.UV[mesh.FUV], uv[[[0, 1, 2]]])


def test_per_face_texcoord_and_texture_comment(tmp_path):
    Image.fromarray(np.full((2, 2, 3), 9, np.uint8)).save(tmp_path / "skin tex.png")
    text = ("ply\nformat ascii 1.0\ncomment TextureFile skin tex.png\nelement vertex 3\nproperty float x\n"
            "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 6 0 0 1 0 0 1\n")
    (tmp_path / "t.ply").write_text(text)
    mesh = load_mesh(tmp_path / "t.ply")
    np.testing.assert_allclose(mesh.UV[mesh.FUV[0]], [[0, 0], [1, 0], [0, 1]])
    assert mesh.has_texture and mesh.materials[0].texture[0, 0, 0] == 9


@pytest.mark.parametrize("header_count, words", [
    ("element vertex 3000000000", "declares 3,000,000,000 'vertex' elements"),
    ("element vertex -4", "negative count"),
])
def test_counts_beyond_the_file_are_refused_before_allocating(tmp_path, header_count, words):
    text = (f"ply\nformat binary_little_endian 1.0\n{header_count}\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n")
    (tmp_path / "h.ply").write_bytes(text.encode() + b"\0" * 64)
    with pytest.raises(MeshError, match=words):
        load_mesh(tmp_path / "h.ply")


def test_truncated_binary_and_point_cloud(tmp_path):
    path = write_ply(tmp_path / "t.ply", xyz(), faces=[[0, 1, 2], [1, 3, 2, 4]])
    data = path.read_bytes()
    (tmp_path / "cut.ply").write_bytes(data[:-5])
    with pytest.raises(MeshError, match="PLY"):
        load_mesh(tmp_path / "cut.ply")
    with pytest.raises(MeshError, match="no triangles"):
        load_mesh(write_ply(tmp_path / "pts.ply", xyz()))
