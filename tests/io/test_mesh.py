"""Loading and validation: every bad input gets a MeshError naming the problem."""

import struct

import numpy as np
import pytest

from data_gen import flat_plane
from meshlab_vis.errors import MeshError
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.obj import save_obj
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import as_mesh, bounds, face_areas, mesh_stats


def write(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize(
    "name, content, needle",
    [
        ("empty.obj", "", "empty"),
        ("points.obj", TRI, "no triangles"),
        ("lines.obj", TRI + "l 1 2\n", "no triangles"),
        ("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"),
        ("inf.obj", "v 0 0 inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN or infinite"),
        ("oob.obj", TRI + "f 1 2 9\n", "OBJ"),
        ("oob.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "OFF"),
        ("trunc.off", "OFF\n3 1 0\n0 0 0\n", "OFF"),
        ("notply.ply", "hello\n", "not a PLY"),
        ("notoff.off", "hello\n", "not an OFF"),
        ("mesh.xyz", "1 2 3\n", "unsupported format"),
        ("bin.obj", b"v 0 0 0\x00\x01", "binary data"),
    ],
)
def test_bad_files_raise_mesh_error(tmp_path, name, content, needle):
    path = write(tmp_path, name, content)
    with pytest.raises(MeshError, match=needle):
        load_mesh(path)


def test_truncated_binary_stl_is_refused_before_parsing(tmp_path):
    header = b"\0" * 80 + struct.pack("<I", 10)
    path = write(tmp_path, "t.stl", header + b"\0" * 100)  # 10 triangles need 500 bytes
    with pytest.raises(MeshError, match="declares 10 triangles"):
        load_mesh(path)


def test_truncated_binary_ply(tmp_path):
    head = (
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    )
    path = write(tmp_path, "t.ply", head.encode() + b"\0\0\0")
    with pytest.raises(MeshError, match="PLY"):
        load_mesh(path)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(MeshError, match="no such file"):
        load_mesh(tmp_path / "nope.obj")
    with pytest.raises(MeshError, match="directory"):
        load_mesh(tmp_path)


def test_array_validation():
    with pytest.raises(MeshError, match=r"shape \(n, 3\)"):
        as_mesh(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(MeshError, match="triangles"):
        as_mesh(np.zeros((4, 3)), [[0, 1, 2, 3]])
    with pytest.raises(MeshError, match="outside"):
        as_mesh(np.zeros((3, 3)), [[0, 1, 3]])
    with pytest.raises(MeshError, match="outside"):
        as_mesh(np.zeros((3, 3)), [[0, -1, 2]])
    with pytest.raises(MeshError, match="no faces"):
        as_mesh(np.zeros((3, 3)), np.zeros((0, 3), int))


def test_quads_are_triangulated_and_stats(tmp_path):
    path = write(tmp_path, "quad.obj", TRI + "v 1 1 0\nf 1 2 4 3\n")
    mesh = load_mesh(path)
    assert mesh.n_faces == 2
    stats = mesh_stats(mesh)
    assert stats["surface_area"] == pytest.approx(1.0)
    assert stats["boundary_edges"] == 4 and not stats["closed"]
    assert stats["euler_characteristic"] == 1


def test_obj_and_npz_round_trip(tmp_path):
    plane = flat_plane(3)
    save_obj(plane, tmp_path / "p.obj")
    back = load_mesh(tmp_path / "p.obj")
    assert back.n_faces == plane.n_faces
    np.testing.assert_allclose(np.sort(back.V, axis=0), np.sort(plane.V, axis=0), atol=1e-7)
    save_npz(plane, tmp_path / "p.npz")
    again = load_mesh(tmp_path / "p.npz")
    np.testing.assert_array_equal(again.FUV, plane.FUV)
    np.testing.assert_allclose(again.UV, plane.UV)


def test_corrupt_npz(tmp_path):
    path = write(tmp_path, "x.npz", b"PK\x03\x04garbage")
    with pytest.raises(MeshError, match="npz"):
        load_mesh(path)


def test_obj_uvs_survive_a_round_trip_with_seams_welded(tmp_path):
    plane = flat_plane(2)
    # Split the UVs along x = 0 (a seam): the right half gets its own UV vertices.
    right = plane.V[plane.F].mean(axis=1)[:, 0] > 0
    UV = np.concatenate([plane.UV, plane.UV + [0.0, 0.0]])
    FUV = np.where(right[:, None], plane.FUV + len(plane.UV), plane.FUV)
    seamed = plane.replace(UV=UV, FUV=FUV)
    save_obj(seamed, tmp_path / "s.obj")
    back = load_mesh(tmp_path / "s.obj")
    assert back.n_vertices == plane.n_vertices  # positions welded again
    assert back.has_uv
    np.testing.assert_allclose(back.UV[back.FUV], seamed.UV[seamed.FUV], atol=1e-7)
    np.testing.assert_allclose(back.V[back.F], seamed.V[seamed.F], atol=1e-7)


def test_face_areas():
    mesh = as_mesh([[0, 0, 0], [2, 0, 0], [0, 3, 0]], [[0, 1, 2]])
    assert face_areas(mesh.V, mesh.F)[0] == pytest.approx(3.0)


def test_bounds_equal_numpys_and_keep_the_dtype():
    rng = np.random.default_rng(1)
    for points in (rng.normal(size=(1000, 3)), rng.normal(size=(7, 2)).astype(np.float32), np.ones((1, 3))):
        lo, hi = bounds(points)
        assert lo.dtype == points.dtype and hi.dtype == points.dtype
        np.testing.assert_array_equal(lo, points.min(axis=0))
        np.testing.assert_array_equal(hi, points.max(axis=0))
    with pytest.raises(ValueError):
        bounds(np.zeros((0, 3)))


def test_bbox_diagonal():
    mesh = as_mesh(np.array([[0, 0, 0], [3, 0, 0], [0, 4, 0]], float), np.array([[0, 1, 2]]))
    assert mesh.bbox_diagonal() == pytest.approx(5.0)
