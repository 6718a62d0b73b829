"""The headline chain: a dense mesh becomes an LOD with a baked normal map, rendered
side by side with the original and compared.

load -> simplify -> atlas -> tangents -> bake -> render -> compare; each stage is a
library function the CLI and the viewer call alike; ``Progress`` times every stage.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import DEMO
from meshlab_vis.errors import OptionError
from meshlab_vis.mesh import Mesh, load_mesh
from meshlab_vis.progress import Progress, silent


@dataclass(frozen=True)
class DemoOptions:
    """Options of ``meshlab-vis demo`` (defaults from ``defaults.DEMO``)."""

    input: Path | None = None
    faces: int = DEMO.faces
    res: int = DEMO.res
    samples: int = DEMO.samples
    view_size: int = DEMO.view_size
    gutter: int = DEMO.gutter
    frame_repeats: int = DEMO.frame_repeats
    shadows: bool = True
    multi_samples: int = DEMO.multi_samples

    def validate(self) -> None:
        from meshlab_vis.bake.maps import check_resolution
        from meshlab_vis.bake.raster import sample_offsets

        check_resolution(self.res, self.samples)
        sample_offsets(self.samples)
        if not 64 <= self.view_size <= 8192:
            raise OptionError(f"--size {self.view_size}: use a view size between 64 and 8192 pixels")
        if self.gutter < 1 or self.gutter > self.res // 8:
            raise OptionError(f"--gutter {self.gutter}: use 1 to {self.res // 8} texels at --res {self.res}")
        if self.frame_repeats < 1:
            raise OptionError("--frames must be at least 1")


@dataclass(frozen=True, eq=False)
class LodResult:
    """The LOD with UVs and tangents, its atlas, the bake and the Hausdorff distance."""

    low: Mesh
    atlas: object
    bake: object
    hausdorff: object
    staged: bool
    intermediate_faces: int


@dataclass(frozen=True, eq=False)
class DemoResult:
    """Everything the report needs."""

    options: DemoOptions
    input_path: Path
    high: Mesh
    lod: LodResult
    views: dict
    error_maps: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)


def load_input(path: Path | None, progress: Progress) -> tuple[Mesh, Path]:
    """The user's mesh, or the built-in default model (built and cached on first use)."""
    if path is None:
        from data_gen import default_model

        return default_model(progress)
    return load_mesh(path), Path(path)


def build_lod(high: Mesh, *, faces: int, res: int, samples: int, gutter: int,
              progress: Progress | None = None) -> LodResult:
    """Simplify, parametrize, compute tangents and bake a normal map of ``high``."""
    from meshlab_vis.bake.maps import bake_maps, default_cage
    from meshlab_vis.bake.rays import RayScene
    from meshlab_vis.geometry.atlas import build_atlas
    from meshlab_vis.geometry.distance import hausdorff
    from meshlab_vis.geometry.normals import vertex_normals
    from meshlab_vis.geometry.simplify import simplify
    from meshlab_vis.geometry.tangents import compute_tangents

    progress = progress or silent()
    if high.N is None:
        high = high.replace(N=vertex_normals(high.V, high.F))
    # The bake's BVH over HIGH builds on Embree's threads while the LOD is simplified and
    # parametrized (the simplifiers run on one core).
    scene = RayScene(high.V, high.F)
    with progress.stage("simplify", f"{high.n_faces:,} -> {faces:,} faces"):
        simplified = simplify(high, faces=faces, progress=progress)
    with progress.stage("hausdorff"):
        dist = hausdorff(high, simplified.mesh)
    with progress.stage("atlas", f"{res} px, gutter {gutter}"):
        atlas = build_atlas(simplified.mesh, resolution=res, gutter=gutter, progress=progress)
    with progress.stage("tangents"):
        low = compute_tangents(atlas.mesh)
    with progress.stage("bake", f"normal map {res}x{res}, {samples} samples/texel"):
        bake = bake_maps(
            high, low, res=res, samples=samples, cage=default_cage(dist.max, high.bbox_diagonal()),
            object_space=False, scene=scene, progress=progress,
        )
    return LodResult(low=low, atlas=atlas, bake=bake, hausdorff=dist, staged=simplified.staged,
                     intermediate_faces=simplified.intermediate_faces)


