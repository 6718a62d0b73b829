"""Compile every numba loop once, right after install: ``python -m meshlab_vis.precompile``.

numba compiles a loop on its first call and keeps the machine code in its on-disk cache
(next to the sources); later processes load it in well under a second. On a fresh
install the first compile of the atlas's and the baker's loops takes most of a minute,
so ``make`` runs this once after installing, on both cores: one process builds the atlas
of a small closed cylinder (chart graph, unfoldings, checks), the other packs a small
chart and loads the baker's kernels and the ray kernels (packing is the atlas's last
step: by the time the first process gets there it finds the loops in the cache).
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor

from data_gen.scenes import icosphere
from data_gen.uv_shapes import closed_cylinder
from meshlab_vis.bake import kernels
from meshlab_vis.geometry import ray_kernels
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.packing import pack
from meshlab_vis.geometry.rays import RayScene


def warm_atlas(**options) -> float:
    """Build the atlas of a small closed cylinder (``options`` as for ``build_atlas``):
    imports the solvers and loads (or compiles) the loops that method uses. Returns the
    seconds it took."""
    start = time.perf_counter()
    build_atlas(closed_cylinder(n_around=12, n_along=3), **options)
    return time.perf_counter() - start


def _packing_and_bake_loops() -> float:
    import numpy as np

    start = time.perf_counter()
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    pack([(square, np.array([[0, 1, 2], [0, 2, 3]]))], resolution=64, gutter=2)
    sphere = icosphere(1)
    scene = RayScene(sphere.V, sphere.F)
    scene.wait()
    kernels.warm_up()
    if scene.handle is not None:  # Embree's library is visible to the JIT linker
        ray_kernels.warm_up()
    return time.perf_counter() - start


def main() -> int:
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=2) as pool:
        jobs = {"atlas": pool.submit(warm_atlas), "packing + bake": pool.submit(_packing_and_bake_loops)}
        times = {name: job.result() for name, job in jobs.items()}
    print("compiled loops ready: " + ", ".join(f"{name} {t:.1f} s" for name, t in times.items())
          + f" ({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
