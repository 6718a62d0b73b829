"""The surface-detail materials against analytic truth, and with every shadow pass."""

import numpy as np
import pytest
from test_offscreen import plane, view_setup  # noqa: F401  (shared fixtures)
from test_offscreen import tilted as tilt

from data_gen.textures import bricks, crossed_quads, height_normals, ramp, tile_plane
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.defaults import MATERIALS
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.render import materials as M
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.light import key_light
from meshlab_vis.render.scene import framing, make_actor
from meshlab_vis.render.shadow_scene import Camera
from meshlab_vis.render.shadows import ShadowMap

SIZE = 128
#: Pixel tolerance of a material against the exact lighting it reproduces (8-bit levels).
MEAN_TOL, MAX_TOL = 1.0, 4


@pytest.fixture(scope="module")
def setup(view_setup):
    return view_setup


def render(mesh, material, camera, light, shadows=False, size=SIZE, **kw):
    return render_view([make_actor(mesh, material)], camera, light, size=size, shadows=shadows, repeats=0, **kw)


def assert_same(a, b, mask=None):
    # Outline pixels blend with the background under the shadow pass's multisampling.
    mask = interior(a, 1) if mask is None else mask
    diff = np.abs(a.image.astype(int) - b.image.astype(int))[mask]
    assert diff.mean() < MEAN_TOL and diff.max() <= MAX_TOL, (diff.mean(), diff.max())


def tilted_reference(plane, n, camera, light, shadows=False):
    return render(plane.replace(N=np.tile(n, (plane.n_vertices, 1))), M.PhongMaterial(), camera, light, shadows)


# --------------------------------------------------------------------------- normal maps


@pytest.mark.parametrize("shadows", [False, True])
@pytest.mark.parametrize("theta, axis", [(25.0, "x"), (-35.0, "y")])
def test_tangent_space_phong_lights_like_tilted_plane(plane, setup, shadows, theta, axis):
    """The classic variant (light and eye moved to tangent space per vertex) matches VTK's
    view-space Phong of a plane whose normals are tilted by the same angle."""
    camera, light = setup
    n = tilt(theta, axis)
    rgb = np.broadcast_to(encode_normals(n), (8, 8, 3)).copy()
    mapped = render(plane, M.TangentSpaceNormalMapMaterial(rgb, light), camera, light, shadows)
    assert_same(mapped, tilted_reference(plane, n, camera, light, shadows))
    flat = render(plane, M.PhongMaterial(), camera, light, shadows)
    assert np.abs(flat.image.astype(int) - mapped.image.astype(int))[mapped.mask].mean() > 5


def test_object_space_map_lights_like_tilted_plane(plane, setup):
    camera, light = setup
    n = tilt(30.0, "y")
    rgb = np.broadcast_to(encode_normals(n), (8, 8, 3)).copy()
    mapped = render(plane, M.ObjectSpaceNormalMapMaterial(rgb), camera, light)
    assert_same(mapped, tilted_reference(plane, n, camera, light))


# --------------------------------------------------------------------------- bump mapping


def interior(view, margin: int = 4) -> np.ndarray:
    """The model's pixels at least ``margin`` pixels inside its outline (map borders clamp
    the finite differences there)."""
    from scipy.ndimage import binary_erosion

    return binary_erosion(view.mask, iterations=margin)


@pytest.mark.parametrize("renormalize", [True, False])
def test_height_bump_of_ramp_equals_constant_tilt_map(plane, setup, renormalize):
    """Bump (b) of h = x / 255 (texel x of 256): dh/du = 256/255, so the world slope is
    depth * 256/255 / world_per_uv and the normal that of a plane tilted by atan(slope)."""
    camera, light = setup
    depth, world_per_uv = 0.5, 2.0
    slope = depth * (256 / 255) / world_per_uv
    n = np.array([-slope, 0.0, 1.0]) / np.hypot(slope, 1.0)
    bump = render(plane, M.HeightBumpMaterial(ramp(256), depth, world_per_uv, renormalize=True), camera, light)
    normal = render(plane, M.NormalMapMaterial(np.broadcast_to(encode_normals(n), (8, 8, 3)).copy()), camera, light)
    assert_same(bump, normal, interior(bump))
    assert_same(bump, tilted_reference(plane, n, camera, light), interior(bump))
    if not renormalize:
        # n + bu T is longer than 1: used as is, the diffuse term grows by |n'| = sqrt(1 + slope^2).
        raw = render(plane, M.HeightBumpMaterial(ramp(256), depth, world_per_uv, renormalize=False), camera, light)
        assert raw.image[interior(raw)].astype(int).mean() > bump.image[interior(bump)].astype(int).mean() + 2


