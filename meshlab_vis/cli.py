"""``meshlab-vis``: the command line.

Each subcommand is a thin layer over library functions. Errors the library raises on
purpose (:class:`~meshlab_vis.errors.MeshlabVisError`) are printed as one line and exit
non-zero; nothing else is printed as a traceback unless ``MESHLAB_VIS_DEBUG=1``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time
from pathlib import Path

from meshlab_vis.defaults import DEMO
from meshlab_vis.errors import MeshlabVisError


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {value}")
    return value


def cmd_info(args) -> int:
    from meshlab_vis.mesh import load_mesh, mesh_stats

    mesh = load_mesh(args.path)
    stats = mesh_stats(mesh)
    if args.json:
        print(json.dumps({"path": str(args.path), **stats}, indent=2))
        return 0
    print(f"{args.path}: valid triangle mesh")
    width = max(len(k) for k in stats)
    for key, value in stats.items():
        if isinstance(value, float):
            value = f"{value:.6g}"
        elif isinstance(value, list):
            value = " ".join(f"{x:.6g}" for x in value)
        elif isinstance(value, int) and not isinstance(value, bool):
            value = f"{value:,}"
        print(f"  {key:<{width}}  {value}")
    warnings = []
    if stats["degenerate_faces"]:
        warnings.append(f"{stats['degenerate_faces']:,} degenerate (zero-area) faces")
    if stats["nonmanifold_edges"]:
        warnings.append(f"{stats['nonmanifold_edges']:,} non-manifold edges")
    if stats["unreferenced_vertices"]:
        warnings.append(f"{stats['unreferenced_vertices']:,} unreferenced vertices")
    for w in warnings:
        print(f"  warning: {w}")
    return 0


def cmd_demo(args) -> int:
    from meshlab_vis.pipeline import DemoOptions, run_demo
    from meshlab_vis.progress import Progress
    from meshlab_vis.report import write_demo

    options = DemoOptions(
        input=Path(args.input) if args.input else None,
        faces=args.faces,
        res=args.res,
        samples=args.samples,
        view_size=args.size,
        frame_repeats=args.frames,
        gutter=args.gutter,
        shadows=not args.no_shadows,
        multi_samples=args.msaa,
    )
    start = time.perf_counter()
    progress = Progress(stream=None if args.quiet else sys.stderr)
    if not args.quiet:
        print(f"meshlab-vis demo -> {args.out}", file=sys.stderr)
    result = run_demo(options, progress)
    with progress.stage("write", str(args.out)):
        write_demo(result, args.out)
    m = result.metrics
    wall = time.perf_counter() - start
    print(
        f"{m['high_faces']:,} -> {m['low_faces']:,} faces | FLIP low {m['flip']['low']:.4f}, "
        f"mapped {m['flip']['mapped']:.4f} (ratio {m['flip_ratio_mapped_to_low']:.3f}) | "
        f"frame high {m['frame_time_s']['high']:.3f} s, mapped {m['frame_time_s']['mapped']:.4f} s "
        f"(ratio {m['frame_time_ratio_mapped_to_high']:.4f}) | {wall:.1f} s | {args.out}/report.html"
    )
    return 0


#: (command, module with add_arguments(parser) and run(args) -> int, help)
MODULE_COMMANDS = [
    ("atlas", "meshlab_vis.atlas_report", "texture atlas of a mesh (LSCM, harmonic, SLIM) with distortion analysis"),
    ("bake", "meshlab_vis.bake.command", "bake normal, height, AO and light maps from HIGH onto LOW"),
    ("shadows", "meshlab_vis.shadow_report",
     "shadow maps, PCF, PCSS, area lights and shadow volumes vs ray-traced references"),
    ("view", "meshlab_vis.viewer.command", "desktop viewer: original vs LOD vs LOD + maps, every knob live"),
    ("gallery", "meshlab_vis.gallery",
     "GLSL surface-detail materials (normal, bump, displacement, parallax, relief, specular, alpha, light maps)"),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="meshlab-vis",
        description="Real-time surface detail and shadows: LODs with baked maps, measured against references.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("info", help="validate a mesh file and print its statistics")
    p.add_argument("path", type=Path, help="OBJ, PLY, STL, OFF or .npz mesh")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("demo", help="high-res vs 500 triangles vs 500 triangles + normal map, side by side")
    p.add_argument("--input", metavar="PATH", help="mesh file (default: the built-in scaly bunny, 3.6M faces)")
    p.add_argument("--faces", type=_positive_int, default=DEMO.faces, help=f"LOD face count (default {DEMO.faces})")
    p.add_argument("--res", type=_positive_int, default=DEMO.res, help=f"normal map size (default {DEMO.res})")
    p.add_argument("--samples", type=_positive_int, default=DEMO.samples, help=f"samples per texel (default {DEMO.samples})")
    p.add_argument("--size", type=_positive_int, default=DEMO.view_size, help=f"view size in pixels (default {DEMO.view_size})")
    p.add_argument("--frames", type=_positive_int, default=DEMO.frame_repeats, help="timed frames per view")
    p.add_argument("--gutter", type=_positive_int, default=DEMO.gutter, help="texels between charts")
    p.add_argument("--no-shadows", action="store_true", help="render without the shadow pass")
    p.add_argument("--msaa", type=int, choices=(0, 2, 4, 8), default=DEMO.multi_samples,
                   help=f"multisample anti-aliasing samples per pixel (default {DEMO.multi_samples})")
    p.add_argument("--out", type=Path, default=Path(DEMO.out), help=f"output directory (default {DEMO.out})")
    p.add_argument("--quiet", action="store_true", help="no per-stage progress")
    p.set_defaults(func=cmd_demo)

    # Commands whose options and work live in their own report modules.
    for name, module, help_text in MODULE_COMMANDS:
        mod = importlib.import_module(module)
        p = sub.add_parser(name, help=help_text)
        mod.add_arguments(p)
        p.set_defaults(func=mod.run)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except MeshlabVisError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("error: out of memory; lower --res, --samples or --size", file=sys.stderr)
        return 3
    except Exception as exc:  # a bug: one line, the traceback only on request
        if os.environ.get("MESHLAB_VIS_DEBUG"):
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (set MESHLAB_VIS_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
