"""An STL soup against the OBJ of the same smooth closed shape, through the demo pipeline
at its default sizes: Hausdorff distances and FLIP ratio of both LODs, and of the soup
read without the weld (what STL input gave before it), in the same run.

Run: ``.venv/bin/python benchmarks/bench_stl_lod.py [--subdivisions 6]``.
"""

from __future__ import annotations

import argparse
import struct
import tempfile
import time
from pathlib import Path

import numpy as np

from data_gen import displaced_sphere
from meshlab_vis.io.obj import save_obj
from meshlab_vis.io.read import read_mesh
from meshlab_vis.pipeline.demo import run_demo
from meshlab_vis.pipeline.options import Options


def save_binary_stl(mesh, path: Path) -> None:
    rows = np.zeros(mesh.n_faces, [("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rows["v"] = mesh.V[mesh.F]
    path.write_bytes(b"binary soup".ljust(80) + struct.pack("<I", mesh.n_faces) + rows.tobytes())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--subdivisions", type=int, default=6, help="icosphere subdivisions of the shape")
    args = parser.parse_args()
    shape, _ = displaced_sphere(subdivisions=args.subdivisions, amplitude=0.03, frequency=5.0)
    shape = shape.replace(N=None, V=shape.V.astype(np.float32).astype(np.float64))
    options = Options()
    print(f"shape: displaced sphere, {shape.n_faces:,} faces; demo defaults: {options.faces} faces, "
          f"{options.res}^2 map, {options.samples} samples, {options.view_size} px views")
    with tempfile.TemporaryDirectory() as tmp:
        obj, stl = Path(tmp) / "shape.obj", Path(tmp) / "shape.stl"
        save_obj(shape, obj)
        save_binary_stl(shape, stl)
        rows = []
        for label, path, weld in (("OBJ", obj, None), ("STL (welded)", stl, None), ("STL unwelded", stl, False)):
            start = time.perf_counter()
            mesh, w = read_mesh(path, weld=weld)
            m = run_demo(mesh, path, options).metrics
            h = m["hausdorff"]
            rows.append((label, mesh.n_vertices, h["max"], h["mean"], m["flip"]["low"], m["flip"]["mapped"],
                         m["flip_ratio_mapped_to_low"], time.perf_counter() - start))
    print(f"{'input':<14} {'vertices':>9} {'Hausdorff':>10} {'mean':>9} {'FLIP low':>9} {'mapped':>8} "
          f"{'ratio':>6} {'time s':>7}")
    for r in rows:
        print(f"{r[0]:<14} {r[1]:>9,} {r[2]:>10.5f} {r[3]:>9.5f} {r[4]:>9.4f} {r[5]:>8.4f} {r[6]:>6.3f} {r[7]:>7.1f}")
    ref = rows[0]
    print(f"STL / OBJ: Hausdorff {rows[1][2] / ref[2]:.3f}, mean {rows[1][3] / ref[3]:.3f}; "
          f"FLIP ratio STL {rows[1][6]:.3f} (goal <= 0.6)")


if __name__ == "__main__":
    main()
