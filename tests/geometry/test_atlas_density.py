"""Atlas density on small LODs of different shapes: utilization at least the target,
low stretch, no folds or overlaps (geometry.packing's search past its first fit)."""

from __future__ import annotations

import numpy as np
import pytest

from atlas_checks import assert_valid_atlas
from data_gen import displaced_sphere, layered
from meshlab_vis.defaults import ATLAS_DENSITY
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
