"""Atlases: validity on the bunny and its LOD for every method, analytic truth on flat and
cylindrical meshes, charts split while packing, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from atlas_checks import assert_valid_atlas
from data_gen import flat_plane
from data_gen.uv_shapes import closed_cylinder, hemisphere
from meshlab_vis.errors import MeshError, OptionError
from meshlab_vis.geometry import packing as pk
from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.atlas import ATLAS_METHODS, build_atlas
from meshlab_vis.mesh import as_mesh


@pytest.mark.parametrize("model", ["lod", "bunny"])
def test_auto_atlas_is_valid_and_low_stretch(model, request):
    """The 500-face LOD and the full bunny."""
    mesh = request.getfixturevalue(model)
    atlas = build_atlas(mesh)
    assert_valid_atlas(atlas, mesh)
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= 1.02
    assert um.utilization(out.UV, out.FUV) >= 0.75


@pytest.mark.parametrize("method", [m for m in ATLAS_METHODS if m != "auto"])
def test_every_method_gives_a_valid_atlas(lod, method):
    assert_valid_atlas(build_atlas(lod, method=method, resolution=256, gutter=2), lod)


def test_flat_square_atlas_is_one_isometric_chart():
    plane = flat_plane(n=8)
    atlas = build_atlas(plane, resolution=256, gutter=4)
    assert atlas.n_charts == 1
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-9)
    assert_valid_atlas(atlas, plane)


def test_closed_cylinder_is_cut_into_disks():
    mesh = closed_cylinder(n_around=32, n_along=8)
    atlas = build_atlas(mesh, resolution=256, gutter=2)
    assert atlas.n_charts >= 2
    assert_valid_atlas(atlas, mesh)
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-3)


def test_a_long_strip_is_split_to_fill_the_square():
    plane = flat_plane(n=16)
    strip = as_mesh(plane.V * [8.0, 0.5, 1.0], plane.F)  # 16 x 1
    # Packed whole, a 16:1 strip covers at most 1/16 of a square.
    uv = strip.V[:, :2] - strip.V[:, :2].min(axis=0)
    whole = pk.pack([(uv, strip.F)], resolution=256, gutter=2, max_splits=0)
    assert whole.density**2 * 16.0 / 256**2 < 1.0 / 16
    atlas = build_atlas(strip, resolution=256, gutter=2)
    assert atlas.n_charts > 4
    assert_valid_atlas(atlas, strip)
    out = atlas.mesh
    assert um.utilization(out.UV, out.FUV) > 0.6
    # Parts keep the strip's own (isometric) unfolding.
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-9)


# --------------------------------------------------------------------------- bad input


def _bowtie_and_fin():
    """Two triangles meeting at one vertex (non-manifold vertex) and three faces on one
    edge (non-manifold edge)."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0],
                  [0.5, 0.5, 1.0], [0.5, 0.5, -1.0]], float)
    F = np.array([[0, 1, 2], [0, 3, 4], [1, 2, 5], [2, 1, 6]])
    return V, F


@pytest.mark.parametrize("case", ["nonmanifold", "zero_area", "isolated_vertex", "duplicate",
                                  "components", "single"])
def test_bad_input_gives_a_valid_atlas(case):
    plane = flat_plane(n=3)
    V, F = plane.V, plane.F
    if case == "nonmanifold":
        V, F = _bowtie_and_fin()
    elif case == "zero_area":
        # A sliver with three distinct but collinear vertices, glued to the grid.
        V = np.concatenate([V, [[0.0, -1.0, 0.0]]])
        F = np.concatenate([F, [[0, 1, V.shape[0] - 1]]])
    elif case == "isolated_vertex":
        V = np.concatenate([V, [[5.0, 5.0, 5.0]]])
    elif case == "duplicate":
        F = np.concatenate([F, F[:3], F[3:5, ::-1]])
    elif case == "components":
        V = np.concatenate([V, V + [3.0, 0.0, 0.0], hemisphere(1).V + [0, 4.0, 0]])
        F = np.concatenate([F, F + plane.n_vertices, hemisphere(1).F + 2 * plane.n_vertices])
    elif case == "single":
        V, F = V[[0, 1, 4]], np.array([[0, 1, 2]])
    mesh = as_mesh(V, F)
    atlas = build_atlas(mesh, resolution=128, gutter=2)
    assert_valid_atlas(atlas, mesh)


def test_isolated_zero_area_face_is_named():
    plane = flat_plane(n=2)
    V = np.concatenate([plane.V, [[5, 5, 5], [6, 6, 6], [7, 7, 7]]])
    F = np.concatenate([plane.F, [[plane.n_vertices, plane.n_vertices + 1, plane.n_vertices + 2]]])
    with pytest.raises(MeshError, match=rf"\[{plane.n_faces}\]"):
        build_atlas(as_mesh(V, F))


@pytest.mark.parametrize("kwargs", [{"method": "nope"}, {"resolution": 4}, {"gutter": -1},
                                    {"gutter": 500}])
def test_bad_options_are_refused(kwargs):
    with pytest.raises(OptionError):
        build_atlas(flat_plane(n=2), **kwargs)


def test_the_gutter_check_catches_charts_too_close():
    plane = flat_plane(n=2)
    mesh = as_mesh(np.concatenate([plane.V, plane.V + [3.0, 0, 0]]),
                   np.concatenate([plane.F, plane.F + plane.n_vertices]))
    atlas = build_atlas(mesh, resolution=128, gutter=4)
    assert_valid_atlas(atlas, mesh)
    # The two squares laid out by hand, 32 texels wide on texel borders, `gap` empty
    # texel columns apart: 2 must be refused, 4 (the gutter) accepted.
    square = (plane.V[:, :2] + 1.0) / 2.0 * 32 / 128
    for gap, ok in ((2, False), (4, True)):
        uv = np.concatenate([square + 8 / 128, square + [(40 + gap) / 128, 8 / 128]])
        layout = dataclasses.replace(atlas, mesh=atlas.mesh.replace(UV=uv, FUV=mesh.F.copy()),
                                     chart=np.repeat([0, 1], plane.n_faces), n_charts=2)
        if ok:
            assert_valid_atlas(layout, mesh)
        else:
            with pytest.raises(AssertionError, match="closer than 4 texels"):
                assert_valid_atlas(layout, mesh)
