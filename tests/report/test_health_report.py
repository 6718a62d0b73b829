"""The bake-health pictures and table (report.health)."""

import numpy as np

from data_gen import displaced_sphere
from meshlab_vis.bake.health import FALLBACK, INVERTED, MISS, TURNED
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.report.health import COLOURS, OUTSIDE, atlas_health_image, flag_codes, health_html, model_health_views


def _flags():
    flags = np.zeros((64, 64), np.uint8)
    covered = np.zeros((64, 64), bool)
    covered[8:56, 8:56] = True
    flags[10, 10] = INVERTED
    flags[10, 20] = INVERTED | TURNED
    flags[20, 10] = FALLBACK
    flags[20, 20] = MISS | FALLBACK
    flags[0, 0] = MISS  # outside the charts: not shown
    return flags, covered


def test_codes_take_the_worst_flag_inside_the_charts():
    flags, covered = _flags()
    code = flag_codes(flags, covered)
    names = list(COLOURS)
    assert names[code[10, 10]] == "defect" and names[code[10, 20]] == "turned"
    assert names[code[20, 10]] == "fallback" and names[code[20, 20]] == "miss"
    assert code[0, 0] == -1 and names[code[30, 30]] == "clean"


def test_atlas_picture_keeps_lone_texels_when_shrunk():
    flags, covered = _flags()
    full = atlas_health_image(flags, covered)
    assert full.shape == (64, 64, 3)
    assert tuple(full[63 - 10, 10]) == COLOURS["defect"] and tuple(full[0, 0]) == OUTSIDE
    small = atlas_health_image(flags, covered, max_side=16)  # 4 x 4 blocks
    assert small.shape == (16, 16, 3)
    assert tuple(small[15 - 2, 2]) == COLOURS["defect"] and tuple(small[15 - 5, 5]) == COLOURS["miss"]


def test_model_views_show_the_flags():
    mesh, _ = displaced_sphere(subdivisions=3, amplitude=0.0)
    low = build_atlas(simplify(mesh, faces=200).mesh, resolution=64, gutter=2).mesh
    flags, covered = np.full((64, 64), INVERTED, np.uint8), np.ones((64, 64), bool)
    views = model_health_views(low, flags, covered, size=96)
    red = [np.mean((v[..., 0] > 150) & (v[..., 1] < 80) & (v[..., 2] < 80)) for v in views]
    assert len(views) == 2 and min(red) > 0.1  # the model fills part of each view, all red


def test_section_lists_the_counts():
    health = {"covered_texels": 100, **{k: {"texels": 1, "fraction": 0.01}
                                        for k in ("inverted", "turned", "defect", "fallback", "miss")}}
    page = health_html(health, "cage")
    assert "Bake health (rule: cage)" in page and "1 (1.000%)" in page and "health_atlas.png" in page
