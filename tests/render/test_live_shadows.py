"""Shadow techniques on a renderer the caller owns: nested shader replacements, the ground
plane, installing and detaching."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen import flat_plane
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light
from meshlab_vis.render.live_shadows import LiveShadows, ground_plane, merge_replacements, nest, shader_replacements
from meshlab_vis.render.materials import PhongMaterial
from meshlab_vis.render.scene import make_actor
from meshlab_vis.render.shadows import NoShadows, ShadowMap, ShadowTechnique, TechniqueView

TAG = "//VTK::Normal::Impl"


def test_nest_puts_the_inner_text_at_the_outer_tag():
    assert nest(f"a\n{TAG}\nb", f"{TAG}\nc", TAG) == f"a\n{TAG}\nc\nb"
    assert nest("a", f"c\n{TAG}", TAG) == "c\na"  # outer drops the tag: it goes inside inner
    assert nest("a", "c", TAG) == "a\nc"  # neither keeps it: both run, outer first


def test_merge_keeps_both_replacements_of_one_tag():
    actor = make_actor(flat_plane(1), PhongMaterial())
    sp = actor.GetShaderProperty()
    sp.AddFragmentShaderReplacement(TAG, True, f"{TAG}\n// material", False)
    before = shader_replacements(actor)
    sp.AddFragmentShaderReplacement(TAG, True, f"{TAG}\n// technique", False)  # overwrites
    merge_replacements(actor, before)
    (text, _), = shader_replacements(actor).values()
    assert text == f"{TAG}\n// technique\n// material"


def test_ground_plane_lies_under_the_points():
    V = np.array([[-1.0, 0.5, -2.0], [3.0, 2.0, 2.0]])
    ground = ground_plane(V, margin=0.5)
    assert ground.n_faces == 2
    assert (ground.V[:, 1] < 0.5).all() and np.ptp(ground.V[:, 1]) == 0
    np.testing.assert_allclose(ground.V[:, [0, 2]].min(axis=0), [1.0 - 4.0, 0.0 - 4.0])
    np.testing.assert_allclose(ground.N, np.tile([0.0, 1.0, 0.0], (4, 1)))


@pytest.mark.parametrize("technique", [NoShadows, lambda: ShadowMap(256, "1")], ids=["none", "shadow_map"])
def test_install_and_detach(technique):
    technique = technique()
    assert isinstance(technique, ShadowTechnique)
    window = _vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(32, 32)
    renderer = _vtk.vtkRenderer()
    renderer.SetAutomaticLightCreation(False)
    window.AddRenderer(renderer)
    actor = make_actor(flat_plane(1), PhongMaterial())
    renderer.AddActor(actor)
    light = Light("spot", (0.0, 0.0, 3.0), (0.0, 0.0, 0.0), cone_angle=40.0)
    try:
        live = LiveShadows(renderer, window, [actor], [], light, technique)
        assert isinstance(live, TechniqueView)
        assert renderer.GetLights().GetNumberOfItems() == 1
        window.Render()
        live.detach()
        assert renderer.GetLights().GetNumberOfItems() == 0 and renderer.GetPass() is None
        assert not renderer.HasObserver(_vtk.vtkCommand.StartEvent)
    finally:
        window.Finalize()