def render_comparison(high: Mesh, lod: LodResult, *, size: int, repeats: int, shadows: bool,
                      multi_samples: int = DEMO.multi_samples, progress: Progress | None = None) -> dict:
    """Render the three views with one camera and light: ``high``, ``low``, ``mapped``."""
    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.render.materials import NormalMapMaterial, PhongMaterial
    from meshlab_vis.render.offscreen import render_view
    from meshlab_vis.render.scene import framing, make_actor

    progress = progress or silent()
    camera, light = framing(high.V)
    normal_rgb = encode_normals(lod.bake.normal_ts)
    plan = [
        ("high", lambda: make_actor(high, PhongMaterial())),
        ("low", lambda: make_actor(lod.low, PhongMaterial())),
        ("mapped", lambda: make_actor(lod.low, NormalMapMaterial(normal_rgb))),
    ]
    views = {}
    for name, actor in plan:
        with progress.stage(f"render {name}", f"{size}x{size}"):
            views[name] = render_view([actor()], camera, light, size=size, shadows=shadows, repeats=repeats,
                                      multi_samples=multi_samples)
    return views


def compare(views: dict) -> tuple[dict, dict]:
    """FLIP, SSIM and PSNR of ``low`` and ``mapped`` against ``high`` over the model's
    pixels (the union of both views' masks).

    Returns the numbers and the per-pixel FLIP maps ``{name: (map (h, w), mask (h, w))}``.
    """
    from meshlab_vis.analysis.image_metrics import flip_map, psnr, ssim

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


def run_demo(options: DemoOptions, progress: Progress | None = None) -> DemoResult:
    """The whole demo; see ``report.write_demo`` for the files it becomes."""
    progress = progress or silent()
    options.validate()
    if options.input:
        what = str(options.input)
    else:
        from data_gen import default_model_path

        what = "default model" + ("" if default_model_path().exists() else " (first run: building and caching it, ~15 s)")
    with progress.stage("load", what):
        high, input_path = load_input(options.input, progress)
    lod = build_lod(high, faces=options.faces, res=options.res, samples=options.samples,
                    gutter=options.gutter, progress=progress)
    views = render_comparison(high, lod, size=options.view_size, repeats=options.frame_repeats,
                              shadows=options.shadows, multi_samples=options.multi_samples, progress=progress)
    return comparison_result(options, input_path, high, lod, views, progress)


def comparison_result(options: DemoOptions, input_path: Path, high: Mesh, lod: LodResult, views: dict,
                      progress: Progress) -> DemoResult:
    """Compare rendered ``views`` (``high``, ``low``, ``mapped``) and gather every number
    of the report: what ``run_demo`` returns, and what the viewer saves as a report."""
    with progress.stage("compare"):
        image_metrics, error_maps = compare(views)
    flip_ratio = image_metrics["flip"]["mapped"] / max(image_metrics["flip"]["low"], 1e-12)
    frame_ratio = views["mapped"].frame_time_s / max(views["high"].frame_time_s, 1e-12)
    metrics = {
        "input": str(input_path),
        "high_faces": high.n_faces,
        "low_faces": lod.low.n_faces,
        "options": {
            "faces": options.faces, "res": options.res, "samples": options.samples,
            "view_size": options.view_size, "gutter": options.gutter, "shadows": options.shadows,
            "frame_repeats": options.frame_repeats, "multi_samples": options.multi_samples,
        },
        "timings_s": dict(progress.timings),
        **image_metrics,
        "flip_ratio_mapped_to_low": flip_ratio,
        "frame_time_s": {name: view.frame_time_s for name, view in views.items()},
        "frame_time_ratio_mapped_to_high": frame_ratio,
        "hausdorff": lod.hausdorff.as_dict(),
        "simplify": {"staged": lod.staged, "intermediate_faces": lod.intermediate_faces},
        "atlas": {"charts": int(lod.atlas.n_charts)},
        "bake": {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in lod.bake.stats.items()},
        "goals": {
            "flip_ratio_max": 0.6,
            "flip_ratio_met": bool(flip_ratio <= 0.6),
            "frame_time_ratio_max": 0.05,
            "frame_time_ratio_met": bool(frame_ratio <= 0.05),
        },
    }
    return DemoResult(options=options, input_path=input_path, high=high, lod=lod, views=views,
                      error_maps=error_maps, metrics=metrics)
