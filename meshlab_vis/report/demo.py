"""The demo's outputs: the three views, their FLIP maps, the labelled comparison, the
normal map, the atlas picture, the LOD (OBJ + MTL + npz), ``metrics.json`` and the HTML
page, all staged and moved into place together (:func:`~meshlab_vis.io.output.staged_output`).
"""

from __future__ import annotations

import html
import os
from pathlib import Path

from meshlab_vis.analysis.uv_figures import atlas_image
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.defaults import MATERIALS
from meshlab_vis.io.images import save_map, write_png_atomic
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.obj import mtl_text, save_obj
from meshlab_vis.io.output import staged_output, write_json
from meshlab_vis.report.figures import heatmap, labelled_row
from meshlab_vis.report.health import HEALTH_FILES, health_html, write_health

DEMO_FILES = (
    "views/high.png", "views/low.png", "views/mapped.png", "views/flip_low.png", "views/flip_mapped.png",
    "comparison.png", "normal_map.png", "atlas.png", "lod.obj", "lod.mtl", "lod.npz", "metrics.json",
    "report.html", *HEALTH_FILES,
)


def write_demo(result, out_dir: str | os.PathLike, progress=None) -> Path:
    """Write every demo output (``DEMO_FILES``) into ``out_dir``; returns the directory."""
    m = result.metrics
    views = result.views
    with staged_output(out_dir, DEMO_FILES, inputs=[result.input_path]) as stage:
        (stage / "views").mkdir()
        for name, view in views.items():
            write_png_atomic(stage / "views" / f"{name}.png", view.image)
        for name, (error, mask) in result.error_maps.items():
            write_png_atomic(stage / "views" / f"flip_{name}.png", heatmap(error, mask))
        labels = [
            f"original: {m['high_faces']:,} triangles",
            f"LOD: {m['low_faces']:,} triangles",
            f"LOD + normal map: {m['low_faces']:,} triangles",
        ]
        sub = [
            f"frame {views['high'].frame_time_s * 1000:.0f} ms",
            f"FLIP {m['flip']['low']:.3f}   frame {views['low'].frame_time_s * 1000:.0f} ms",
            f"FLIP {m['flip']['mapped']:.3f}   {m['options']['res']}^2 map   frame "
            f"{views['mapped'].frame_time_s * 1000:.0f} ms",
        ]
        write_png_atomic(stage / "comparison.png", labelled_row([views[k].image for k in ("high", "low", "mapped")], labels, sub))
        bake = result.lod.bake
        save_map(stage / "normal_map.png", encode_normals(bake.normal_ts))
        low = result.lod.low
        write_png_atomic(
            stage / "atlas.png", atlas_image(low.UV, low.FUV, result.lod.atlas.chart, min(1024, m["options"]["res"]))
        )
        save_obj(low, stage / "lod.obj", mtllib="lod.mtl", material="lod")
        save_npz(low, stage / "lod.npz")  # with the per-corner tangents the map was baked in
        (stage / "lod.mtl").write_text(mtl_text("lod", "normal_map.png", MATERIALS.surface_color), encoding="ascii")
        write_health(stage, bake, low, m["options"]["view_size"])
        write_json(stage / "metrics.json", m)
        (stage / "report.html").write_text(demo_html(m), encoding="utf-8")
    return Path(out_dir)


def _table(rows) -> str:
    body = "".join(
        f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows
    )
    return f"<table>{body}</table>"


def demo_html(m: dict) -> str:
    """The demo's report page (images referenced relatively)."""
    fmt = lambda x, d=4: f"{x:.{d}f}" if isinstance(x, (int, float)) and x is not None else str(x)  # noqa: E731
    quality = [
        ("FLIP low vs high", fmt(m["flip"]["low"])),
        ("FLIP mapped vs high", fmt(m["flip"]["mapped"])),
        ("FLIP ratio mapped / low (goal <= 0.6)", fmt(m["flip_ratio_mapped_to_low"], 3)),
        ("SSIM low / mapped", f"{fmt(m['ssim']['low'])} / {fmt(m['ssim']['mapped'])}"),
        ("PSNR low / mapped (dB)", f"{fmt(m['psnr']['low'], 2)} / {fmt(m['psnr']['mapped'], 2)}"),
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
<div class="row"><img src="views/flip_low.png" alt="FLIP low"> <img src="views/flip_mapped.png" alt="FLIP mapped"></div>
<p>FLIP error maps: LOD without maps (left), LOD with the normal map (right); black = no visible difference.</p>
{_table(quality)}
<h2>Frame time (same window, same camera and light)</h2>
{_table(speed)}
<h2>Stage timings</h2>
{_table(stages)}
<h2>Baked maps</h2>
<div class="row"><img src="normal_map.png" alt="normal map"> <img src="atlas.png" alt="atlas"></div>
<p>Tangent-space normal map (OpenGL +Y, linear) and the atlas's charts. Model: <code>lod.obj</code> + <code>lod.mtl</code>.</p>
{health_html(m["bake"]["health"], m["bake"]["rule"])}
</body></html>
"""
