"""``meshlab-vis demo``: the original, its LOD and the LOD with its baked normal map,
side by side, compared and written as a report (``out/demo`` by default). An input with
colour also gets a base-colour map and the colour views (``pipeline.comparison``)."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from meshlab_vis.commands.arguments import add_up_argument, positive_int
from meshlab_vis.commands.inputs import MESH_HELP, add_input_options, describe_input, load_input
from meshlab_vis.defaults import BAKE_RULE, BAKE_RULES, DEMO, OUT
from meshlab_vis.geometry.up_axis import detect_up
from meshlab_vis.pipeline.demo import run_demo
from meshlab_vis.pipeline.options import Options
from meshlab_vis.progress import Progress
from meshlab_vis.report.demo import write_demo


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--input", metavar="PATH", help=f"{MESH_HELP} file (default: the built-in scaly bunny, 3.6M faces)")
    add_input_options(p)
    p.add_argument("--faces", type=positive_int, default=DEMO.faces, help=f"LOD face count (default {DEMO.faces})")
    p.add_argument("--res", type=positive_int, default=DEMO.res, help=f"normal map size (default {DEMO.res})")
    p.add_argument("--samples", type=positive_int, default=DEMO.samples,
                   help=f"samples per texel (default {DEMO.samples})")
    p.add_argument("--size", type=positive_int, default=DEMO.view_size,
                   help=f"view size in pixels (default {DEMO.view_size})")
    p.add_argument("--frames", type=positive_int, default=DEMO.frame_repeats, help="timed frames per view")
    p.add_argument("--gutter", type=positive_int, default=DEMO.gutter, help="texels between charts")
    p.add_argument("--no-shadows", action="store_true", help="render without the shadow pass")
    p.add_argument("--msaa", type=int, choices=(0, 2, 4, 8), default=DEMO.multi_samples,
                   help=f"multisample anti-aliasing samples per pixel (default {DEMO.multi_samples})")
    add_up_argument(p)
    p.add_argument("--bake-rule", choices=BAKE_RULES, default=BAKE_RULE.rule,
                   help=f"which surface a texel shows: cage or nearest (default {BAKE_RULE.rule})")
    p.add_argument("--out", type=Path, default=Path(OUT.demo), help=f"output directory (default {OUT.demo})")
    p.add_argument("--quiet", action="store_true", help="no per-stage progress")


def options_of(args) -> Options:
    """The pipeline options the demo's arguments ask for."""
    return Options(faces=args.faces, res=args.res, samples=args.samples, view_size=args.size,
                   frame_repeats=args.frames, gutter=args.gutter, shadows=not args.no_shadows,
                   multi_samples=args.msaa, bake_rule=args.bake_rule)


def run(args) -> int:
    options = options_of(args)
    options.validate()  # before the (possibly long) load
    input_path = Path(args.input) if args.input else None
    start = time.perf_counter()
    progress = Progress(stream=None if args.quiet else sys.stderr)
    if not args.quiet:
        print(f"meshlab-vis demo -> {args.out}", file=sys.stderr)
    with progress.stage("load", describe_input(input_path)):
        high, source = load_input(input_path, progress, args.weld)
    up = detect_up(source, high.V, high.F, given=args.up)
    progress.note("up axis", f"{up.axis}: {up.reason}")
    # An input with colour gets the base-colour map and the colour views.
    options = replace(options, up=up.axis, basecolor=high.has_color)
    result = run_demo(high, source, options, progress)
    with progress.stage("write", str(args.out)):
        write_demo(result, args.out)
    m = result.metrics
    wall = time.perf_counter() - start
    print(
        f"{m['high_faces']:,} -> {m['low_faces']:,} faces | FLIP {m['peer_view']} {m['flip'][m['peer_view']]:.4f}, "
        f"mapped {m['flip']['mapped']:.4f} (ratio to {m['peer_view']} {m['flip_ratio']:.3f}) | "
        f"frame high {m['frame_time_s']['high']:.3f} s, mapped {m['frame_time_s']['mapped']:.4f} s "
        f"(ratio {m['frame_time_ratio_mapped_to_high']:.4f}) | {wall:.1f} s | {args.out}/report.html"
    )
    return 0
