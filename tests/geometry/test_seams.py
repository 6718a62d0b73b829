"""The mapped LOD shows no seams along chart boundaries: the image error next to UV
seams is no larger than elsewhere on the surface."""

import numpy as np
import pytest

from data_gen import displaced_sphere
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.bake.maps import bake_maps, default_cage
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.geometry.uv_metrics import seam_edges
from meshlab_vis.render.materials import NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.scene import framing, make_actor

SIZE = 320


def project(points, camera, size):
    """Pixel (row, col) of 3D points for the VTK perspective camera (square viewport)."""
    pos = np.asarray(camera.position)
    d = np.asarray(camera.focal_point) - pos
    d /= np.linalg.norm(d)
    up = np.asarray(camera.view_up, float)
    up -= d * (up @ d)
    up /= np.linalg.norm(up)
    right = np.cross(d, up)
    v = points - pos
    z = v @ d
    t = np.tan(np.radians(camera.view_angle) / 2)
    x, y = (v @ right) / (z * t), (v @ up) / (z * t)
    return ((1 - y) / 2 * size).astype(int), ((x + 1) / 2 * size).astype(int)


@pytest.mark.parametrize("azimuth", [0.0, 120.0])
def test_no_seams_in_normal_mapped_render(azimuth):
    high, _ = displaced_sphere(subdivisions=6, amplitude=0.02, frequency=9.0)
    low = simplify(high, faces=300).mesh
    low = compute_tangents(build_atlas(low, resolution=512, gutter=4).mesh)
    bake = bake_maps(high, low, res=512, samples=4, cage=default_cage(hausdorff(high, low).max, 2.0))
    camera, light = framing(high.V, azimuth=azimuth, elevation=20.0)
    ref = render_view([make_actor(high, PhongMaterial())], camera, light, size=SIZE, shadows=False, repeats=0)
    mapped = render_view([make_actor(low, NormalMapMaterial(encode_normals(bake.normal_ts)))], camera, light,
                         size=SIZE, shadows=False, repeats=0)
    error = np.abs(ref.image.astype(float) - mapped.image.astype(float)).mean(axis=2)

    # Seam pixels: points along every seam edge that face the camera, projected.
    edges = seam_edges(low.F, low.FUV)
    assert len(edges) > 20
    t = np.linspace(0.05, 0.95, 24)[:, None, None]
    pts = (low.V[edges[:, 0]] * (1 - t) + low.V[edges[:, 1]] * t).reshape(-1, 3)
    nrm = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    facing = np.sum(nrm * (np.asarray(camera.position) - pts), axis=1) / np.linalg.norm(
        np.asarray(camera.position) - pts, axis=1) > 0.35
    rows, cols = project(pts[facing], camera, SIZE)
    seam = np.zeros((SIZE, SIZE), bool)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            seam[np.clip(rows + dr, 0, SIZE - 1), np.clip(cols + dc, 0, SIZE - 1)] = True
    # Stay away from the silhouette, where the LOD's outline differs from the sphere's.
    from scipy.ndimage import binary_erosion

    interior = binary_erosion(ref.mask & mapped.mask, iterations=6)
    near, far = seam & interior, ~seam & interior
    assert near.sum() > 200 and far.sum() > 5000
    assert error[near].mean() <= 1.25 * error[far].mean() + 0.5
    assert np.percentile(error[near], 95) <= 1.25 * np.percentile(error[far], 95) + 1.0
