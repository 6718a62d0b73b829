"""Atlas density on small LODs of different shapes: utilization at least the target,
low stretch, no folds or overlaps (geometry.packing's search past its first fit, the
small charts merged into their neighbours)."""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
import pytest

from atlas_checks import assert_valid_atlas
from data_gen import displaced_sphere, hard_cases, layered
from meshlab_vis.defaults import ATLAS, ATLAS_DENSITY
from meshlab_vis.geometry import atlas as atlas_module
from meshlab_vis.geometry import charts as charting
from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.simplify import simplify

SHAPES = {
    "displaced_sphere": lambda: displaced_sphere(subdivisions=5, amplitude=0.03, frequency=7.0)[0],
    "nested_shells": lambda: layered.nested_shells(5),
    "sheet_over_body": lambda: layered.sheet_over_body(5),
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_small_lod_atlases_reach_the_target_utilization(name):
    low = simplify(SHAPES[name](), faces=500).mesh
    atlas = build_atlas(low, resolution=1024, gutter=4)
    assert_valid_atlas(atlas, low)  # no folds, no overlaps, inside the square
    out = atlas.mesh
    assert um.utilization(out.UV, out.FUV) >= ATLAS_DENSITY.target
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= 1.02
    assert np.isfinite(out.UV).all()


@lru_cache(maxsize=1)
def _scattered_parts():
    """A 240-face LOD of 16 separate closed shells: a hundred charts of a few triangles
    each before merging, whose gutters take a large share of the square (0.698 before
    small charts were merged and the packer restarted with hard charts first)."""
    return simplify(hard_cases.many_components(count=16, subdivisions=2), faces=240).mesh


def test_many_small_components_reach_the_target_utilization():
    low = _scattered_parts()
    atlas = build_atlas(low, resolution=1024, gutter=4)
    assert_valid_atlas(atlas, low)  # no folds, no overlaps, the gutter kept
    out = atlas.mesh
    assert um.utilization(out.UV, out.FUV) >= ATLAS_DENSITY.target
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= 1.02


def test_merging_small_charts_keeps_the_stretch_bounds(monkeypatch):
    """Merged charts: fewer of them than without merging, each a valid chart whose own
    stretch stays within ``merge_stretch``, the atlas's L2 within ``merge_l2``."""
    low = _scattered_parts()
    merged = build_atlas(low, resolution=1024, gutter=4)
    monkeypatch.setattr(atlas_module, "ATLAS_DENSITY", dataclasses.replace(ATLAS_DENSITY, merge_overhead=np.inf))
    apart = build_atlas(low, resolution=1024, gutter=4)
    assert merged.n_charts < 0.8 * apart.n_charts
    out = merged.mesh
    own = um.chart_l2_stretch(out.V, out.F, out.UV, out.FUV, merged.chart, merged.n_charts)
    assert np.nanmax(own) <= ATLAS_DENSITY.merge_stretch + 1e-9
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= ATLAS_DENSITY.merge_l2 + 1e-9


def test_chart_contacts_sum_the_shared_edges():
    """A 3 x 1 strip of unit squares (two triangles each) in three charts: charts 0-1 and
    1-2 touch along one unit edge each, 0 and 2 not at all."""
    x = np.arange(4.0)
    V = np.array([[a, b, 0.0] for b in (0.0, 1.0) for a in x])
    F = np.array([f for i in range(3) for f in ([i, i + 1, i + 5], [i, i + 5, i + 4])])
    graph = charting.face_graph(V, F, np.ones(6, bool), crease_weight=ATLAS.crease_weight)
    pairs, length = charting.chart_contacts(V, F, graph, np.array([0, 0, 1, 1, 2, 2]))
    np.testing.assert_array_equal(pairs, [[0, 1], [1, 2]])
    np.testing.assert_allclose(length, [1.0, 1.0])
