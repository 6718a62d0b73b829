"""glTF / GLB reading: primitives, node transforms, materials with textures and their
TEXCOORD_n, COLOR_0 of each type, strided and sparse accessors, refusals by name."""

import json
import warnings

import numpy as np
import pytest
from gltf_builder import Builder, triangle_primitive

from meshlab_vis.errors import MeshError, MeshWarning
from meshlab_vis.io.read import load_mesh, read_mesh

TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
QUAD_F = [[0, 1, 2], [0, 2, 3]]


def two_primitive_glb(tmp_path):
    """Two primitives (a textured quad read through TEXCOORD_1, a red triangle) on a
    child node translated and scaled below a rotated root."""
    b = Builder()
    tex = b.image(np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8))
    textured = b.material(factor=(0.5, 1, 1, 1), texture=tex, tex_coord=1)
    red = b.material(factor=(1, 0, 0, 1))
    uv0 = np.zeros((4, 2), np.float32)
    uv1 = QUAD[:, :2].copy()
    quad = triangle_primitive(b, QUAD, QUAD_F, TEXCOORD_0=(uv0, False), TEXCOORD_1=(uv1, False))
    quad["material"] = textured
    tri = triangle_primitive(b, TRI + [0, 0, 1], [[0, 1, 2]])
    tri["material"] = red
    mesh = b.mesh([quad, tri])
    child = b.node(root=False, mesh=mesh, translation=[10, 0, 0], scale=[2, 2, 2])
    # Root: 90 degrees about z (quaternion x, y, z, w).
    b.node(children=[child], rotation=[0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    path = tmp_path / "two.glb"
    path.write_bytes(b.glb())
    return path


def test_two_primitives_with_nested_transforms_and_materials(tmp_path):
    mesh = load_mesh(two_primitive_glb(tmp_path), weld=False)
    assert mesh.n_faces == 3 and mesh.n_vertices == 7
    # Child: x -> 2x + 10; root: (x, y) -> (-y, x).
    local = np.concatenate([QUAD, TRI + [0, 0, 1]])
    scaled = local * 2 + [10, 0, 0]
    expect = np.stack([-scaled[:, 1], scaled[:, 0], scaled[:, 2]], axis=1)
    np.testing.assert_allclose(mesh.V, expect, atol=1e-9)
    assert mesh.face_material.tolist() == [0, 0, 1]
    textured, red = mesh.materials
    np.testing.assert_allclose(textured.base_color, [0.5, 1, 1, 1])
    np.testing.assert_allclose(red.base_color, [1, 0, 0, 1])
    assert textured.texture.shape == (2, 2, 4) and textured.texture[0, 0].tolist() == [255, 0, 0, 255]
    # TEXCOORD_1 is the one read, with v flipped to the Mesh's bottom-left origin.
    np.testing.assert_allclose(mesh.UV[mesh.FUV[0]], [[0, 1], [1, 1], [1, 0]])
    assert mesh.has_texture


def test_glb_is_welded_by_default_keeping_uv_seams(tmp_path):
    b = Builder()
    # Two triangles sharing an edge, split at a UV seam: 6 vertices, 4 positions.
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    uv = np.array([[0, 0], [0.4, 0], [0, 0.4], [0.6, 0], [1, 1], [0.6, 0.6]], np.float32)
    b.mesh([triangle_primitive(b, V, [[0, 1, 2], [3, 4, 5]], TEXCOORD_0=(uv, False))])
    b.node(mesh=0)
    (tmp_path / "s.glb").write_bytes(b.glb())
    mesh, weld = read_mesh(tmp_path / "s.glb")
    assert (weld.before, weld.after) == (6, 4) and mesh.n_vertices == 4
    np.testing.assert_allclose(mesh.UV[mesh.FUV[1]], [[0.6, 1], [1, 0], [0.6, 0.4]], atol=1e-6)


def test_matrix_node_and_mirror_keeps_faces_outward(tmp_path):
    b = Builder()
    b.mesh([triangle_primitive(b, TRI, [[0, 1, 2]])])
    m = np.diag([-1.0, 1, 1, 1])
    m[:3, 3] = [0, 0, 5]
    b.node(mesh=0, matrix=m.T.ravel().tolist())  # column-major
    (tmp_path / "m.glb").write_bytes(b.glb())
    mesh = load_mesh(tmp_path / "m.glb")
    np.testing.assert_allclose(mesh.V, TRI * [-1, 1, 1] + [0, 0, 5])
    n = np.cross(mesh.V[mesh.F[0, 1]] - mesh.V[mesh.F[0, 0]], mesh.V[mesh.F[0, 2]] - mesh.V[mesh.F[0, 0]])
    assert n[2] > 0  # still facing +z like the original triangle


@pytest.mark.parametrize("dtype, normalized, width", [
    (np.float32, False, 3), (np.float32, False, 4), (np.uint8, True, 4), (np.uint8, True, 3), (np.uint16, True, 4),
])
def test_color_0_of_each_type_is_linear_and_stored_srgb(tmp_path, dtype, normalized, width):
    linear = np.array([[0.0, 0.5, 1.0, 0.25], [0.2, 0.2, 0.2, 1.0], [1.0, 0.0, 0.0, 0.5]])[:, :width]
    top = np.iinfo(dtype).max if normalized else 1
    stored = np.round(linear * top).astype(dtype) if normalized else linear.astype(dtype)
    b = Builder()
    b.mesh([triangle_primitive(b, TRI, [[0, 1, 2]], COLOR_0=(stored, normalized))])
    b.node(mesh=0)
    (tmp_path / "c.glb").write_bytes(b.glb())
    mesh = load_mesh(tmp_path / "c.glb")
    lin = stored / top
    srgb = np.where(lin[:, :3] <= 0.0031308, 12.92 * lin[:, :3], 1.055 * lin[:, :3] ** (1 / 2.4) - 0.055)
    np.testing.assert_allclose(mesh.colors[:, :3], srgb, atol=1e-6)
    np.testing.assert_allclose(mesh.colors[:, 3], lin[:, 3] if width == 4 else 1.0, atol=1e-6)


def test_gltf_with_external_bin_and_image_with_spaces(tmp_path):
    b = Builder()
    b.mesh([triangle_primitive(b, TRI, [[0, 1, 2]], TEXCOORD_0=(TRI[:, :2].copy(), False))])
    b.doc["images"] = [{"uri": "my%20texture.png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    b.doc["meshes"][0]["primitives"][0]["material"] = 0
    b.node(mesh=0)
    text, data = b.gltf("mesh data.bin")
    (tmp_path / "mesh data.bin").write_bytes(data)
    (tmp_path / "m.gltf").write_text(text)
    from PIL import Image

    Image.fromarray(np.full((3, 3, 3), 77, np.uint8)).save(tmp_path / "my texture.png")
    mesh = load_mesh(tmp_path / "m.gltf")
    assert mesh.materials[0].texture[0, 0, 0] == 77
    (tmp_path / "my texture.png").unlink()
    with pytest.warns(MeshWarning, match="'my texture.png'.*not found"):
        assert load_mesh(tmp_path / "m.gltf").materials[0].texture is None


def test_data_uri_strided_and_sparse_accessors(tmp_path):
    b = Builder()
    pos = b.accessor(QUAD, stride=16)  # 12 bytes of position + 4 of padding
    idx = b.accessor(np.array([0, 1, 2, 0, 2, 3], np.uint32))
    sparse_idx = b.view(np.array([1], np.uint16).tobytes())
    sparse_val = b.view(np.array([[5, 0, 0]], np.float32).tobytes())
    b.doc["accessors"][pos]["sparse"] = {"count": 1, "indices": {"bufferView": sparse_idx, "componentType": 5123},
                                         "values": {"bufferView": sparse_val}}
    b.mesh([{"attributes": {"POSITION": pos}, "indices": idx}])
    b.node(mesh=0)
    text, _ = b.gltf()
    (tmp_path / "d.gltf").write_text(text)
    mesh = load_mesh(tmp_path / "d.gltf", weld=False)
    np.testing.assert_allclose(mesh.V, [[0, 0, 0], [5, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert mesh.F.tolist() == QUAD_F


def test_strips_and_fans_are_converted(tmp_path):
    b = Builder()
    strip = {"attributes": {"POSITION": b.accessor(QUAD[[0, 1, 3, 2]])}, "mode": 5}
    fan = {"attributes": {"POSITION": b.accessor((QUAD + [0, 0, 1]).astype(np.float32))}, "mode": 6}
    b.mesh([strip, fan])
    b.node(mesh=0)
    (tmp_path / "sf.glb").write_bytes(b.glb())
    mesh = load_mesh(tmp_path / "sf.glb", weld=False)
    assert mesh.n_faces == 4
    e1 = mesh.V[mesh.F[:, 1]] - mesh.V[mesh.F[:, 0]]
    e2 = mesh.V[mesh.F[:, 2]] - mesh.V[mesh.F[:, 0]]
    assert (np.cross(e1, e2)[:, 2] > 0).all()  # all counter-clockwise, as the quads are


def _doc_glb(tmp_path, edit) -> object:
    b = Builder()
    b.mesh([triangle_primitive(b, TRI, [[0, 1, 2]])])
    b.node(mesh=0)
    edit(b)
    path = tmp_path / "x.glb"
    path.write_bytes(b.glb())
    return path


@pytest.mark.parametrize("edit, words", [
    (lambda b: b.doc.update(extensionsRequired=["KHR_draco_mesh_compression"]), "KHR_draco_mesh_compression"),
    (lambda b: b.doc.update(extensionsRequired=["EXT_meshopt_compression"]), "EXT_meshopt_compression"),
    (lambda b: b.doc["meshes"][0]["primitives"][0].update(extensions={"KHR_draco_mesh_compression": {}}), "Draco"),
    (lambda b: b.doc.update(extensionsRequired=["KHR_texture_transform"]), "KHR_texture_transform"),
    (lambda b: b.doc["meshes"][0]["primitives"][0].update(mode=0), "1 POINTS"),
    (lambda b: b.doc["meshes"][0]["primitives"][0].update(mode=1), "1 LINES"),
    (lambda b: b.doc["nodes"][0].update(children=[0]), "reached twice"),
    (lambda b: b.doc["accessors"][0].update(count=10**9), "need"),
    (lambda b: b.doc["accessors"][0].update(count="3"), "'count' should be int"),
    (lambda b: b.doc["bufferViews"][0].update(byteLength=10**9), "past the end"),
    (lambda b: b.doc["nodes"][0].update(mesh=7), r"meshes\[7\]"),
    (lambda b: b.doc["asset"].update(version="1.0"), "only glTF 2.0"),
])
def test_refusals_by_name(tmp_path, edit, words):
    with pytest.raises(MeshError, match=words):
        load_mesh(_doc_glb(tmp_path, edit))


def test_lines_beside_triangles_are_left_out_with_a_warning(tmp_path):
    def add_lines(b):
        b.doc["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "mode": 1})
    with pytest.warns(MeshWarning, match="left out 1 LINES"):
        assert load_mesh(_doc_glb(tmp_path, add_lines)).n_faces == 1


def test_truncated_glb_and_bad_json(tmp_path):
    path = _doc_glb(tmp_path, lambda b: None)
    data = path.read_bytes()
    (tmp_path / "cut.glb").write_bytes(data[:-8])
    with pytest.raises(MeshError, match="truncated"):
        load_mesh(tmp_path / "cut.glb")
    (tmp_path / "bad.gltf").write_text("{not json")
    with pytest.raises(MeshError, match="malformed"):
        load_mesh(tmp_path / "bad.gltf")
    (tmp_path / "list.gltf").write_text(json.dumps([1, 2]))
    with pytest.raises(MeshError, match="not an object"):
        load_mesh(tmp_path / "list.gltf")


def test_plain_glb_loads_without_warnings(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_mesh(_doc_glb(tmp_path, lambda b: None)).n_faces == 1


@pytest.mark.parametrize("uri", [".", "missing.bin", "/dev/zero"])
def test_buffer_uri_that_is_not_a_readable_file(tmp_path, uri):
    b = Builder()
    b.mesh([triangle_primitive(b, TRI, [[0, 1, 2]])])
    b.node(mesh=0)
    text, _ = b.gltf("placeholder.bin")
    (tmp_path / "u.gltf").write_text(text.replace("placeholder.bin", uri))
    with pytest.raises(MeshError, match="not found next to the glTF file"):
        load_mesh(tmp_path / "u.gltf")
