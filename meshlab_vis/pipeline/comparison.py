"""The last two stages: the three views rendered with one camera and light (the
original, the LOD, the LOD with its normal map) and their image error against the
original over the model's pixels."""

from __future__ import annotations

from meshlab_vis.analysis.image_metrics import flip_map, psnr, ssim
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.bake.maps import BakeResult
from meshlab_vis.defaults import DEMO
from meshlab_vis.mesh import Mesh
from meshlab_vis.progress import Progress, silent
from meshlab_vis.render.materials import NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.scene import framing, make_actor


def render_comparison(high: Mesh, low: Mesh, bake: BakeResult, *, size: int, repeats: int, shadows: bool,
                      multi_samples: int = DEMO.multi_samples, up: str = "y", progress: Progress | None = None) -> dict:
    """Render the three views with one camera and light: ``high``, ``low`` and ``mapped``
    (``low`` with ``bake``'s tangent-space normal map); name -> ``render.offscreen.View``."""
    progress = progress or silent()
    camera, light = framing(high.V, up=up)
    normal_rgb = encode_normals(bake.normal_ts)
    plan = [
        ("high", lambda: make_actor(high, PhongMaterial())),
        ("low", lambda: make_actor(low, PhongMaterial())),
        ("mapped", lambda: make_actor(low, NormalMapMaterial(normal_rgb))),
    ]
    views = {}
    for name, actor in plan:
        with progress.stage(f"render {name}", f"{size}x{size}"):
            views[name] = render_view([actor()], camera, light, size=size, shadows=shadows, repeats=repeats,
                                      multi_samples=multi_samples, progress=progress)
    return views


def compare(views: dict) -> tuple[dict, dict]:
    """FLIP, SSIM and PSNR of ``low`` and ``mapped`` against ``high`` over the model's
    pixels (the union of both views' masks).

    Returns the numbers and the per-pixel FLIP maps ``{name: (map (h, w), mask (h, w))}``.
    """
    ref = views["high"]
    out: dict = {"flip": {}, "ssim": {}, "psnr": {}}
    maps = {}
    for name in ("low", "mapped"):
        mask = ref.mask | views[name].mask
        error = flip_map(ref.image, views[name].image)
        maps[name] = (error, mask)
        out["flip"][name] = float(error[mask].mean())
        out["ssim"][name] = ssim(ref.image, views[name].image, mask)
        out["psnr"][name] = psnr(ref.image, views[name].image, mask)
    out["mask_pixels"] = int((ref.mask | views["low"].mask | views["mapped"].mask).sum())
    return out, maps
