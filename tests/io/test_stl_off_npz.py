"""STL (binary, ASCII, welded), OFF, the .npz archive with appearance, the weld option,
and the polygon / strip helpers."""

import struct

import numpy as np
import pytest

from meshlab_vis.errors import MeshError
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.polygons import fan_triangles, strip_triangles
from meshlab_vis.io.read import load_mesh, read_mesh
from meshlab_vis.mesh import as_material, as_mesh

# A tetrahedron as a soup: 4 faces, 12 corners, 4 positions.
TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


def binary_stl(V, F, header=b"solid but binary"):
    facets = b"".join(struct.pack("<3f", 0, 0, 0) + V[f].astype("<f4").tobytes() + b"\0\0" for f in F)
    return header.ljust(80, b" ") + struct.pack("<I", len(F)) + facets


def ascii_stl(V, F):
    rows = ["solid tet"]
    for f in F:
        rows += ["  facet normal 0 0 0", "    outer loop"]
        rows += [f"      vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V[f]]
        rows += ["    endloop", "  endfacet"]
    return ("\n".join(rows + ["endsolid tet"]) + "\n").encode()


@pytest.mark.parametrize("make", [binary_stl, ascii_stl])
def test_stl_is_welded_by_default_and_reports_it(tmp_path, make):
    (tmp_path / "t.stl").write_bytes(make(TET_V, TET_F))
    mesh, weld = read_mesh(tmp_path / "t.stl")
    assert (weld.before, weld.after) == (12, 4)
    assert mesh.n_vertices == 4 and mesh.n_faces == 4
    np.testing.assert_allclose(mesh.V[mesh.F], TET_V[TET_F])  # same triangles, same winding
    from meshlab_vis.mesh import edge_topology

    assert edge_topology(mesh.F)["boundary_edges"] == 0
    soup = load_mesh(tmp_path / "t.stl", weld=False)
    assert soup.n_vertices == 12


def test_negative_zero_welds_with_zero(tmp_path):
    V = TET_V.copy()
    V2 = V.copy()
    V2[0] = [-0.0, -0.0, 0.0]
    soup = np.concatenate([V[TET_F[:2]].reshape(-1, 3), V2[TET_F[2:]].reshape(-1, 3)])
    mesh = as_mesh(soup, np.arange(12).reshape(-1, 3))
    from meshlab_vis.io.weld import weld_mesh

    assert weld_mesh(mesh)[0].n_vertices == 4


def test_weld_option_on_an_obj_soup_keeps_colours_and_uvs(tmp_path):
    soup = TET_V[TET_F].reshape(-1, 3)
    lines = [f"v {x} {y} {z} 1 0 0" for x, y, z in soup] + [f"vt {i / 12} 0" for i in range(12)]
    lines += [f"f {3 * i + 1}/{3 * i + 1} {3 * i + 2}/{3 * i + 2} {3 * i + 3}/{3 * i + 3}" for i in range(4)]
    (tmp_path / "soup.obj").write_text("\n".join(lines) + "\n")
    assert load_mesh(tmp_path / "soup.obj").n_vertices == 12  # OBJ: no weld unless asked
    mesh, weld = read_mesh(tmp_path / "soup.obj", weld=True)
    assert mesh.n_vertices == 4 and weld.after == 4
    assert mesh.colors.shape == (4, 4) and mesh.FUV.max() == 11  # UVs stay per corner


@pytest.mark.parametrize("data, words", [
    (b"\0" * 80 + struct.pack("<I", 10) + b"\0" * 100, "declares 10 triangles"),
    (b"\0" * 80 + struct.pack("<I", 4_000_000_000), "declares 4,000,000,000 triangles"),
    (b"\0" * 40, "truncated binary STL"),
    (b"solid x\n facet normal 0 0 0\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n", "not three per facet"),
    (b"solid x\n vertex 0 0 0\n vertex 1 zero 0\n vertex 0 1 0\n", "not three numbers"),
    (b"solid nothing\nendsolid\n", "no triangles"),
    (b"\0" * 80 + struct.pack("<I", 0), "0 triangles"),
])
def test_bad_stl(tmp_path, data, words):
    (tmp_path / "b.stl").write_bytes(data)
    with pytest.raises(MeshError, match=words):
        load_mesh(tmp_path / "b.stl")


def test_off_polygons_colours_and_comments(tmp_path):
    text = ("COFF # coloured\n# a comment line\n5 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n"
            "0 1 0 255 255 255\n2 0 0 10 10 10\n4 0 1 2 3\n3 1 4 2 1 0 0\n")
    (tmp_path / "c.off").write_text(text)
    mesh = load_mesh(tmp_path / "c.off")
    assert mesh.F.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 2]]
    np.testing.assert_allclose(mesh.colors[0], [1, 0, 0, 1])


