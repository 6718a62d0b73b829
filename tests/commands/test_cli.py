"""The command line end to end on small inputs, and its answers to bad input."""

import json

import numpy as np
import pytest

from data_gen import bunny_path
from data_gen.default_model import build_default_model
from meshlab_vis.cli import main
from meshlab_vis.report.demo import DEMO_FILES


def test_info_prints_statistics(capsys):
    assert main(["info", str(bunny_path())]) == 0
    out = capsys.readouterr().out
    assert "valid triangle mesh" in out and "56,172" in out
    assert main(["info", "--json", str(bunny_path())]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["faces"] == 56172 and stats["closed"] is True


@pytest.mark.parametrize(
    "args, needle",
    [
        (["info", "missing.obj"], "no such file"),
        (["demo", "--input", "missing.ply"], "no such file"),
        (["demo", "--res", "8"], "map size between"),
        (["demo", "--samples", "3"], "square number"),
        (["demo", "--size", "20"], "view size"),
    ],
)
def test_bad_arguments_exit_2_with_message(tmp_path, capsys, args, needle):
    out = tmp_path / "out"
    assert main(args + ([] if args[0] == "info" else ["--out", str(out), "--quiet"])) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_demo_on_malformed_file_leaves_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n")
    out = tmp_path / "out"
    assert main(["demo", "--input", str(bad), "--out", str(out), "--quiet"]) == 2
    assert "bad.obj" in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())


