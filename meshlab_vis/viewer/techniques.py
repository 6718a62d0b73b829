"""The viewer's registries of materials and shadow techniques.

The shading and shadow panels are built from these tables: a technique appears in the
viewer by adding one entry (a key, a label, its knobs and a factory). Nothing here imports
Qt, so the tables are usable (and tested) without a display.

Knob values are in the units the panel shows; the factories convert them to the library's
units (shadow biases and light sizes scale with the model's size, so they are given as
fractions of the bounding-box diagonal). Start values and ranges are ``defaults.VIEWER``'s
(which says why each is what it is) or the library's own defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from meshlab_vis.defaults import SHADOWS, VIEWER
from meshlab_vis.render.materials import BaseColorMaterial, NormalMapMaterial, PhongMaterial
from meshlab_vis.render.shadow_volumes import ShadowVolumes
from meshlab_vis.render.shadows import KERNELS, PCSS, MultiSampleAreaLight, NoShadows, ShadowMap


@dataclass(frozen=True)
class Knob:
    """A continuous (``choices`` empty) or discrete option of a technique.

    ``lo``, ``hi``, ``step`` bound a slider; ``choices`` make it a drop-down list.
    """

    key: str
    label: str
    default: float | int | bool | str
    lo: float = 0.0
    hi: float = 1.0
    step: float = 0.01
    choices: tuple = ()


@dataclass(frozen=True)
class MaterialEntry:
    """A shading technique: ``build(lod, knobs) -> material`` with ``apply(actor)``."""

    key: str
    label: str
    build: Callable
    knobs: tuple[Knob, ...] = ()
    needs_maps: bool = True

    def defaults(self) -> dict:
        return {k.key: k.default for k in self.knobs}


@dataclass(frozen=True)
class ShadowEntry:
    """A shadow technique: ``build(knobs, diagonal) -> technique`` (a fresh instance per
    view) and the light radius it needs, ``light_radius(knobs, diagonal)``."""

    key: str
    label: str
    build: Callable
    knobs: tuple[Knob, ...] = ()
    light_radius: Callable = field(default=lambda knobs, diagonal: 0.0)
    why_no_depth_map: str = ""
    #: The technique draws the scene with its own flat material (the shading technique
    #: is then not shown).
    own_material: bool = False

    def defaults(self) -> dict:
        return {k.key: k.default for k in self.knobs}


def _normal_rgb(lod):
    return lod.bake.normal_texels


def _phong(lod, knobs):
    return PhongMaterial(flat=bool(knobs.get("flat", False)))


def _normal_map(lod, knobs):
    return NormalMapMaterial(_normal_rgb(lod), strength=float(knobs["strength"]))


def _base_color(lod, knobs):
    # A model without colour has no base-colour map: its base colour is plain white.
    base = lod.bake.basecolor_texels
    normal = _normal_rgb(lod) if knobs.get("normal_map", True) else None
    return BaseColorMaterial(base_color_map=base, normal_map=normal, strength=float(knobs.get("strength", 1.0)))


#: Shading techniques by key, in panel order. Add an entry to add a material.
MATERIALS: dict[str, MaterialEntry] = {}


def register_material(entry: MaterialEntry) -> MaterialEntry:
    MATERIALS[entry.key] = entry
    return entry


register_material(MaterialEntry(
    "phong", "Phong (no maps)", _phong,
    (Knob("flat", "flat shading", False, choices=(False, True)),), needs_maps=False))
register_material(MaterialEntry(
    "normal_map", "Normal map", _normal_map,
    (Knob("strength", "strength", *VIEWER.normal_map_strength),)))
register_material(MaterialEntry(
    "base_color", "Base colour (+ normal map)", _base_color,
    (Knob("normal_map", "with the normal map", True, choices=(True, False)),
     Knob("strength", "normal strength", *VIEWER.normal_map_strength))))


# --------------------------------------------------------------------------- shadows

_RES = Knob("resolution", "map resolution", VIEWER.shadow_resolution, choices=VIEWER.shadow_resolutions)
#: Constant bias in thousandths of the diagonal (the library's default scene is 2 units
#: across, so its world bias of 0.002 is 1/1000 of that).
_BIAS = Knob("bias", "bias (1/1000 diagonal)", *VIEWER.shadow_bias)
_SLOPE = Knob("slope", "slope bias", *VIEWER.slope_bias)
_LIGHT = Knob("light_size", "light radius (% diagonal)", *VIEWER.light_size)
#: The PCF kernels the panel offers: the library's, less the one-tap kernel (that is
#: "Shadow map (hard)").
_PCF_KERNELS = tuple(k for k in KERNELS if k != "1")


def _map_options(knobs, diagonal) -> dict:
    return dict(resolution=int(knobs["resolution"]), bias_constant=float(knobs["bias"]) * 1e-3 * diagonal,
                bias_slope=float(knobs["slope"]))


def _light_radius(knobs, diagonal) -> float:
    return float(knobs["light_size"]) / 100.0 * diagonal


def _none(knobs, diagonal):
    return NoShadows()


def _hard(knobs, diagonal):
    return ShadowMap(kernel="1", **_map_options(knobs, diagonal))


def _pcf(knobs, diagonal):
    return ShadowMap(kernel=str(knobs["kernel"]), radius=float(knobs["radius"]), **_map_options(knobs, diagonal))


def _pcss(knobs, diagonal):
    return PCSS(**_map_options(knobs, diagonal))


def _area(knobs, diagonal):
    return MultiSampleAreaLight(samples=int(knobs["samples"]), kernel="1", **_map_options(knobs, diagonal))


def _volumes(knobs, diagonal):
    return ShadowVolumes(mode=str(knobs["mode"]))


#: Shadow techniques by key, in panel order. Add an entry to add a technique.
SHADOW_TECHNIQUES: dict[str, ShadowEntry] = {}


def register_shadow(entry: ShadowEntry) -> ShadowEntry:
    SHADOW_TECHNIQUES[entry.key] = entry
    return entry


register_shadow(ShadowEntry("none", "No shadows", _none,
                            why_no_depth_map="no shadow map: this mode draws no shadows"))
register_shadow(ShadowEntry("shadow_map", "Shadow map (hard)", _hard, (_RES, _BIAS, _SLOPE)))
register_shadow(ShadowEntry("pcf", "Shadow map + PCF", _pcf, (
    _RES, Knob("kernel", "PCF kernel", SHADOWS.kernel, choices=_PCF_KERNELS),
    Knob("radius", "kernel radius (texels)", *VIEWER.pcf_radius), _BIAS, _SLOPE)))
register_shadow(ShadowEntry("pcss", "PCSS (soft)", _pcss, (_RES, _BIAS, _SLOPE, _LIGHT), light_radius=_light_radius))
register_shadow(ShadowEntry("area_light", "Area light (many maps)", _area, (
    Knob("resolution", "map resolution", VIEWER.area_resolution, choices=VIEWER.shadow_resolutions),
    Knob("samples", "light samples", *VIEWER.area_samples), _BIAS, _SLOPE, _LIGHT),
    light_radius=_light_radius))
register_shadow(ShadowEntry("shadow_volume", "Stencil shadow volumes", _volumes, (
    Knob("mode", "stencil test", "zfail", choices=("zfail", "zpass")),),
    why_no_depth_map="no depth map: shadow volumes count in the stencil buffer instead",
    own_material=True))


# --------------------------------------------------------------------------- defaults


def default_material(high) -> str:
    """The key of the LOD + maps view's technique when the model ``high`` (a Mesh) opens:
    its maps, not plain Phong (the view is there to show them); with colour, the base
    colour and the normal map."""
    return "base_color" if high is not None and high.has_color else "normal_map"
