"""The texture-atlas sequence of the lecture in four panels (``atlas_sequence.png``):
(a) the charts on the original mesh, (b) the base mesh (the LOD), (c) the atlas before
pull-push filling (the baked base colour, or the normal map, where texels were covered;
the gutter left empty) and (d) the textured base mesh (the LOD with its base-colour map
and normal map, or with the normal map shading when the input has no colour).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.analysis.uv_figures import chart_palette
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.io.srgb import encode_rgba
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.materials import BaseColorMaterial, NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.scene import framing, make_actor
from meshlab_vis.report.figures import labelled_row


def charts_on_original(high: Mesh, low: Mesh, chart: np.ndarray) -> np.ndarray:
    """The chart of every face of ``high``: that of the LOD face whose centroid lies
    nearest to its centroid, (M,) int64."""
    from scipy.spatial import cKDTree

    low_centres = low.V[low.F].mean(axis=1)
    nearest = cKDTree(low_centres).query(high.V[high.F].mean(axis=1), workers=-1)[1]
    return np.asarray(chart, np.int64)[nearest]


def _face_coloured_actor(mesh: Mesh, rgb: np.ndarray):
    """A plain Phong actor of ``mesh`` whose faces take the colours ``rgb`` (m, 3) uint8
    (VTK cell scalars, drawn as they are)."""
    from meshlab_vis.render import _vtk

    actor = make_actor(mesh, PhongMaterial(), attributes=False)
    mapper = actor.GetMapper()
    colours = _vtk.numpy_to_vtk(np.ascontiguousarray(rgb, np.uint8), deep=True)
    colours.SetName("chart_rgb")
    mapper.GetInput().GetCellData().SetScalars(colours)
    mapper.SetScalarModeToUseCellData()
    mapper.SetColorModeToDirectScalars()
    mapper.ScalarVisibilityOn()
    return actor


def atlas_sequence(high: Mesh, low: Mesh, chart: np.ndarray, bake, *, size: int = 512) -> np.ndarray:
    """The four panels side by side, labelled, (h, 4 size, 3) uint8.

    high : the original; low : the LOD with UVs, normals and tangents; chart : (m,) the
    chart of every LOD face; bake : its ``bake.maps.BakeResult`` (``basecolor`` is used
    when baked)."""
    camera, light = framing(high.V)
    n_charts = int(np.max(chart)) + 1 if len(chart) else 1
    palette = np.round(chart_palette(n_charts) * 255).astype(np.uint8)
    normal_rgb = encode_normals(bake.normal_ts)
    if bake.basecolor is not None:
        atlas_rgb = encode_rgba(bake.basecolor)[..., :3]
        textured = BaseColorMaterial(base_color_map=atlas_rgb, normal_map=normal_rgb)
        what = "base colour + normal map"
    else:
        atlas_rgb = normal_rgb
        textured = NormalMapMaterial(normal_rgb)
        what = "normal map"
    raw = np.where((bake.coverage > 0)[..., None], atlas_rgb, 1.0)
    raw = np.round(np.flipud(np.clip(raw, 0, 1)) * 255).astype(np.uint8)
    from PIL import Image

    raw = np.asarray(Image.fromarray(raw).resize((size, size), Image.Resampling.BOX))

    def shot(actor):
        return render_view([actor], camera, light, size=size, shadows=False, repeats=0).image

    panels = [
        shot(_face_coloured_actor(high, palette[charts_on_original(high, low, chart)])),
        shot(make_actor(low, PhongMaterial())),
        raw,
        shot(make_actor(low, textured)),
    ]
    return labelled_row(panels,
                        ["(a) charts on the original", "(b) base mesh", "(c) atlas before pull-push",
                         "(d) textured base mesh"],
                        [f"{n_charts} charts, {high.n_faces:,} faces", f"{low.n_faces:,} faces",
                         f"{bake.coverage.shape[0]} px, covered texels only", what])
