"""Stencil shadow volumes: silhouettes from the light, extrusion to infinity, caps,
z-pass and z-fail (Carmack's reverse), depth clamp.

Geometry (pure numpy, :func:`shadow_volume`): faces of a closed caster that face the
light form the front cap; edges between a light-facing and a back-facing face are the
silhouette, each extruded to a quad whose far edge lies at infinity (homogeneous w = 0);
back-facing faces moved to infinity form the back cap. Every triangle faces out of the
volume, so along a ray from the eye, front faces enter a volume and back faces leave it.

Rendering (:class:`ShadowVolumes`): three layered renderers share one camera, as
VTK_NOTES describes: (0) the scene with ambient light only; (1) the volumes, colour and
depth writes off, counting into the stencil buffer: z-pass increments on front faces
that pass the depth test and decrements on back faces; z-fail counts the faces behind
the visible point instead (decrement front, increment back on depth fail), which needs
the caps but also works with the eye inside a volume; depth clamp keeps the far cap at
infinity from being clipped; (2) the lit scene where the count is zero. All GL state
goes through ``renderer.GetState()`` so VTK's state cache stays in sync.
"""

from __future__ import annotations

import warnings

import numpy as np

from meshlab_vis.errors import MeshError, OptionError
from meshlab_vis.geometry.normals import face_normals
from meshlab_vis.mesh import Mesh
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light
from meshlab_vis.render.polydata import to_pyvista
from meshlab_vis.render.scene import vtk_light
from meshlab_vis.render.shader_source import load_shader
from meshlab_vis.render.shadow_scene import SceneMesh
from meshlab_vis.render.shadows import TechniqueView, scene_actor, set_uniforms

# OpenGL enums used with vtkOpenGLState.
GL_STENCIL_TEST = 0x0B90
GL_DEPTH_CLAMP = 0x864F
GL_DEPTH_TEST = 0x0B71
GL_CULL_FACE = 0x0B44
GL_BLEND = 0x0BE2
GL_ALWAYS = 0x0207
GL_EQUAL = 0x0202
GL_LESS = 0x0201
GL_LEQUAL = 0x0203
GL_KEEP = 0x1E00
GL_INCR_WRAP = 0x8507
GL_DECR_WRAP = 0x8508
GL_FRONT = 0x0404
GL_BACK = 0x0405
GL_STENCIL_BUFFER_BIT = 0x0400

MODES = ("zpass", "zfail")


class OpenCasterError(MeshError):
    """A shadow-volume caster is not a closed 2-manifold (its volume would leak)."""


def silhouette_edges(F: np.ndarray, lit: np.ndarray) -> np.ndarray:
    """Directed silhouette edges of a closed triangle mesh.

    Parameters
    ----------
    F : (m, 3) int
    lit : (m,) bool
        Faces that face the light.

    Returns
    -------
    (s, 2) int
        Edges (a, b) in the winding of their light-facing face, whose other face is not
        light-facing.
    """
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    face = np.tile(np.arange(F.shape[0]), 3)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    # In a closed 2-manifold every undirected edge appears exactly twice: sorted, the two
    # uses of an edge are neighbours.
    a, b = order[0::2], order[1::2]
    if not np.array_equal(key[a], key[b]):
        raise OpenCasterError("the caster is not a closed 2-manifold (an edge is not shared by exactly two faces)")
    la, lb = lit[face[a]], lit[face[b]]
    sil = np.concatenate([e[a[la & ~lb]], e[b[lb & ~la]]])
    return sil