def test_bump_offsets_equal_normal_of_n_plus_offsets(plane, setup):
    camera, light = setup
    bu, bv = 0.3, -0.2
    n = np.array([bu, bv, 1.0]) / np.linalg.norm([bu, bv, 1.0])
    offsets = np.broadcast_to([bu / 0.5, bv / 0.5], (8, 8, 2)).copy()
    bump = render(plane, M.BumpOffsetMaterial(offsets, scale=0.5), camera, light)
    assert_same(bump, tilted_reference(plane, n, camera, light))


def test_tiled_bump_repeats(setup):
    """Tileable: a map repeated 4 times over the plane lights each tile alike."""
    camera, light = setup
    mesh = compute_tangents(tile_plane(4))
    h, _ = bricks(64, rows=2, columns=1)
    view = render(mesh, M.HeightBumpMaterial(h, 0.05, 2.0, tiles=4), camera, light, size=256)
    plain = render(mesh, M.PhongMaterial(), camera, light, size=256)
    changed = np.abs(view.image.astype(int) - plain.image.astype(int)).sum(axis=2) > 20
    ys, xs = np.nonzero(view.mask)
    # Mortar lines (changed pixels) occur in each of the 4 x 4 tiles.
    tiles_hit = {(int(4 * (y - ys.min()) / (np.ptp(ys) + 1)), int(4 * (x - xs.min()) / (np.ptp(xs) + 1)))
                 for y, x in zip(*np.nonzero(changed & view.mask))}
    assert len(tiles_hit) == 16


# --------------------------------------------------------------------------- displacement


def test_displacement_of_ramp_is_the_tilted_plane(setup):
    """p' = p + n (scale (h - midlevel) + bias) of a linear ramp is a tilted plane: it renders
    like that plane's true geometry (positions and normals)."""
    _, light = setup
    grid = compute_tangents(tile_plane(16))
    scale, mid, bias = 0.4, 0.5, 0.05
    h = ramp(256)
    displaced = render(grid, M.DisplacementMaterial(h, scale, midlevel=mid, bias=bias, world_per_uv=2.0),
                       *framing(grid.V + [0, 0, 0.2], azimuth=0.0, elevation=0.0)[:1], light)
    # The same displacement in numpy: h(u) is linear in u between texel centres.
    u = grid.UV[:, 0]
    hv = np.clip((u * 256 - 0.5) / 255, 0.0, 1.0)
    V = grid.V.copy()
    V[:, 2] = scale * (hv - mid) + bias
    slope = scale * (256 / 255) / 2.0
    n = np.array([-slope, 0.0, 1.0]) / np.hypot(slope, 1.0)
    truth = grid.replace(V=V, N=np.tile(n, (grid.n_vertices, 1)))
    reference = render(truth, M.PhongMaterial(), *framing(grid.V + [0, 0, 0.2], azimuth=0.0, elevation=0.0)[:1], light)
    # The outermost half texel clamps (h constant there): compare inside it. The GPU and
    # numpy round the displaced positions differently, so a pixel here and there on a
    # triangle edge may rasterize to the neighbouring triangle: allow 0.2 % of pixels.
    inside = interior(reference, 6)
    diff = np.abs(displaced.image.astype(int) - reference.image.astype(int))[inside].max(axis=1)
    assert diff.mean() < MEAN_TOL and np.mean(diff > MAX_TOL) < 0.002, (diff.mean(), np.mean(diff > MAX_TOL))
    # ...and it is displaced: the flat grid renders differently.
    flat = render(grid, M.PhongMaterial(), *framing(grid.V + [0, 0, 0.2], azimuth=0.0, elevation=0.0)[:1], light)
    assert np.abs(flat.image.astype(int) - displaced.image.astype(int))[inside].mean() > 2


def test_displacement_height_map_has_no_mips():
    """The vertex stage reads level 0 only; a mipmapped map there is slow and noisy on
    llvmpipe (see ``materials._map``)."""
    actor = make_actor(compute_tangents(tile_plane(2)), M.DisplacementMaterial(ramp(16), 0.1, tiles=2))
    tex = actor.GetProperty().GetTexture("heightMap")
    assert not tex.GetMipmap() and tex.GetRepeat()


# --------------------------------------------------------------------------- parallax


