"""The corpus benchmark: every corpus mesh through the one stage chain, beside the single
simplification passes on the same input at the same face count, in the same run.

Per mesh: the symmetric Hausdorff distance (max / mean, % of the bounding-box diagonal)
of our LOD, of pymeshlab's quadric edge collapse (topology and normals preserved, every
other parameter at pymeshlab's default) and of fast-simplification, and our ratios to the
better of the two (goals: max <= 1.1, mean <= 1.0); FLIP of the flat LOD and of the
normal-mapped LOD against the dense mesh and their ratio (goal <= 0.6); inverted texels
(baked tangent-space normals with z < 0, fraction of covered texels; goal <= 1%); the
atlas' utilization (goal >= 0.75) and L2 stretch (goal <= 1.02); the stage times and
the simplifier's pick.

Run: ``.venv/bin/python benchmarks/bench_corpus.py [--faces 500] [--only NAME ...]
[--res 1024] [--size 512] [--markdown]``. About 20-40 s per mesh on two cores.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from data_gen import corpus
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.simplify import fast_quadric, quadric_collapse
from meshlab_vis.geometry.uv_metrics import uv_report
from meshlab_vis.mesh import as_mesh
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import run_stages
from meshlab_vis.progress import Progress


def peers(high, faces: int) -> dict:
    """Hausdorff (and time) of each single pass on ``high`` at ``faces`` faces."""
    out = {}
    for name, run in (("qec", lambda: quadric_collapse(high.V, high.F, faces)),
                      ("fast", lambda: fast_quadric(high.V, high.F, faces))):
        start = time.perf_counter()
        V, F = run()
        seconds = time.perf_counter() - start
        out[name] = (hausdorff(high, as_mesh(V, F)), int(F.shape[0]), seconds)
    return out


def measure(name: str, options: Options) -> dict:
    """Our chain and the peers on corpus mesh ``name``: one row of the table."""
    high = corpus.load(name)
    diag = high.bbox_diagonal()
    progress = Progress(stream=None)
    results = run_stages(high, options, until="compare", progress=progress)
    simplified = results["simplify"]
    ours = results["hausdorff"]
    single = peers(high, options.faces)
    best_max = min(h.max for h, _, _ in single.values())
    best_mean = min(h.mean for h, _, _ in single.values())
    image, _ = results["compare"]
    bake = results["bake"]
    covered = bake.coverage > 0
    inverted = float((bake.normal_ts[..., 2][covered] < 0.0).mean()) if covered.any() else 0.0
    atlas = results["atlas"]
    uv = uv_report(atlas.mesh, resolution=options.res)
    return {
        "name": name, "faces_in": high.n_faces, "faces_out": simplified.mesh.n_faces,
        "ours": (100 * ours.max / diag, 100 * ours.mean / diag),
        "qec": (100 * single["qec"][0].max / diag, 100 * single["qec"][0].mean / diag, single["qec"][1]),
        "fast": (100 * single["fast"][0].max / diag, 100 * single["fast"][0].mean / diag, single["fast"][1]),
        "ratio_max": ours.max / max(best_max, 1e-300), "ratio_mean": ours.mean / max(best_mean, 1e-300),
        "flip_low": image["flip"]["low"], "flip_mapped": image["flip"]["mapped"],
        "flip_ratio": image["flip"]["mapped"] / max(image["flip"]["low"], 1e-12),
        "inverted": inverted, "utilization": uv["utilization"], "l2": uv["l2_stretch"],
        "method": simplified.method, "times": dict(progress.timings),
        "peer_times": {k: v[2] for k, v in single.items()},
    }


COLUMNS = ("mesh", "faces", "ours max/mean %", "QEC max/mean %", "fast max/mean %", "max ratio",
           "mean ratio", "FLIP low", "FLIP mapped", "FLIP ratio", "inverted %", "util.", "L2",
           "picked", "simplify s", "QEC s", "bake s", "total s")


def cells(row: dict) -> list[str]:
    t = row["times"]
    return [row["name"], f"{row['faces_in']:,}->{row['faces_out']}",
            f"{row['ours'][0]:.2f} / {row['ours'][1]:.3f}",
            f"{row['qec'][0]:.2f} / {row['qec'][1]:.3f}", f"{row['fast'][0]:.2f} / {row['fast'][1]:.3f}",
            f"{row['ratio_max']:.2f}", f"{row['ratio_mean']:.2f}", f"{row['flip_low']:.4f}",
            f"{row['flip_mapped']:.4f}", f"{row['flip_ratio']:.2f}", f"{100 * row['inverted']:.2f}",
            f"{row['utilization']:.3f}", f"{row['l2']:.3f}", row["method"], f"{t.get('simplify', 0):.1f}",
            f"{row['peer_times']['qec']:.1f}", f"{t.get('bake', 0):.1f}", f"{sum(t.values()):.1f}"]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--faces", type=int, default=500)
    parser.add_argument("--only", nargs="*", default=None, help="corpus names (default: all)")
    parser.add_argument("--res", type=int, default=None, help="bake resolution (default: the demo's)")
    parser.add_argument("--size", type=int, default=None, help="view size (default: the demo's)")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = parser.parse_args()
    changes = {k: v for k, v in (("res", args.res), ("view_size", args.size)) if v is not None}
    options = Options(faces=args.faces, **changes)
    names = args.only or list(corpus.CORPUS)
    print(f"== corpus: {len(names)} meshes at {args.faces} faces; load average at start {os.getloadavg()[0]:.1f}")
    rows = []
    for name in names:
        row = measure(name, options)
        rows.append(row)
        if not args.markdown:
            print("  " + "  ".join(f"{c}={v}" for c, v in zip(COLUMNS, cells(row))), flush=True)
    if args.markdown:
        print("| " + " | ".join(COLUMNS) + " |")
        print("|" + "---|" * len(COLUMNS))
        for row in rows:
            print("| " + " | ".join(cells(row)) + " |")
    r_max = [r["ratio_max"] for r in rows]
    r_mean = [r["ratio_mean"] for r in rows]
    flips = [r["flip_ratio"] for r in rows]
    print(f"\nHausdorff max ratio: worst {max(r_max):.2f} (goal <= 1.1), met on "
          f"{sum(r <= 1.1 for r in r_max)}/{len(rows)}; mean ratio: worst {max(r_mean):.2f} (goal <= 1.0), met on "
          f"{sum(r <= 1.0 for r in r_mean)}/{len(rows)}")
    print(f"FLIP ratio: median {np.median(flips):.2f} (goal <= 0.45), worst {max(flips):.2f} (goal <= 0.6); "
          f"inverted texels worst {100 * max(r['inverted'] for r in rows):.2f}% (goal <= 1%); utilization worst "
          f"{min(r['utilization'] for r in rows):.3f} (goal >= 0.75); L2 worst {max(r['l2'] for r in rows):.3f}")
    print(f"load average at end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
