"""The ray-traced shadow references against analytic truth: the square occluder's shadow
(a convex polygon computed by hand) and the sphere's penumbra under a spherical light (a
ratio of spherical-cap overlaps)."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen.scenes import (cap_overlap, sphere_area_light_scene, sphere_penumbra_image, square_occluder_scene,
                             square_shadow_mask)
from meshlab_vis.analysis.shadow_reference import (area_light_visibility, edge_band, hard_shadow_mask, mask_error,
                                                   monte_carlo_error, visibility_error)

SQUARE_SIZE = (200, 150)


@pytest.fixture(scope="module")
def square():
    scene = square_occluder_scene()
    exact, ground_px = square_shadow_mask(scene, SQUARE_SIZE)
    return scene, exact, ground_px


def test_cap_overlap_matches_quadrature():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(400_000, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for a1, a2, g in [(0.3, 0.2, 0.4), (0.5, 0.5, 0.6), (0.4, 0.1, 0.2), (0.2, 0.2, 0.5)]:
        ax2 = np.array([np.sin(g), 0.0, np.cos(g)])
        inside = (v[:, 2] > np.cos(a1)) & (v @ ax2 > np.cos(a2))
        numeric = inside.mean() * 4 * np.pi
        exact = cap_overlap(np.array([a1]), np.array([a2]), np.array([g]))[0]
        assert exact == pytest.approx(numeric, abs=0.004)
    assert cap_overlap(np.array([0.2]), np.array([0.2]), np.array([0.5]))[0] == 0.0


def test_ray_traced_mask_equals_hand_computed_parallelogram(square):
    scene, exact, ground_px = square
    lit, cov = hard_shadow_mask(scene, SQUARE_SIZE)
    assert ground_px.sum() > 0.5 * ground_px.size
    assert (~exact & ground_px).sum() > 400  # a real shadow is in view
    wrong = ((lit != exact) & ground_px & cov).sum()
    assert wrong <= 2  # at most a pixel centre exactly on the boundary


def test_monte_carlo_matches_sphere_penumbra():
    scene = sphere_area_light_scene(subdivisions=4)
    size = (64, 64)
    hits, g, truth = sphere_penumbra_image(scene, size)
    mc, _ = area_light_visibility(scene, size, samples=256, hits=hits, seed=5)
    err = visibility_error(mc, g, truth, g)
    assert err["penumbra_pixels"] > 100
    assert err["mae"] < 0.01
    assert err["mae_penumbra"] < 0.02
    mc2, _ = area_light_visibility(scene, size, samples=256, hits=hits, seed=6)
    assert monte_carlo_error(mc, mc2, g)["mae"] < 0.005


def test_edge_band_and_mask_error_count_correctly():
    ref = np.zeros((20, 20), bool)
    ref[:, 10:] = True
    cov = np.ones_like(ref)
    band = edge_band(ref, cov, 2)
    assert band[:, 7:13].all() and not band[:, :7].any() and not band[:, 13:].any()
    lit = ref.copy()
    lit[:, 10] = False  # one column wrong, inside the band
    e = mask_error(lit, cov, ref, cov, band=2)
    assert e.overall == pytest.approx(20 / 400)
    assert e.edge == pytest.approx(20 / 120)


