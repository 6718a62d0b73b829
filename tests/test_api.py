"""The public API at the package top: a PyVista mesh to an LOD with its normal map and
back to PyVista, in the few lines the README shows."""

import subprocess
import sys

import numpy as np
import pyvista as pv

import meshlab_vis as mv


def bumpy_sphere() -> pv.PolyData:
    """A closed sphere with bumps of known height (about 2% of the radius)."""
    sphere = pv.Sphere(radius=1.0, theta_resolution=160, phi_resolution=160).triangulate().clean()
    p = sphere.points
    bumps = 0.02 * np.sin(8 * np.arctan2(p[:, 1], p[:, 0])) * np.sin(8 * np.arccos(np.clip(p[:, 2], -1, 1)))
    sphere.points = p * (1.0 + bumps)[:, None]
    return sphere


def test_pyvista_mesh_to_lod_with_normal_map_and_back():
    high = mv.from_pyvista(bumpy_sphere())
    lod = mv.build_lod(high, mv.Options(faces=400, res=256, samples=1, gutter=2))
    assert isinstance(lod, mv.LodResult) and lod.low.n_faces <= 400
    poly = mv.to_pyvista(lod.low)
    assert poly.n_cells == lod.low.n_faces
    assert {"Normals", "TCoords", "tangent4"} <= set(poly.point_data.keys())
    normal_map = mv.encode_normals(lod.bake.normal_ts)
    assert normal_map.shape == (256, 256, 3)
    # The bumps are in the map: tangent-space normals tilt away from the LOD's normal
    # where the chart covers the map, and they are unit vectors.
    n = lod.bake.normal_ts[lod.bake.coverage > 0]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-5)
    assert np.degrees(np.arccos(np.clip(n[:, 2], -1, 1))).mean() > 2.0
    actor = mv.make_actor(lod.low, mv.NormalMapMaterial(normal_map))
    assert actor.GetMapper().GetInput().GetNumberOfCells() == lod.low.n_faces


def test_importing_the_package_loads_no_renderer_or_solver():
    code = "import sys, meshlab_vis; print(sorted(m for m in ('vtkmodules', 'pymeshlab', 'igl', 'numba') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_every_public_name_resolves():
    for name in mv.__all__:
        assert getattr(mv, name) is not None
