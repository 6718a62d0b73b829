"""The last two stages: the views rendered with one camera and light, and their image
error against the original over the model's pixels.

Without colour the views are the original (``high``), the LOD (``low``) and the LOD with
its normal map (``mapped``). When the input has colour and the bake has its
``basecolor`` map, every view shows colour (:class:`~meshlab_vis.render.materials.BaseColorMaterial`):
the original with its own textures and vertex colours (``high``), the LOD carrying the
colour only per vertex, as a simplifier alone keeps it (``vertex``, the peer), the LOD
with its base-colour map (``basecolor``) and with base colour + normal map (``mapped``).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.analysis.image_metrics import flip_map, psnr, ssim
from meshlab_vis.bake.colour import vertex_colours_of
from meshlab_vis.bake.maps import BakeResult
from meshlab_vis.defaults import DEMO, IMAGE_OUTPUT
from meshlab_vis.geometry.rays import n_threads
from meshlab_vis.mesh import Mesh, as_mesh
from meshlab_vis.progress import Progress, silent
from meshlab_vis.render.materials import BaseColorMaterial, NormalMapMaterial, PhongMaterial
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.scene import framing, make_actor

#: The views of an input without colour, and of one with colour (the reference first).
PLAIN_VIEWS = ("high", "low", "mapped")
COLOUR_VIEWS = ("high", "vertex", "basecolor", "mapped")


def colour_views(views: dict) -> bool:
    """Whether rendered ``views`` are the colour set (:data:`COLOUR_VIEWS`)."""
    return "basecolor" in views


def peer_view(views: dict) -> str:
    """The view the mapped LOD is measured against: the LOD with colour per vertex, or
    the plain LOD."""
    return "vertex" if colour_views(views) else "low"


def appearance_actors(mesh: Mesh, normal_map=None) -> list:
    """Actors that draw ``mesh`` with its own appearance: one per material its faces use
    (that material's base colour and texture, the mesh's vertex colours), drawn with
    :class:`~meshlab_vis.render.materials.BaseColorMaterial`; ``normal_map`` as that
    material's. A mesh with UVs becomes one VTK point per face corner, so UV seams stay
    split (``render.polydata``)."""
    materials = mesh.materials or ()
    face_material = mesh.face_material if mesh.face_material is not None else np.zeros(mesh.n_faces, np.int32)
    actors = []
    for index in np.unique(face_material) if materials else [0]:
        mat = materials[index] if materials else None
        faces = np.flatnonzero(face_material == index)
        part = mesh if faces.size == mesh.n_faces else as_mesh(
            mesh.V, mesh.F[faces], N=mesh.N, UV=mesh.UV, FUV=None if mesh.FUV is None else mesh.FUV[faces],
            tangents=None if mesh.tangents is None else mesh.tangents[faces], colors=mesh.colors)
        # A material's texture has its top row (v = 1) first; maps have v growing with y.
        texture = np.flipud(mat.texture) if mat is not None and mat.texture is not None and mesh.has_uv else None
        factor = tuple(mat.base_color[:3]) if mat is not None else (1.0, 1.0, 1.0)
        actors.append(make_actor(part, BaseColorMaterial(base_color_map=texture, factor=factor,
                                                         vertex_colours=mesh.colors is not None,
                                                         normal_map=normal_map)))
    return actors


def original_actors(mesh: Mesh) -> list:
    """The actors of the original as the views show it: with its own appearance
    (:func:`appearance_actors`) when it has colour, in plain Phong otherwise."""
    return appearance_actors(mesh) if mesh.has_color else [make_actor(mesh, PhongMaterial())]


def render_original(high: Mesh, *, colour: bool, size: int, repeats: int, shadows: bool,
                    multi_samples: int = DEMO.multi_samples, up: str = "y", progress: Progress | None = None,
                    before_timing=None):
    """The ``high`` view of :func:`render_comparison`: the original with its own colour
    (``colour``) or in plain Phong, with the views' camera and light
    (a ``render.offscreen.View`` with its depth and camera); ``before_timing`` as
    ``render.offscreen.render_view``'s."""
    camera, light = framing(high.V, up=up)
    actors = original_actors(high) if colour else [make_actor(high, PhongMaterial())]
    return render_view(actors, camera, light, size=size, shadows=shadows, repeats=repeats,
                       multi_samples=multi_samples, progress=progress, before_timing=before_timing)


