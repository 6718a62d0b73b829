"""The cage rule against analytic truth on layered geometry, the back-face rule, and the
bake's health flags (bake.cage, bake.nearest.first_front_hit, bake.health)."""

import numpy as np
import pytest

from data_gen import flat_plane
from data_gen.analytic import _icosphere
from data_gen.layered import NestedShells
from meshlab_vis.bake.cage import cage_directions
from meshlab_vis.bake.health import FALLBACK, INVERTED, MISS, TURNED, health_counts, texel_flags
from meshlab_vis.bake.maps import bake_maps
from meshlab_vis.bake.nearest import first_front_hit
from meshlab_vis.bake.raster import rasterize_uv
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.normals import face_normals, vertex_normals
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.mesh import as_mesh


def _outer_normal_error(shape, result, low):
    s = rasterize_uv(low.UV, low.FUV, result.normal_os.shape[0], 1)
    p = np.einsum("kc,kcd->kd", s.bary.astype(float), low.V[low.F[s.face]])
    baked = result.normal_os.reshape(-1, 3)[s.texel]
    return np.degrees(np.arccos(np.clip(np.sum(baked * shape.outer_normal(p), axis=1), -1, 1)))


def test_nested_shells_bake_the_outer_surface():
    """A displaced sphere over an inner shell at 0.9 R under a smooth sheet: from a
    sphere LOD the cage rule bakes the outer surface's closed-form normal (the sheet
    where it covers the body); the nearest surface is the bumps under the sheet."""
    shape = NestedShells()
    high = shape.mesh(6)
    d, F = _icosphere(3)
    low = as_mesh(d, F)
    low = compute_tangents(build_atlas(low.replace(N=vertex_normals(low.V, low.F)), resolution=256, gutter=2).mesh)
    angle = {rule: _outer_normal_error(shape, bake_maps(high, low, res=256, samples=4, cage=0.1, rule=rule), low)
             for rule in ("cage", "nearest")}
    assert angle["cage"].mean() < 1.0 and np.percentile(angle["cage"], 99) < 5.0
    assert np.percentile(angle["nearest"], 99) > 5.0  # the case is hard for the nearest surface


def _layers(back_z, front_z, front_tilt):
    """A sheet facing down at z = back_z over a plane facing up (normal tilted by
    ``front_tilt`` in x) at z = front_z, both over [-1, 1]^2."""
    back, front = flat_plane(4), flat_plane(4)
    n = np.array([np.sin(front_tilt), 0.0, np.cos(front_tilt)])
    Vf = front.V.copy()
    Vf[:, 2] = front_z - Vf[:, 0] * n[0] / n[2]
    V = np.concatenate([back.V + [0.0, 0.0, back_z], Vf])
    F = np.concatenate([back.F[:, ::-1], front.F + back.n_vertices])
    N = np.concatenate([np.tile([0.0, 0.0, -1.0], (back.n_vertices, 1)), np.tile(n, (front.n_vertices, 1))])
    return as_mesh(V, F, N=N), n


def test_cage_rays_pass_through_back_faces():
    """Over the LOD (z = 0) a sheet seen from behind at z = 0.01, under it a tilted
    plane facing up about z = -0.2: the cage rule passes the sheet's back and bakes the
    plane (its normal, its depth); the nearest surface is the sheet, inverted."""
    tilt = np.radians(5.0)
    high, n = _layers(0.01, -0.2, tilt)
    low = compute_tangents(flat_plane(2))
    cage = bake_maps(high, low, res=32, samples=1, cage=0.4, rule="cage")
    np.testing.assert_allclose(cage.normal_os.reshape(-1, 3), np.tile(n, (32 * 32, 1)), atol=1e-4)
    x = (np.arange(32) + 0.5) / 32 * 2 - 1
    np.testing.assert_allclose(cage.height, np.tile(-0.2 - np.tan(tilt) * x, (32, 1)), atol=1e-4)
    assert cage.stats["health"]["inverted"]["texels"] == 0
    nearest = bake_maps(high, low, res=32, samples=1, cage=0.4, rule="nearest")
    assert nearest.stats["health"]["inverted"]["texels"] == 32 * 32
    assert nearest.stats["health"]["defect"]["fraction"] == 1.0


