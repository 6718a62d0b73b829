"""The demo's outputs: the views, their FLIP maps, the labelled comparison, the normal
map (and the base-colour map when the input has colour), the atlas picture and the
atlas sequence, the LOD (OBJ + MTL + npz + GLB), ``metrics.json`` and the HTML page, all
staged and moved into place together (:func:`~meshlab_vis.io.output.staged_output`).
"""

from __future__ import annotations

import html
import os
from pathlib import Path

from meshlab_vis.analysis.uv_figures import atlas_image
from meshlab_vis.defaults import MATERIALS
from meshlab_vis.io.gltf import write_glb
from meshlab_vis.io.images import ImageWriter, map_png, write_bytes_atomic
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.obj import mtl_text, save_obj
from meshlab_vis.io.output import staged_output, write_json
from meshlab_vis.pipeline.comparison import COLOUR_VIEWS, PLAIN_VIEWS, colour_views, image_threads
from meshlab_vis.render.scene import framing
from meshlab_vis.report.atlas_sequence import atlas_sequence
from meshlab_vis.report.figures import heatmap, labelled_row
from meshlab_vis.report.health import HEALTH_FILES, health_html, health_images

_COMMON_FILES = ("comparison.png", "normal_map.png", "atlas.png", "atlas_sequence.png", "lod.obj", "lod.mtl",
                 "lod.npz", "lod.glb", "metrics.json", "report.html",
                 *HEALTH_FILES)
#: The files of a demo without colour.
DEMO_FILES = (*(f"views/{v}.png" for v in PLAIN_VIEWS), *(f"views/flip_{v}.png" for v in PLAIN_VIEWS[1:]),
              *_COMMON_FILES)
#: The files of a demo of a coloured input (the base-colour map besides).
COLOUR_DEMO_FILES = (*(f"views/{v}.png" for v in COLOUR_VIEWS), *(f"views/flip_{v}.png" for v in COLOUR_VIEWS[1:]),
                     "basecolor.png", *_COMMON_FILES)
#: Panel titles of the comparison, by view.
_TITLES = {"high": "original", "low": "LOD", "mapped": "LOD + normal map", "vertex": "LOD, colour per vertex",
           "basecolor": "LOD + base colour map"}


def demo_files(views: dict) -> tuple[str, ...]:
    """The files :func:`write_demo` writes for rendered ``views``."""
    return COLOUR_DEMO_FILES if colour_views(views) else DEMO_FILES


def write_demo(result, out_dir: str | os.PathLike, progress=None) -> Path:
    """Write every demo output (:func:`demo_files`) into ``out_dir``; returns the directory."""
    m = result.metrics
    views = result.views
    colour = colour_views(views)
    names = COLOUR_VIEWS if colour else PLAIN_VIEWS
    _, light = framing(result.high.V, up=result.options.up)
    # The images are encoded on the writer's threads while the pictures are drawn here
    # (one thread in a process held to one native thread: a batch worker's share).
    writer = ImageWriter(image_threads())
    with staged_output(out_dir, demo_files(views), inputs=[result.input_path]) as stage, writer as images:
        (stage / "views").mkdir()
        for name, view in views.items():
            images.png(stage / "views" / f"{name}.png", view.image)
        bake = result.lod.bake
        normal_png = images.submit(map_png, bake.normal_texels)
        base_png = images.submit(map_png, bake.basecolor_texels) if colour else None
        for name, (error, mask) in result.error_maps.items():
            images.png(stage / "views" / f"flip_{name}.png", heatmap(error, mask))
        titles = dict(_TITLES, mapped="LOD + base colour + normal map" if colour else _TITLES["mapped"])
        labels = [f"{titles[k]}: {m['high_faces' if k == 'high' else 'low_faces']:,} triangles" for k in names]
        sub = [f"frame {views['high'].frame_time_s * 1000:.0f} ms"] + [
            f"FLIP {m['flip'][k]:.3f}   " + (f"{m['options']['res']}^2 map   " if k in ("mapped", "basecolor") else "")
            + f"frame {views[k].frame_time_s * 1000:.0f} ms" for k in names[1:]]
        images.png(stage / "comparison.png", labelled_row([views[k].image for k in names], labels, sub))
        low = result.lod.low
        images.png(stage / "atlas.png",
                   atlas_image(low.UV, low.FUV, result.lod.atlas.chart, min(1024, m["options"]["res"])))
        images.png(stage / "atlas_sequence.png",
                   atlas_sequence(views["high"], low, result.lod.atlas.chart, bake, light,
                                  high_faces=result.high.n_faces, size=min(512, m["options"]["view_size"])))
        for name, image in health_images(bake, low, m["options"]["view_size"]).items():
            images.png(stage / name, image)
        save_obj(low, stage / "lod.obj", mtllib="lod.mtl", material="lod")
        save_npz(low, stage / "lod.npz")  # with the per-corner tangents the map was baked in
        (stage / "lod.mtl").write_text(mtl_text("lod", "normal_map.png", MATERIALS.surface_color,
                                                basecolor_map="basecolor.png" if colour else None), encoding="ascii")
        write_json(stage / "metrics.json", m)
        (stage / "report.html").write_text(demo_html(m), encoding="utf-8")
        # The maps' PNGs, encoded once: the files and the GLB's textures.
        write_bytes_atomic(stage / "normal_map.png", normal_png.result())
        if colour:
            write_bytes_atomic(stage / "basecolor.png", base_png.result())
        write_glb(stage / "lod.glb", low, normal_png.result(), basecolor_rgb=base_png.result() if colour else None)
    return Path(out_dir)


