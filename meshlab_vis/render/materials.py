"""Materials: one small class each, applied to a VTK actor.

A material sets the actor's Phong parameters and, for the mapped techniques, binds its
textures and injects its GLSL (``render/shaders/*.glsl``) through VTK shader
replacements. Every replacement writes back the VTK tag it extends, so VTK's own code
(lighting, the shadow pass) is still injected around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.render import _vtk
from meshlab_vis.render.shader_source import load_shader


@dataclass(frozen=True)
class Surface:
    """Phong reflectance shared by every material (colours are linear RGB in [0, 1])."""

    color: tuple[float, float, float] = (0.82, 0.70, 0.55)
    ambient: float = 0.22
    diffuse: float = 0.85
    specular: float = 0.25
    specular_power: float = 24.0


def texture_from_array(texels: np.ndarray, *, interpolate: bool = True, mipmap: bool = True) -> "_vtk.vtkTexture":
    """A linear (not sRGB) VTK texture from a map indexed ``[y, x]`` with y growing with v.

    texels : (h, w, c) uint8 or float in [0, 1] (floats are quantized to 8 bits, as the
    exported PNG is, so the render shows exactly what a user's engine will load).
    """
    arr = np.asarray(texels)
    if arr.dtype != np.uint8:
        arr = np.round(np.clip(arr, 0.0, 1.0) * 255.0).astype(np.uint8)
    if arr.ndim == 2:
        arr = arr[..., None]
    h, w, c = arr.shape
    image = _vtk.vtkImageData()
    image.SetDimensions(w, h, 1)
    # VTK images are x-fastest from the bottom row: exactly the [y, x] (v up) order.
    scalars = _vtk.numpy_to_vtk(np.ascontiguousarray(arr.reshape(-1, c)), deep=True)
    scalars.SetName("texels")
    image.GetPointData().SetScalars(scalars)
    tex = _vtk.vtkTexture()
    tex.SetInputData(image)
    tex.SetColorModeToDirectScalars()
    tex.SetInterpolate(interpolate)
    tex.SetMipmap(mipmap)
    tex.SetRepeat(False)
    tex.SetEdgeClamp(True)
    tex.SetUseSRGBColorSpace(False)
    return tex


@dataclass(frozen=True)
class PhongMaterial:
    """Plain Phong shading with interpolated vertex normals (``flat=True``: per face)."""

    surface: Surface = Surface()
    flat: bool = False
    name: str = "phong"

    def apply(self, actor) -> None:
        prop = actor.GetProperty()
        s = self.surface
        prop.SetColor(*s.color)
        prop.SetAmbient(s.ambient)
        prop.SetDiffuse(s.diffuse)
        prop.SetSpecular(s.specular)
        prop.SetSpecularPower(s.specular_power)
        if self.flat:
            prop.SetInterpolationToFlat()
        else:
            prop.SetInterpolationToPhong()


@dataclass(frozen=True, eq=False)
class NormalMapMaterial:
    """Tangent-space normal mapping with the project's shader.

    normal_map : (h, w, 3) colours in [0, 1] (rgb = n / 2 + 1/2, OpenGL +Y), indexed
    ``[y, x]`` with y growing with v. strength scales the map's x and y (1 = as baked).
    The mesh needs per-vertex ``tangent4`` (xyz, w) and texture coordinates.
    """

    normal_map: np.ndarray
    strength: float = 1.0
    surface: Surface = Surface()
    name: str = "normal_map"

    def apply(self, actor) -> None:
        PhongMaterial(self.surface).apply(actor)
        actor.GetProperty().SetTexture("normalMap", texture_from_array(self.normal_map))
        sp = actor.GetShaderProperty()
        sp.GetFragmentCustomUniforms().SetUniformf("normalStrength", float(self.strength))
        sp.AddVertexShaderReplacement("//VTK::Normal::Dec", True, load_shader("normal_map.vs.dec"), False)
        sp.AddVertexShaderReplacement("//VTK::Normal::Impl", True, load_shader("normal_map.vs.impl"), False)
        sp.AddFragmentShaderReplacement("//VTK::Normal::Dec", True, load_shader("normal_map.fs.dec"), False)
        sp.AddFragmentShaderReplacement("//VTK::Normal::Impl", True, load_shader("normal_map.fs.impl"), False)
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, load_shader("no_texture_modulation.fs"), False)
