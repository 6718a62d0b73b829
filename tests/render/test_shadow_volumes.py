"""Stencil shadow volumes: the volume geometry, z-pass and z-fail against the analytic
shadow and the ray-traced reference, open casters."""

from __future__ import annotations

import numpy as np
import pytest
from test_shadows import lit_and_error, square  # noqa: F401  (shared fixture)

from data_gen.scenes import camera_in_shadow, ground, icosphere, square_occluder_scene, sweep_scene
from meshlab_vis.analysis.shadow_reference import hard_shadow_mask, mask_error
from meshlab_vis.mesh import edge_topology
from meshlab_vis.render.light import Light
from meshlab_vis.render.shadow_scene import SceneMesh, ShadowScene
from meshlab_vis.render.shadow_volumes import OpenCasterError, ShadowVolumes, shadow_volume, silhouette_edges
from meshlab_vis.render.shadows import ShadowView


def test_volume_geometry_is_closed_and_outward():
    sphere = icosphere(2, 0.3, (0.0, 0.0, 1.0))
    for light in (Light("directional", (0.3, 0.2, 1.0), (0, 0, 0)), Light("spot", (0.2, 0.1, 3.0), (0, 0, 0))):
        P, T = shadow_volume(sphere.V, sphere.F, light)
        topo = edge_topology(T)
        assert topo["boundary_edges"] == 0
        # Replace the points at infinity by far finite points: the volume is positive.
        Q = np.where(P[:, 3:] > 0, P[:, :3], P[:, :3] / np.linalg.norm(P[:, :3], axis=1, keepdims=True) * 50.0
                     + (np.asarray(light.position) if light.kind == "spot" else 0.0))
        signed = np.einsum("ij,ij->i", Q[T[:, 0]], np.cross(Q[T[:, 1]], Q[T[:, 2]])).sum() / 6.0
        assert signed > 0
    lit = np.zeros(sphere.n_faces, bool)
    assert silhouette_edges(sphere.F, lit).shape == (0, 2)


@pytest.mark.parametrize("mode", ["zpass", "zfail"])
def test_volumes_match_parallelogram(mode, square):
    brightest, error = lit_and_error(square, ShadowVolumes(mode))
    assert brightest > 100
    assert error <= 0.002


def test_volumes_on_sweep_scene_within_goal():
    scene = sweep_scene()
    size = (160, 160)
    ref, ref_cov = hard_shadow_mask(scene, size)
    with ShadowView(scene, ShadowVolumes("zfail"), size) as v:
        vis, cov = v.mask()
    assert mask_error(vis > 0.5, cov, ref, ref_cov).overall <= 0.002


def test_zfail_works_with_the_camera_in_shadow():
    scene = camera_in_shadow(square_occluder_scene())
    size = (96, 96)
    ref, ref_cov = hard_shadow_mask(scene, size)
    assert (~ref & ref_cov).mean() > 0.03  # the eye looks out of the shadow it stands in
    errors = {}
    for mode in ("zpass", "zfail"):
        with ShadowView(scene, ShadowVolumes(mode), size) as v:
            vis, cov = v.mask()
        errors[mode] = mask_error(vis > 0.5, cov, ref, ref_cov).overall
    assert errors["zfail"] <= 0.002
    assert errors["zpass"] > 0.1  # the known failure of z-pass


def _open_scene():
    base = square_occluder_scene()
    lid = ground(0.2)
    lid = lid.replace(V=lid.V + [0.0, 0.0, 0.4])
    return ShadowScene(base.meshes + (SceneMesh("open lid", lid),), base.light, base.camera)


def test_open_caster_is_an_error_naming_it():
    with pytest.raises(OpenCasterError, match="open lid"):
        ShadowView(_open_scene(), ShadowVolumes("zfail"), (32, 32))


def test_open_caster_can_be_skipped_with_a_warning():
    with pytest.warns(UserWarning, match="open lid"):
        v = ShadowView(_open_scene(), ShadowVolumes("zfail", open_casters="skip"), (64, 48))
    with v:
        vis, cov = v.mask()
    assert cov.any() and (vis[cov] < 0.5).any()  # the closed square still casts
