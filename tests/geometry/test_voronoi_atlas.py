"""MeshLab's Voronoi atlas read back onto the input: the same charts and UVs however
often it ran before in the process."""

from __future__ import annotations

import numpy as np

from meshlab_vis.defaults import ATLAS
from meshlab_vis.geometry import charts
from meshlab_vis.geometry.voronoi_atlas import voronoi_charts


def test_voronoi_charts_do_not_depend_on_earlier_runs(lod):
    """MeshLab seeds the regions from a generator that lives as long as its process: run
    in one process, a second call got other regions."""
    usable = np.ones(lod.n_faces, bool)
    graph = charts.face_graph(lod.V, lod.F, usable, crease_weight=ATLAS.crease_weight)
    chart, corner_uv = voronoi_charts(lod.V, lod.F, graph, ATLAS.voronoi_regions)
    assert corner_uv.shape == (lod.n_faces, 3, 2) and np.isfinite(corner_uv).all()
    assert chart.min() == 0 and chart.max() >= 1
    for _ in range(2):
        again_chart, again_uv = voronoi_charts(lod.V, lod.F, graph, ATLAS.voronoi_regions)
        np.testing.assert_array_equal(again_chart, chart)
        np.testing.assert_array_equal(again_uv, corner_uv)
