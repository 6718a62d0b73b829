"""``meshlab-vis atlas``: parametrize a mesh into a texture atlas and measure it.

``meshlab-vis atlas INPUT [--method M] [--res 1024] [--gutter 4] [--out DIR]`` writes

- ``uv.obj``: the mesh with one ``vt`` per UV corner (seams split);
- ``atlas.json``: the distortion metrics, chart count and ``time_s`` (the
  parametrization alone: no start-up, no file I/O, no pictures);
- ``uv_layout.png``: the layout coloured by L2 stretch with chart outlines;
- ``charts.png``: the charts on the mesh; ``checker.png``: a checkerboard on the mesh;
- ``sheet.png``: charts on the mesh, the base mesh, the atlas before pull-push filling
  and the textured base mesh (a checkerboard);
- ``atlas_sequence.png``: the same four panels with the mesh's own colour (textures,
  vertex colours) baked onto its new atlas (``report.atlas_sequence``), or with its
  normal map shading when it has no colour.

``--compare`` runs every method on the same mesh and writes ``compare.json``,
``compare.md`` (one table) and ``compare.png`` (the layouts side by side).
Every file is staged and renamed into ``DIR`` only when all exist.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from meshlab_vis.analysis import uv_figures as fig
from meshlab_vis.commands.arguments import add_up_argument
from meshlab_vis.commands.inputs import MESH_HELP, add_input_options
from meshlab_vis.commands.precompile import warm_atlas
from meshlab_vis.defaults import ATLAS, OUT
from meshlab_vis.geometry.atlas import ATLAS_METHODS, build_atlas
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.up_axis import detect_up
from meshlab_vis.geometry.uv_metrics import face_distortion, uv_report
from meshlab_vis.io.images import write_png_atomic
from meshlab_vis.io.obj import save_obj
from meshlab_vis.io.output import staged_output, write_json
from meshlab_vis.io.read import load_mesh
from meshlab_vis.progress import Progress
from meshlab_vis.report.atlas_sequence import atlas_sequence
from meshlab_vis.report.figures import labelled_row, resize_box

SINGLE_FILES = ("uv.obj", "atlas.json", "uv_layout.png", "charts.png", "checker.png", "sheet.png",
                "atlas_sequence.png")
COMPARE_FILES = ("compare.json", "compare.md", "compare.png")
#: Side of the rendered views and the layout images, pixels.
VIEW_SIZE = 640


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``meshlab-vis atlas``."""
    parser.add_argument("input", type=Path, help=MESH_HELP)
    add_input_options(parser)
    parser.add_argument("--method", choices=ATLAS_METHODS, default="auto",
                        help="chart unfolding (default auto: LSCM, SLIM where LSCM stretches)")
    parser.add_argument("--res", type=int, default=ATLAS.resolution,
                        help=f"texture resolution the atlas is packed for (default {ATLAS.resolution})")
    parser.add_argument("--gutter", type=int, default=ATLAS.gutter,
                        help=f"empty texels between charts (default {ATLAS.gutter})")
    parser.add_argument("--out", type=Path, default=Path(OUT.atlas),
                        help=f"output directory (default {OUT.atlas})")
    parser.add_argument("--compare", action="store_true",
                        help="run every method and write one table and one picture")
    add_up_argument(parser)
    parser.add_argument("--quiet", action="store_true", help="no per-stage progress")


def _timed_atlas(mesh, method: str, res: int, gutter: int, progress):
    """``build_atlas`` and its time without start-up: a build of a small mesh first
    imports the solvers and loads the compiled loops (from numba's disk cache, or
    compiles them on a fresh install), which the timed build then finds."""
    warm_atlas(method=method, resolution=res, gutter=gutter)
    start = time.perf_counter()
    atlas = build_atlas(mesh, method=method, resolution=res, gutter=gutter, progress=progress)
    return atlas, time.perf_counter() - start


