"""Baking speed and exactness, against peers measured in the same run.

1. Exactness and speed vs pymeshlab's closest-point transfer
   (``transfer_attributes_to_texture_per_vertex``, vertex normals -> texture) on an
   analytic displaced sphere: same meshes, same atlas, same resolution; object-space
   angular error of both against the exact normals, and the time ratio.
2. The default model (3.6M triangles): a 2048^2 tangent-space normal map with 4
   samples per texel, acceleration structure included; rays/s as a fraction of a
   plain coherent-ray throughput measured on the same scene in the same run; with the
   default cage rule and the nearest-surface rule, two runs each, and the ratios of
   their second runs (wall and CPU seconds).

Run: ``.venv/bin/python benchmarks/bench_bake.py [--res 2048] [--skip-sphere] [--skip-default]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from data_gen import default_model, displaced_sphere
from meshlab_vis.bake.images import decode_normals
from meshlab_vis.bake.maps import bake_maps, default_cage
from meshlab_vis.bake.raster import rasterize_uv
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.geometry.tangents import compute_tangents


def angular_error(normals: np.ndarray, low, exact, res: int) -> np.ndarray:
    """Degrees between baked object-space normals (res, res, 3) and the exact normal at
    each covered texel centre's point on the low surface."""
    s = rasterize_uv(low.UV, low.FUV, res, 1)
    p = np.einsum("kc,kcd->kd", s.bary.astype(np.float64), low.V[low.F[s.face]])
    baked = normals.reshape(-1, 3)[s.texel]
    baked = baked / np.linalg.norm(baked, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(baked * exact(p), axis=1), -1, 1)))


def pymeshlab_transfer(high, low, res: int) -> tuple[np.ndarray, float]:
    """Object-space normal texture by pymeshlab's closest-point transfer; (map, seconds)."""
    import imageio.v3 as iio
    import pymeshlab

    with tempfile.TemporaryDirectory() as tmp:
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(high.V, high.F.astype(np.int32), v_normals_matrix=high.N))
        ms.add_mesh(pymeshlab.Mesh(low.V, low.F.astype(np.int32), v_normals_matrix=low.N,
                                   w_tex_coords_matrix=low.UV[low.FUV].reshape(-1, 2)))
        name = "transfer.png"  # pymeshlab saves textures next to the mesh file
        start = time.perf_counter()
        ms.transfer_attributes_to_texture_per_vertex(
            sourcemesh=0, targetmesh=1, attributeenum="Vertex Normal", textname=name, textw=res, texth=res,
            pullpush=True,
        )
        seconds = time.perf_counter() - start
        ms.set_current_mesh(1)
        ms.save_current_mesh(str(Path(tmp) / "low.obj"))
        img = iio.imread(Path(tmp) / name)[..., :3].astype(np.float64) / 255.0
    return decode_normals(np.flipud(img)), seconds


def coherent_throughput(scene: RayScene, V: np.ndarray, n: int = 4_000_000) -> tuple[float, float]:
    """Rays/s of a grid of parallel rays across the model's bounding box (coherent):
    per wall second and per CPU second (all threads; robust to other processes' load)."""
    lo, hi = V.min(0), V.max(0)
    side = int(np.sqrt(n))
    x, y = np.meshgrid(np.linspace(lo[0], hi[0], side), np.linspace(lo[1], hi[1], side))
    o = np.column_stack([x.ravel(), y.ravel(), np.full(side * side, lo[2] - 0.1)])
    d = np.tile([0.0, 0.0, 1.0], (side * side, 1))
    start, cpu = time.perf_counter(), time.process_time()
    scene.intersect(o, d)
    return side * side / (time.perf_counter() - start), side * side / (time.process_time() - cpu)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--res", type=int, default=2048)
    parser.add_argument("--skip-default", action="store_true")
    parser.add_argument("--skip-sphere", action="store_true")
    args = parser.parse_args()
    if not args.skip_sphere:
        sphere_vs_pymeshlab()
    if not args.skip_default:
        default_model_bake(args.res)