@pytest.mark.parametrize("text, words", [
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "lists fewer"),
    ("OFF\n3000000000 1 0\n0 0 0\n", "truncated"),
    ("OFF\nthree 1 0\n", "not whole numbers"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least 3"),
    ("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no triangles"),
])
def test_bad_off(tmp_path, text, words):
    (tmp_path / "b.off").write_text(text)
    with pytest.raises(MeshError, match=words):
        load_mesh(tmp_path / "b.off")


def test_npz_round_trips_the_appearance(tmp_path):
    tex = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4)
    mesh = as_mesh(TET_V, TET_F, UV=TET_V[:, :2], FUV=TET_F, colors=np.full((4, 3), 0.5),
                   materials=[as_material("a", (1, 0, 0)), as_material("b", (0.5, 0.5, 0.5, 0.5), texture=tex)],
                   face_material=[0, 1, 1, 0])
    save_npz(mesh, tmp_path / "m.npz")
    back = load_mesh(tmp_path / "m.npz")
    np.testing.assert_array_equal(back.colors, mesh.colors)
    assert back.face_material.tolist() == [0, 1, 1, 0]
    assert [m.name for m in back.materials] == ["a", "b"]
    np.testing.assert_array_equal(back.materials[1].texture, tex)
    assert back.materials[0].texture is None
    np.testing.assert_allclose(back.materials[1].base_color, [0.5, 0.5, 0.5, 0.5])


def test_npz_member_declaring_more_than_it_holds_is_refused(tmp_path):
    import io
    import zipfile

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": (10**9, 3)})
    with zipfile.ZipFile(tmp_path / "h.npz", "w") as z:
        z.writestr("V.npy", buf.getvalue() + b"\0" * 24)
        z.writestr("F.npy", buf.getvalue())
    with pytest.raises(MeshError, match="declares 24,000,000,000 bytes"):
        load_mesh(tmp_path / "h.npz")


def test_fan_and_strip_helpers():
    assert fan_triangles([3, 5]).tolist() == [[0, 1, 2], [3, 4, 5], [3, 5, 6], [3, 6, 7]]
    assert strip_triangles([0, 1, 2, 3, 4]).tolist() == [[0, 1, 2], [2, 1, 3], [2, 3, 4]]
    assert strip_triangles([-1, 0, 1, -1, 2]).shape == (0, 3)
    with pytest.raises(MeshError, match="at least 3"):
        fan_triangles([3, 2])


def test_info_reports_the_weld(tmp_path, capsys):
    from meshlab_vis.cli import main

    (tmp_path / "t.stl").write_bytes(binary_stl(TET_V, TET_F))
    assert main(["info", str(tmp_path / "t.stl")]) == 0
    out = capsys.readouterr().out
    assert "welded 12 -> 4 vertices" in out and "closed" in out
    assert main(["info", "--no-weld", "--json", str(tmp_path / "t.stl")]) == 0
    import json

    stats = json.loads(capsys.readouterr().out)
    assert stats["vertices"] == 12 and "vertices_in_file" not in stats


def test_weld_of_a_symmetric_soup_is_exact():
    """Positions that differ only by signs or order of coordinates stay apart, equal ones merge."""
    from itertools import permutations, product

    from meshlab_vis.io.weld import weld_map

    base = np.array([0.25, 0.5, 1.5])
    points = np.array([np.array(p) * s for p in permutations(base) for s in product((-1, 1), repeat=3)])
    V = np.concatenate([points, points[::-1], points + 0.0])
    keep, remap = weld_map(V)
    assert keep.size == 48 and keep.tolist() == list(range(48))
    np.testing.assert_array_equal(V[keep][remap], V)