def atlas_summary(atlas, time_s: float) -> dict:
    """The metrics of ``atlas.json``: :func:`uv_report` plus the atlas's own facts."""
    from collections import Counter


    return {
        "method": atlas.method,
        "time_s": time_s,
        "resolution": atlas.resolution,
        "gutter": atlas.gutter,
        "charts": atlas.n_charts,
        "chart_methods": dict(Counter(atlas.chart_method)),
        "texels_per_unit": atlas.density,
        **uv_report(atlas.mesh, resolution=atlas.resolution),
    }


def run(args) -> int:
    """Run ``meshlab-vis atlas``; returns the exit status. Library errors propagate."""
    progress = Progress(stream=None if args.quiet else sys.stderr)
    with progress.stage("load", str(args.input)):
        mesh = load_mesh(args.input, weld=args.weld)
    if args.compare:
        return _run_compare(args, mesh, progress)
    with progress.stage("atlas", f"{args.method}, {args.res} px, gutter {args.gutter}"):
        atlas, time_s = _timed_atlas(mesh, args.method, args.res, args.gutter, progress)
    summary = {"input": str(args.input), "faces": mesh.n_faces, **atlas_summary(atlas, time_s)}
    _write_single(args, mesh, atlas, summary, progress)
    if not args.quiet:
        print(f"{atlas.n_charts} charts in {time_s:.2f} s | utilization {summary['utilization']:.3f}, "
              f"L2 stretch {summary['l2_stretch']:.4f}, folds {summary['folded_faces']}, "
              f"overlap {summary['overlap_area']:.2g} -> {args.out}")
    return 0


def _write_single(args, original, atlas, summary: dict, progress) -> None:
    mesh = atlas.mesh
    shown = mesh.replace(N=vertex_normals(mesh.V, mesh.F))
    res = min(atlas.resolution, 1024)
    with progress.stage("pictures"):
        l2 = face_distortion(mesh.V, mesh.F, mesh.UV, mesh.FUV)["l2_stretch"]
        layout = fig.distortion_layout(
            mesh.UV, mesh.FUV, atlas.chart, l2, res,
            title=f"{atlas.method}: {atlas.n_charts} charts, utilization {summary['utilization']:.3f}, "
                  f"L2 {summary['l2_stretch']:.4f}")
        face_of = fig.face_raster(mesh.UV, mesh.FUV, res)
        charts_tex, covered = fig.chart_texture(face_of, atlas.chart)
        checker_tex, _ = fig.checker_texture(face_of)
        up = detect_up(args.input, mesh.V, mesh.F, given=args.up).axis
        charts_views = fig.render_views(shown, fig.filled(charts_tex, covered), size=VIEW_SIZE, up=up)
        checker_views = fig.render_views(shown, fig.filled(checker_tex, covered), size=VIEW_SIZE, up=up)
        base = fig.render_views(shown, None, size=VIEW_SIZE, azimuths=(30.0,), up=up)[0]
        raw = resize_box(fig.display(checker_tex), VIEW_SIZE)
        sheet = labelled_row(
            [charts_views[0], base, raw, checker_views[0]],
            ["charts on the mesh", "base mesh", "atlas before pull-push filling", "textured base mesh"],
            [f"{atlas.n_charts} charts", f"{mesh.n_faces:,} faces",
             f"{atlas.resolution} px, gutter {atlas.gutter}", f"{fig.CHECKER_CELLS} checker cells"])
    with progress.stage("bake", "the mesh's colour onto its atlas"):
        sequence = _colour_sequence(original, shown, atlas, up)
    with progress.stage("write", str(args.out)), \
            staged_output(args.out, SINGLE_FILES, inputs=[args.input]) as stage:
        write_png_atomic(stage / "atlas_sequence.png", sequence)
        save_obj(mesh, stage / "uv.obj")
        write_json(stage / "atlas.json", summary)
        write_png_atomic(stage / "uv_layout.png", layout)
        write_png_atomic(stage / "charts.png", labelled_row(charts_views, ["front", "back"]))
        write_png_atomic(stage / "checker.png", labelled_row(checker_views, ["front", "back"]))
        write_png_atomic(stage / "sheet.png", sheet)