def test_parallax_offset_is_zero_at_normal_incidence():
    """Seen head-on through a telephoto lens (all rays within 0.5 degrees of the normal),
    parallax and relief mapping show the plain normal map; at 45 degrees they do not."""
    mesh = compute_tangents(tile_plane(1))
    h, _ = bricks(128)
    depth, wpu = 0.1, 2.0
    nm = encode_normals(height_normals(h, depth, wpu))
    light = key_light(position=(-1.0, 1.0, 3.0), focal_point=(0.0, 0.0, 0.0), cone_angle=50.0)
    head_on = Camera(position=(0.0, 0.0, 120.0), focal_point=(0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), view_angle=1.0)
    oblique = Camera(position=(0.0, -2.5, 2.5), focal_point=(0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), view_angle=30.0)
    for camera, same in ((head_on, True), (oblique, False)):
        normal = render(mesh, M.NormalMapMaterial(nm), camera, light)
        for mat in (M.ParallaxMaterial(h, nm, depth, wpu), M.ReliefMaterial(h, nm, depth, wpu, self_shadow=False)):
            view = render(mesh, mat, camera, light)
            diff = np.abs(view.image.astype(int) - normal.image.astype(int))[normal.mask]
            if same:
                assert diff.mean() < 0.5 and np.mean(diff > 4) < 0.01, (mat.name, diff.mean())
            else:
                assert diff.mean() > 3, (mat.name, diff.mean())


@pytest.mark.parametrize("steps", [(1, 1, 0), (MATERIALS.relief_min_steps, MATERIALS.relief_max_steps,
                                   MATERIALS.relief_refine_steps)])
def test_relief_of_a_planar_height_field_is_the_tilted_plane(steps):
    """The march ends with the crossing of the ray and the straight line between its last
    two map samples, exact for a planar height field: even one linear step and no
    bisection shows, pixel for pixel, the colour of the tilted plane that the ramp
    encodes (true geometry), where a ray hits it. Colours are the hit's (u, v), unlit."""
    from data_gen.textures import relief_mesh

    depth, wpu = 0.3, 2.0
    h = ramp(256)
    albedo = np.dstack([h, h.T, np.full_like(h, 0.5)])  # red = u, green = v
    unlit = M.Surface(color=(1.0, 1.0, 1.0), ambient=1.0, diffuse=0.0, specular=0.0)
    a = np.radians(55.0)
    camera = Camera(position=(-2.6 * np.sin(a) / np.sqrt(2), -2.6 * np.sin(a) / np.sqrt(2), 2.6 * np.cos(a)),
                    focal_point=(0.0, 0.0, -0.1), view_up=(0.0, 0.0, 1.0), view_angle=30.0)
    light = key_light(position=(-1.0, 1.0, 3.0), focal_point=(0.0, 0.0, 0.0), cone_angle=50.0)
    lo, hi, refine = steps
    relief = render(compute_tangents(tile_plane(1)), M.ReliefMaterial(
        h, np.full((4, 4, 3), 0.5), depth, wpu, min_steps=lo, max_steps=hi, refine_steps=refine, self_shadow=False,
        albedo=albedo, surface=unlit), camera, light, size=96)
    truth = render(relief_mesh(h, depth, n=32), M.AlbedoMaterial(albedo, surface=unlit), camera, light, size=96)
    both = interior(relief, 2) & interior(truth, 2)
    assert both.mean() > 0.25
    diff = np.abs(relief.image.astype(int) - truth.image.astype(int))[both]
    assert diff.mean() < 1.0 and np.mean(diff > 3) < 0.01, (diff.mean(), np.mean(diff > 3))


def test_march_height_maps_have_no_mips():
    """Parallax and relief read their height map at level 0 only (a lookup without mips
    is the cheapest on llvmpipe); every map's anisotropic filtering is the default's."""
    h = ramp(16)
    rgb = np.full((4, 4, 3), 0.5)
    mesh = compute_tangents(tile_plane(2))
    for mat in (M.ParallaxMaterial(h, rgb, 0.1, albedo=rgb), M.ReliefMaterial(h, rgb, 0.1, albedo=rgb)):
        prop = make_actor(mesh, mat).GetProperty()
        assert not prop.GetTexture("heightMap").GetMipmap(), mat.name
        for name in ("normalMap", "albedoMap"):
            tex = prop.GetTexture(name)
            assert tex.GetMipmap() and tex.GetMaximumAnisotropicFiltering() == MATERIALS.anisotropy, (mat.name, name)
    with pytest.raises(OptionError):
        M.ReliefMaterial(h, rgb, 0.1, refine_steps=-1).apply(make_actor(mesh, M.PhongMaterial()))