def render_comparison(high: Mesh, low: Mesh, bake: BakeResult, *, size: int, repeats: int, shadows: bool,
                      multi_samples: int = DEMO.multi_samples, up: str = "y", scene=None, original=None,
                      progress: Progress | None = None) -> dict:
    """Render the views of the module text with one camera and light, standing on the
    ``up`` axis; name -> ``render.offscreen.View``. ``scene``: a ``geometry.rays.RayScene``
    over ``high`` (for the per-vertex colour of the ``vertex`` view; built here if None).
    ``original``: the ``high`` view already rendered (:func:`render_original` with the
    same arguments), or None to render it here."""
    progress = progress or silent()
    camera, light = framing(high.V, up=up)
    normal_rgb = bake.normal_texels
    colour = bake.basecolor is not None and high.has_color
    if colour:
        base_rgb = bake.basecolor_texels
        plan = [
            ("vertex", lambda: [make_actor(low.replace(colors=vertex_colours_of(high, low, scene or _scene(high))),
                                           BaseColorMaterial(vertex_colours=True))]),
            ("basecolor", lambda: [make_actor(low, BaseColorMaterial(base_color_map=base_rgb))]),
            ("mapped", lambda: [make_actor(low, BaseColorMaterial(base_color_map=base_rgb, normal_map=normal_rgb))]),
        ]
    else:
        plan = [
            ("low", lambda: [make_actor(low, PhongMaterial())]),
            ("mapped", lambda: [make_actor(low, NormalMapMaterial(normal_rgb))]),
        ]
    views = {}
    if original is None:
        with progress.stage("render high", f"{size}x{size}"):
            original = render_original(high, colour=colour, size=size, repeats=repeats, shadows=shadows,
                                       multi_samples=multi_samples, up=up, progress=progress)
    views["high"] = original
    for name, actors in plan:
        with progress.stage(f"render {name}", f"{size}x{size}"):
            views[name] = render_view(actors(), camera, light, size=size, shadows=shadows, repeats=repeats,
                                      multi_samples=multi_samples, progress=progress)
    return views


def _scene(high: Mesh):
    from meshlab_vis.geometry.rays import RayScene

    scene = RayScene(high.V, high.F)
    scene.wait()
    return scene


def image_threads() -> int:
    """Threads that compare views or encode a report's images at once:
    ``IMAGE_OUTPUT.threads``, at most the process's native threads (one in a batch
    worker held to one)."""
    return max(1, min(IMAGE_OUTPUT.threads, n_threads()))


def compare(views: dict) -> tuple[dict, dict]:
    """FLIP, SSIM and PSNR of every view against ``high`` over the model's pixels (the
    union of both views' masks), the views compared at once on ``IMAGE_OUTPUT``'s
    threads (FLIP and SSIM release the GIL).

    Returns the numbers and the per-pixel FLIP maps ``{name: (map (h, w), mask (h, w))}``.
    """
    from concurrent.futures import ThreadPoolExecutor

    ref = views["high"]
    names = [n for n in views if n != "high"]

    def one(name):
        mask = ref.mask | views[name].mask
        error = flip_map(ref.image, views[name].image, mask)  # the background around both is white
        return mask, error, ssim(ref.image, views[name].image, mask), psnr(ref.image, views[name].image, mask)

    with ThreadPoolExecutor(max_workers=max(1, min(len(names), image_threads()))) as pool:
        done = dict(zip(names, pool.map(one, names)))
    out: dict = {"flip": {}, "ssim": {}, "psnr": {}}
    maps = {}
    union = ref.mask.copy()
    for name in names:
        mask, error, out["ssim"][name], out["psnr"][name] = done[name]
        union |= views[name].mask
        maps[name] = (error, mask)
        out["flip"][name] = float(error[mask].mean())
    out["mask_pixels"] = int(union.sum())
    return out, maps
