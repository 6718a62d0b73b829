"""Off-screen views: the normal-mapping shader against exact lighting, frame times, the
depth seen from a light."""

import numpy as np
import pytest

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.errors import RenderError
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.render.light import Light
from meshlab_vis.render.materials import NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import light_depth_image, render_view
from meshlab_vis.render.readback import read_buffer
from meshlab_vis.render.scene import framing, make_actor, make_lights
from meshlab_vis.render.shadows import ShadowMap

SIZE = 160


def tilted(theta_deg: float, axis: str = "x") -> np.ndarray:
    t = np.radians(theta_deg)
    return np.array([np.sin(t), 0.0, np.cos(t)]) if axis == "x" else np.array([0.0, np.sin(t), np.cos(t)])


@pytest.fixture(scope="module")
def plane():
    mesh = flat_plane(2)
    # VTK's shadow baker renders nothing for a scene of zero thickness (a degenerate light
    # frustum): lift the centre vertex a little. Shading uses the given normals (+z).
    V = mesh.V.copy()
    V[4, 2] = 0.01
    return compute_tangents(mesh.replace(V=V))


@pytest.fixture(scope="module")
def view_setup(plane):
    return framing(plane.V, azimuth=0.0, elevation=0.0)


@pytest.mark.parametrize("shadows", [False, True])
@pytest.mark.parametrize("theta, axis", [(25.0, "x"), (-35.0, "y")])
def test_constant_tilt_map_lights_like_tilted_normals(plane, view_setup, shadows, theta, axis):
    camera, light = view_setup
    n = tilted(theta, axis)
    # The map stores the tilt in tangent space; T = +x, B = +y, N = +z on this plane.
    rgb = np.broadcast_to(encode_normals(n), (8, 8, 3)).copy()
    mapped = render_view([make_actor(plane, NormalMapMaterial(rgb))], camera, light, size=SIZE, shadows=shadows, repeats=0)
    reference_mesh = plane.replace(N=np.tile(n, (plane.n_vertices, 1)))
    reference = render_view([make_actor(reference_mesh, PhongMaterial())], camera, light, size=SIZE, shadows=shadows, repeats=0)
    flat = render_view([make_actor(plane, PhongMaterial())], camera, light, size=SIZE, shadows=shadows, repeats=0)
    diff = np.abs(mapped.image.astype(int) - reference.image.astype(int))[mapped.mask]
    assert diff.mean() < 1.0 and diff.max() <= 4
    # ...and the tilt is visible: differs clearly from the untilted plane.
    assert np.abs(flat.image.astype(int) - mapped.image.astype(int))[mapped.mask].mean() > 5


