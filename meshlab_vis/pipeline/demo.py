"""The headline job: a dense mesh becomes an LOD with a baked normal map, rendered side
by side with the original and compared (:func:`run_demo`); :func:`comparison_result`
gathers every number the report shows (``report.demo.write_demo`` writes the files).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import COLOUR, DEMO
from meshlab_vis.mesh import Mesh
from meshlab_vis.pipeline.comparison import compare, peer_view
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import LodResult, run_stages
from meshlab_vis.progress import Progress, silent


@dataclass(frozen=True, eq=False)
class DemoResult:
    """Everything the report needs: the options, the input, the LOD, the three views
    (name -> ``render.offscreen.View``), the FLIP maps (name -> (error, mask)) and the
    metrics (what ``metrics.json`` holds)."""

    options: Options
    input_path: Path
    high: Mesh
    lod: LodResult
    views: dict
    error_maps: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)


def run_demo(high: Mesh, input_path: Path, options: Options | None = None,
             progress: Progress | None = None) -> DemoResult:
    """The whole chain on ``high`` (read from ``input_path``), then the numbers."""
    options = options or Options()
    progress = progress or silent()
    results = run_stages(high, options, until="compare", progress=progress)
    image_metrics, error_maps = results["compare"]
    return comparison_result(options, input_path, high, LodResult.from_results(results), results["render"],
                             progress, image_metrics=image_metrics, error_maps=error_maps)


def comparison_result(options: Options, input_path: Path, high: Mesh, lod: LodResult, views: dict,
                      progress: Progress, *, image_metrics: dict | None = None,
                      error_maps: dict | None = None) -> DemoResult:
    """Every number of the report for rendered ``views`` (``high``, ``low``, ``mapped``;
    or with colour ``high``, ``vertex``, ``basecolor``, ``mapped``: see
    ``pipeline.comparison``), compared here unless ``image_metrics`` and ``error_maps``
    are given: what :func:`run_demo` returns, and what the viewer saves as a report.
    The FLIP ratio is the mapped view's against its peer's (``low``, or with colour
    ``vertex``), recorded as ``flip_ratio_mapped_to_low`` or
    ``flip_ratio_mapped_to_vertex``."""
    if image_metrics is None:
        with progress.stage("compare"):
            image_metrics, error_maps = compare(views)
    peer = peer_view(views)
    goal_flip = COLOUR.goal_flip_ratio if peer == "vertex" else DEMO.goal_flip_ratio
    flip_ratio = image_metrics["flip"]["mapped"] / max(image_metrics["flip"][peer], 1e-12)
    frame_ratio = views["mapped"].frame_time_s / max(views["high"].frame_time_s, 1e-12)
    metrics = {
        "input": str(input_path),
        "high_faces": high.n_faces,
        "low_faces": lod.low.n_faces,
        "options": options.report(),
        "timings_s": dict(progress.timings),
        **image_metrics,
        f"flip_ratio_mapped_to_{peer}": flip_ratio,
        "flip_ratio": flip_ratio,
        "peer_view": peer,
        "frame_time_s": {name: view.frame_time_s for name, view in views.items()},
        "frame_time_ratio_mapped_to_high": frame_ratio,
        "hausdorff": lod.hausdorff.as_dict(),
        "simplify": {"staged": lod.staged, "intermediate_faces": lod.intermediate_faces},
        "atlas": {"charts": int(lod.atlas.n_charts)},
        "bake": {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in lod.bake.stats.items()},
        "goals": {
            "flip_ratio_max": goal_flip,
            "flip_ratio_met": bool(flip_ratio <= goal_flip),
            "frame_time_ratio_max": DEMO.goal_frame_time_ratio,
            "frame_time_ratio_met": bool(frame_ratio <= DEMO.goal_frame_time_ratio),
        },
    }
    return DemoResult(options=options, input_path=input_path, high=high, lod=lod, views=views,
                      error_maps=error_maps, metrics=metrics)
