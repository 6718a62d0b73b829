"""The registries of materials and shadow techniques (no display needed by the module
itself): knob defaults inside their ranges and from ``defaults``, the factories' unit
conversions, registering an entry."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from meshlab_vis.defaults import SHADOWS, VIEWER
from meshlab_vis.render.materials import NormalMapMaterial, PhongMaterial
from meshlab_vis.render.shadow_volumes import ShadowVolumes
from meshlab_vis.render.shadows import KERNELS, PCSS, MultiSampleAreaLight, NoShadows, ShadowMap
from meshlab_vis.viewer import techniques
from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES, Knob, ShadowEntry, register_shadow

ENTRIES = [*MATERIALS.values(), *SHADOW_TECHNIQUES.values()]


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: e.key)
def test_every_knob_starts_inside_its_range_on_its_grid(entry):
    for knob in entry.knobs:
        if knob.choices:
            assert knob.default in knob.choices, knob
            continue
        assert knob.lo <= knob.default <= knob.hi, knob
        steps = (knob.default - knob.lo) / knob.step
        assert steps == pytest.approx(round(steps)), knob
    assert entry.defaults() == {k.key: k.default for k in entry.knobs}


def test_start_values_come_from_the_defaults():
    def knob(entry, key) -> Knob:
        return next(k for k in SHADOW_TECHNIQUES[entry].knobs if k.key == key)

    def slider(k: Knob) -> tuple:
        return (k.default, k.lo, k.hi, k.step)

    assert slider(knob("area_light", "samples")) == VIEWER.area_samples == (4, 1, SHADOWS.max_area_samples, 1)
    assert knob("area_light", "resolution").default == VIEWER.area_resolution
    for entry in ("shadow_map", "pcf", "pcss"):
        assert knob(entry, "resolution").default == VIEWER.shadow_resolution
        assert knob(entry, "resolution").choices == VIEWER.shadow_resolutions
        assert slider(knob(entry, "bias")) == VIEWER.shadow_bias
        assert slider(knob(entry, "slope")) == VIEWER.slope_bias and knob(entry, "slope").default == SHADOWS.bias_slope
    for entry in ("pcss", "area_light"):
        assert slider(knob(entry, "light_size")) == VIEWER.light_size
    assert knob("pcf", "kernel").default == SHADOWS.kernel
    assert set(knob("pcf", "kernel").choices) == set(KERNELS) - {"1"}
    assert slider(knob("pcf", "radius")) == VIEWER.pcf_radius
    assert slider(MATERIALS["normal_map"].knobs[0]) == VIEWER.normal_map_strength


def test_shadow_factories_scale_bias_and_light_with_the_diagonal():
    diagonal = 3.0
    built = {key: entry.build(entry.defaults(), diagonal) for key, entry in SHADOW_TECHNIQUES.items()}
    assert isinstance(built["none"], NoShadows)
    assert isinstance(built["pcss"], PCSS)
    assert isinstance(built["area_light"], MultiSampleAreaLight)
    assert isinstance(built["shadow_volume"], ShadowVolumes) and built["shadow_volume"].mode == "zfail"
    hard, pcf = built["shadow_map"], built["pcf"]
    assert type(hard) is ShadowMap and hard.kernel == "1"
    assert (pcf.kernel, pcf.radius) == (SHADOWS.kernel, VIEWER.pcf_radius[0])
    # Bias in thousandths of the diagonal, light size in percent of it.
    knobs = {**SHADOW_TECHNIQUES["pcf"].defaults(), "bias": 4.0, "slope": 2.5, "resolution": 256}
    tech = SHADOW_TECHNIQUES["pcf"].build(knobs, diagonal)
    assert tech.bias_constant == pytest.approx(4.0e-3 * diagonal) and tech.bias_slope == 2.5
    assert tech.resolution == 256
    area = SHADOW_TECHNIQUES["area_light"]
    assert area.build({**area.defaults(), "samples": 7}, diagonal).samples == 7
    for key in ("pcss", "area_light"):
        entry = SHADOW_TECHNIQUES[key]
        assert entry.light_radius({**entry.defaults(), "light_size": 10.0}, diagonal) == pytest.approx(0.3)
    assert SHADOW_TECHNIQUES["pcf"].light_radius(knobs, diagonal) == 0.0
    assert all(SHADOW_TECHNIQUES[k].why_no_depth_map for k in ("none", "shadow_volume"))
    assert [k for k, e in SHADOW_TECHNIQUES.items() if e.own_material] == ["shadow_volume"]


def _lod(normal_ts, basecolor=None):
    from meshlab_vis.bake.maps import BakeResult

    res = normal_ts.shape[0]
    return SimpleNamespace(bake=BakeResult(normal_ts=normal_ts, normal_os=None, height=np.zeros((res, res)),
                                           coverage=np.ones((res, res)), miss=np.zeros((res, res), bool),
                                           basecolor=basecolor))


def test_material_factories():
    normal_ts = np.zeros((4, 4, 3))
    normal_ts[..., 2] = 1.0  # flat: +z everywhere
    lod = _lod(normal_ts)
    phong = MATERIALS["phong"].build(lod, {"flat": True})
    assert isinstance(phong, PhongMaterial) and phong.flat
    mapped = MATERIALS["normal_map"].build(lod, {"strength": 1.5})
    assert isinstance(mapped, NormalMapMaterial) and mapped.strength == 1.5
    # Stored as colours: n / 2 + 1/2, in 8 bits as the PNG holds them.
    assert np.allclose(mapped.normal_map[..., :3] / 255.0, [0.5, 0.5, 1.0], atol=0.5 / 255)
    assert not MATERIALS["phong"].needs_maps and MATERIALS["normal_map"].needs_maps


def test_registering_adds_a_technique_at_the_end(monkeypatch):
    registry = dict(SHADOW_TECHNIQUES)
    monkeypatch.setattr(techniques, "SHADOW_TECHNIQUES", registry)
    entry = register_shadow(ShadowEntry("test", "Test", lambda knobs, diagonal: NoShadows()))
    assert list(registry)[-1] == "test" and registry["test"] is entry
    assert entry.light_radius({}, 2.0) == 0.0


def test_base_colour_technique_and_its_default_for_coloured_models():
    from meshlab_vis.render.materials import BaseColorMaterial

    normal_ts = np.zeros((4, 4, 3))
    normal_ts[..., 2] = 1.0
    base = np.full((4, 4, 3), 0.2140411)  # linear: sRGB 0.5
    entry = MATERIALS["base_color"]
    lod = _lod(normal_ts, base)
    material = entry.build(lod, entry.defaults())
    assert isinstance(material, BaseColorMaterial) and material.normal_map is not None
    np.testing.assert_allclose(material.base_color_map / 255.0, 0.5, atol=0.5 / 255)  # bound sRGB-encoded
    assert entry.build(lod, {**entry.defaults(), "normal_map": False}).normal_map is None
    plain = entry.build(_lod(normal_ts), entry.defaults())
    assert plain.base_color_map is None and plain.factor == (1.0, 1.0, 1.0)  # no colour: white
    assert techniques.default_material(SimpleNamespace(has_color=True)) == "base_color"
    assert techniques.default_material(SimpleNamespace(has_color=False)) == "normal_map"
