"""Scene description (camera, key light) and VTK actors built from meshes.

A :class:`Camera` and a :class:`KeyLight` are plain data shared by every view of a
comparison, so the views differ only in the mesh and material.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.mesh import Mesh
from meshlab_vis.render import _vtk


@dataclass(frozen=True)
class Camera:
    """A perspective camera (model units; view_angle in degrees, vertical)."""

    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    view_up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    view_angle: float = 30.0

    def apply(self, vtk_camera) -> None:
        vtk_camera.SetPosition(*self.position)
        vtk_camera.SetFocalPoint(*self.focal_point)
        vtk_camera.SetViewUp(*self.view_up)
        vtk_camera.SetViewAngle(self.view_angle)


@dataclass(frozen=True)
class KeyLight:
    """A shadow-casting spot light aimed at ``focal_point`` plus a dim camera fill light
    (``fill`` intensity; fills cast no shadows)."""

    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    cone_angle: float = 30.0
    intensity: float = 1.0
    fill: float = 0.3


def _direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from azimuth (about +y, from +z toward +x) and elevation, degrees."""
    a, e = np.radians(azimuth), np.radians(elevation)
    return np.array([np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)])


def framing(V: np.ndarray, *, azimuth: float = 30.0, elevation: float = 15.0, view_angle: float = 30.0,
            light_azimuth: float = -40.0, light_elevation: float = 50.0) -> tuple[Camera, KeyLight]:
    """A camera that frames the points ``V`` (n, 3) and a key light above and to one side.

    Y is up; the camera looks from +z rotated by ``azimuth`` about y.
    """
    lo, hi = V.min(axis=0), V.max(axis=0)
    center = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    distance = radius / np.sin(np.radians(view_angle) / 2) * 0.92
    cam = Camera(
        position=tuple(center + distance * _direction(azimuth, elevation)),
        focal_point=tuple(center),
        view_angle=view_angle,
    )
    light_distance = 4.0 * radius
    cone = float(np.degrees(np.arcsin(min(1.0, radius / light_distance)))) * 1.25
    light = KeyLight(
        position=tuple(center + light_distance * _direction(azimuth + light_azimuth, light_elevation)),
        focal_point=tuple(center),
        cone_angle=cone,
    )
    return cam, light


def polydata(mesh: Mesh, *, per_corner: bool | None = None) -> "_vtk.vtkPolyData":
    """VTK polydata of a mesh with float32 normals, texture coordinates and ``tangent4``.

    With per-corner attributes (UVs, tangents) every corner becomes its own vertex, so
    seams keep their split values exactly (cheap for LODs; the dense mesh stays indexed).
    """
    if per_corner is None:
        per_corner = mesh.has_uv or mesh.tangents is not None
    if per_corner:
        points = mesh.V[mesh.F].reshape(-1, 3)
        faces = np.arange(points.shape[0], dtype=np.int64).reshape(-1, 3)
        normals = mesh.N[mesh.F].reshape(-1, 3) if mesh.N is not None else None
        uv = mesh.UV[mesh.FUV].reshape(-1, 2) if mesh.has_uv else None
        tangents = mesh.tangents.reshape(-1, 4) if mesh.tangents is not None else None
    else:
        points, faces, normals, uv, tangents = mesh.V, mesh.F, mesh.N, None, None
    pd = _vtk.vtkPolyData()
    pts = _vtk.vtkPoints()
    pts.SetData(_vtk.numpy_to_vtk(np.ascontiguousarray(points, np.float32), deep=True))
    pd.SetPoints(pts)
    cells = _vtk.vtkCellArray()
    offsets = np.arange(0, 3 * faces.shape[0] + 1, 3, dtype=np.int64)
    cells.SetData(_vtk.numpy_to_vtk(offsets, deep=True), _vtk.numpy_to_vtk(np.ascontiguousarray(faces.ravel()), deep=True))
    pd.SetPolys(cells)
    pdata = pd.GetPointData()
    if normals is not None:
        arr = _vtk.numpy_to_vtk(np.ascontiguousarray(normals, np.float32), deep=True)
        arr.SetName("Normals")
        pdata.SetNormals(arr)
    if uv is not None:
        arr = _vtk.numpy_to_vtk(np.ascontiguousarray(uv, np.float32), deep=True)
        arr.SetName("TCoords")
        pdata.SetTCoords(arr)
    if tangents is not None:
        arr = _vtk.numpy_to_vtk(np.ascontiguousarray(tangents, np.float32), deep=True)
        arr.SetName("tangent4")
        pdata.AddArray(arr)
    return pd


def make_actor(mesh: Mesh, material) -> "_vtk.vtkActor":
    """An actor for ``mesh`` drawn with ``material`` (an object with ``apply(actor)``)."""
    pd = polydata(mesh)
    mapper = _vtk.vtkOpenGLPolyDataMapper()
    mapper.SetInputData(pd)
    mapper.ScalarVisibilityOff()
    if pd.GetPointData().GetArray("tangent4") is not None:
        mapper.MapDataArrayToVertexAttribute(
            "tangentMC4", "tangent4", _vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
        )
    actor = _vtk.vtkActor()
    actor.SetMapper(mapper)
    material.apply(actor)
    return actor


def make_lights(light: KeyLight) -> list:
    """VTK lights for a :class:`KeyLight`: the shadow-casting spot and the camera fill."""
    key = _vtk.vtkLight()
    key.SetLightTypeToSceneLight()
    key.SetPositional(True)
    key.SetPosition(*light.position)
    key.SetFocalPoint(*light.focal_point)
    key.SetConeAngle(light.cone_angle)
    key.SetExponent(1.0)
    key.SetIntensity(light.intensity)
    key.SetAttenuationValues(1.0, 0.0, 0.0)
    lights = [key]
    if light.fill > 0:
        fill = _vtk.vtkLight()
        fill.SetLightTypeToCameraLight()
        fill.SetPosition(0.0, 0.0, 1.0)
        fill.SetFocalPoint(0.0, 0.0, 0.0)
        fill.SetIntensity(light.fill)
        lights.append(fill)
    return lights
