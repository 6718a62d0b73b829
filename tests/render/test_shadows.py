"""Shadow techniques against analytic shadows and the ray-traced reference.

Numbers first: the square occluder's shadow is a convex polygon computed by hand, the
sphere's penumbra under a spherical light a ratio of spherical-cap overlaps; the
ray tracer is checked against both (tests/analysis/test_shadow_reference.py), then each
technique against them here. Images are small
(<= 200 px) so the whole file runs in well under two minutes on two cores.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from data_gen.scenes import (icosphere, sphere_area_light_scene, sphere_penumbra_image, square_occluder_scene,
                             square_shadow_mask)
from meshlab_vis.analysis.shadow_reference import mask_error, surface_hits, visibility_error
from meshlab_vis.errors import OptionError
from meshlab_vis.render.light import Light
from meshlab_vis.render.shadow_scene import SceneMesh, ShadowScene
from meshlab_vis.render.shadow_volumes import ShadowVolumes
from meshlab_vis.render.shadows import KERNELS, PCSS, MultiSampleAreaLight, NoShadows, ShadowMap, ShadowView

SQUARE_SIZE = (200, 150)  # non-square on purpose: VTK's own shadow pass is wrong there


@pytest.fixture(scope="module")
def square():
    scene = square_occluder_scene()
    exact, ground_px = square_shadow_mask(scene, SQUARE_SIZE)
    return scene, exact, ground_px


def ground_error(vis, cov, exact, ground_px) -> float:
    g = ground_px & cov
    return mask_error((vis > 0.5) & g, g, exact & g, g).overall


def lit_and_error(square, technique) -> tuple[float, float]:
    """Brightest shaded value and the mask's error on the ground of the square scene."""
    scene, exact, ground_px = square
    with ShadowView(scene, technique, SQUARE_SIZE) as v:
        img = v.render("lit")
        vis, cov = v.mask()
    return float(img[..., :3].max()), ground_error(vis, cov, exact, ground_px)


# --------------------------------------------------------------------------- shadow maps


def test_shadow_map_matches_parallelogram_in_non_square_view(square):
    scene, exact, ground_px = square
    with ShadowView(scene, ShadowMap(2048, "5x5"), SQUARE_SIZE) as v:
        vis, cov = v.mask()
    assert ground_error(vis, cov, exact, ground_px) <= 0.003


def test_shadow_map_error_falls_with_resolution(square):
    scene, exact, ground_px = square
    with ShadowView(scene, ShadowMap(64, "1"), SQUARE_SIZE) as v:
        errors = []
        for res in (64, 256, 1024):
            v.technique.set_resolution(res, v)
            errors.append(ground_error(*v.mask(), exact, ground_px))
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] > 3 * errors[2]  # 64 texels: visible jaggies


def test_bias_extremes_show_acne_and_peter_panning(square):
    scene, exact, ground_px = square
    with ShadowView(scene, ShadowMap(1024, "1"), SQUARE_SIZE) as v:
        good = ground_error(*v.mask(), exact, ground_px)
        v.technique.configure(v, bias_constant=0.0, bias_slope=0.0, receiver_plane=False)
        acne = ground_error(*v.mask(), exact, ground_px)
        # More bias than the gap between slab and ground (about 0.4 along the light).
        v.technique.configure(v, bias_constant=0.45, bias_slope=0.0, receiver_plane=True)
        huge = ground_error(*v.mask(), exact, ground_px)
    assert good < 0.002
    assert acne > 0.05  # the lit ground shadows itself
    assert huge > 5 * good  # the shadow detaches from the occluder


def test_shadow_map_cache_counter():
    scene = square_occluder_scene()
    with ShadowView(scene, ShadowMap(512, "1"), (96, 96)) as v:
        v.render()
        assert v.technique.bakes == 1
        for i in range(4):  # the camera alone moves: the map is reused
            v.set_camera(scene.camera.orbit(15.0 * (i + 1)))
            v.render("mask")
        v.technique.configure(v, kernel="poisson", bias_slope=2.0)  # uniforms only
        v.render()
        assert v.technique.bakes == 1
        assert v.frames == 6
        v.move_light(Light("directional", (0.2, 0.3, 1.0), (0.0, 0.0, 0.0)))
        v.render()
        assert v.technique.bakes == 2
        v.actors[1].SetPosition(0.05, 0.0, 0.0)  # a caster moves
        v.render()
        assert v.technique.bakes == 3