def shadow_volume(V: np.ndarray, F: np.ndarray, light: Light, *, caps: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The shadow volume of a closed mesh, with vertices at infinity.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
        A closed 2-manifold, triangles counter-clockwise seen from outside.
    light : Light
        Point (spot) or directional.
    caps : bool
        Include the front cap (light-facing faces) and the back cap (the other faces at
        infinity); z-fail needs them, z-pass does not.

    Returns
    -------
    P : (2n, 4) float
        Homogeneous vertices: ``P[:n]`` are ``(V, 1)``, ``P[n:]`` the same vertices
        extruded to infinity, ``(V - light, 0)`` or ``(-direction, 0)``.
    T : (t, 3) int
        Triangles into ``P``, facing out of the volume.
    """
    n = V.shape[0]
    fn = face_normals(V, F, unit=False)
    if light.kind == "directional":
        lit = fn @ light.direction > 0
        far = np.broadcast_to(-light.direction, V.shape)
    else:
        centroid = V[F].mean(axis=1)
        # n . (L - x) is constant over a flat face: the centroid decides for all of it.
        lit = np.sum(fn * (np.asarray(light.position) - centroid), axis=1) > 0
        far = V - np.asarray(light.position)
    P = np.concatenate([np.column_stack([V, np.ones(n)]), np.column_stack([far, np.zeros(n)])])
    sil = silhouette_edges(F, lit)
    a, b = sil[:, 0], sil[:, 1]
    # The lit face runs a -> b; the side quad (b, a, a', b') then faces outwards.
    sides = np.concatenate([np.column_stack([b, a, a + n]), np.column_stack([b, a + n, b + n])])
    parts = [sides]
    if caps:
        parts += [F[lit], F[~lit] + n]
    return P, np.concatenate(parts)


def closed_casters(meshes, *, open_casters: str = "error") -> list[SceneMesh]:
    """The casters that can have a shadow volume.

    Parameters
    ----------
    open_casters : "error" or "skip"
        What to do with a caster that is not closed: raise :class:`OpenCasterError`
        naming it, or leave it out with a warning naming it.
    """
    if open_casters not in ("error", "skip"):
        raise OptionError(f"open_casters must be 'error' or 'skip', got {open_casters!r}")
    casters = [sm for sm in meshes if sm.casts]
    bad = [sm.name for sm in casters if not sm.closed]
    if bad and open_casters == "error":
        raise OpenCasterError(
            f"shadow volumes need closed 2-manifold casters; not closed: {', '.join(bad)}. "
            "Close the holes, mark them as non-casting, or skip them (open_casters='skip')")
    if bad:
        warnings.warn(f"shadow volumes: skipping casters that are not closed: {', '.join(bad)}", stacklevel=3)
    return [sm for sm in casters if sm.name not in bad]


def _volume_polydata(P: np.ndarray, T: np.ndarray):
    """Polydata of a shadow volume: xyz as points, w as the point array ``mlvW``."""
    # Valid by construction, and without triangles where no caster has a silhouette (the
    # light inside them): no validation.
    poly = to_pyvista(Mesh(V=np.ascontiguousarray(P[:, :3]), F=T), attributes=False)
    poly.point_data["mlvW"] = P[:, 3].astype(np.float32)
    return poly


class ShadowVolumes:
    """Stencil shadow volumes of the scene's closed casters.

    Parameters
    ----------
    mode : "zpass" or "zfail"
        z-fail (Carmack's reverse) also works with the eye inside a shadow.
    open_casters : "error" or "skip"
        See :func:`closed_casters`.
    """

    needs_stencil = True

    def __init__(self, mode: str = "zfail", *, open_casters: str = "error"):
        if mode not in MODES:
            raise OptionError(f"shadow-volume mode must be one of {', '.join(MODES)}, got {mode!r}")
        self.mode = mode
        self.open_casters = open_casters
        self.bakes = 0  # volumes rebuilt (the light moved)

    @property
    def label(self) -> str:
        return f"volumes_{self.mode}"

    def install(self, view: TechniqueView) -> None:
        casters = closed_casters(view.scene.meshes, open_casters=self.open_casters)
        win = view.window
        win.SetNumberOfLayers(3)
        base = view.renderer  # layer 0: ambient only
        for a in view.actors:
            a.GetProperty().SetDiffuse(0.0)
            self._add_output(a, lit=0)
        self.volume_ren = _vtk.vtkRenderer()
        self.lit_ren = _vtk.vtkRenderer()
        for layer, ren in ((1, self.volume_ren), (2, self.lit_ren)):
            ren.SetLayer(layer)
            ren.SetPreserveColorBuffer(True)
            ren.SetPreserveDepthBuffer(True)
            ren.SetAutomaticLightCreation(False)
            ren.SetActiveCamera(base.GetActiveCamera())
            ren.SetViewport(*base.GetViewport())  # the same tile of the window
            win.AddRenderer(ren)
        self.light = vtk_light(view.scene.light)
        self.lit_ren.AddLight(self.light)
        self.lit_actors = [scene_actor(sm) for sm in view.scene.meshes]
        for a in self.lit_actors:
            self._add_output(a, lit=1)
            a.GetMapper().AddObserver(_vtk.vtkCommand.StartEvent, self._lit_state)
            self.lit_ren.AddActor(a)
        self.lit_ren.AddObserver(_vtk.vtkCommand.EndEvent, self._restore_state)
        # One actor holds every caster's volume so the stencil is cleared exactly once.
        self.volume_mapper = _vtk.vtkOpenGLPolyDataMapper()
        self.volume_mapper.ScalarVisibilityOff()
        self.volume_mapper.SetVBOShiftScaleMethod(0)  # a shift would move the w = 0 directions
        self.volume_mapper.MapDataArrayToVertexAttribute("mlvW", "mlvW", _vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, -1)
        self.volume_actor = _vtk.vtkActor()
        self.volume_actor.SetMapper(self.volume_mapper)
        sp = self.volume_actor.GetShaderProperty()
        sp.AddVertexShaderReplacement("//VTK::Normal::Dec", True, load_shader("shadow_volume_attribute"), False)
        sp.AddVertexShaderReplacement("gl_Position = MCDCMatrix * vertexMC;", False, load_shader("shadow_volume_position"), False)
        self.volume_ren.AddActor(self.volume_actor)
        self.volume_mapper.AddObserver(_vtk.vtkCommand.StartEvent, self._volume_state)
        self.volume_ren.AddObserver(_vtk.vtkCommand.EndEvent, self._restore_state)
        self._casters = casters
        self._view = view
        self._light_key = None

    def _add_output(self, actor, *, lit: int) -> None:
        # The ambient layer has no light, so VTK compiles no normals for it: its own output.
        name = "shadow_volume_output" if lit else "shadow_volume_ambient"
        actor.GetShaderProperty().AddFragmentShaderReplacement("//VTK::Light::Impl", False, load_shader(name), False)
        set_uniforms(actor, mlvLit=lit, mlvOutputMode=0)
        actor.GetShaderProperty().GetFragmentCustomUniforms().SetUniform4f("mlvLightVC", [0.0, 0.0, 1.0, 0.0])

    def _rebuild(self, light: Light) -> None:
        Ps, Ts, base = [], [], 0
        for sm in self._casters:
            P, T = shadow_volume(sm.mesh.V, sm.mesh.F, light, caps=self.mode == "zfail")
            Ps.append(P)
            Ts.append(T + base)
            base += P.shape[0]
        if Ps:
            self.volume_mapper.SetInputData(_volume_polydata(np.concatenate(Ps), np.concatenate(Ts)))
        self.volume_actor.SetVisibility(bool(Ps))
        self.bakes += 1

    # -- GL state, set at the last moment (VTK resets masks when it clears and per actor)
    def _volume_state(self, *_):
        st = self.volume_ren.GetState()
        st.vtkglStencilMask(0xFF)
        st.vtkglClear(GL_STENCIL_BUFFER_BIT)
        st.vtkglEnable(GL_STENCIL_TEST)
        st.vtkglStencilFunc(GL_ALWAYS, 0, 0xFF)
        if self.mode == "zpass":
            st.vtkglStencilOpSeparate(GL_FRONT, GL_KEEP, GL_KEEP, GL_INCR_WRAP)
            st.vtkglStencilOpSeparate(GL_BACK, GL_KEEP, GL_KEEP, GL_DECR_WRAP)
        else:
            st.vtkglStencilOpSeparate(GL_FRONT, GL_KEEP, GL_DECR_WRAP, GL_KEEP)
            st.vtkglStencilOpSeparate(GL_BACK, GL_KEEP, GL_INCR_WRAP, GL_KEEP)
        # The front cap coincides with the caster's lit faces (same vertices, same
        # matrices, so the same depths): with LESS an equal depth fails, so z-fail counts
        # the cap it sits on and the surface stays lit; z-pass draws no cap.
        st.vtkglDepthFunc(GL_LESS)
        st.vtkglColorMask(False, False, False, False)
        st.vtkglDepthMask(False)
        st.vtkglEnable(GL_DEPTH_TEST)
        st.vtkglDisable(GL_CULL_FACE)
        st.vtkglEnable(GL_DEPTH_CLAMP)

    def _lit_state(self, *_):
        st = self.lit_ren.GetState()
        st.vtkglEnable(GL_STENCIL_TEST)
        st.vtkglStencilMask(0x00)
        st.vtkglStencilFunc(GL_EQUAL, 0, 0xFF)
        st.vtkglStencilOpSeparate(GL_FRONT, GL_KEEP, GL_KEEP, GL_KEEP)
        st.vtkglStencilOpSeparate(GL_BACK, GL_KEEP, GL_KEEP, GL_KEEP)
        st.vtkglDepthFunc(GL_LEQUAL)  # the same surfaces as the ambient layer drew
        st.vtkglDepthMask(False)

    def _restore_state(self, ren, _event):
        st = ren.GetState()
        st.vtkglDisable(GL_STENCIL_TEST)
        st.vtkglDisable(GL_DEPTH_CLAMP)
        st.vtkglStencilMask(0xFF)
        st.vtkglColorMask(True, True, True, True)
        st.vtkglDepthMask(True)
        st.vtkglDepthFunc(GL_LEQUAL)

    # -- per frame
    def before_render(self, view: TechniqueView, mode: str) -> None:
        light = view.scene.light
        key = (light.kind, tuple(light.position), tuple(light.focal_point))
        if key != self._light_key:
            self._rebuild(light)
            self._light_key = key
        M = np.array([[view.renderer.GetActiveCamera().GetViewTransformMatrix().GetElement(i, j)
                       for j in range(4)] for i in range(4)])
        if light.kind == "directional":
            lvc = np.append(M[:3, :3] @ light.direction, 0.0)
        else:
            lvc = np.append((M @ np.append(light.position, 1.0))[:3], 1.0)
        for a in view.actors + self.lit_actors:
            set_uniforms(a, mlvOutputMode=int(mode == "mask"))
            a.GetShaderProperty().GetFragmentCustomUniforms().SetUniform4f("mlvLightVC", lvc.tolist())

    def after_render(self, view: TechniqueView) -> None:
        pass

    def release(self, view: TechniqueView) -> None:
        pass

    def move_light(self, view: TechniqueView, light: Light) -> None:
        """Move the light; the volumes are rebuilt before the next frame."""
        nl = vtk_light(light)
        self.light.SetPosition(nl.GetPosition())
        self.light.SetFocalPoint(nl.GetFocalPoint())
