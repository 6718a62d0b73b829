"""Atlases against xatlas on the same meshes, and the disk unfoldings on a 100k-vertex disk.

Inputs: the Stanford bunny (56,172 faces) and its 500-face LOD (the pipeline's
simplification). Both tools are timed in this run on the same input, without import or
file I/O (ours also split into charting and packing); utilization is UV area over atlas
area and L2 stretch is Sander's normalized stretch, computed by the same functions for
both. xatlas runs twice: with its default
options (as the issue quotes it) and at 1024 px with a 4-texel padding. The first call of
ours in the process (imports, numba's cached loops) is printed on its own and not timed
with the rest.

A second table (``--lods``) covers the 500-face LODs of ``small_lods`` (pymeshlab's
sample meshes, an analytic sphere, the layered hard cases) at 1024 px, gutter 4:
utilization, L2 stretch, folds and overlap, and the time against the same atlas with
everything past the first packing turned off (``ATLAS_DENSITY.target`` 0: no merging of
small charts, no tries past the search), measured in this run.

Run: ``.venv/bin/python benchmarks/bench_atlas.py [--repeats 3] [--lods]`` after
``pip install -r benchmarks/requirements.txt`` (xatlas is a benchmark-only dependency).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from data_gen import bunny_path
from data_gen.uv_shapes import disk_grid
from meshlab_vis.geometry import parametrize as pz
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.geometry.uv_metrics import clockwise_faces, folded_faces, l2_stretch, overlap_area, utilization
from meshlab_vis.io.read import load_mesh
from meshlab_vis.progress import Progress

RES = 1024
GUTTER = 4


def best_time(fn, repeats: int):
    """The fastest of ``repeats`` runs of ``fn()`` and its last result."""
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def measure(V, F, UV, FUV) -> dict:
    return {
        "utilization": utilization(UV, FUV),
        "l2": l2_stretch(V, F, UV, FUV),
        "folds": int(folded_faces(V, F, UV, FUV).size),
        "clockwise": int(clockwise_faces(UV, FUV).size),
        "overlap": overlap_area(UV, FUV, RES),
    }


def run_ours(mesh, repeats: int) -> dict:
    """Our atlas, timed, with the share of packing (from the stage's progress message)."""
    best = {"time": float("inf")}
    for _ in range(repeats):
        marks = {}

        def note(stage, fraction, message):
            if message == "packing":
                marks.setdefault("packing", time.perf_counter())

        start = time.perf_counter()
        atlas = build_atlas(mesh, resolution=RES, gutter=GUTTER, progress=Progress(note, stream=None))
        end = time.perf_counter()
        if end - start < best["time"]:
            best = {"time": end - start, "packing": end - marks["packing"], "atlas": atlas}
    m = best["atlas"].mesh
    return {"time": best["time"], "packing": best["packing"], "charts": best["atlas"].n_charts,
            **measure(m.V, m.F, m.UV, m.FUV)}


def run_xatlas(mesh, repeats: int, *, sized: bool) -> dict:
    import xatlas

    def once():
        atlas = xatlas.Atlas()
        atlas.add_mesh(mesh.V.astype(np.float32), mesh.F.astype(np.uint32))
        pack = xatlas.PackOptions()
        if sized:
            pack.resolution = RES
            pack.padding = GUTTER
        atlas.generate(xatlas.ChartOptions(), pack)
        return atlas

    t, atlas = best_time(once, repeats)
    vmapping, indices, uvs = atlas[0]
    # Texel space scaled by the longer side: isotropic, so stretch is not distorted by a
    # non-square atlas; utilization is over the atlas rectangle.
    w, h = atlas.width, atlas.height
    texel = uvs * np.array([w, h])
    UV = texel / max(w, h)
    FUV = indices.astype(np.int64)
    F = vmapping[FUV].astype(np.int64)
    assert np.array_equal(F, mesh.F), "xatlas reordered faces"
    out = measure(mesh.V, mesh.F, UV, FUV)
    out["utilization"] = out["utilization"] * max(w, h) ** 2 / (w * h)
    return {"time": t, "charts": atlas.chart_count, "size": f"{w}x{h}", **out}


def print_rows(name: str, rows: dict) -> None:
    print(f"== {name}")
    print(f"  {'':22s} {'time s':>8s} {'charts':>6s} {'util':>6s} {'L2':>7s} {'folds':>5s} {'cw':>6s} "
          f"{'overlap':>8s}")
    for label, r in rows.items():
        extra = f"  ({r['size']})" if "size" in r else ""
        if "packing" in r:
            extra = f"  (charts {r['time'] - r['packing']:.3f} s, packing {r['packing']:.3f} s)"
        print(f"  {label:22s} {r['time']:8.3f} {r['charts']:6d} {r['utilization']:6.3f} {r['l2']:7.4f} "
              f"{r['folds']:5d} {r['clockwise']:6d} {r['overlap']:8.2g}{extra}")
    ours = rows["meshlab_vis"]
    for label, r in rows.items():
        if label == "meshlab_vis":
            continue
        print(f"  ours / {label}: time {ours['time'] / r['time']:.2f}x, utilization "
              f"{ours['utilization'] / r['utilization']:.3f}x, L2 stretch {ours['l2'] / r['l2']:.4f}x")


def disk_timings(repeats: int) -> None:
    disk = disk_grid(316)
    print(f"== disk unfoldings on a {disk.n_vertices:,}-vertex disk (goals: LSCM < 2 s, harmonic < 1 s)")
    for method in ("lscm", "harmonic", "harmonic-uniform", "lscm-free"):
        t, _ = best_time(lambda: pz.unfold(disk.V, disk.F, method), repeats)
        print(f"  {method:18s} {t:7.3f} s")


def lod_table(repeats: int) -> None:
    """Utilization and time on the small LODs, against the search stopping at its first fit."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from small_lods import inputs, lod

    from meshlab_vis.geometry import atlas as atlas_module
    from meshlab_vis.geometry import packing

    searching = packing.ATLAS_DENSITY
    first_fit = dataclasses.replace(searching, target=0.0)
    print(f"== 500-face LODs at {RES} px, gutter {GUTTER} (target utilization {searching.target})")
    print(f"  {'mesh':20s} {'util':>6s} {'L2':>7s} {'folds':>5s} {'overlap':>8s} {'time s':>7s} "
          f"{'first fit':>9s} {'util':>6s} {'ratio':>6s}")
    worst = 1.0
    for name, high in inputs().items():
        low = lod(high)
        rows = {}
        for label, knobs in (("search", searching), ("first", first_fit)):
            packing.ATLAS_DENSITY = atlas_module.ATLAS_DENSITY = knobs
            t, atlas = best_time(lambda: build_atlas(low, resolution=RES, gutter=GUTTER), repeats)
            m = atlas.mesh
            rows[label] = {"time": t, **measure(m.V, m.F, m.UV, m.FUV)}
        packing.ATLAS_DENSITY = atlas_module.ATLAS_DENSITY = searching
        r, f = rows["search"], rows["first"]
        worst = min(worst, r["utilization"])
        print(f"  {name:20s} {r['utilization']:6.3f} {r['l2']:7.4f} {r['folds']:5d} {r['overlap']:8.2g} "
              f"{r['time']:7.3f} {f['time']:9.3f} {f['utilization']:6.3f} {r['time'] / f['time']:6.2f}")
    print(f"  lowest utilization {worst:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3,
                        help="runs per timing (the fastest counts); the LOD's atlases run 5x as often")
    parser.add_argument("--skip-disk", action="store_true")
    parser.add_argument("--lods", action="store_true", help="only the table of small LODs")
    args = parser.parse_args()
    if args.lods:
        lod_table(args.repeats)
        return

    bunny = load_mesh(bunny_path())
    lod = simplify(bunny, faces=500).mesh
    # The first call imports libigl and loads (or, on a fresh checkout, compiles) the
    # compiled packing and chart-graph loops: timed and printed, then left out of the
    # timings below.
    start = time.perf_counter()
    build_atlas(lod)
    print(f"== first build_atlas call in this process (imports, compiled loops loaded or "
          f"compiled): {time.perf_counter() - start:.3f} s")
    for name, mesh in ((f"{lod.n_faces}-face bunny LOD", lod), (f"{bunny.n_faces:,}-face bunny", bunny)):
        # A 500-face atlas takes tens of milliseconds: more runs keep the best of them
        # clear of scheduling noise.
        repeats = 5 * args.repeats if mesh.n_faces < 10_000 else 1
        rows = {
            "meshlab_vis": run_ours(mesh, repeats),
            "xatlas default": run_xatlas(mesh, repeats, sized=False),
            f"xatlas {RES} pad {GUTTER}": run_xatlas(mesh, repeats, sized=True),
        }
        print_rows(name, rows)
    if not args.skip_disk:
        disk_timings(args.repeats)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
