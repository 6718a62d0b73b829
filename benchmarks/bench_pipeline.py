"""The headline pipeline on the cached default model: stage times, and the staged
simplification against a single-pass pymeshlab quadric edge collapse of the same mesh
(time ratio and Hausdorff distance of both LODs), measured in the same run.

Run: ``.venv/bin/python benchmarks/bench_pipeline.py [--faces 500] [--skip-single-pass]``.
The single pass takes about 85 s on two cores.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from data_gen import default_model
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.simplify import _qec, simplify
from meshlab_vis.mesh import as_mesh
from meshlab_vis.pipeline.demo import run_demo
from meshlab_vis.pipeline.options import Options
from meshlab_vis.progress import Progress


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--faces", type=int, default=500)
    parser.add_argument("--skip-single-pass", action="store_true")
    args = parser.parse_args()

    default_model()  # build the cache outside the timings (loaded again below, as the demo does)
    print("== meshlab-vis demo stages (default options, cached default model)")
    progress = Progress(stream=None)
    start = time.perf_counter()
    with progress.stage("load"):
        high, path = default_model()
    result = run_demo(high, path, Options(faces=args.faces), progress)
    wall = time.perf_counter() - start
    for name, seconds in progress.timings.items():
        print(f"  {name:<14s} {seconds:7.2f} s")
    print(f"  {'total':<14s} {wall:7.2f} s  (goal < 60 s, aim 20 s)")
    m = result.metrics
    print(f"  FLIP low {m['flip']['low']:.4f}  mapped {m['flip']['mapped']:.4f}  ratio "
          f"{m['flip_ratio_mapped_to_low']:.3f} (goal <= 0.6)")
    print(f"  frame high {m['frame_time_s']['high']:.3f} s  mapped {m['frame_time_s']['mapped']:.4f} s  ratio "
          f"{m['frame_time_ratio_mapped_to_high']:.4f} (goal <= 0.05)")

    high = result.high
    print(f"== simplification {high.n_faces:,} -> {args.faces} faces")
    start = time.perf_counter()
    staged = simplify(high, faces=args.faces).mesh
    t_staged = time.perf_counter() - start
    h_staged = hausdorff(high, staged)
    print(f"  staged (fast pre-pass + QEC): {t_staged:7.2f} s  Hausdorff max {h_staged.max:.5f} mean {h_staged.mean:.5f}")
    if args.skip_single_pass:
        return
    start = time.perf_counter()
    V, F = _qec(high.V, high.F, args.faces)
    t_single = time.perf_counter() - start
    single = as_mesh(V, F)
    h_single = hausdorff(high, single)
    print(f"  single-pass pymeshlab QEC   : {t_single:7.2f} s  Hausdorff max {h_single.max:.5f} mean {h_single.mean:.5f}")
    print(f"  speed-up {t_single / t_staged:.1f}x; Hausdorff ratio staged / single "
          f"max {h_staged.max / h_single.max:.2f}, mean {h_staged.mean / h_single.mean:.2f}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
