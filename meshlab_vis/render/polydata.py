"""Meshes as PyVista polydata and back: what every VTK view draws, and PyVista interop.

:func:`to_pyvista` is the one conversion of a :class:`~meshlab_vis.mesh.Mesh` to VTK
(the actors of every view, the shadow casters, the light's depth view, the shadow
volumes); :func:`from_pyvista` reads any PyVista polydata back into a ``Mesh``.

Point arrays, as the materials' shaders read them:

* ``Normals`` (n, 3) float32: the mesh's vertex normals (VTK's active normals);
* ``TCoords`` (n, 2) float32: texture coordinates (VTK's active texture coordinates);
* ``tangent4`` (n, 4) float32: tangent xyz and handedness w = +-1 (bitangent = w *
  cross(N, T)), mapped to the shaders' ``tangentMC4`` attribute. Float32, as VTK wants
  tangents (it silently ignores float64 ones for its own normal mapping).

Texture coordinates and tangents are per corner (seams split them, not the positions),
while a VTK point has one value of each: a mesh with either becomes one point per face
corner, so every seam keeps its split values exactly (cheap for LODs; a dense mesh
without them stays indexed).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.io.srgb import decode_rgba
from meshlab_vis.mesh import Mesh, as_mesh

#: Name of the point array that holds per-corner tangents (xyz, handedness w).
TANGENT_ARRAY = "tangent4"
#: Name of the point array that holds the vertex colours (linear RGBA).
COLOUR_ARRAY = "colour4"


def to_pyvista(mesh: Mesh, *, attributes: bool = True, points_dtype=np.float64,
               share_triangles: bool = False) -> "pv.PolyData":  # noqa: F821
    """PyVista polydata of a mesh: its triangles and the attributes the shaders read.

    Parameters
    ----------
    mesh : Mesh
    attributes : bool
        Include the mesh's normals (``Normals``), texture coordinates (``TCoords``),
        tangents (``tangent4``) and vertex colours (``colour4``), those it has. False: positions and triangles only, the
        mesh indexed as it is (shadow casters, depth views: VTK then shades each face
        with its geometric normal).
    points_dtype : numpy dtype
        The points' type: float64 (as ``mesh.V``), or float32 for a view that draws them
        (the GPU reads float32; one copy instead of two).
    share_triangles : bool
        Let the polydata's triangles share the mesh's ``F`` instead of copying it (for
        actors that only draw; a dense view then holds one copy of its triangles, 0.35 GB
        fewer at 14.4M faces). The interop default copies: its users edit the polydata.

    Returns
    -------
    pyvista.PolyData
        Points (n, 3) float64: ``mesh.V``, or with per-corner attributes ``mesh.V[mesh.F]``
        (one point per face corner, n = 3 m, face ``i`` is points ``3i, 3i+1, 3i+2``);
        triangles (m, 3); the point arrays of the module text.
    """
    import pyvista as pv

    per_corner = attributes and (mesh.has_uv or mesh.tangents is not None)
    if per_corner:
        points = mesh.V[mesh.F].reshape(-1, 3)
        faces = np.arange(points.shape[0], dtype=np.int64).reshape(-1, 3)
        normals = mesh.N[mesh.F].reshape(-1, 3) if mesh.N is not None else None
        uv = mesh.UV[mesh.FUV].reshape(-1, 2) if mesh.has_uv else None
        tangents = mesh.tangents.reshape(-1, 4) if mesh.tangents is not None else None
        colours = mesh.colors[mesh.F].reshape(-1, 4) if mesh.colors is not None else None
    else:
        points, faces, uv, tangents = mesh.V, mesh.F, None, None
        normals = mesh.N if attributes else None
        colours = mesh.colors if attributes else None
    # Copies by default: the polydata shares no memory with the mesh (the interop's users
    # edit it); the points are always copied (VTK may write to them, e.g. a shift-scale).
    cells = pv.CellArray.from_regular_cells(faces, deep=not share_triangles)
    poly = pv.PolyData(np.array(points, dtype=points_dtype), faces=cells)
    if normals is not None:
        poly.point_data.set_array(np.ascontiguousarray(normals, np.float32), "Normals")
        poly.point_data.active_normals_name = "Normals"
    if uv is not None:
        poly.point_data.set_array(np.ascontiguousarray(uv, np.float32), "TCoords")
        poly.point_data.active_texture_coordinates_name = "TCoords"
    if tangents is not None:
        poly.point_data.set_array(np.ascontiguousarray(tangents, np.float32), TANGENT_ARRAY)
    if colours is not None:
        poly.point_data.set_array(decode_rgba(colours), COLOUR_ARRAY)
    return poly


def from_pyvista(poly: "pv.PolyData") -> Mesh:  # noqa: F821
    """A :class:`~meshlab_vis.mesh.Mesh` of PyVista polydata (the inverse of
    :func:`to_pyvista`).

    Polygons and triangle strips are triangulated; lines and vertices are left out. Point
    arrays read: the active normals as ``N``; the active texture coordinates as per-corner
    UVs (``UV`` the points' coordinates, ``FUV = F``); ``tangent4`` (n, 4) as per-corner
    tangents. Three-component tangents carry no handedness and are left out. The points
    stay as they are: polydata of :func:`to_pyvista` with per-corner attributes gives one
    vertex per corner (the same triangles, positions and attributes corner by corner).

    Parameters
    ----------
    poly : pyvista.PolyData

    Returns
    -------
    Mesh
        Validated by :func:`~meshlab_vis.mesh.as_mesh`.

    Raises
    ------
    MeshError
        The polydata has no polygons, or invalid values (NaN, wrong shapes).
    """
    import pyvista as pv

    if not isinstance(poly, pv.PolyData):
        raise MeshError(f"from_pyvista needs a pyvista.PolyData, got {type(poly).__name__}; "
                        "extract its surface first (dataset.extract_surface())")
    if poly.GetNumberOfPolys() == 0 and poly.GetNumberOfStrips() == 0:
        raise MeshError("the polydata has no polygons; a triangle mesh is needed (is this a point cloud?)")
    tri = poly if poly.is_all_triangles and poly.n_strips == 0 else poly.triangulate()
    F = np.asarray(tri.regular_faces, dtype=np.int64)
    data = tri.point_data
    normals = data.active_normals
    uv = data.active_texture_coordinates
    tangents = data.get(TANGENT_ARRAY)
    if tangents is not None and (tangents.ndim != 2 or tangents.shape[1] != 4):
        tangents = None
    return as_mesh(
        np.asarray(tri.points, dtype=np.float64), F,
        N=None if normals is None else np.asarray(normals, dtype=np.float64),
        UV=None if uv is None else np.asarray(uv, dtype=np.float64),
        FUV=None if uv is None else F,
        tangents=None if tangents is None else np.asarray(tangents, dtype=np.float64)[F],
    )