def test_demo_refuses_more_faces_than_input(tmp_path, capsys):
    small = tmp_path / "tet.off"
    small.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    assert main(["demo", "--input", str(small), "--faces", "500", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "only 4 faces" in capsys.readouterr().err


def test_demo_end_to_end_small(tmp_path, capsys):
    out = tmp_path / "demo"
    code = main([
        "demo", "--input", str(bunny_path()), "--faces", "300", "--res", "256", "--samples", "1",
        "--size", "192", "--frames", "1", "--out", str(out), "--quiet",
    ])
    assert code == 0, capsys.readouterr().err
    for name in DEMO_FILES:
        assert (out / name).is_file(), name
    assert not [p for p in out.iterdir() if p.name.startswith(".staging")]
    m = json.loads((out / "metrics.json").read_text())
    assert m["input"] == str(bunny_path())
    assert m["high_faces"] == 56172 and abs(m["low_faces"] - 300) <= 4
    for key in ("load", "simplify", "atlas", "tangents", "bake", "compare"):
        assert m["timings_s"][key] >= 0
    assert 0 < m["flip"]["mapped"] < m["flip"]["low"]  # the map brings the LOD closer
    assert m["ssim"]["mapped"] > m["ssim"]["low"]
    assert m["frame_time_s"]["high"] > 0 and m["frame_time_s"]["mapped"] > 0
    assert m["bake"]["miss_texels"] == 0  # every texel found the high surface
    obj = (out / "lod.obj").read_text()
    assert "mtllib lod.mtl" in obj and "\nvt " in obj and "\nf " in obj
    assert "normal_map.png" in (out / "lod.mtl").read_text()
    import imageio.v3 as iio

    views = [iio.imread(out / "views" / f"{n}.png") for n in ("high", "low", "mapped")]
    assert all(v.shape == (192, 192, 3) for v in views)
    assert iio.imread(out / "normal_map.png").shape == (256, 256, 3)


def test_demo_never_writes_over_its_input(tmp_path, capsys):
    out = tmp_path / "demo"
    out.mkdir()
    victim = out / "lod.obj"
    victim.write_bytes(bunny_path().read_bytes())
    before = victim.read_bytes()
    code = main(["demo", "--input", str(victim), "--faces", "200", "--res", "128", "--samples", "1",
                 "--size", "96", "--frames", "1", "--out", str(out), "--quiet"])
    assert code == 2
    assert "overwrite the input" in capsys.readouterr().err
    assert victim.read_bytes() == before


def test_default_model_recipe_on_fewer_faces():
    mesh = build_default_model(subdivisions=1)
    assert mesh.n_faces == 56172 * 4
    # The scales displace the surface by up to SCALE_HEIGHT along the normal.
    from data_gen.default_model import SCALE_HEIGHT
    from meshlab_vis.geometry.distance import hausdorff
    from meshlab_vis.io.read import load_mesh

    base = load_mesh(bunny_path())
    d = hausdorff(mesh, base, samples=50000, low_samples=5000)
    assert SCALE_HEIGHT * 0.5 < d.high_to_low < SCALE_HEIGHT * 3
    assert np.allclose(np.linalg.norm(mesh.N, axis=1), 1.0)


def test_bake_command_writes_maps_and_json(tmp_path, capsys):
    from data_gen import displaced_plane, flat_plane
    from meshlab_vis.io.npz import save_npz
    from meshlab_vis.io.obj import save_obj

    high, _ = displaced_plane(n=128, amplitude=0.03)
    save_npz(high, tmp_path / "high.npz")
    save_obj(flat_plane(4), tmp_path / "low.obj")
    out = tmp_path / "bake"
    code = main(["bake", str(tmp_path / "high.npz"), str(tmp_path / "low.obj"), "--maps", "normal,height,ao,light",
                 "--res", "64", "--samples", "1", "--ao-rays", "8", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    for name in ("normal.png", "height.png", "ao.png", "light.png", "mask.png", "health.png", "bake.json"):
        assert (out / name).is_file()
    info = json.loads((out / "bake.json").read_text())
    assert info["miss_texels"] == 0 and info["rays"] > 0 and info["time_s"] > 0
    assert info["bake_rule"] == "cage" and info["health"]["covered_texels"] == 64 * 64
    assert info["health"]["inverted"]["texels"] == 0 and info["health"]["miss"]["fraction"] == 0.0
    assert info["parametrized"] is False  # the OBJ's UVs were kept
    assert info["height_range"][0] == pytest.approx(-0.03, abs=3e-3)


@pytest.mark.parametrize("options", [(), ("--green", "directx", "--bits", "16")])
def test_bake_command_exports_the_maps_it_writes(tmp_path, capsys, options):
    """The GLB's normal texture is the OpenGL 8-bit map: the same bytes as ``normal.png``
    with the default options, and as ``lod_normal.png`` (which the MTL names) when the
    options ask for another ``normal.png``, which then holds the DirectX 16-bit map."""
    from data_gen import displaced_plane, flat_plane
    from meshlab_vis.io.gltf import read_glb_mesh
    from meshlab_vis.io.images import load_map
    from meshlab_vis.io.npz import save_npz
    from meshlab_vis.io.obj import save_obj

    high, _ = displaced_plane(n=64, amplitude=0.03)
    save_npz(high, tmp_path / "high.npz")
    save_obj(flat_plane(4), tmp_path / "low.obj")
    out = tmp_path / "bake"
    code = main(["bake", str(tmp_path / "high.npz"), str(tmp_path / "low.obj"), "--maps", "normal", "--res", "32",
                 "--samples", "1", "--out", str(out), "--quiet", *options])
    assert code == 0, capsys.readouterr().err
    texture = read_glb_mesh((out / "lod.glb").read_bytes())["normal_png"]
    exported = "lod_normal.png" if options else "normal.png"
    assert (out / exported).read_bytes() == texture
    assert f"norm {exported}" in (out / "lod.mtl").read_text()
    opengl = load_map(out / exported)
    if options:
        assert (out / "normal.png").read_bytes()[24] == 16  # the IHDR's bit depth
        directx = load_map(out / "normal.png")
        np.testing.assert_allclose(directx[..., 1], 1 - opengl[..., 1], atol=1 / 255)
        np.testing.assert_allclose(directx[..., [0, 2]], opengl[..., [0, 2]], atol=1 / 255)
    else:
        assert not (out / "lod_normal.png").exists()


def test_bake_command_refuses_meshes_that_do_not_overlap(tmp_path, capsys):
    from data_gen import displaced_plane, flat_plane
    from meshlab_vis.io.npz import save_npz
    from meshlab_vis.io.obj import save_obj

    high, _ = displaced_plane(n=32)
    save_npz(high.replace(V=high.V + [0, 0, 3.0]), tmp_path / "high.npz")
    save_obj(flat_plane(2), tmp_path / "low.obj")
    code = main(["bake", str(tmp_path / "high.npz"), str(tmp_path / "low.obj"), "--res", "32",
                 "--samples", "1", "--cage", "0.1", "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 2
    assert "do not overlap" in capsys.readouterr().err
    assert not (tmp_path / "o" / "normal.png").exists()


def test_a_reader_that_stops_early_ends_the_command_quietly():
    """``meshlab-vis info MESH | head -1``: the reader has gone when the command writes;
    no traceback, no 'internal error'."""
    import os
    import subprocess
    import sys

    read, write = os.pipe()
    os.close(read)  # every write of the command then fails with a broken pipe
    try:
        done = subprocess.run([sys.executable, "-m", "apps.batch", "info", str(bunny_path())], stdout=write,
                              stderr=subprocess.PIPE, timeout=120)
    finally:
        os.close(write)
    assert done.returncode == 141
    assert done.stderr.decode() == ""
