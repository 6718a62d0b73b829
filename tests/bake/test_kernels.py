"""The baker's compiled loops against their numpy forms (bake.kernels)."""

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.geometry.tangents import fragment_frame


def test_kernels_match_their_numpy_forms():
    rng = np.random.default_rng(4)
    k = 1000
    n = rng.normal(size=(k, 3)).astype(np.float32)
    side = np.cross(n, rng.normal(size=(k, 3)))  # tangents well away from the normals
    t4 = np.concatenate([side + 0.3 * rng.normal(size=(k, 3)), rng.choice([-1.0, 1.0], (k, 1))], axis=1)
    t4 = t4.astype(np.float32)
    t4[:5, :3] = 0.0  # no tangent: the degenerate case
    T, B, N = (np.empty((k, 3), np.float32) for _ in range(3))
    assert kernels.fragment_frames(n, t4, T, B, N) == 5
    want = fragment_frame(n, t4)
    for got, ref in zip((T[5:], B[5:], N), (want[0][5:], want[1][5:], want[2])):
        np.testing.assert_allclose(got, ref, atol=1e-6)
    W = rng.normal(size=(7, 3, 10)).astype(np.float32)
    face = rng.integers(0, 7, k)
    bary = rng.dirichlet([1, 1, 1], k).astype(np.float32)
    p, nn, tt = (np.empty((k, c), np.float32) for c in (3, 3, 4))
    kernels.interpolate(W, face, bary, p, nn, tt)
    np.testing.assert_allclose(np.concatenate([p, nn, tt], axis=1), np.einsum("kc,kcd->kd", bary, W[face]), atol=1e-5)
    corner_n = rng.normal(size=(7, 3, 3)).astype(np.float32)
    u, v = bary[:, 1].copy(), bary[:, 2].copy()
    nh, ts = np.empty((k, 3), np.float32), np.empty((k, 3), np.float32)
    kernels.shade_hits(corner_n, face, u, v, T, B, N, nh, ts, face, np.zeros(1, np.float32),
                       kernels.empty_colour_source(), np.zeros((0, 4), np.float32))
    ref = np.einsum("kc,kcd->kd", bary, corner_n[face])
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    np.testing.assert_allclose(nh, ref, atol=1e-5)
    np.testing.assert_allclose(ts, np.stack([(ref * T).sum(1), (ref * B).sum(1), (ref * N).sum(1)], 1), atol=1e-5)
    texel = rng.integers(0, 50, k)
    means, counts = np.zeros((60, 3), np.float32), np.zeros(60, np.float32)
    kernels.texel_means(texel, nh, np.array([0]), np.array([k]), 0, 60, means, counts)
    np.testing.assert_array_equal(counts, np.bincount(texel, minlength=60))
    for c in range(3):
        want_c = np.bincount(texel, nh[:, c], minlength=60) / np.maximum(counts, 1)
        np.testing.assert_allclose(means[:, c], want_c, atol=1e-5)