def _colour_sequence(original, shown, atlas, up: str) -> np.ndarray:
    """``atlas_sequence.png``: the input's colour (and normals) baked from the input
    itself onto its new atlas, at the atlas's resolution (at most 1024), seen standing
    on the ``up`` axis."""
    from meshlab_vis.bake.maps import bake_maps
    from meshlab_vis.geometry.tangents import compute_tangents
    from meshlab_vis.pipeline.comparison import original_actors
    from meshlab_vis.render.offscreen import render_view
    from meshlab_vis.render.scene import framing

    low = compute_tangents(shown)
    source = original.replace(N=shown.N)
    res = min(atlas.resolution, 1024)
    bake = bake_maps(source, low, res=res, samples=1, cage=1e-3 * max(source.bbox_diagonal(), 1e-12),
                     basecolor=source.has_color, object_space=False)
    camera, light = framing(source.V, up=up)
    seen = render_view(original_actors(source), camera, light, size=VIEW_SIZE, shadows=False, repeats=0)
    return atlas_sequence(seen, low, atlas.chart, bake, light, high_faces=source.n_faces, size=VIEW_SIZE)


#: Columns of the comparison table: (heading, key path in the summary, format).
COMPARE_COLUMNS = (
    ("method", ("method",), "{}"),
    ("charts", ("charts",), "{}"),
    ("time s", ("time_s",), "{:.3f}"),
    ("utilization", ("utilization",), "{:.3f}"),
    ("L2 stretch", ("l2_stretch",), "{:.4f}"),
    ("Linf p95", ("linf_stretch", "p95"), "{:.3f}"),
    ("angle mean", ("angle_distortion", "mean"), "{:.3f}"),
    ("area mean", ("area_distortion", "mean"), "{:.3f}"),
    ("folds", ("folded_faces",), "{}"),
    ("overlap", ("overlap_area",), "{:.2g}"),
    ("seam length", ("seam_length",), "{:.3f}"),
    ("density spread", ("texel_density_spread",), "{:.3f}"),
)


def _cell(row: dict, path: tuple, fmt: str) -> str:
    value = row
    for key in path:
        value = value[key]
    return fmt.format(value)


def compare_table(rows: list[dict]) -> str:
    """A Markdown table of the comparison rows (one per method)."""
    head = "| " + " | ".join(c[0] for c in COMPARE_COLUMNS) + " |"
    rule = "|" + "|".join("---" for _ in COMPARE_COLUMNS) + "|"
    body = ["| " + " | ".join(_cell(r, c[1], c[2]) for c in COMPARE_COLUMNS) + " |" for r in rows]
    return "\n".join([head, rule, *body]) + "\n"


def _run_compare(args, mesh, progress) -> int:
    rows, layouts = [], []
    for method in ATLAS_METHODS:
        with progress.stage(method):
            atlas, time_s = _timed_atlas(mesh, method, args.res, args.gutter, progress)
            row = atlas_summary(atlas, time_s)
            m = atlas.mesh
            l2 = face_distortion(m.V, m.F, m.UV, m.FUV)["l2_stretch"]
            layouts.append(fig.distortion_layout(
                m.UV, m.FUV, atlas.chart, l2, min(atlas.resolution, 512),
                title=f"{method}: util {row['utilization']:.3f}, L2 {row['l2_stretch']:.4f}, "
                      f"{time_s:.2f} s"))
        rows.append(row)
    half = (len(layouts) + 1) // 2
    top = labelled_row(layouts[:half], [r["method"] for r in rows[:half]])
    bottom_imgs = layouts[half:] + [np.full_like(layouts[0], 255)] * (half - len(layouts[half:]))
    bottom = labelled_row(bottom_imgs, [r["method"] for r in rows[half:]] + [""] * (half - len(layouts[half:])))
    picture = np.concatenate([top, bottom], axis=0)
    with progress.stage("write", str(args.out)), \
            staged_output(args.out, COMPARE_FILES, inputs=[args.input]) as stage:
        write_json(stage / "compare.json", {"input": str(args.input), "faces": mesh.n_faces,
                                            "resolution": args.res, "gutter": args.gutter,
                                            "methods": rows})
        (stage / "compare.md").write_text(compare_table(rows), encoding="utf-8")
        write_png_atomic(stage / "compare.png", picture)
    if not args.quiet:
        print(compare_table(rows), end="")
    return 0
