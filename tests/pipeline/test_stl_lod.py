"""An STL (a triangle soup) of a smooth closed shape gives an LOD as good as the same
shape from an OBJ: the same Hausdorff distance and a normal map that pays (FLIP ratio
<= 0.6), because the reader welds the soup back into one surface."""

import struct

import numpy as np
import pytest

from data_gen import displaced_sphere
from meshlab_vis.io.obj import save_obj
from meshlab_vis.io.read import load_mesh, read_mesh
from meshlab_vis.pipeline.demo import run_demo
from meshlab_vis.pipeline.options import Options

#: The goal's bound on FLIP(LOD + normal map) / FLIP(LOD).
FLIP_RATIO_MAX = 0.6


def save_binary_stl(mesh, path):
    tri = mesh.V[mesh.F].astype("<f4")
    normals = np.zeros((mesh.n_faces, 3), "<f4")
    rows = np.zeros(mesh.n_faces, [("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rows["n"], rows["v"] = normals, tri
    path.write_bytes(b"binary soup".ljust(80) + struct.pack("<I", mesh.n_faces) + rows.tobytes())


def lod_metrics(path, options, weld=None):
    high = load_mesh(path, weld=weld)
    return run_demo(high, path, options).metrics


def test_stl_soup_gives_the_lod_of_the_obj(tmp_path):
    shape, _ = displaced_sphere(subdivisions=5, amplitude=0.03, frequency=5.0)
    shape = shape.replace(N=None)
    # The STL stores float32 positions: give the OBJ the same ones, so both hold one shape.
    shape = shape.replace(V=shape.V.astype(np.float32).astype(np.float64))
    save_obj(shape, tmp_path / "shape.obj")
    save_binary_stl(shape, tmp_path / "shape.stl")
    stl, weld = read_mesh(tmp_path / "shape.stl")
    assert (weld.before, weld.after) == (3 * shape.n_faces, shape.n_vertices)

    # 256 px: the views frame the bounding box's corners with a margin, so a sphere
    # spans about 58% of the view; at 160 px the two ratios' pixel noise (0.03-0.06
    # apart) nears the tolerance.
    options = Options(faces=300, res=128, samples=1, view_size=256, frame_repeats=1, shadows=False)
    obj_m = lod_metrics(tmp_path / "shape.obj", options)
    stl_m = lod_metrics(tmp_path / "shape.stl", options)
    # The welded soup lists its vertices in another order than the OBJ, so the simplifier
    # breaks ties differently: the same distances up to that (the maxima move more).
    for key, rel in (("max", 0.1), ("high_to_low", 0.1), ("mean", 0.05), ("rms", 0.05)):
        assert stl_m["hausdorff"][key] == pytest.approx(obj_m["hausdorff"][key], rel=rel), (key, stl_m["hausdorff"],
                                                                                            obj_m["hausdorff"])
    assert stl_m["flip_ratio_mapped_to_low"] <= FLIP_RATIO_MAX, stl_m["flip"]
    assert stl_m["flip_ratio_mapped_to_low"] == pytest.approx(obj_m["flip_ratio_mapped_to_low"], abs=0.05)
