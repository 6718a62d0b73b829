"""A view's VTK scene: actors from meshes and materials, VTK lights from a
:class:`~meshlab_vis.render.light.Light`, and a default framing.

A :class:`~meshlab_vis.render.shadow_scene.Camera` and a key light (both plain data) are
shared by every view of a comparison, so the views differ only in the mesh and material.
:func:`make_actor` is the one actor builder and :func:`vtk_light` the one light builder
of every view: the material views, the shadow techniques and the viewer.
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.defaults import FRAMING
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.up_axis import axis_frame
from meshlab_vis.mesh import Mesh, bounds
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light, key_light
from meshlab_vis.render.materials import Material
from meshlab_vis.render.polydata import TANGENT_ARRAY, to_pyvista
from meshlab_vis.render.shadow_scene import Camera

__all__ = ["framing", "framing_distance", "box_corners", "make_actor", "vtk_light", "make_lights"]


def _direction(frame, azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from azimuth (about the frame's up, from its front toward its right)
    and elevation (above the plane of right and front), degrees; ``frame`` is
    (right, up, front) as :func:`~meshlab_vis.geometry.up_axis.axis_frame` gives it."""
    right, up, front = frame
    a, e = np.radians(azimuth), np.radians(elevation)
    return np.cos(e) * np.sin(a) * right + np.sin(e) * up + np.cos(e) * np.cos(a) * front


def box_corners(V: np.ndarray) -> np.ndarray:
    """The eight corners of the bounding box of the points ``V`` (n, 3), (8, 3) float."""
    lo, hi = bounds(V)
    pick = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=bool)
    return np.where(pick, hi, lo)


