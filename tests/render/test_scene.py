"""The VTK scene builders: actors from meshes and materials, VTK lights from a Light,
the default framing."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen import flat_plane
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.render.light import Light, key_light
from meshlab_vis.render.materials import Material, MatteMaterial, PhongMaterial, Surface
from meshlab_vis.render.polydata import TANGENT_ARRAY
from meshlab_vis.render.scene import framing, make_actor, make_lights, vtk_light


def test_spot_light():
    light = Light("spot", (0.0, 1.0, 2.0), (0.0, 0.0, 0.5), cone_angle=25.0, exponent=2.0, intensity=0.7)
    vl = vtk_light(light)
    assert vl.GetLightType() == 3  # a scene light: fixed in the world
    assert vl.GetPositional()
    assert vl.GetPosition() == (0.0, 1.0, 2.0) and vl.GetFocalPoint() == (0.0, 0.0, 0.5)
    assert vl.GetConeAngle() == 25.0 and vl.GetExponent() == 2.0
    assert vl.GetAttenuationValues() == (1.0, 0.0, 0.0)
    assert vl.GetIntensity() == pytest.approx(0.7)


def test_directional_and_point_lights():
    assert not vtk_light(Light("directional", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0))).GetPositional()
    point = vtk_light(Light("point", (1.0, 2.0, 3.0)))
    assert point.GetPositional() and point.GetConeAngle() == 180.0  # VTK's point light


def test_a_light_sample_moves_and_dims_the_vtk_light():
    light = Light("spot", (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), radius=0.2)
    vl = vtk_light(light, position=(0.1, 0.0, 2.0), intensity=0.25)
    assert vl.GetPosition() == (0.1, 0.0, 2.0) and vl.GetFocalPoint() == (0.0, 0.0, 0.0)
    assert vl.GetIntensity() == 0.25


def test_make_lights_adds_the_camera_fill():
    key, fill = make_lights(key_light((0.0, 1.0, 2.0), (0.0, 0.0, 0.0), fill=0.4))
    assert key.GetExponent() == 1.0 and key.GetPositional()
    assert fill.GetLightType() == 2  # a camera light: it moves with the camera
    assert fill.GetIntensity() == pytest.approx(0.4)
    assert len(make_lights(key_light((0.0, 1.0, 2.0), (0.0, 0.0, 0.0), fill=0.0))) == 1


def test_actor_maps_tangents_and_applies_the_material():
    mesh = compute_tangents(flat_plane(2))
    actor = make_actor(mesh, PhongMaterial(Surface(color=(0.1, 0.2, 0.3))))
    poly = actor.GetMapper().GetInput()
    assert poly.GetNumberOfPoints() == 3 * mesh.n_faces  # per-corner UVs and tangents
    assert poly.GetPointData().GetArray(TANGENT_ARRAY) is not None
    assert poly.GetPointData().GetNormals() is not None
    assert actor.GetProperty().GetColor() == pytest.approx((0.1, 0.2, 0.3))
    assert actor.GetMapper().GetVBOShiftScaleMethod() != 0


def test_actor_without_attributes_uploads_positions_exactly():
    mesh = flat_plane(2)
    actor = make_actor(mesh, MatteMaterial((0.5, 0.5, 0.5), ambient=0.3, opacity=0.5),
                       attributes=False, exact_positions=True)
    poly = actor.GetMapper().GetInput()
    assert poly.GetNumberOfPoints() == mesh.n_vertices
    assert poly.GetPointData().GetNormals() is None and poly.GetPointData().GetTCoords() is None
    assert actor.GetMapper().GetVBOShiftScaleMethod() == 0
    prop = actor.GetProperty()
    assert (prop.GetAmbient(), prop.GetDiffuse(), prop.GetSpecular(), prop.GetOpacity()) == pytest.approx(
        (0.3, 0.7, 0.0, 0.5))


def test_materials_are_materials():
    assert isinstance(PhongMaterial(), Material) and isinstance(MatteMaterial(), Material)
    assert not isinstance(object(), Material)


def test_framing_looks_at_the_centre_and_the_cone_covers_the_model():
    V = np.array([[-1.0, -2.0, 0.0], [3.0, 2.0, 1.0]])
    camera, light = framing(V, azimuth=0.0, elevation=0.0)
    centre = np.array([1.0, 0.0, 0.5])
    np.testing.assert_allclose(camera.focal_point, centre)
    np.testing.assert_allclose(np.subtract(camera.position, centre) / np.linalg.norm(np.subtract(camera.position, centre)),
                               [0.0, 0.0, 1.0], atol=1e-12)
    assert light.kind == "spot" and light.exponent == 1.0 and light.fill > 0
    np.testing.assert_allclose(light.focal_point, centre)
    # The bounding sphere (radius half the diagonal) lies inside the cone.
    radius = np.linalg.norm(V[1] - V[0]) / 2
    distance = np.linalg.norm(np.subtract(light.position, centre))
    assert np.sin(np.radians(light.cone_angle)) >= radius / distance
