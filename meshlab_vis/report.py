"""Reports: PNG sheets, JSON metrics and an HTML page, written atomically.

Every output goes first into a staging directory inside the output directory; only
when all files exist are they renamed into place (each rename is atomic), so a failed
run leaves the output directory as it was, and no file is ever half-written.
"""

from __future__ import annotations

import html
import json
import math
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from meshlab_vis.errors import OutputError

DEMO_FILES = (
    "views/high.png", "views/low.png", "views/mapped.png", "views/flip_low.png", "views/flip_mapped.png",
    "comparison.png", "normal_map.png", "atlas.png", "lod.obj", "lod.mtl", "lod.npz", "metrics.json",
    "report.html",
)


@contextmanager
def staged_output(out_dir: str | os.PathLike, names, inputs=()):
    """Yield a staging directory; on success move ``names`` (relative paths) into ``out_dir``.

    Raises :class:`OutputError` if an output would overwrite one of ``inputs`` or the
    directory cannot be created. On any exception the staging directory is removed and
    ``out_dir`` is untouched.
    """
    out = Path(out_dir)
    targets = {(out / n).resolve() for n in names}
    for path in inputs:
        if path is not None and Path(path).resolve() in targets:
            raise OutputError(f"the output {path} would overwrite the input; choose another --out directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise OutputError(f"the output directory {out} is not writable")
    stage = Path(tempfile.mkdtemp(prefix=".staging-", dir=out))
    try:
        yield stage
        missing = [n for n in names if not (stage / n).exists()]
        if missing:
            raise OutputError(f"internal: outputs not produced: {missing}")
        for n in names:
            (out / n).parent.mkdir(parents=True, exist_ok=True)
            os.replace(stage / n, out / n)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_json(path: Path, data: dict) -> None:
    def default(o):
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, Path):
            return str(o)
        raise TypeError(type(o).__name__)

    def finite(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: finite(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [finite(v) for v in o]
        return o

    path.write_text(json.dumps(finite(data), indent=2, default=default) + "\n", encoding="utf-8")


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


def labelled_row(images, labels, sublabels=None) -> np.ndarray:
    """Images (each (h, w, 3) uint8, same h) side by side with a caption strip under each."""
    from PIL import Image, ImageDraw

    h = images[0].shape[0]
    size = max(14, h // 36)
    strip = int(size * (3.4 if sublabels else 2.0))
    width = sum(im.shape[1] for im in images)
    canvas = Image.new("RGB", (width, h + strip), (255, 255, 255))
    draw = ImageDraw.Draw(canvas)
    font, small = _font(size), _font(int(size * 0.8))
    x = 0
    for i, im in enumerate(images):
        canvas.paste(Image.fromarray(np.ascontiguousarray(im[..., :3])), (x, 0))
        w = im.shape[1]
        text = labels[i]
        tw = draw.textlength(text, font=font)
        draw.text((x + (w - tw) / 2, h + size * 0.4), text, fill=(20, 20, 20), font=font)
        if sublabels:
            tw = draw.textlength(sublabels[i], font=small)
            draw.text((x + (w - tw) / 2, h + size * 1.8), sublabels[i], fill=(90, 90, 90), font=small)
        if i:
            draw.line([(x, 0), (x, h)], fill=(200, 200, 200), width=2)
        x += w
    return np.asarray(canvas)


def heatmap(values: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """A magma-coloured image of values in [0, 1], white outside ``mask``; (h, w, 3) uint8."""
    from matplotlib import colormaps

    rgb = colormaps["magma"](np.clip(values, 0.0, 1.0))[..., :3]
    if mask is not None:
        rgb[~mask] = 1.0
    return np.round(rgb * 255).astype(np.uint8)


def atlas_image(UV: np.ndarray, FUV: np.ndarray, chart: np.ndarray, res: int = 1024) -> np.ndarray:
    """The UV layout: charts in distinct colours with dark outlines, (res, res, 3) uint8,
    top row = v = 1 (as the map files)."""
    from meshlab_vis.analysis.uv_figures import chart_outline, chart_texture, face_raster

    face_of = face_raster(UV, FUV, res)
    rgb, covered = chart_texture(face_of, chart)
    rgb[~covered] = 1.0
    chart_of = np.where(covered, chart[np.maximum(face_of, 0)], -1)
    rgb[chart_outline(chart_of)] = (0.15, 0.15, 0.2)
    return np.round(np.flipud(rgb) * 255).astype(np.uint8)


def _mtl(name: str, normal_map: str, color) -> str:
    r, g, b = color
    return (
        "# written by meshlab_vis\n"
        f"newmtl {name}\n"
        "Ka 0.2 0.2 0.2\n"
        f"Kd {r:.4f} {g:.4f} {b:.4f}\n"
        "Ks 0.25 0.25 0.25\n"
        "Ns 24\n"
        "illum 2\n"
        "# tangent-space normal map, OpenGL (+Y) convention, linear colour\n"
        f"norm {normal_map}\n"
        f"map_Bump -bm 1.0 {normal_map}\n"
    )


def write_demo(result, out_dir: str | os.PathLike, progress=None) -> Path:
    """Write every demo output (``DEMO_FILES``) into ``out_dir``; returns the directory."""
    from meshlab_vis.bake.images import encode_normals, save_map, write_png_atomic
    from meshlab_vis.mesh import save_npz, save_obj
    from meshlab_vis.render.materials import Surface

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
        (stage / "lod.mtl").write_text(_mtl("lod", "normal_map.png", Surface().color), encoding="ascii")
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
</body></html>
"""
