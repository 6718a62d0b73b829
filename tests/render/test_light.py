"""The one Light type: validation, geometry towards the light, area samples, key lights."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from meshlab_vis.errors import OptionError
from meshlab_vis.render.light import KEY_EXPONENT, KEY_FILL, KINDS, Light, key_light, unit_vector


def test_kinds():
    assert KINDS == ("directional", "spot", "point")


def test_directional_light_comes_from_one_direction_at_infinity():
    light = Light("directional", (3.0, 0.0, 4.0), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(light.direction, [0.6, 0.0, 0.8])
    points = np.array([[0.0, 0.0, 0.0], [10.0, -2.0, 1.0]])
    dirs, dist = light.to_light(points)
    np.testing.assert_allclose(dirs, [[0.6, 0.0, 0.8]] * 2)
    assert np.isinf(dist).all()


@pytest.mark.parametrize("kind", ["spot", "point"])
def test_positional_lights_are_at_their_position(kind):
    light = Light(kind, (0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    points = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 2.0], [0.0, 3.0, -2.0]])
    dirs, dist = light.to_light(points)
    np.testing.assert_allclose(dist, [2.0, 2.0, 5.0])
    np.testing.assert_allclose(dirs, [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -0.6, 0.8]])


def test_a_point_light_needs_no_aim():
    light = Light("point", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), radius=0.5, samples=4)
    assert (light.radius, light.samples) == (0.5, 4)


@pytest.mark.parametrize("changes", [
    dict(kind="area"),
    dict(kind="spot", cone_angle=90.0),
    dict(kind="spot", cone_angle=0.0),
    dict(kind="directional", radius=0.1),
    dict(kind="spot", radius=-0.1),
    dict(kind="point", samples=0),
    dict(kind="spot", intensity=-1.0),
    dict(kind="spot", exponent=-1.0),
    dict(kind="spot", fill=-0.1),
    dict(kind="spot", position=(0.0, 0.0, 0.0)),  # on its own focal point: no direction
    dict(kind="directional", position=(0.0, 0.0, np.nan)),
])
def test_invalid_lights_are_refused(changes):
    with pytest.raises(OptionError):
        Light(**{"focal_point": (0.0, 0.0, 0.0), **changes})


def test_lights_are_frozen_and_compare_by_value():
    light = Light("spot", (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), cone_angle=20.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        light.radius = 1.0
    assert light == Light("spot", (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), cone_angle=20.0)


def test_disk_samples_cover_the_light_disk_evenly():
    R, n = 0.5, 400
    light = Light("spot", (1.0, 2.0, 3.0), (1.0, 2.0, 0.0), radius=R)
    pts = light.disk_samples(n)
    offset = pts - np.asarray(light.position)
    assert pts.shape == (n, 3)
    np.testing.assert_allclose(offset[:, 2], 0.0, atol=1e-12)  # in the plane facing the focal point
    r = np.linalg.norm(offset, axis=1)
    assert r.max() <= R
    # An even area density: the mean of r^2 over a disk is R^2 / 2, the centroid its centre.
    assert np.mean(r ** 2) == pytest.approx(R * R / 2, rel=0.01)
    np.testing.assert_allclose(offset.mean(axis=0), 0.0, atol=0.01 * R)
    np.testing.assert_array_equal(light.disk_samples(n, seed=0), pts)  # seeded
    assert not np.allclose(light.disk_samples(n, seed=1), pts)


def test_key_light_has_the_cosine_falloff_and_a_fill():
    light = key_light((0.0, 1.0, 2.0), (0.0, 0.0, 0.0), cone_angle=40.0)
    assert light.kind == "spot" and light.cone_angle == 40.0
    assert light.exponent == KEY_EXPONENT == 1.0
    assert light.fill == KEY_FILL > 0
    assert key_light((0.0, 1.0, 2.0), (0.0, 0.0, 0.0), fill=0.0).fill == 0.0


def test_uniform_cone_keeps_placement_and_drops_the_falloff():
    light = key_light((0.0, 1.0, 2.0), (0.0, 0.0, 0.0), cone_angle=40.0)
    cone = light.uniform_cone()
    assert cone.exponent == 0.0 and cone.radius == 0.0
    assert dataclasses.replace(cone, exponent=light.exponent) == light
    assert light.uniform_cone(0.25).radius == 0.25


def test_unit_vector():
    np.testing.assert_allclose(unit_vector([0.0, 3.0, 4.0]), [0.0, 0.6, 0.8])
    with pytest.raises(OptionError):
        unit_vector([0.0, 0.0, 0.0])


def test_the_light_module_imports_no_vtk():
    """The baker and the references import the light without any rendering library."""
    code = ("import sys, meshlab_vis.render.light; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('vtk', 'vtkmodules', 'pyvista')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
