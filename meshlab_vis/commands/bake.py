"""``meshlab-vis bake HIGH LOW``: bake maps from a high-res mesh onto a low-poly mesh.

LOW keeps its own UVs when it has them (else it is parametrized first); tangents are
computed per corner. Writes one PNG per map (``basecolor.png``: sRGB, with alpha when
HIGH has any), ``mask.png`` (coverage in grey, texels whose rays missed in red),
``health.png`` (the bake's suspicious texels on the atlas, ``report.health``),
``lod.glb`` and ``lod.obj`` + ``lod.mtl`` (LOW with its maps) and ``bake.json``,
atomically.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from meshlab_vis.bake.images import encode_normals, height_to_unit
from meshlab_vis.bake.raster import overlapping_faces
from meshlab_vis.commands.inputs import MESH_HELP, add_input_options
from meshlab_vis.defaults import BAKE, BAKE_RULE, BAKE_RULES, DEMO, MATERIALS, OUT
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.io.gltf import write_glb
from meshlab_vis.io.images import map_png, save_map, write_bytes_atomic, write_png_atomic
from meshlab_vis.io.obj import mtl_text, save_obj
from meshlab_vis.io.output import staged_output, write_json
from meshlab_vis.io.read import load_mesh
from meshlab_vis.io.srgb import encode_rgba
from meshlab_vis.mesh import Mesh, bounds
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import bake_cage, run_stages
from meshlab_vis.progress import Progress
from meshlab_vis.render.light import Light
from meshlab_vis.report.figures import coverage_image
from meshlab_vis.report.health import atlas_health_image

MAPS = ("normal", "object_normal", "height", "ao", "light", "basecolor")


def _maps(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in MAPS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown map(s) {unknown or text!r}; choose from {', '.join(MAPS)}")
    return names


def _light(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--light wants x,y,z or x,y,z,radius, got {text!r}") from None
    if len(values) not in (3, 4) or not np.isfinite(values).all():
        raise argparse.ArgumentTypeError(f"--light wants x,y,z or x,y,z,radius, got {text!r}")
    return values


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("high", type=Path, help=f"high-resolution source mesh ({MESH_HELP})")
    parser.add_argument("low", type=Path, help="low-poly target mesh (its UVs are kept if present)")
    add_input_options(parser)
    parser.add_argument("--maps", type=_maps, default=("normal",), help=f"comma-separated: {','.join(MAPS)}")
    parser.add_argument("--res", type=int, default=DEMO.res, help=f"map size in texels (default {DEMO.res})")
    parser.add_argument("--samples", type=int, default=DEMO.samples, help="samples per texel: 1, 4, 9 or 16")
    parser.add_argument("--cage", type=float, default=None, help="ray distance (default from the Hausdorff distance)")
    parser.add_argument("--gutter", type=int, default=DEMO.gutter, help="texels between charts when parametrizing")
    parser.add_argument("--ao-rays", type=int, default=BAKE.ao_rays, help="AO rays per texel")
    parser.add_argument("--light", type=_light, default=None,
                        help="light for the light map: x,y,z[,radius] (default: above the model)")
    parser.add_argument("--bake-rule", choices=BAKE_RULES, default=BAKE_RULE.rule,
                        help=f"which surface a texel shows: the first front face from the cage inwards, or the "
                             f"nearest along the normal (default {BAKE_RULE.rule})")
    parser.add_argument("--bits", type=int, choices=(8, 16), default=8, help="PNG bit depth")
    parser.add_argument("--green", choices=("opengl", "directx"), default="opengl", help="normal map Y convention")
    parser.add_argument("--out", type=Path, default=Path(OUT.bake), help=f"output directory (default {OUT.bake})")
    parser.add_argument("--quiet", action="store_true")


def _default_light(high: Mesh) -> Light:
    """A light above the model, to its left and in front, a fifth of its size across."""
    lo, hi = bounds(high.V)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    return Light("point", position=tuple(centre + radius * np.array([-1.0, 2.5, 1.5])), radius=0.2 * radius)


def run(args) -> int:
    progress = Progress(stream=None if args.quiet else sys.stderr)
    options = Options(res=args.res, samples=args.samples, gutter=args.gutter, cage=args.cage,
                      ao_rays=args.ao_rays if "ao" in args.maps else 0, object_space="object_normal" in args.maps,
                      bake_rule=args.bake_rule, basecolor="basecolor" in args.maps)
    options.validate()  # before the loads
    with progress.stage("load"):
        high = load_mesh(args.high, weld=args.weld)
        low = load_mesh(args.low, weld=args.weld)
    if "light" in args.maps:
        if args.light is None:
            light = _default_light(high)
        else:
            light = Light("point", position=args.light[:3], radius=args.light[3] if len(args.light) == 4 else 0.0)
        options = replace(options, light=light)
    light = options.light
    low = low.replace(N=vertex_normals(low.V, low.F))
    warnings = []
    # LOW stands for the simplified mesh; with UVs of its own it is also the atlas.
    given = {"simplify": low}
    if low.has_uv:
        bad = overlapping_faces(low.UV, low.FUV)
        if bad.size:
            shown = ", ".join(str(f) for f in bad[:20]) + (" ..." if bad.size > 20 else "")
            warnings.append(f"{bad.size} faces of LOW have overlapping UVs (faces {shown}); "
                            "their texels receive one face's detail")
            print(f"warning: {warnings[-1]}", file=sys.stderr)
        given["atlas"] = low
    if args.cage is not None:
        given["hausdorff"] = None  # the bake's rays reach as far as --cage says
    parametrized = "atlas" not in given
    t_work = time.perf_counter()
    results = run_stages(high, options, until="bake", given=given, progress=progress)
    result, low = results["bake"], results["tangents"]
    cage = bake_cage(high, options, results["hausdorff"])
    work_s = time.perf_counter() - t_work

    if "basecolor" in args.maps and not high.has_color:
        warnings.append(f"{args.high} has no colour (no vertex colours, texture or coloured material): "
                        "basecolor.png is plain white")
        print(f"warning: {warnings[-1]}", file=sys.stderr)
    files = ([f"{name}.png" for name in args.maps]
             + ["mask.png", "health.png", "bake.json", "lod.glb", "lod.obj", "lod.mtl"]
             + (["low_uv.obj"] if parametrized else []))
    # The exported model's normal map: glTF and the MTL readers take OpenGL (+Y) maps.
    normal_name = "normal.png" if "normal" in args.maps and args.green == "opengl" else "lod_normal.png"
    if normal_name not in files:
        files.append(normal_name)
    with staged_output(args.out, files, inputs=[args.high, args.low]) as stage:
        # The exported model's maps (8-bit, OpenGL +Y), PNG-encoded once from the bake's
        # cached texels: the GLB's textures, and the same files where the options match.
        normal_png = map_png(result.normal_texels)
        base_png = map_png(result.basecolor_texels) if result.basecolor is not None else None
        exported = {"normal": normal_png if args.green == "opengl" else None, "basecolor": base_png}
        images = {
            "normal": lambda: encode_normals(result.normal_ts, green=args.green),
            "object_normal": lambda: encode_normals(result.normal_os, green=args.green),
            "height": lambda: height_to_unit(result.height),
            "ao": lambda: result.ao,
            "light": lambda: result.light,
            "basecolor": lambda: encode_rgba(result.basecolor),
        }
        for name in args.maps:
            if args.bits == 8 and exported.get(name) is not None:
                write_bytes_atomic(stage / f"{name}.png", exported[name])
            else:
                save_map(stage / f"{name}.png", images[name](), bits=args.bits)
        if normal_name == "lod_normal.png":
            write_bytes_atomic(stage / normal_name, normal_png)
        write_glb(stage / "lod.glb", low, normal_png, basecolor_rgb=base_png)
        save_obj(low, stage / "lod.obj", mtllib="lod.mtl", material="lod")
        (stage / "lod.mtl").write_text(mtl_text("lod", normal_name, MATERIALS.surface_color,
                                                basecolor_map="basecolor.png" if base_png is not None else None),
                                       encoding="ascii")
        write_png_atomic(stage / "mask.png", coverage_image(result.coverage, result.miss))
        write_png_atomic(stage / "health.png", atlas_health_image(result.flags, result.coverage > 0))
        if parametrized:
            save_obj(low, stage / "low_uv.obj")
        h = result.height
        write_json(stage / "bake.json", {
            "high": str(args.high), "low": str(args.low), "maps": list(args.maps),
            "time_s": work_s,
            "timings_s": {k: v for k, v in result.stats.items() if k.endswith("_s") and k != "rays_per_s"}
            | dict(progress.timings),
            "rays": result.stats["rays"], "rays_per_s": result.stats["rays_per_s"],
            "miss_samples": result.stats["miss_samples"], "miss_texels": result.stats["miss_texels"],
            "covered_texels": result.stats["covered_texels"], "coverage": result.stats["coverage"],
            "cage": cage, "res": args.res, "samples": args.samples, "green": args.green, "bits": args.bits,
            "height_range": [float(h.min()), float(h.max())],
            "height_encoding": "png = (h - height_range[0]) / (height_range[1] - height_range[0])",
            "light": None if light is None else {"position": list(light.position), "radius": light.radius},
            "parametrized": parametrized, "warnings": warnings,
            "bake_rule": options.bake_rule, "health": result.stats["health"],
        })
    if not args.quiet:
        print(f"baked {', '.join(args.maps)} at {args.res}x{args.res} in {work_s:.2f} s "
              f"({result.stats['rays_per_s'] / 1e6:.2f} M rays/s, {result.stats['miss_texels']} miss texels) -> {args.out}")
    return 0