def _table(rows) -> str:
    body = "".join(
        f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows
    )
    return f"<table>{body}</table>"


def demo_html(m: dict) -> str:
    """The demo's report page (images referenced relatively)."""
    fmt = lambda x, d=4: f"{x:.{d}f}" if isinstance(x, (int, float)) and x is not None else str(x)  # noqa: E731
    peer = m.get("peer_view", "low")
    shown = [k for k in m["flip"]]
    quality = [(f"FLIP {k} vs high", fmt(m["flip"][k])) for k in shown] + [
        (f"FLIP ratio mapped / {peer} (goal <= {m['goals']['flip_ratio_max']})", fmt(m["flip_ratio"], 3)),
        (f"SSIM {' / '.join(shown)}", " / ".join(fmt(m["ssim"][k]) for k in shown)),
        (f"PSNR {' / '.join(shown)} (dB)", " / ".join(fmt(m["psnr"][k], 2) for k in shown)),
        ("Hausdorff distance (max / mean)", f"{fmt(m['hausdorff']['max'], 5)} / {fmt(m['hausdorff']['mean'], 5)}"),
        ("triangles high / low", f"{m['high_faces']:,} / {m['low_faces']:,}"),
        ("atlas charts", m["atlas"]["charts"]),
        ("bake: rays, rays/s, miss texels",
         f"{m['bake']['rays']:,}, {m['bake']['rays_per_s'] / 1e6:.2f} M/s, {m['bake']['miss_texels']}"),
    ]
    speed = [(f"frame time {k} (s)", fmt(v)) for k, v in m["frame_time_s"].items()]
    speed.append(("frame ratio mapped / high (goal <= 0.05)", fmt(m["frame_time_ratio_mapped_to_high"])))
    stages = [(k, f"{v:.2f} s") for k, v in m["timings_s"].items()]
    stages.append(("total", f"{sum(m['timings_s'].values()):.2f} s"))
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>meshlab_vis demo report</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1400px}} img{{max-width:100%}}
table{{border-collapse:collapse;margin:1em 0}} th,td{{border:1px solid #ccc;padding:4px 10px;text-align:left}}
th{{background:#f4f4f4}} .row img{{width:32%}}</style></head><body>
<h1>{m['high_faces']:,} triangles vs {m['low_faces']:,} triangles + normal map</h1>
<p>Input: <code>{html.escape(m['input'])}</code></p>
<img src="comparison.png" alt="comparison">
<h2>Image error against the original (model pixels only)</h2>
<div class="row">{" ".join(f'<img src="views/flip_{k}.png" alt="FLIP {k}">' for k in shown)}</div>
<p>FLIP error maps of {", ".join(shown)} (left to right); black = no visible difference.</p>
{_table(quality)}
<h2>Frame time (same window, same camera and light)</h2>
{_table(speed)}
<h2>Stage timings</h2>
{_table(stages)}
<h2>Baked maps</h2>
<div class="row"><img src="normal_map.png" alt="normal map"> {'<img src="basecolor.png" alt="base colour map"> ' if peer == "vertex" else ""}<img src="atlas.png" alt="atlas"></div>
<p>Tangent-space normal map (OpenGL +Y, linear){", base-colour map (sRGB)" if peer == "vertex" else ""} and the atlas's charts. Model: <code>lod.glb</code>, <code>lod.obj</code> + <code>lod.mtl</code>.</p>
<img src="atlas_sequence.png" alt="atlas sequence">
{health_html(m["bake"]["health"], m["bake"]["rule"])}
</body></html>
"""
