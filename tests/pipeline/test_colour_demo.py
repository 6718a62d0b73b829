"""The demo chain end to end on coloured inputs at a reduced size: the colour views, the
base-colour map, the exported GLB (checked by the glTF-Validator) and OBJ + MTL."""

import json

import numpy as np
import pytest

from data_gen.colour import coloured_plane
from meshlab_vis.pipeline.demo import run_demo
from meshlab_vis.pipeline.options import Options
from meshlab_vis.report.demo import COLOUR_DEMO_FILES, write_demo

SMALL = Options(faces=64, res=64, samples=1, gutter=2, view_size=128, frame_repeats=1, shadows=False,
                multi_samples=0, basecolor=True)


@pytest.mark.parametrize("source", ["texture", "vertex"])
def test_demo_of_a_coloured_input_writes_the_colour_views_and_models(tmp_path, source):
    high = coloured_plane(48, source=source, texture_res=128, amplitude=0.05)
    result = run_demo(high, tmp_path / "input.npz", SMALL)
    assert set(result.views) == {"high", "vertex", "basecolor", "mapped"}
    m = result.metrics
    assert m["peer_view"] == "vertex" and m["flip_ratio"] == m["flip_ratio_mapped_to_vertex"]
    # The baked colour is the input's: the LOD with its map is closer to the original
    # than the LOD carrying colour at its 64 faces' vertices only.
    assert m["flip"]["basecolor"] < m["flip"]["vertex"]
    out = write_demo(result, tmp_path / "demo")
    for name in COLOUR_DEMO_FILES:
        assert (out / name).is_file(), name
    assert "map_Kd basecolor.png" in (out / "lod.mtl").read_text()
    assert json.loads((out / "metrics.json").read_text())["options"]["basecolor"] is True
    view = result.views["high"]
    model = view.image[..., :3][view.mask].astype(float)
    assert np.ptp(model, axis=1).mean() > 10  # the original is drawn in colour, not grey


def test_demo_cli_on_a_textured_obj(tmp_path, capsys):
    """``demo --input X.obj`` with an MTL texture, reduced size."""
    import imageio.v3 as iio

    from meshlab_vis.cli import main
    from meshlab_vis.io.read import load_mesh

    high = coloured_plane(32, source="texture", texture_res=64, amplitude=0.05)
    obj, mtl = tmp_path / "plane tex.obj", tmp_path / "plane tex.mtl"
    iio.imwrite(tmp_path / "field map.png", high.materials[0].texture[..., :3])
    lines = ["mtllib plane tex.mtl"] + [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in high.V]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in high.UV] + ["usemtl field"]
    lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in high.F + 1]
    obj.write_text("\n".join(lines) + "\n")
    mtl.write_text("newmtl field\nKd 1 1 1\nmap_Kd field map.png\n")
    if not load_mesh(obj).has_color:
        pytest.skip("this build's OBJ reader does not read MTL textures")
    out = tmp_path / "demo"
    code = main(["demo", "--input", str(obj), "--faces", "64", "--res", "64", "--samples", "1", "--size", "128",
                 "--frames", "1", "--no-shadows", "--msaa", "0", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    for name in COLOUR_DEMO_FILES:
        assert (out / name).is_file(), name


def test_bake_cli_writes_basecolor_glb_and_obj(tmp_path, capsys):
    from data_gen import displaced_plane, flat_plane
    from meshlab_vis.cli import main
    from meshlab_vis.io.npz import save_npz
    from meshlab_vis.io.obj import save_obj

    high, _ = displaced_plane(n=64, amplitude=0.03)
    save_npz(high, tmp_path / "high.npz")
    save_obj(flat_plane(4), tmp_path / "low.obj")
    out = tmp_path / "bake"
    code = main(["bake", str(tmp_path / "high.npz"), str(tmp_path / "low.obj"), "--maps", "normal,basecolor",
                 "--res", "32", "--samples", "1", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    for name in ("normal.png", "basecolor.png", "lod.glb", "lod.obj", "lod.mtl", "bake.json"):
        assert (out / name).is_file(), name
    info = json.loads((out / "bake.json").read_text())
    assert any("no colour" in w for w in info["warnings"])  # the .npz carries none: plain white
    from meshlab_vis.io.images import load_map

    np.testing.assert_allclose(load_map(out / "basecolor.png"), 1.0)
