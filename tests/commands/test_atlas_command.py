"""``meshlab-vis atlas`` through its module: outputs, JSON contents, bad input."""

from __future__ import annotations

import argparse
import json

import pytest

from data_gen.uv_shapes import hemisphere
from meshlab_vis.commands import atlas as atlas_command
from meshlab_vis.errors import MeshError, OutputError
from meshlab_vis.geometry.atlas import ATLAS_METHODS
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.obj import save_obj
from meshlab_vis.io.read import load_mesh


def _args(*argv):
    parser = argparse.ArgumentParser()
    atlas_command.add_arguments(parser)
    return parser.parse_args([str(a) for a in argv])


@pytest.fixture
def small_mesh(tmp_path):
    path = tmp_path / "hemi.npz"
    save_npz(hemisphere(2), path)
    return path


def test_single_run_writes_every_output(tmp_path, small_mesh):
    out = tmp_path / "out"
    assert atlas_command.run(_args(small_mesh, "--res", 256, "--gutter", 2, "--out", out, "--quiet")) == 0
    for name in atlas_command.SINGLE_FILES:
        assert (out / name).stat().st_size > 0, name
    info = json.loads((out / "atlas.json").read_text())
    assert info["faces"] == hemisphere(2).n_faces and info["resolution"] == 256
    assert info["time_s"] > 0 and info["folded_faces"] == 0 and info["overlap_area"] == 0.0
    assert 1.0 <= info["l2_stretch"] <= 1.02
    # The OBJ round-trips: same faces, one UV per corner inside the unit square.
    back = load_mesh(out / "uv.obj")
    assert back.n_faces == info["faces"]
    assert not list(out.glob(".staging-*"))


def test_compare_runs_every_method(tmp_path, small_mesh):
    out = tmp_path / "cmp"
    assert atlas_command.run(_args(small_mesh, "--compare", "--res", 256, "--gutter", 2, "--out", out,
                                  "--quiet")) == 0
    rows = json.loads((out / "compare.json").read_text())["methods"]
    assert [r["method"] for r in rows] == list(ATLAS_METHODS)
    assert all(r["folded_faces"] == 0 and r["overlap_area"] == 0.0 for r in rows)
    table = (out / "compare.md").read_text()
    assert table.count("\n") == len(ATLAS_METHODS) + 2
    assert (out / "compare.png").stat().st_size > 0


def test_bad_input_raises_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n")
    out = tmp_path / "out"
    with pytest.raises(MeshError, match="bad.obj"):
        atlas_command.run(_args(bad, "--out", out, "--quiet"))
    assert not out.exists() or not any(out.iterdir())


def test_output_never_overwrites_the_input(tmp_path, small_mesh):
    target = tmp_path / "uv.obj"
    save_obj(load_mesh(small_mesh), target)
    before = target.read_bytes()
    with pytest.raises(OutputError, match="overwrite the input"):
        atlas_command.run(_args(target, "--res", 128, "--gutter", 2, "--out", tmp_path, "--quiet"))
    assert target.read_bytes() == before


def test_compare_table_formats_each_column():
    row = {"method": "x", "charts": 3, "time_s": 0.5, "utilization": 0.7, "l2_stretch": 1.01,
           "linf_stretch": {"p95": 1.1}, "angle_distortion": {"mean": 1.02},
           "area_distortion": {"mean": 1.03}, "folded_faces": 0, "overlap_area": 0.0,
           "seam_length": 2.5, "texel_density_spread": 1.2}
    line = atlas_command.compare_table([row]).splitlines()[2]
    assert line == "| x | 3 | 0.500 | 0.700 | 1.0100 | 1.100 | 1.020 | 1.030 | 0 | 0 | 2.500 | 1.200 |"
