"""glTF 2.0 and OBJ export of an LOD, checked by reading the files back."""

import json

import numpy as np
import pytest

from meshlab_vis.errors import MeshError, OutputError
from meshlab_vis.io.gltf import read_glb_mesh, unpack_glb, write_glb
from meshlab_vis.io.obj import write_obj_bundle
from meshlab_vis.io.read import load_mesh


@pytest.fixture(scope="module")
def lod():
    from data_gen import bunny_path
    from meshlab_vis.geometry.normals import vertex_normals
    from meshlab_vis.pipeline.cache import StageCache
    from meshlab_vis.pipeline.options import Options

    high = load_mesh(bunny_path())
    high = high.replace(N=vertex_normals(high.V, high.F))
    return StageCache().run(high, "bunny", Options(faces=200, res=64, samples=1, gutter=2))


def test_glb_round_trip_keeps_corners_tangents_and_normal_map(tmp_path, lod):
    import imageio.v3 as iio

    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.io.images import quantize

    rgb = encode_normals(lod.bake.normal_ts)
    path = write_glb(tmp_path / "lod.glb", lod.low, rgb)
    got = read_glb_mesh(path.read_bytes())
    low = lod.low
    m = low.n_faces
    assert got["POSITION"].shape == (3 * m, 3) and got["TANGENT"].shape == (3 * m, 4)
    np.testing.assert_allclose(got["POSITION"], low.V[low.F].reshape(-1, 3), atol=1e-6)
    uv = low.UV[low.FUV].reshape(-1, 2)
    np.testing.assert_allclose(got["TEXCOORD_0"][:, 0], uv[:, 0], atol=1e-6)
    np.testing.assert_allclose(got["TEXCOORD_0"][:, 1], 1.0 - uv[:, 1], atol=1e-6)  # glTF: origin top left
    t = got["TANGENT"]
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(np.sign(t[:, 3]), np.sign(low.tangents.reshape(-1, 4)[:, 3]))
    np.testing.assert_allclose(np.linalg.norm(got["NORMAL"], axis=1), 1.0, atol=1e-5)
    assert got["indices"].tolist() == list(range(3 * m))
    doc = got["document"]
    assert doc["asset"]["version"] == "2.0"
    assert doc["materials"][0]["normalTexture"]["index"] == 0
    acc = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    assert len(acc["min"]) == 3 and len(acc["max"]) == 3
    # The PNG's top row is v = 1: sampling it at glTF's (u, 1 - v) reads the baked texel.
    png = iio.imread(got["normal_png"])
    np.testing.assert_array_equal(png, np.flipud(quantize(rgb)))
    # Every bufferView lies inside the binary chunk, 4-byte aligned.
    _, binary = unpack_glb(path.read_bytes())
    for view in doc["bufferViews"]:
        assert view["byteOffset"] % 4 == 0 and view["byteOffset"] + view["byteLength"] <= len(binary)
    json.dumps(doc)


def test_glb_refuses_meshes_without_tangents_and_bad_suffix(tmp_path, lod):
    from meshlab_vis.bake.images import encode_normals

    rgb = encode_normals(lod.bake.normal_ts)
    with pytest.raises(MeshError, match="tangents"):
        write_glb(tmp_path / "x.glb", lod.low.replace(tangents=None), rgb)
    with pytest.raises(OutputError, match=".glb"):
        write_glb(tmp_path / "x.gltf", lod.low, rgb)
    with pytest.raises(MeshError, match="not a glTF"):
        unpack_glb(b"x" * 40)
    assert not list(tmp_path.iterdir())


def test_obj_bundle_reads_back(tmp_path, lod):
    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.io.images import load_map

    rgb = encode_normals(lod.bake.normal_ts)
    obj, mtl, png = write_obj_bundle(tmp_path / "lod.obj", lod.low, rgb)
    assert load_mesh(obj).n_faces == lod.low.n_faces
    lines = obj.read_text().splitlines()
    vt = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("vt ")])
    np.testing.assert_allclose(vt, lod.low.UV, atol=1e-7)
    faces = [ln.split()[1:] for ln in lines if ln.startswith("f ")]
    fuv = np.array([[int(c.split("/")[1]) - 1 for c in f] for f in faces])
    np.testing.assert_array_equal(fuv, lod.low.FUV)
    assert "norm lod_normal.png" in mtl.read_text() and "mtllib lod.mtl" in obj.read_text()
    np.testing.assert_allclose(load_map(png), np.round(rgb * 255) / 255, atol=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lod.mtl", "lod.obj", "lod_normal.png"]


def test_glb_with_a_base_colour_map_and_the_mtl_names_it(tmp_path, lod):
    import imageio.v3 as iio

    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.io.images import quantize
    from meshlab_vis.io.obj import mtl_text

    rng = np.random.default_rng(1)
    base = rng.random((64, 64, 3))
    path = write_glb(tmp_path / "lod.glb", lod.low, encode_normals(lod.bake.normal_ts), basecolor_rgb=base)
    got = read_glb_mesh(path.read_bytes())
    material = got["document"]["materials"][0]
    assert material["pbrMetallicRoughness"]["baseColorTexture"] == {"index": 1, "texCoord": 0}
    assert material["pbrMetallicRoughness"]["baseColorFactor"] == [1.0, 1.0, 1.0, 1.0]
    assert "alphaMode" not in material
    np.testing.assert_array_equal(iio.imread(got["basecolor_png"]), np.flipud(quantize(base)))
    # With alpha: a four-channel PNG and alpha blending.
    alpha = np.concatenate([base, np.full((64, 64, 1), 0.5)], axis=2)
    path = write_glb(tmp_path / "alpha.glb", lod.low, encode_normals(lod.bake.normal_ts), basecolor_rgb=alpha)
    got = read_glb_mesh(path.read_bytes())
    assert got["document"]["materials"][0]["alphaMode"] == "BLEND"
    assert iio.imread(got["basecolor_png"]).shape == (64, 64, 4)
    text = mtl_text("lod", "normal.png", (0.5, 0.5, 0.5), basecolor_map="basecolor.png")
    assert "map_Kd basecolor.png" in text and "Kd 1.0000 1.0000 1.0000" in text and "norm normal.png" in text


def test_the_validator_catches_a_broken_glb(tmp_path_factory, lod):
    """The check every test's GLB files go through fails on a file that breaks the spec."""
    from gltf_validation import validate_glb

    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.io.gltf import gltf_buffers, pack_glb
    from meshlab_vis.io.images import png_bytes, quantize

    doc, binary = gltf_buffers(lod.low, png_bytes(quantize(encode_normals(lod.bake.normal_ts))))
    del doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]["min"]
    bad = tmp_path_factory.mktemp("broken") / "broken.glb"  # not in a tmp_path: the autouse check skips it
    bad.write_bytes(pack_glb(doc, binary))
    with pytest.raises(pytest.fail.Exception, match="errors"):
        validate_glb([bad])