def framing_distance(corners: np.ndarray, center: np.ndarray, camera_dir: np.ndarray, view_up: np.ndarray,
                     view_angle: float, aspect: float, margin: float) -> float:
    """The least distance from ``center`` along ``camera_dir`` at which a camera looking
    at ``center`` sees every point of ``corners`` (k, 3) at least ``margin`` of the view's
    width and height away from its edges.

    ``view_angle`` is the full vertical field of view (degrees) and ``aspect`` the view's
    width over its height. A point at offset q from the centre lies at depth D - q.d and
    at q.right, q.up across; it is inside when each is at most (1 - 2 margin) tan(half
    angle) times the depth along its axis, which bounds D from below, point by point.
    """
    forward = -camera_dir
    right = np.cross(forward, view_up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    q = corners - center
    tan_y = (1.0 - 2.0 * margin) * np.tan(np.radians(view_angle) / 2)
    tan_x = tan_y * aspect
    along = q @ camera_dir
    need = np.maximum(np.abs(q @ right) / tan_x, np.abs(q @ up) / tan_y) + along
    return float(need.max())


def framing(V: np.ndarray, *, up: str = "y", aspect: float = 1.0, azimuth: float = FRAMING.azimuth,
            elevation: float = FRAMING.elevation, view_angle: float = FRAMING.view_angle,
            light_azimuth: float = FRAMING.light_azimuth, light_elevation: float = FRAMING.light_elevation,
            margin: float = FRAMING.margin) -> tuple[Camera, Light]:
    """A camera that frames the points ``V`` (n, 3) and a key light
    (:func:`~meshlab_vis.render.light.key_light`) above and to one side.

    Parameters
    ----------
    V : (n, 3) float
        The model's points (its bounding-box corners suffice).
    up : "x", "y" or "z"
        The model's up axis (:mod:`meshlab_vis.geometry.up_axis`): the camera's view-up,
        the axis azimuths turn about and elevations rise along, for the camera and the
        key light alike.
    aspect : float
        Width over height of the view the camera is for: the corners of the bounding box
        fit across its narrower side too.
    azimuth, elevation : float, degrees
        The camera's direction from the model's front (``axis_frame``'s), about and
        above the up axis.
    view_angle : float, degrees
        Full vertical field of view.
    light_azimuth, light_elevation : float, degrees
        The key light's direction, its azimuth relative to the camera's.
    margin : float
        Every corner of the bounding box lies at least this fraction of the view's
        width and height inside its edges.
    """
    if not aspect > 0:
        raise OptionError(f"view aspect {aspect}: give the view's width over its height, above 0")
    frame = axis_frame(up)
    lo, hi = bounds(V)
    center = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    direction = _direction(frame, azimuth, elevation)
    corners = box_corners(np.array([lo, hi])) if np.any(hi > lo) else center[None] + frame[1] * radius
    distance = framing_distance(corners, center, direction, frame[1], view_angle, aspect, margin)
    distance = max(distance, 1e-3 * radius)
    cam = Camera(
        position=tuple(center + distance * direction),
        focal_point=tuple(center),
        view_up=tuple(frame[1]),
        view_angle=view_angle,
        clipping_range=(max(distance - 1.5 * radius, 1e-3 * distance), distance + 1.5 * radius),
    )
    light_distance = FRAMING.light_distance * radius
    cone = float(np.degrees(np.arcsin(min(1.0, radius / light_distance)))) * FRAMING.cone_margin
    light = key_light(tuple(center + light_distance * _direction(frame, azimuth + light_azimuth, light_elevation)),
                      tuple(center), cone_angle=cone)
    return cam, light


def make_actor(mesh: Mesh, material: Material, *, attributes: bool = True,
               exact_positions: bool = False) -> "_vtk.vtkActor":
    """An actor for ``mesh`` drawn with ``material``.

    Parameters
    ----------
    mesh : Mesh
    material : Material
        Applied to the new actor (its Phong parameters, textures and shader code).
    attributes : bool
        Upload the mesh's normals, texture coordinates and tangents
        (:func:`~meshlab_vis.render.polydata.to_pyvista`); tangents reach the shaders as
        the vertex attribute ``tangentMC4``. False: positions and triangles only.
    exact_positions : bool
        Keep the mesh's float64 positions and upload them without VTK's coordinate shift
        and scale, so geometry built from the same vertices elsewhere (shadow-volume caps
        over their casters) gets bit-identical depths. Otherwise the positions are
        rounded to float32 here.

    Notes
    -----
    The GPU draws float32 positions either way; what the rounding here changes is the
    bounds VTK computes from the points, to which its shadow-map baker fits the light's
    frustum. The material views were drawn from float32 points, the shadow views
    (``exact_positions``) from float64 ones; each keeps its own, so that no shadow edge
    moves by a pixel.
    """
    poly = to_pyvista(mesh, attributes=attributes, points_dtype=np.float64 if exact_positions else np.float32,
                      share_triangles=True)
    mapper = _vtk.vtkOpenGLPolyDataMapper()
    if exact_positions:
        mapper.SetVBOShiftScaleMethod(0)
    mapper.SetInputData(poly)
    mapper.ScalarVisibilityOff()
    if poly.GetPointData().GetArray(TANGENT_ARRAY) is not None:
        mapper.MapDataArrayToVertexAttribute(
            "tangentMC4", TANGENT_ARRAY, _vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
        )
    actor = _vtk.vtkActor()
    actor.SetMapper(mapper)
    material.apply(actor)
    return actor


def vtk_light(light: Light, *, position=None, intensity: float | None = None) -> "_vtk.vtkLight":
    """The VTK scene light of ``light`` (its fill, if any, is :func:`make_lights`'s).

    Spot lights are positional with the light's cone, spot ``exponent`` and no distance
    attenuation (1, 0, 0); point lights are positional with a cone of 180 degrees (VTK's
    point light: it casts no shadow-map shadow); directional lights are not positional.

    Parameters
    ----------
    light : Light
    position : (3,) float, optional
        Place the VTK light here instead of ``light.position`` (one sample of an area
        light).
    intensity : float, optional
        Instead of ``light.intensity``.
    """
    vl = _vtk.vtkLight()
    vl.SetLightTypeToSceneLight()
    vl.SetPosition(*map(float, light.position if position is None else position))
    vl.SetFocalPoint(*map(float, light.focal_point))
    vl.SetIntensity(light.intensity if intensity is None else intensity)
    if light.kind == "directional":
        vl.SetPositional(False)
    else:
        vl.SetPositional(True)
        vl.SetConeAngle(light.cone_angle if light.kind == "spot" else 180.0)
        vl.SetExponent(light.exponent)
        vl.SetAttenuationValues(1.0, 0.0, 0.0)
    return vl


def make_lights(light: Light, camera=None) -> list:
    """The VTK lights of a material view: :func:`vtk_light` of ``light`` (VTK light 0),
    then a fill light of intensity ``light.fill`` along the view if it is above 0.

    Without ``camera`` the fill is a camera light (it follows a camera that moves). With
    a fixed ``camera`` (a ``render.shadow_scene.Camera``; an off-screen view) it lights
    the same pixels as a scene light: a point light far behind the eye on the view axis,
    which VTK neither moves before each frame nor gives a shadow map (it gives one to
    every directional light and re-bakes all of them whenever any light has moved, so a
    camera fill made each frame of a fixed view bake two maps again: for a dense mesh,
    most of the frame's time). Fills cast no shadow (see ``Light.fill``).
    """
    lights = [vtk_light(light)]
    if light.fill > 0:
        fill = _vtk.vtkLight()
        if camera is None:
            fill.SetLightTypeToCameraLight()
            fill.SetPosition(0.0, 0.0, 1.0)
            fill.SetFocalPoint(0.0, 0.0, 0.0)
        else:
            fill.SetLightTypeToSceneLight()
            eye, focal = np.asarray(camera.position, float), np.asarray(camera.focal_point, float)
            fill.SetPositional(True)
            fill.SetConeAngle(180.0)
            fill.SetAttenuationValues(1.0, 0.0, 0.0)
            # 10^6 view distances behind the eye: parallel to the view axis to within 1e-6 rad.
            fill.SetPosition(*map(float, eye + 1e6 * (eye - focal)))
            fill.SetFocalPoint(*map(float, eye))
        fill.SetIntensity(light.fill)
        lights.append(fill)
    return lights