@pytest.mark.parametrize("kernel", list(KERNELS))
def test_each_kernel_renders(kernel, square):
    brightest, error = lit_and_error(square, ShadowMap(1024, kernel))
    assert brightest > 100
    assert error <= 0.004


def test_translucent_actor_is_kept():
    scene = square_occluder_scene()
    glass = SceneMesh("glass", icosphere(2, 0.15, (0.6, -0.6, 0.3)), (0.2, 0.9, 0.2), casts=False, opacity=0.5)
    scene = ShadowScene(scene.meshes + (glass,), scene.light, scene.camera)
    size = (120, 90)
    hits = surface_hits(scene, size)
    glass_px = hits.owner == 2
    assert glass_px.sum() > 30
    with ShadowView(scene, ShadowMap(512, "1"), size) as v:
        img = v.render("lit").astype(float)
    green = img[..., 1] - 0.5 * (img[..., 0] + img[..., 2])
    assert np.median(green[glass_px]) > 30  # tinted by the translucent sphere


def test_options_are_validated():
    with pytest.raises(OptionError):
        ShadowMap(32)
    with pytest.raises(OptionError):
        ShadowMap(1024, "7x7")
    with pytest.raises(OptionError):
        MultiSampleAreaLight(0)
    with pytest.raises(OptionError):
        ShadowVolumes("zmiddle")
    with pytest.raises(OptionError):
        Light("spot", (0, 0, 1), (0, 0, 0), cone_angle=95.0)
    with pytest.raises(OptionError):
        ShadowView(square_occluder_scene(), PCSS(512), (32, 32))  # a directional light has no size


# --------------------------------------------------------------------------- soft shadows


@pytest.fixture(scope="module")
def penumbra_truth():
    scene = sphere_area_light_scene(subdivisions=4)
    size = (96, 96)
    _, g, truth = sphere_penumbra_image(scene, size)
    return scene, size, g, truth


def test_pcss_against_analytic_penumbra(penumbra_truth):
    scene, size, g, truth = penumbra_truth
    with ShadowView(scene, PCSS(1024), size) as v:
        vis, cov = v.mask()
        v.render("lit")
    err = visibility_error(vis, g & cov, truth, g & cov)
    assert err["mae"] <= 0.05
    hard = (truth < 0.5)
    assert err["mae"] < np.abs(hard.astype(float) - truth)[g].mean()  # softer than a hard shadow


def test_multisample_light_against_analytic_penumbra(penumbra_truth):
    scene, size, g, truth = penumbra_truth
    with ShadowView(scene, MultiSampleAreaLight(8, 512), size) as v:
        vis, cov = v.mask()
    err = visibility_error(vis, g & cov, truth, g & cov)
    assert err["mae"] <= 0.02


def test_no_shadows_baseline_renders():
    with ShadowView(square_occluder_scene(), NoShadows(), (64, 48)) as v:
        vis, cov = v.mask()
        assert v.frame_time(2) > 0
    assert (vis[cov] == 1.0).all()


# --------------------------------------------------------------------------- the report


def test_quick_report_writes_every_output(tmp_path):
    import imageio.v2 as imageio

    from meshlab_vis.commands.shadows import build_report
    from meshlab_vis.progress import silent

    out = tmp_path / "shadows"
    report = build_report(out, quick=True, progress=silent())
    data = json.loads((out / "shadows.json").read_text())
    assert (out / "shadows.html").stat().st_size > 1000
    ref = imageio.imread(out / "masks" / "reference.png") > 127
    row = next(r for r in data["hard"]["shadow_maps"] if r["resolution"] == 1024 and r["kernel"] == "5x5")
    mask = imageio.imread(out / row["mask"]) > 127
    # The masks alone reproduce the numbers (coverage from the reference, the same here
    # up to silhouette pixels).
    recomputed = ((mask != ref)).mean()
    assert recomputed == pytest.approx(row["overall"] * row["pixels"] / ref.size, abs=0.003)
    assert data["cache"]["after_5_camera_moves"] == data["cache"]["after_first_frame"] == 1
    assert data["frame_times"]["none"]["ratio_to_none"] == 1.0
    assert set(report["goals"]) >= {"volumes_max_misclassified", "pcss_mae", "multisample_mae"}
    assert not list(tmp_path.glob(".shadows.tmp-*"))  # the temporary directory is gone


