"""The two bake rules side by side on the same LODs and atlases: suspicious texels and time.

For each mesh (``small_lods``: pymeshlab's samples, an analytic sphere, the layered hard
cases) the 500-face LOD is parametrized once and baked twice, with the cage rule (first
front face from the cage inwards) and the nearest-surface rule, at the same resolution,
samples and cage (the pipeline's default from the Hausdorff distance). Printed per mesh
and rule: inverted texels (tangent-space z < 0) in % of the covered texels, those of
them where the true surface turns more than 90 degrees from the LOD ("turned"), the
rest ("defect": the goal is <= 1%), fallback and miss texels, and the bake's seconds;
then the time ratio cage / nearest (both rules' kernels are loaded before the first
timing). Timings are noisy on a shared machine.

Run: ``.venv/bin/python benchmarks/bench_bake_rule.py [--res 1024] [--only NAME ...]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from small_lods import inputs, lod  # noqa: E402

from data_gen import displaced_sphere  # noqa: E402

from meshlab_vis.bake.maps import bake_maps, default_cage  # noqa: E402
from meshlab_vis.geometry.atlas import build_atlas  # noqa: E402
from meshlab_vis.geometry.distance import hausdorff  # noqa: E402
from meshlab_vis.geometry.normals import vertex_normals  # noqa: E402
from meshlab_vis.geometry.rays import RayScene  # noqa: E402
from meshlab_vis.geometry.tangents import compute_tangents  # noqa: E402

RULES = ("cage", "nearest")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--res", type=int, default=1024)
    ap.add_argument("--samples", type=int, default=4)
    ap.add_argument("--only", nargs="*", default=None, help="mesh names")
    args = ap.parse_args(argv)
    print(f"{'mesh':<20} {'rule':<8} {'inverted%':>9} {'turned%':>8} {'defect%':>8} {'fallback%':>9} "
          f"{'miss%':>6} {'bake s':>7}")
    worst = {rule: 0.0 for rule in RULES}
    # Load (or compile) both rules' kernels before anything is timed.
    sphere, _ = displaced_sphere(subdivisions=3)
    small = compute_tangents(build_atlas(sphere, resolution=64, gutter=2).mesh)
    for rule in RULES:
        bake_maps(sphere, small, res=64, samples=1, cage=0.05, rule=rule)
    for name, high in inputs(args.only).items():
        if high.N is None:
            high = high.replace(N=vertex_normals(high.V, high.F))
        low = lod(high)
        cage = default_cage(hausdorff(high, low).max, high.bbox_diagonal())
        low = compute_tangents(build_atlas(low, resolution=args.res).mesh)
        scene = RayScene(high.V, high.F)
        times = {}
        for rule in RULES:
            t0 = time.perf_counter()
            result = bake_maps(high, low, res=args.res, samples=args.samples, cage=cage, scene=scene,
                               object_space=False, rule=rule)
            times[rule] = time.perf_counter() - t0
            h = result.stats["health"]
            pct = {k: 100 * h[k]["fraction"] for k in ("inverted", "turned", "defect", "fallback", "miss")}
            worst[rule] = max(worst[rule], pct["defect"])
            print(f"{name:<20} {rule:<8} {pct['inverted']:9.3f} {pct['turned']:8.3f} {pct['defect']:8.3f} "
                  f"{pct['fallback']:9.3f} {pct['miss']:6.3f} {times[rule]:7.2f}")
        print(f"{'':<20} time cage / nearest {times['cage'] / times['nearest']:.2f}")
    print("worst defect% " + ", ".join(f"{rule} {worst[rule]:.3f}" for rule in RULES))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
