"""Shadow techniques on an interactive window, over actors that carry their own material.

:class:`~meshlab_vis.render.shadows.ShadowView` owns an off-screen window and flat actors.
An interactive viewer owns its windows (a Qt widget's) and draws the LOD with a material,
so :class:`LiveShadows` gives a technique what it needs of a view (``scene``,
``renderer``, ``window``, ``actors``) over the caller's renderer and runs the technique's
per-frame hooks from the renderer's start and end events.

A material and a shadow technique may both replace the same VTK tag (both extend
``//VTK::Normal::Impl``, for instance). VTK keeps one replacement per tag, so the second
would silently drop the first; :func:`merge_replacements` nests them instead: the
technique's text takes the place of the tag inside the material's text, which is what
applying both, one after the other, would do.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.vtkCommonCore import reference as _ref

from meshlab_vis.geometry.up_axis import axis_frame
from meshlab_vis.mesh import Mesh, as_mesh, bounds
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light
from meshlab_vis.render.materials import Material
from meshlab_vis.render.shadow_scene import Camera, SceneMesh, ShadowScene
from meshlab_vis.render.shadows import ShadowTechnique

#: Colour of the ground plane that receives the model's shadow (linear RGB).
GROUND_COLOR = (0.78, 0.78, 0.80)


def shader_replacements(actor) -> dict:
    """The actor's shader replacements, ``{(stage, tag, replace_first): (text, replace_all)}``."""
    sp = actor.GetShaderProperty()
    out = {}
    for i in range(sp.GetNumberOfShaderReplacements()):
        name, first, value, every = _ref(""), _ref(False), _ref(""), _ref(False)
        sp.GetNthShaderReplacement(i, name, first, value, every)
        out[(sp.GetNthShaderReplacementTypeAsString(i), str(name), bool(first))] = (str(value), bool(every))
    return out


def nest(outer: str, inner: str, tag: str) -> str:
    """One replacement text that does what ``outer`` then ``inner`` at ``tag`` would.

    ``outer`` normally writes the tag back: ``inner`` takes its place. If ``outer`` drops
    the tag on purpose but ``inner`` keeps it, ``outer`` goes inside ``inner``; if neither
    keeps it, both run, ``outer`` first.
    """
    if tag in outer:
        return outer.replace(tag, inner, 1)
    if tag in inner:
        return inner.replace(tag, outer, 1)
    return outer + "\n" + inner


def merge_replacements(actor, before: dict) -> None:
    """Restore the replacements in ``before`` that a later ``Add...Replacement`` on the
    same tag overwrote, nested with the newer text (see :func:`nest`)."""
    after = shader_replacements(actor)
    sp = actor.GetShaderProperty()
    adders = {"Vertex": sp.AddVertexShaderReplacement, "Fragment": sp.AddFragmentShaderReplacement,
              "Geometry": sp.AddGeometryShaderReplacement}
    for key, (old, every) in before.items():
        new = after.get(key, (old, every))[0]
        if new != old:
            stage, tag, first = key
            adders[stage](tag, first, nest(old, new, tag), every)


def reset_actor(actor, material: Material) -> None:
    """Strip an actor of shader replacements and textures and apply ``material`` again
    (reuses the uploaded geometry, e.g. of a multi-million-triangle mesh)."""
    actor.GetShaderProperty().ClearAllShaderReplacements()
    actor.GetProperty().RemoveAllTextures()
    material.apply(actor)


def ground_plane(V: np.ndarray, *, margin: float = 0.6, up: str = "y") -> Mesh:
    """A square under the points ``V`` that receives their shadow, two triangles facing
    ``up`` (the model's up axis: "x", "y" or "z").

    The square is centred under the bounding box and ``1 + 2 margin`` times its largest
    horizontal side wide, just below its lowest point along ``up``.
    """
    right, normal, front = axis_frame(up)
    k = int(np.argmax(normal))
    lo, hi = bounds(V)
    center = (lo + hi) / 2
    extent = hi - lo
    half = max(float(extent @ np.abs(right)), float(extent @ np.abs(front)), 1e-9) * (0.5 + margin)
    base = center.copy()
    base[k] = lo[k] - 1e-3 * float(np.linalg.norm(extent))
    # (right, front) corners counter-clockwise seen from above: the triangles face ``up``.
    P = np.array([base + half * (sr * right + sf * front) for sr, sf in ((-1, 1), (1, 1), (1, -1), (-1, -1))])
    N = np.tile(normal, (4, 1))
    return as_mesh(P, np.array([[0, 1, 2], [0, 2, 3]]), N=N)


class LiveShadows:
    """A shadow technique installed on a renderer the caller owns.

    Parameters
    ----------
    renderer, window
        The interactive view's renderer and render window.
    actors : list of vtkActor
        The actors drawn (with their materials applied); the technique adds its shader
        code to theirs.
    meshes : list of SceneMesh
        The same objects as plain data, in the same order (shadow volumes build their
        geometry from them).
    light : Light
    technique : ShadowTechnique
        A fresh instance: it keeps per-window GPU state.
    mode : "lit" or "mask"
        What each frame draws ("mask": light visibility in red, surface in green).
    """

    def __init__(self, renderer, window, actors: list, meshes: list[SceneMesh], light: Light,
                 technique: ShadowTechnique, mode: str = "lit"):
        self.mode = mode
        self.renderer = renderer
        self.window = window
        self.actors = list(actors)
        self.technique = technique
        self.scene = ShadowScene(tuple(meshes), light, Camera())
        self._renderers_before = self._renderer_list()
        before = [shader_replacements(a) for a in self.actors]
        technique.install(self)
        for actor, snapshot in zip(self.actors, before):
            merge_replacements(actor, snapshot)
        self._observers = [
            renderer.AddObserver(_vtk.vtkCommand.StartEvent, self._before_render),
            renderer.AddObserver(_vtk.vtkCommand.EndEvent, self._after_render),
        ]

    def _renderer_list(self) -> list:
        rens = self.window.GetRenderers()
        return [rens.GetItemAsObject(i) for i in range(rens.GetNumberOfItems())]

    def _before_render(self, *_):
        self.technique.before_render(self, self.mode)

    def _after_render(self, *_):
        self.technique.after_render(self)

    def move_light(self, light: Light) -> None:
        """Move the light (same kind and radius); shadow maps re-bake, volumes rebuild."""
        self.scene = self.scene.with_light(light)
        self.technique.move_light(self, light)

    def detach(self) -> None:
        """Take the technique off the renderer: passes, lights, observers, extra layers.

        The actors keep their shader code: rebuild them with :func:`reset_actor`.
        """
        for tag in self._observers:
            self.renderer.RemoveObserver(tag)
        self._observers = []
        for ren in self._renderer_list():
            if all(ren is not r for r in self._renderers_before):
                ren.RemoveAllViewProps()
                self.window.RemoveRenderer(ren)
        self.window.SetNumberOfLayers(max(1, len(self._renderers_before)))
        self.technique.release(self)
        self.renderer.SetPass(None)
        self.renderer.RemoveAllLights()