def sphere_vs_pymeshlab() -> None:

    print("== exactness vs pymeshlab closest-point transfer (displaced sphere)")
    high, exact = displaced_sphere(subdivisions=7, amplitude=0.03, frequency=7.0)
    low = simplify(high, faces=800).mesh
    low = compute_tangents(build_atlas(low, resolution=1024, gutter=4).mesh)
    cage = default_cage(hausdorff(high, low).max, high.bbox_diagonal())
    res = 1024
    start = time.perf_counter()
    ours = bake_maps(high, low, res=res, samples=4, cage=cage)
    t_ours = time.perf_counter() - start
    theirs, t_theirs = pymeshlab_transfer(high, low, res)
    e_ours = angular_error(ours.normal_os, low, exact, res)
    e_theirs = angular_error(theirs, low, exact, res)
    print(f"  high {high.n_faces:,} faces, low {low.n_faces} faces, {res}x{res}")
    print(f"  meshlab_vis (4 samples): {t_ours:6.2f} s   mean {e_ours.mean():.3f} deg  p99 {np.percentile(e_ours, 99):.3f} deg")
    print(f"  pymeshlab transfer     : {t_theirs:6.2f} s   mean {e_theirs.mean():.3f} deg  p99 {np.percentile(e_theirs, 99):.3f} deg")
    print(f"  time ratio ours / pymeshlab = {t_ours / t_theirs:.2f}; error ratio = {e_ours.mean() / e_theirs.mean():.2f}")


def default_model_bake(res: int) -> None:
    print(f"== default model: {res}^2 tangent-space normal map, 4 samples/texel")
    high, _ = default_model()
    low = simplify(high, faces=500).mesh
    low = compute_tangents(build_atlas(low, resolution=res, gutter=4).mesh)
    cage = default_cage(hausdorff(high, low).max, high.bbox_diagonal())
    second = {}
    for rule, run in ((rule, run) for rule in ("cage", "nearest") for run in ("first", "second")):
        start = time.perf_counter()
        # The scene starts its BVH build at once; bake_maps rasterizes meanwhile.
        scene = RayScene(high.V, high.F)
        result = bake_maps(high, low, res=res, samples=4, cage=cage, scene=scene, object_space=False, rule=rule)
        total = time.perf_counter() - start
        st = result.stats
        if run == "second":
            second[rule] = (total, st["trace_cpu_s"])
        plain, plain_cpu = coherent_throughput(scene, high.V)
        per_cpu = st["trace_rays"] / st["trace_cpu_s"]
        print(f"  {rule} rule, {run} run: total {total:.2f} s, time_s {st['time_s']:.2f} s, BVH included")
        print(f"    stages (wall): BVH build {st['build_s']:.2f} s on Embree's threads, beside it raster "
              f"{st['raster_s']:.2f} s and kernel loading {st['prepare_s']:.2f} s, then waiting for the BVH "
              f"{st['build_wait_s']:.2f} s; trace+shade {st['trace_s']:.2f} s on all cores; retries "
              f"{st['retry_s']:.2f} s; fill {st['fill_s']:.2f} s on all cores")
        print(f"    trace+shade CPU {st['trace_cpu_s']:.2f} s: frames {st['frames_cpu_s']:.2f}, rays "
              f"{st['rays_cpu_s']:.2f}, shading {st['shade_cpu_s']:.2f} (worker threads; the rest is the "
              f"main thread and bookkeeping)")
        print(f"    rays {st['rays']:,} ({st['rays'] / st['samples_total']:.2f} per sample) at "
              f"{st['rays_per_s'] / 1e6:.2f} M/s; plain coherent rays {plain / 1e6:.2f} M/s; "
              f"fraction {st['rays_per_s'] / plain:.2f}; samples {st['samples_total'] / st['trace_s'] / 1e6:.2f} M/s")
        print(f"    per CPU second (load-independent): {per_cpu / 1e6:.2f} M/s vs plain {plain_cpu / 1e6:.2f} M/s, "
              f"fraction {per_cpu / plain_cpu:.2f}; load average {os.getloadavg()[0]:.2f}")
        print(f"    miss texels {st['miss_texels']} of {st['covered_texels']:,} covered; closest-point fallback "
              f"{st['closest_point_samples']} of {st['samples_total']:,} samples")
        health = st["health"]
        print("    health: " + ", ".join(f"{k} {health[k]['texels']} ({100 * health[k]['fraction']:.4f}%)"
                                         for k in ("inverted", "defect", "fallback", "miss")))
    print(f"  cage / nearest (second runs): wall {second['cage'][0] / second['nearest'][0]:.2f}, "
          f"trace+shade CPU {second['cage'][1] / second['nearest'][1]:.2f}")


if __name__ == "__main__":
    main()
