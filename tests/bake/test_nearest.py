"""The nearest surface along a line (bake.nearest): one ray first equals two rays."""

import numpy as np
import pytest

from data_gen import displaced_plane
from meshlab_vis.bake.nearest import nearest_one_ray_first, nearest_two_rays
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.mesh import as_mesh


def _sheets():
    """Three wavy sheets stacked in z (0, 0.05, 0.1 apart plus waves) and a scatter of
    small random triangles between them: many places with surfaces on both sides."""
    rng = np.random.default_rng(5)
    parts, offset = [], 0
    for z0 in (0.0, 0.05, 0.1):
        sheet, _ = displaced_plane(n=48, amplitude=0.01, waves=2)
        parts.append((sheet.V + [0.0, 0.0, z0], sheet.F + offset))
        offset += sheet.n_vertices
    centres = rng.uniform([-1, -1, -0.02], [1, 1, 0.12], size=(300, 3))
    tri = centres[:, None] + rng.normal(scale=0.02, size=(300, 3, 3))
    parts.append((tri.reshape(-1, 3), np.arange(900).reshape(300, 3) + offset))
    V = np.concatenate([p[0] for p in parts])
    F = np.concatenate([p[1] for p in parts])
    return as_mesh(V, F)


@pytest.mark.parametrize("compiled", [True, False])
def test_one_ray_first_equals_nearest_of_both_directions(compiled):
    """nearest_one_ray_first (either guess) finds what two rays from p find: the same
    face and signed distance, in all three of its cases (one ray, two, four); both as
    the compiled per-sample kernel tracing Embree's scene and through embreex's run."""
    mesh = _sheets()
    scene = RayScene(mesh.V, mesh.F)
    assert scene.handle is not None
    if not compiled:
        scene.handle = None
    rng = np.random.default_rng(6)
    k = 20000
    p = np.column_stack([rng.uniform(-0.9, 0.9, (k, 2)), rng.uniform(-0.03, 0.13, k)]).astype(np.float32)
    n = rng.normal(size=(k, 3)) * [0.3, 0.3, 1.0]
    n = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    reach = 0.06
    ref = nearest_two_rays(scene, p, n, reach)
    for side in (np.ones(k, np.float32), -np.ones(k, np.float32), rng.choice([-1.0, 1.0], k).astype(np.float32)):
        before = scene.rays_cast
        got = nearest_one_ray_first(scene, p, n, reach, side)
        rays = scene.rays_cast - before
        assert k < rays < 4 * k  # one ray where the guess holds, two or four where not
        assert np.array_equal(got.face >= 0, ref.face >= 0)
        same = got.face == ref.face
        # Different faces only where two hits are equally near (a shared edge or vertex).
        np.testing.assert_allclose(got.dist, ref.dist, atol=2e-6)
        assert same.mean() > 0.999
        hit = ref.face >= 0
        assert (ref.dist[hit] > 0).any() and (ref.dist[hit] < 0).any()
        np.testing.assert_allclose(got.u[same], ref.u[same], atol=1e-4)
    # Both sides within reach occur (the four-ray case): surfaces at both signs.
    up = nearest_two_rays(scene, p, n, reach, np.ones(k, np.float32))
    down = scene.intersect(p, -n, reach)
    assert ((up.face >= 0) & (scene.intersect(p, n, reach).hit) & down.hit).sum() > 100


def test_guessed_side_costs_one_ray_where_right():
    """A guess that names the side of the nearest surface costs one ray per point.

    Points on the surface itself have no side: the height field's triangles whose three
    corners lie on its zero lines (|z| < 1e-18) are flat at z = 0, where the points
    are. There the through ray's hit lies at ``reach`` only up to the rounding of
    Embree's float32 t (it comes out one ulp short), which cannot prove the other side
    empty; they are checked apart: the surface is found at distance 0.
    """
    high, _ = displaced_plane(n=64, amplitude=0.02, waves=2)
    scene = RayScene(high.V, high.F)
    rng = np.random.default_rng(1)
    k, reach = 5000, 0.1
    p = np.column_stack([rng.uniform(-0.9, 0.9, (k, 2)), np.zeros(k)]).astype(np.float32)
    n = np.tile(np.float32([0, 0, 1]), (k, 1))
    ref = nearest_two_rays(scene, p, n, reach)
    assert (ref.face >= 0).all()
    rounding = 8 * np.spacing(np.float32(reach))
    on_surface = np.abs(ref.dist) <= rounding
    flat = np.abs(high.V[high.F][..., 2]).max(axis=1) < 1e-15
    assert on_surface.any() and flat[ref.face[on_surface]].all()
    off = ~on_surface
    side = np.where(ref.dist[off] > 0, 1.0, -1.0).astype(np.float32)
    assert (side > 0).any() and (side < 0).any()
    before = scene.rays_cast
    got = nearest_one_ray_first(scene, p[off], n[off], reach, side)
    assert scene.rays_cast - before == off.sum()
    assert (got.face >= 0).all()
    np.testing.assert_array_equal(np.sign(got.dist), side)  # on the guessed side
    np.testing.assert_allclose(got.dist, ref.dist[off], atol=2e-6)
    on = nearest_one_ray_first(scene, p[on_surface], n[on_surface], reach, np.ones(on_surface.sum(), np.float32))
    assert (on.face >= 0).all() and np.abs(on.dist).max() <= rounding
