"""Samples whose rays miss within the cage (bake.recover), through bake_maps."""

import numpy as np

from data_gen import flat_plane
from meshlab_vis.bake.maps import bake_maps
from meshlab_vis.bake.recover import RETRY_CAGE
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.mesh import as_mesh


def _part(plane, keep, dz=0.0):
    """The faces of ``plane`` where ``keep(x)`` holds for all corners, lifted by dz."""
    F = plane.F[keep(plane.V[plane.F][:, :, 0]).all(axis=1)]
    return plane.V + [0.0, 0.0, dz], F


def test_a_surface_beyond_the_cage_is_found_by_the_deeper_retry():
    """A step: z = 0.02 left of x = 0.5, z = 2.5 cage right of it (within RETRY_CAGE
    cages): the right quarter misses at first and is retraced, with its true height."""
    cage, res = 0.1, 32
    assert 2.5 < RETRY_CAGE
    plane = flat_plane(8)
    (V1, F1), (V2, F2) = _part(plane, lambda x: x <= 0.5, 0.02), _part(plane, lambda x: x >= 0.5, 2.5 * cage)
    high = as_mesh(np.concatenate([V1, V2]), np.concatenate([F1, F2 + len(V1)]),
                   N=np.tile([0.0, 0.0, 1.0], (2 * len(V1), 1)))
    result = bake_maps(high, compute_tangents(flat_plane(2)), res=res, samples=1, cage=cage)
    x = (np.arange(res) + 0.5) / res * 2 - 1
    right = np.broadcast_to(x > 0.5, (res, res))
    assert result.stats["retraced_samples"] == right.sum()
    assert result.stats["miss_samples"] == 0 and result.stats["closest_point_samples"] == 0
    np.testing.assert_allclose(result.height[right], 2.5 * cage, atol=1e-6)
    np.testing.assert_allclose(result.height[~right], 0.02, atol=1e-6)


def test_samples_with_no_surface_anywhere_take_the_nearest_vertex():
    """The high mesh is the low plane's part left of x = 0.75, in its plane: rays from
    the rest, in any direction but within the plane, miss. Those samples are misses,
    take the plane's normal at distance 0 and count as open sky for AO."""
    res = 16
    plane = flat_plane(8)
    V, F = _part(plane, lambda x: x <= 0.75)
    high = as_mesh(V, F, N=plane.N)
    result = bake_maps(high, compute_tangents(flat_plane(2)), res=res, samples=1, cage=0.1, ao_rays=4)
    x = (np.arange(res) + 0.5) / res * 2 - 1
    lost = np.broadcast_to(x > 0.75, (res, res))
    assert result.stats["miss_samples"] == lost.sum() == result.stats["miss_texels"]
    np.testing.assert_array_equal(result.miss, lost)
    np.testing.assert_allclose(result.normal_os[lost], np.tile([0.0, 0.0, 1.0], (lost.sum(), 1)), atol=1e-6)
    np.testing.assert_allclose(result.height[lost], 0.0, atol=1e-6)
    np.testing.assert_array_equal(result.ao[lost], 1.0)