def test_map_orientation_follows_uv(plane, view_setup):
    """A tilt stored only in the upper-left quadrant (u < 1/2, v > 1/2) changes only the
    upper-left of the image (camera looks down -z with +y up, u = +x, v = +y)."""
    camera, light = view_setup
    res = 64
    normals = np.tile([0.0, 0.0, 1.0], (res, res, 1))
    normals[res // 2 :, : res // 2] = tilted(40.0)  # rows are v (up), columns u
    mapped = render_view([make_actor(plane, NormalMapMaterial(encode_normals(normals)))], camera, light, size=SIZE, repeats=0)
    flat = render_view([make_actor(plane, PhongMaterial())], camera, light, size=SIZE, repeats=0)
    changed = np.abs(mapped.image.astype(int) - flat.image.astype(int)).sum(axis=2) > 6
    ys, xs = np.nonzero(mapped.mask)
    cy, cx = ys.mean(), xs.mean()
    quadrant = changed & mapped.mask
    rows, cols = np.nonzero(quadrant)
    assert rows.size > 0.15 * mapped.mask.sum()
    # Image row 0 is the top: changed pixels lie above and left of the centre (give or
    # take the 3-pixel band that bilinear filtering blurs across the quadrant's border).
    assert np.all(rows < cy + 3) and np.all(cols < cx + 3)
    assert np.mean(rows < cy) > 0.9 and np.mean(cols < cx) > 0.9


def test_frame_time_is_measured(plane, view_setup):
    camera, light = view_setup
    view = render_view([make_actor(plane, PhongMaterial())], camera, light, size=96, repeats=2)
    assert len(view.frame_times_s) == 2 and view.frame_time_s > 0


def test_timed_frames_reuse_the_shadow_map(view_setup):
    """Only the first frame of a fixed view bakes its shadow map: the timed frames
    measure what an interactive frame costs while only the eye moves (the fill light
    must not count as a light that moved)."""
    mesh = displaced_sphere(subdivisions=3, amplitude=0.02, frequency=5.0)[0]
    camera, light = framing(mesh.V)
    assert light.fill > 0
    technique = ShadowMap(256, "1")
    view = render_view([make_actor(mesh, PhongMaterial())], camera, light, size=64, shadows=technique,
                       repeats=4, budget_s=60.0)
    assert len(view.frame_times_s) == 4
    assert technique.bakes == 1


@pytest.mark.parametrize("shadows", [False, True])
def test_a_fixed_views_fill_lights_as_the_camera_fill_does(shadows):
    """``make_lights(light, camera)`` lights a fixed view as VTK's camera fill does:
    the same pixels."""
    import pyvista as pv

    mesh = displaced_sphere(subdivisions=3, amplitude=0.05, frequency=5.0)[0]
    camera, light = framing(mesh.V)
    images = []
    for lights in (make_lights(light), make_lights(light, camera)):
        assert lights[1].LightTypeIsCameraLight() == (len(images) == 0)
        pl = pv.Plotter(off_screen=True, window_size=(96, 96), lighting="none")
        try:
            pl.renderer.AddActor(make_actor(mesh, PhongMaterial()))
            for vl in lights:
                pl.renderer.AddLight(vl)
            camera.apply(pl.camera)
            if shadows:
                pl.enable_shadows()
            pl.ren_win.Render()
            images.append(read_buffer(pl.ren_win).astype(int))
        finally:
            pl.close()
    assert images[0].std() > 5  # something lit
    diff = np.abs(images[0] - images[1])
    if not shadows:
        assert diff.max() <= 1
    else:
        # VTK gave the camera fill a shadow map of its own (the fill casts none now):
        # its self-shadowing speckles differ, a few pixels by a few levels.
        assert (diff > 1).mean() < 0.005 and diff.max() <= 8


def test_mask_mode_needs_a_shadow_technique(plane, view_setup):
    camera, light = view_setup
    with pytest.raises(RenderError, match="mask"):
        render_view([make_actor(plane, PhongMaterial())], camera, light, size=32, shadows=True, repeats=0, mode="mask")


def test_light_depth_image_of_a_plane_seen_at_an_angle():
    """A square seen from a light above its -y edge: covered in the middle, depths
    stretched to [0, 0.9], nearest at the bottom (the -y side, towards the light)."""
    light = Light("spot", (0.0, -2.0, 2.0), (0.0, 0.0, 0.0), cone_angle=40.0)
    depth = light_depth_image([flat_plane(1)], light, size=64)
    assert depth.shape == (64, 64)
    covered = depth < 1.0
    assert covered[32, 32] and not covered[0, 0] and not covered[63, 63]
    assert depth[covered].min() == 0.0 and depth[covered].max() == pytest.approx(0.9)
    column = depth[:, 32][covered[:, 32]]
    assert column[0] > 0.8 and column[-1] < 0.1 and np.all(np.diff(column) <= 1e-6)


def test_surface_points_lie_on_the_rendered_sphere():
    """Every model pixel's unprojected depth is a point of the sphere it shows (radius 1
    about the origin), to a small part of a pixel's footprint."""
    import trimesh

    from meshlab_vis.mesh import as_mesh

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    mesh = as_mesh(np.asarray(sphere.vertices), np.asarray(sphere.faces))
    camera, light = framing(mesh.V, up="z")
    view = render_view([make_actor(mesh, PhongMaterial())], camera, light, size=128, shadows=False,
                       repeats=0, multi_samples=0)
    points = view.surface_points()
    inside = view.mask
    assert inside.sum() > 0.2 * inside.size
    assert np.isnan(points[~inside]).all()
    radius = np.linalg.norm(points[inside], axis=1)
    # The polygonal sphere's faces lie up to 1 - cos(edge/2) inside the unit sphere.
    assert np.abs(radius - 1.0).max() < 0.01
    # Pixels facing the camera show the side nearest it.
    toward = np.asarray(camera.position) / np.linalg.norm(camera.position)
    assert (points[inside] @ toward).min() > -0.05