def test_relief_self_shadow_of_a_flat_map_shadows_nothing(plane, setup):
    """A constant height field cannot shadow itself: the shadow march (bounded by the
    map's highest texel) leaves the lighting exactly as without it."""
    camera, light = framing(plane.V, azimuth=20.0, elevation=40.0)
    h = np.full((16, 16), 0.6)
    rgb = np.full((16, 16, 3), 0.5)
    a = render(plane, M.ReliefMaterial(h, rgb, 0.1, 2.0, self_shadow=False), camera, light, size=64)
    b = render(plane, M.ReliefMaterial(h, rgb, 0.1, 2.0), camera, light, size=64)
    assert np.array_equal(a.image, b.image)
    with pytest.raises(OptionError):
        render(plane, M.ReliefMaterial(h, rgb, 0.1, 2.0, shadow_steps=0), camera, light, size=64)


# --------------------------------------------------------------------------- alpha maps


def test_alpha_test_removes_exactly_texels_below_threshold():
    """An 8 x 8 map of random 8-bit alphas on a quad seen head-on (each texel a block of
    pixels): the pixels left are those whose texel's alpha >= threshold."""
    rng = np.random.default_rng(5)
    alpha = rng.integers(0, 256, size=(8, 8)) / 255.0
    threshold = 0.5
    mesh = tile_plane(1)
    camera = Camera(position=(0.0, 0.0, 3.0), focal_point=(0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), view_angle=45.0)
    light = key_light(position=(0.0, 0.0, 3.0), focal_point=(0.0, 0.0, 0.0), cone_angle=60.0)
    kept = render(mesh, M.AlphaMapMaterial(alpha, threshold), camera, light, size=256)
    full = render(mesh, M.PhongMaterial(), camera, light, size=256)
    # Pixel -> uv on the quad (an affine map: the quad is parallel to the image plane).
    ys, xs = np.nonzero(full.mask)
    u = (xs - xs.min() + 0.5) / (np.ptp(xs) + 1)
    v = 1.0 - (ys - ys.min() + 0.5) / (np.ptp(ys) + 1)
    expected = np.zeros_like(full.mask)
    expected[ys, xs] = alpha[np.minimum((v * 8).astype(int), 7), np.minimum((u * 8).astype(int), 7)] >= threshold
    # Linear filtering of alpha moves the cut off the texel edges by under a texel where
    # neighbours straddle the threshold; count pixel by pixel away from texel edges.
    edge = (np.abs(u * 8 - np.round(u * 8)) < 0.5) | (np.abs(v * 8 - np.round(v * 8)) < 0.5)
    core = np.zeros_like(full.mask)
    core[ys[~edge], xs[~edge]] = True
    assert np.array_equal(kept.mask[core], expected[core])
    n_texels = int((alpha >= threshold).sum())
    assert 0 < n_texels < 64
    assert abs(kept.mask.sum() / full.mask.sum() - n_texels / 64) < 0.02


def test_cut_out_casts_its_own_shadow_with_shadow_map():
    """A 4 x 4 checker cut-out above the ground, lit from above: with the project's
    ShadowMap, the ground is lit exactly where the light passes through the holes."""
    ground = tile_plane(1, half=1.0)
    card = tile_plane(1, half=0.5)
    card = card.replace(V=card.V + [0.0, 0.0, 0.5])
    checker = (np.add.outer(np.arange(4), np.arange(4)) % 2).astype(float)
    lamp = np.array([2.5, 0.0, 6.0])
    light = key_light(position=tuple(lamp), focal_point=(0.0, 0.0, 0.0), cone_angle=30.0, fill=0.0)
    camera = Camera(position=(0.0, 0.0, 4.0), focal_point=(0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), view_angle=36.0)
    size = 192
    actors = [make_actor(ground, M.PhongMaterial()), make_actor(card, M.AlphaMapMaterial(checker, 0.5))]
    view = render_view(actors, camera, light, size=size, shadows=ShadowMap(1024, "1"), repeats=0, mode="mask")
    visibility = view.image[..., 0] / 255.0
    origin, dirs = camera.pixel_rays((size, size))

    def opaque(p):  # p (..., 3) on the card's plane: 1 where the checker is solid
        uv = p[..., :2] + 0.5
        inside = np.all((uv >= 0) & (uv < 1), axis=-1)
        cell = np.clip((uv * 4).astype(int), 0, 3)
        return inside & (checker[cell[..., 1], cell[..., 0]] > 0.5)

    hit_card = origin + dirs * ((0.5 - origin[2]) / dirs[..., 2])[..., None]
    hit_ground = origin + dirs * ((0.0 - origin[2]) / dirs[..., 2])[..., None]
    on_ground = ~opaque(hit_card) & np.all(np.abs(hit_ground[..., :2]) < 1.0, axis=-1)
    to_lamp = lamp - hit_ground
    through = hit_ground + to_lamp * ((0.5 - hit_ground[..., 2]) / to_lamp[..., 2])[..., None]
    shadowed = opaque(through)
    # Leave out pixels within about a pixel of a shadow edge (the map's texels blur it).
    from scipy.ndimage import binary_dilation, binary_erosion

    band = binary_dilation(shadowed, iterations=2) & ~binary_erosion(shadowed, iterations=2)
    check = on_ground & ~band
    assert shadowed[on_ground].mean() > 0.1 and (~shadowed[on_ground]).mean() > 0.1
    lit = visibility > 0.5
    wrong = lit[check] == shadowed[check]
    assert wrong.mean() < 0.01, wrong.mean()