@pytest.mark.parametrize("technique", [lambda: ShadowMap(2048, "5x5"), lambda: ShadowVolumes("zfail")],
                         ids=["shadow_map", "zfail"])
def test_shadows_are_right_in_a_tile_of_a_larger_window(square, technique):
    """The same non-square view drawn as the upper-right tile of a larger window (next to
    another renderer) gives the same shadow as alone: VTK's own pass gets this wrong."""
    scene, exact, ground_px = square
    w, h = SQUARE_SIZE
    with ShadowView(scene, technique(), SQUARE_SIZE, tile=(130, 90, w + 170, h + 110)) as v:
        vis, cov = v.mask()
    assert vis.shape == (h, w)
    assert ground_error(vis, cov, exact, ground_px) <= 0.003


def test_tile_must_fit_its_window(square):
    scene, _, _ = square
    with pytest.raises(OptionError, match="does not fit"):
        ShadowView(scene, NoShadows(), (100, 100), tile=(50, 0, 120, 100))


# --------------------------------------------------------------------------- light code


def _lit(scene, technique, *, plain: bool, cone_cos=None) -> np.ndarray:
    technique.plain_lights = plain
    with ShadowView(scene, technique, (96, 96)) as v:
        if cone_cos is not None:
            for a in v.actors:
                a.GetShaderProperty().GetFragmentCustomUniforms().SetUniformf("mlvConeCos", cone_cos)
        return v.render("lit")[..., :3].astype(int)


@pytest.mark.parametrize("kind, make", [
    ("spot", NoShadows), ("spot", lambda: ShadowMap(512, "3x3")), ("spot", lambda: MultiSampleAreaLight(3, 256)),
    ("directional", NoShadows), ("directional", lambda: ShadowMap(512, "3x3"))])
def test_plain_light_code_draws_what_vtks_does(kind, make):
    """The exact, cheaper light code (no specular either: the scenes' materials have none)
    draws VTK's image."""
    scene = sphere_area_light_scene(subdivisions=2)
    if kind == "directional":
        scene = scene.with_light(Light("directional", scene.light.position, scene.light.focal_point))
    vtk_code = _lit(scene, make(), plain=False)
    ours = _lit(scene, make(), plain=True)
    assert vtk_code.max() > 100  # lit
    assert np.abs(ours - vtk_code).max() <= 1
    if kind == "spot":
        # Our code is the one drawing: a cone that contains nothing leaves only ambient light.
        dark = _lit(scene, make(), plain=True, cone_cos=2.0)
        assert dark.max() < 0.5 * vtk_code.max()


def test_plain_light_code_drops_the_specular_term_of_materials_without_one():
    """The text replaced for a material without specular is the text VTK writes: the
    compiled shader has our line and not VTK's (a mismatch would silently keep VTK's)."""
    scene = sphere_area_light_scene(subdivisions=2)
    with ShadowView(scene, NoShadows(), (96, 96)) as v:
        assert all(a.GetProperty().GetSpecular() == 0.0 for a in v.actors)
        v.render("lit")
        program = v.renderer.GetRenderWindow().GetShaderCache().GetLastShaderBound()
        source = program.GetFragmentShader().GetSource()
    assert "the material has no specular term" in source
    assert "sf = sign(df)*attenuation" not in source


@pytest.mark.parametrize("kernel", ["3x3", "5x5"])
def test_gathered_box_kernels_match_single_taps(square, kernel):
    """Box kernels read by 2 x 2 texel gathers give the single lookups' visibility: the
    3x3 box the same taps and compares, the 5x5 box differs only where its probes (nine
    gathered taps instead of five single ones) decide differently."""
    scene, exact, ground_px = square
    masks = []
    for gather in (False, True):
        technique = ShadowMap(1024, kernel)
        technique.gather = gather
        with ShadowView(scene, technique, SQUARE_SIZE) as v:
            masks.append(v.mask())
    (single, cov), (gathered, cov2) = masks
    assert (cov == cov2).all()
    penumbra = (single > 0) & (single < 1)
    assert penumbra.sum() > 50  # the filter is soft somewhere
    diff = np.abs(single - gathered)
    if kernel == "3x3":
        assert diff.max() <= 1.5 / 255
    else:
        assert (diff > 1.5 / 255).mean() < 0.002
    assert ground_error(gathered, cov2, exact, ground_px) <= ground_error(single, cov, exact, ground_px) + 0.001
