"""The fixture that fails tests on VTK errors really sees them: a broken shader
replacement produces a compile error event."""

import pyvista as pv

from data_gen import flat_plane
from meshlab_vis.render.materials import PhongMaterial
from meshlab_vis.render.scene import make_actor


def test_shader_compile_error_is_reported():
    actor = make_actor(flat_plane(1), PhongMaterial())
    actor.GetShaderProperty().AddFragmentShaderReplacement(
        "//VTK::Light::Impl", True, "//VTK::Light::Impl\n this is not glsl;\n", False
    )
    pl = pv.Plotter(off_screen=True, window_size=(64, 64))
    with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as catcher:
        pl.renderer.AddActor(actor)
        pl.ren_win.Render()
    pl.close()
    assert catcher.error_events, "a shader compile error must reach the VTK error catcher"
