"""Shading helpers of the baker (bake.shade): cosine-weighted directions."""

import numpy as np

from meshlab_vis.bake.shade import cosine_directions


def test_cosine_directions_are_unit_in_the_hemisphere_with_cosine_density():
    """About any normal (also along the x axis, where the frame's helper axis changes),
    the directions are unit, above the surface, and cos(theta) has the cosine-weighted
    density 2 c: mean 2/3, P(cos < c) = c^2."""
    rng = np.random.default_rng(2)
    n = rng.normal(size=(400, 3))
    n[:100] = [1.0, 0.0, 0.0]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n = n.astype(np.float32)
    d = cosine_directions(n, 64, rng)
    assert d.shape == (400, 64, 3) and d.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(d, axis=2), 1.0, atol=1e-5)
    cos = np.einsum("kj,ksj->ks", n, d)
    assert cos.min() >= 0.0
    assert abs(cos.mean() - 2 / 3) < 0.005
    for c in (0.3, 0.6, 0.9):
        assert abs((cos < c).mean() - c * c) < 0.01
    # Stratified: each of the 64 strata of cos^2 gets exactly one direction per normal.
    strata = np.floor(np.clip(1.0 - cos.astype(np.float64) ** 2, 0, 1 - 1e-9) * 64).astype(int)
    assert (np.sort(strata, axis=1) == np.arange(64)).mean() > 0.99
