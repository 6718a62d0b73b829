"""The texture-atlas sequence of the lecture in four panels (``atlas_sequence.png``):
(a) the charts on the original mesh, (b) the base mesh (the LOD), (c) the atlas before
pull-push filling (the baked base colour, or the normal map, where texels were covered;
the gutter left empty) and (d) the textured base mesh (the LOD with its base-colour map
and normal map, or with the normal map shading when the input has no colour).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.analysis.uv_figures import chart_palette
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.light import Light
from meshlab_vis.render.materials import BaseColorMaterial, NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import View, render_view
from meshlab_vis.render.scene import make_actor
from meshlab_vis.report.figures import labelled_row, resize_box


def charts_of_points(points: np.ndarray, low: Mesh, chart: np.ndarray) -> np.ndarray:
    """The chart each point lies in: that of the LOD face whose centroid is nearest.

    points : (..., 3) float (NaN rows allowed: they get -1); low : the LOD; chart : (m,)
    the chart of every LOD face. Returns (...,) int64."""
    from scipy.spatial import cKDTree

    flat = points.reshape(-1, 3)
    found = np.isfinite(flat).all(axis=1)
    out = np.full(flat.shape[0], -1, np.int64)
    if found.any():
        nearest = cKDTree(low.V[low.F].mean(axis=1)).query(flat[found], workers=-1)[1]
        out[found] = np.asarray(chart, np.int64)[nearest]
    return out.reshape(points.shape[:-1])


def charts_panel(original: View, low: Mesh, chart: np.ndarray, palette: np.ndarray) -> np.ndarray:
    """Panel (a): the rendered original with every pixel tinted by the chart its surface
    point lies in (:func:`charts_of_points` on the view's unprojected depth), keeping the
    view's shading; white background. (h, w, 3) uint8 at the view's size."""
    charts = charts_of_points(original.surface_points(), low, chart)
    shade = original.image.astype(np.float32).mean(axis=2)
    inside = charts >= 0
    # Brightest model pixels at full palette colour (ignoring the top percent of highlights).
    shade = np.clip(shade / max(float(np.percentile(shade[inside], 99)), 1.0), 0.0, 1.0) if inside.any() else shade
    panel = np.full(original.image.shape, 255, np.uint8)
    panel[inside] = np.round(palette[charts[inside]] * shade[inside, None]).astype(np.uint8)
    return panel


def atlas_sequence(original: View, low: Mesh, chart: np.ndarray, bake, light: Light, *,
                   high_faces: int, size: int = 512) -> np.ndarray:
    """The four panels side by side, labelled, (h, 4 size, 3) uint8.

    original : the original rendered with its depth and camera
    (``render.offscreen.render_view``; the demo's own view of it), whose camera and
    ``light`` the LOD panels are drawn with; low : the LOD with UVs, normals and tangents;
    chart : (m,) the chart of every LOD face; bake : its ``bake.maps.BakeResult``
    (``basecolor`` is used when baked); high_faces : the original's face count (caption)."""
    camera = original.camera
    n_charts = int(np.max(chart)) + 1 if len(chart) else 1
    palette = np.round(chart_palette(n_charts) * 255).astype(np.uint8)
    normal_rgb = bake.normal_texels
    if bake.basecolor is not None:
        atlas_rgb = bake.basecolor_texels[..., :3]
        textured = BaseColorMaterial(base_color_map=atlas_rgb, normal_map=normal_rgb)
        what = "base colour + normal map"
    else:
        atlas_rgb = normal_rgb
        textured = NormalMapMaterial(normal_rgb)
        what = "normal map"
    raw = np.ascontiguousarray(np.flipud(np.where((bake.coverage > 0)[..., None], atlas_rgb, np.uint8(255))))

    def shot(actor):
        return render_view([actor], camera, light, size=size, shadows=False, repeats=0).image

    panels = [
        resize_box(charts_panel(original, low, chart, palette), size),
        shot(make_actor(low, PhongMaterial())),
        resize_box(raw, size),
        shot(make_actor(low, textured)),
    ]
    return labelled_row(panels,
                        ["(a) charts on the original", "(b) base mesh", "(c) atlas before pull-push",
                         "(d) textured base mesh"],
                        [f"{n_charts} charts, {high_faces:,} faces", f"{low.n_faces:,} faces",
                         f"{bake.coverage.shape[0]} px, covered texels only", what])