def test_first_front_hit_compiled_and_batched_agree():
    """The compiled search and the embreex one (no scene handle) find the same faces."""
    high, _ = _layers(0.01, -0.02, 0.3)
    face_n = face_normals(high.V, high.F, unit=False).astype(np.float32)
    rng = np.random.default_rng(1)
    o = np.column_stack([rng.uniform(-0.9, 0.9, (200, 2)), np.full(200, 0.5)]).astype(np.float32)
    d = np.tile(np.float32([0.0, 0.0, -1.0]), (200, 1))
    tfar = np.full(200, 2.0, np.float32)
    scene = RayScene(high.V, high.F)
    compiled, ng = first_front_hit(scene, face_n, o, d, tfar)
    scene.handle = None
    batched, ng_batched = first_front_hit(scene, face_n, o, d, tfar)
    assert compiled.hit.all()
    np.testing.assert_array_equal(compiled.face, batched.face)
    np.testing.assert_allclose(compiled.t, batched.t, atol=1e-5)
    np.testing.assert_allclose(ng, ng_batched, rtol=1e-5, atol=1e-7)  # Embree's normals are ours
    assert (compiled.face >= 32).all()  # all on the plane below the sheet


def test_cage_directions_do_not_split_at_hard_edges():
    """A cube with split corners (flat shading, a vertex per face corner): the corners
    at one position share one unit direction, leaning out of every face there."""
    import trimesh

    cube = trimesh.creation.box()
    F = np.asarray(cube.faces)
    split = np.asarray(cube.vertices)[F].reshape(-1, 3)  # a vertex per face corner
    D = cage_directions(split, np.arange(split.shape[0]).reshape(-1, 3)).reshape(-1, 3)
    corner = F.ravel()
    for c in range(8):
        same = D[corner == c]
        np.testing.assert_allclose(same, np.repeat(same[:1], len(same), axis=0), atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(D, axis=1), 1.0, atol=1e-6)
    fn = np.repeat(face_normals(np.asarray(cube.vertices), F), 3, axis=0)
    assert (np.sum(D * fn, axis=1) > 0.3).all()  # out of every face at the corner


def test_health_flags_and_counts():
    res = 4
    uvs = rasterize_uv(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), np.array([[0, 1, 2], [0, 2, 3]]),
                       res, 1)
    normal = np.tile(np.float32([0.0, 0.0, 1.0]), (res, res, 1))
    normal[0, 0] = normal[0, 1] = (0.0, 0.6, -0.8)
    covered = np.ones((res, res), bool)
    k = uvs.texel.size
    at = {t: np.flatnonzero(uvs.texel == t) for t in range(res * res)}
    turned, fallback, miss = np.zeros(k, bool), np.zeros(k, bool), np.zeros(k, bool)
    turned[at[1]] = True
    fallback[at[5]] = True
    miss[at[6]] = True
    flags = texel_flags(uvs, normal, covered, turned, fallback, miss)
    assert flags[0, 0] == INVERTED and flags[0, 1] == INVERTED | TURNED
    assert flags[1, 1] == FALLBACK and flags[1, 2] == MISS
    assert (flags.ravel()[[t for t in range(16) if t not in (0, 1, 5, 6)]] == 0).all()
    counts = health_counts(flags, covered)
    assert counts["covered_texels"] == 16
    assert [counts[name]["texels"] for name in ("inverted", "turned", "defect", "fallback", "miss")] == [2, 1, 1, 1, 1]
    assert counts["defect"]["fraction"] == pytest.approx(1 / 16)


def test_an_unknown_rule_is_refused():
    low = compute_tangents(flat_plane(2))
    with pytest.raises(OptionError, match="bake-rule"):
        bake_maps(low, low, res=16, samples=1, cage=0.1, rule="closest")
