"""The scene every shadow technique and the ray-traced reference consume.

A :class:`ShadowScene` holds meshes, one light (:class:`~meshlab_vis.render.light.Light`)
and one camera as plain numpy data (no VTK), so that the renderer
(:mod:`meshlab_vis.render.shadows`) and the reference
(:mod:`meshlab_vis.analysis.shadow_reference`) see exactly the same geometry, light and
pixel grid. The camera follows VTK's conventions (vertical view angle, view up
orthogonalized, pixel centres at half-integers) so that a ray through pixel ``(row, col)``
hits what the rasterizer draws there.

Images are indexed ``[row, col]`` with row 0 at the top (as PNG files), whereas OpenGL
reads pixels bottom-up; :func:`meshlab_vis.render.readback.read_buffer` flips once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from meshlab_vis.mesh import Mesh, bounds, edge_topology
from meshlab_vis.render.light import Light, unit_vector


@dataclass(frozen=True, eq=False)
class SceneMesh:
    """One object of the scene.

    Attributes
    ----------
    name : str
        Shown in warnings and errors (e.g. "the fence is not closed").
    mesh : Mesh
    color : (3,) float in [0, 1]
    casts : bool
        Whether it casts shadows (shadow volumes need closed casters).
    opacity : float in (0, 1]
        Below 1 the object is drawn translucent (it then casts no shadow-map shadow).
    """

    name: str
    mesh: Mesh
    color: tuple = (0.8, 0.8, 0.8)
    casts: bool = True
    opacity: float = 1.0

    @property
    def closed(self) -> bool:
        topo = edge_topology(self.mesh.F)
        return topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0


@dataclass(frozen=True)
class Camera:
    """A perspective camera with VTK's conventions.

    Attributes
    ----------
    position, focal_point, view_up : (3,) float
    view_angle : float, degrees
        Full vertical field of view.
    clipping_range : (2,) float
        Near and far distances; set explicitly so no renderer resets them.
    """

    position: tuple = (0.0, -3.0, 1.5)
    focal_point: tuple = (0.0, 0.0, 0.0)
    view_up: tuple = (0.0, 0.0, 1.0)
    view_angle: float = 30.0
    clipping_range: tuple = (0.1, 20.0)

    def apply(self, vtk_camera) -> None:
        """Set a ``vtkCamera`` to this camera (clipping range included)."""
        vtk_camera.SetPosition(*map(float, self.position))
        vtk_camera.SetFocalPoint(*map(float, self.focal_point))
        vtk_camera.SetViewUp(*map(float, self.view_up))
        vtk_camera.SetViewAngle(self.view_angle)
        vtk_camera.SetClippingRange(*self.clipping_range)

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Right, up and forward unit vectors, each (3,)."""
        forward = unit_vector(np.subtract(self.focal_point, self.position))
        right = np.cross(forward, self.view_up)
        right = unit_vector(right)
        return right, np.cross(right, forward), forward

    def pixel_rays(self, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Primary rays through pixel centres.

        Parameters
        ----------
        size : (width, height) int, pixels

        Returns
        -------
        origin : (3,) float
        dirs : (height, width, 3) float, unit; row 0 is the top row of the image
        """
        w, h = size
        right, up, forward = self.basis()
        t = np.tan(np.radians(self.view_angle) / 2.0)
        x = (2.0 * (np.arange(w) + 0.5) / w - 1.0) * t * (w / h)
        y = (1.0 - 2.0 * (np.arange(h) + 0.5) / h) * t
        d = forward + x[None, :, None] * right + y[:, None, None] * up
        d /= np.linalg.norm(d, axis=2, keepdims=True)
        return np.asarray(self.position, float), d

    def orbit(self, degrees: float) -> "Camera":
        """The camera turned about the view-up axis through the focal point."""
        a = np.radians(degrees)
        axis = unit_vector(self.view_up)
        p = np.subtract(self.position, self.focal_point)
        rot = (p * np.cos(a) + np.cross(axis, p) * np.sin(a) + axis * np.dot(axis, p) * (1 - np.cos(a)))
        return Camera(tuple(np.add(self.focal_point, rot)), self.focal_point, self.view_up,
                      self.view_angle, self.clipping_range)


@dataclass(frozen=True, eq=False)
class ShadowScene:
    """Meshes, one light and one camera: what every technique and the reference share.

    Attributes
    ----------
    meshes : tuple of SceneMesh
    light : Light
    camera : Camera
    name : str
    """

    meshes: tuple
    light: Light
    camera: Camera
    name: str = "scene"
    _cache: dict = field(default_factory=dict, repr=False)

    def combined(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All meshes as one triangle soup.

        Returns
        -------
        V : (n, 3) float
        F : (m, 3) int
        owner : (m,) int, index into ``meshes`` of each face
        """
        if "combined" not in self._cache:
            Vs, Fs, owner, base = [], [], [], 0
            for i, sm in enumerate(self.meshes):
                Vs.append(sm.mesh.V)
                Fs.append(sm.mesh.F + base)
                owner.append(np.full(sm.mesh.n_faces, i))
                base += sm.mesh.n_vertices
            self._cache["combined"] = (np.concatenate(Vs), np.concatenate(Fs), np.concatenate(owner))
        return self._cache["combined"]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        V = self.combined()[0]
        return bounds(V)

    def diagonal(self) -> float:
        lo, hi = self.bounds()
        return float(np.linalg.norm(hi - lo))

    def with_camera(self, camera: Camera) -> "ShadowScene":
        # The cache holds geometry only (triangle soup, ray-tracing BVH): share it.
        return ShadowScene(self.meshes, self.light, camera, self.name, self._cache)

    def with_light(self, light: Light) -> "ShadowScene":
        return ShadowScene(self.meshes, light, self.camera, self.name, self._cache)