# --------------------------------------------------------------------------- every shader


def all_materials(light):
    rng = np.random.default_rng(0)
    h = rng.uniform(size=(32, 32))
    rgb = rng.uniform(0.3, 0.7, size=(32, 32, 3))
    return [
        M.PhongMaterial(), M.NormalMapMaterial(rgb), M.TangentSpaceNormalMapMaterial(rgb, light),
        M.ObjectSpaceNormalMapMaterial(rgb), M.BumpOffsetMaterial(rgb[..., :2] * 2 - 1, scale=0.3),
        M.HeightBumpMaterial(h, 0.05, 2.0, tiles=2), M.DisplacementMaterial(h, 0.1, world_per_uv=2.0),
        M.ParallaxMaterial(h, rgb, 0.05, 2.0, albedo=rgb), M.ReliefMaterial(h, rgb, 0.05, 2.0, tiles=2),
        M.AlbedoMaterial(rgb), M.SpecularMapMaterial(h, rgb), M.AlphaMapMaterial(h, albedo=rgb),
        M.LightMapMaterial(rgb),
    ]


@pytest.mark.parametrize("shadows", ["none", "vtk", "shadow_map"])
def test_every_material_compiles_and_renders(plane, setup, shadows):
    """Every shader compiles and runs with no shadows, VTK's shadow pass and the project's
    ShadowMap (the autouse fixture fails the test on any VTK error or warning)."""
    camera, light = framing(plane.V, azimuth=20.0, elevation=30.0)
    for material in all_materials(light):
        pass_ = {"none": False, "vtk": True, "shadow_map": ShadowMap(256)}[shadows]
        view = render(plane, material, camera, light, pass_, size=64)
        assert view.mask.sum() > 200, material.name
        assert 20 < view.image[view.mask].mean() < 250, material.name


def test_crossed_quads_are_double_sided():
    mesh = crossed_quads(0.5)
    alpha = np.ones((4, 4))
    camera = Camera(position=(2.0, 2.5, 0.5), focal_point=(0.0, 0.0, 0.5), view_up=(0.0, 0.0, 1.0))
    light = key_light(position=(1.0, -2.0, 3.0), focal_point=(0.0, 0.0, 0.5), cone_angle=40.0)
    view = render(mesh, M.AlphaMapMaterial(alpha), camera, light)
    # Both quads are seen (from the side they face away from, too), none culled.
    assert view.mask.mean() > 0.05


# --------------------------------------------------------------------------- the gallery


def test_gallery_quick_writes_every_output(tmp_path):
    import json

    from meshlab_vis.cli import main
    from meshlab_vis.commands.gallery import output_names

    out = tmp_path / "gallery"
    assert main(["gallery", "--quick", "--out", str(out)]) == 0
    for name in output_names():
        assert (out / name).is_file(), name
    report = json.loads((out / "gallery.json").read_text())
    assert set(report["parallax_flip_by_angle"]) == {"0", "30", "60", "75"}
    for errs in report["parallax_flip_by_angle"].values():
        assert all(0.0 < errs[k] < 1.0 for k in ("normal", "parallax", "pom"))
    assert report["comparisons"]["normal_map"]["normal_map"]["flip"] < report["comparisons"]["normal_map"]["flat"]["flip"]
    assert report["comparisons"]["light_map"]["light_map"]["flip"] < report["comparisons"]["light_map"]["no_shadows"]["flip"]
    assert report["comparisons"]["bump"]["bump_height"]["frame_time_s"] > 0
    assert not list(out.glob(".staging-*"))
