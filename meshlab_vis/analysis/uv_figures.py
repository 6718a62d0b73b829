"""Pictures of a UV atlas: the layout coloured by distortion, textures in atlas space
(charts, checkerboard) and the mesh rendered with them.

Atlas-space images are indexed ``[y, x]`` with y growing with v (the convention of
``io.images.save_map`` and ``render.materials.texture_from_array``); functions that
return display images (top row = v = 1) say so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake.images import fill_gutter
from meshlab_vis.bake.raster import rasterize_uv
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.materials import PhongMaterial, Surface, texture_from_array
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.scene import framing, make_actor

#: Checkerboard cells across the unit square.
CHECKER_CELLS = 32
#: L2 stretch mapped to the top of the colour scale in the layout picture.
STRETCH_SCALE_MAX = 1.25


def face_raster(UV: np.ndarray, FUV: np.ndarray, res: int) -> np.ndarray:
    """The face covering each texel center, -1 where none, (res, res) int64 ``[y, x]``."""
    samples = rasterize_uv(UV, FUV, res, 1)
    face_of = np.full(res * res, -1, np.int64)
    face_of[samples.texel] = samples.face
    return face_of.reshape(res, res)


def chart_outline(chart_of: np.ndarray) -> np.ndarray:
    """Texels whose right or upper neighbour lies in another chart (or none), (h, w) bool."""
    edge = np.zeros(chart_of.shape, bool)
    edge[:, :-1] |= chart_of[:, :-1] != chart_of[:, 1:]
    edge[:-1, :] |= chart_of[:-1, :] != chart_of[1:, :]
    return edge


def chart_palette(n_charts: int, seed: int = 7) -> np.ndarray:
    """Distinct light colours, (n_charts, 3) float in [0, 1] (seeded, reproducible)."""
    return np.random.default_rng(seed).uniform(0.35, 0.95, size=(max(n_charts, 1), 3))


def chart_texture(face_of: np.ndarray, chart: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Charts in their palette colours, (h, w, 3) float, and the covered mask (h, w)."""
    covered = face_of >= 0
    rgb = np.zeros(face_of.shape + (3,))
    rgb[covered] = chart_palette(int(chart.max()) + 1)[chart[face_of[covered]]]
    return rgb, covered


def checker_texture(face_of: np.ndarray, cells: int = CHECKER_CELLS) -> tuple[np.ndarray, np.ndarray]:
    """A two-tone checkerboard of ``cells`` squares per side inside the charts,
    (h, w, 3) float, and the covered mask."""
    res = face_of.shape[0]
    j, i = np.indices(face_of.shape)
    odd = ((i * cells // res) + (j * cells // res)) % 2 == 1
    rgb = np.where(odd[..., None], (0.95, 0.93, 0.88), (0.18, 0.32, 0.62))
    covered = face_of >= 0
    rgb[~covered] = 0.0
    return rgb, covered


def filled(texture: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """The texture with the gutter filled (dilation, then pull-push), so filtering at
    chart borders reads chart colours."""
    return fill_gutter(texture, covered)


@dataclass(frozen=True)
class ColourScale:
    """Per-face distortion values (1 = ideal) to colours: ``low`` .. ``high`` onto the
    part ``bottom`` .. ``bottom + span`` of a matplotlib colormap, clipped, non-finite
    values at the top.

    Attributes
    ----------
    colormap : str
        A matplotlib colormap name.
    high : float
        The value at the top of the scale.
    low : float
        The value at the bottom.
    bottom, span : float
        The part of the colormap used, fractions of it.
    """

    colormap: str
    high: float
    low: float = 1.0
    bottom: float = 0.0
    span: float = 1.0

    def position(self, values: np.ndarray) -> np.ndarray:
        """Where ``values`` fall on the colormap, same shape, in [0, 1]."""
        level = np.where(np.isfinite(values), (values - self.low) / (self.high - self.low), 1.0)
        return self.bottom + self.span * np.clip(level, 0.0, 1.0)

    def colours(self, values: np.ndarray) -> np.ndarray:
        """The colours of ``values`` (k,), (k, 3) uint8 (matplotlib's bytes)."""
        from matplotlib import colormaps

        return colormaps[self.colormap](self.position(values), bytes=True)[..., :3]


#: The layout picture's scale: viridis from 1 to ``STRETCH_SCALE_MAX``.
LAYOUT_SCALE = ColourScale("viridis", STRETCH_SCALE_MAX)


def distortion_image(UV: np.ndarray, FUV: np.ndarray, values: np.ndarray, res: int,
                     scale: ColourScale, *, regions: np.ndarray | None = None,
                     border: tuple[int, int, int] = (0, 0, 0), border_growth: int = 0,
                     border_inside: bool = False) -> np.ndarray:
    """The UV layout with every face coloured by its value on ``scale``, white outside
    the charts, and the borders between regions drawn, (res, res, 3) uint8 ``[y, x]``
    (y with v).

    Parameters
    ----------
    UV : (k, 2) float
    FUV : (m, 3) int
    values : (m,) float
        Per-face distortion (1 = ideal).
    res : int
        Texels per side.
    scale : ColourScale
    regions : (m,) int, optional
        A label per face (charts, say): the borders drawn are those between texels of
        different labels or none (:func:`chart_outline`). Default: every face its own.
    border : (3,) int
        The borders' colour.
    border_growth : int
        Texels the one-texel borders are grown by (binary dilation), so they survive a
        downsampled display.
    border_inside : bool
        Draw the borders only inside the charts.
    """
    from scipy import ndimage

    face_of = face_raster(UV, FUV, res)
    covered = face_of >= 0
    rgb = np.full(face_of.shape + (3,), 255, np.uint8)
    rgb[covered] = scale.colours(values[face_of[covered]])
    label = face_of if regions is None else np.where(covered, regions[np.maximum(face_of, 0)], -1)
    edge = chart_outline(label)
    if border_growth > 0:
        edge = ndimage.binary_dilation(edge, iterations=border_growth)
    rgb[edge & covered if border_inside else edge] = border
    return rgb


def distortion_layout(UV: np.ndarray, FUV: np.ndarray, chart: np.ndarray, values: np.ndarray,
                      res: int, *, scale: ColourScale = LAYOUT_SCALE, title: str = "") -> np.ndarray:
    """The UV layout coloured by a per-face value (1 = ideal) with chart outlines
    (:func:`distortion_image`) and a colour bar, as a display image (h, w, 3) uint8."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize

    # Thicken the one-texel outlines so they survive the figure's downsampling.
    image = distortion_image(UV, FUV, values, res, scale, regions=chart,
                             border_growth=max(1, res // 384))
    fig, ax = plt.subplots(figsize=(7.2, 6.4), dpi=110)
    try:
        ax.imshow(image, origin="lower", extent=(0, 1, 0, 1), interpolation="nearest")
        ax.set_xlabel("u")
        ax.set_ylabel("v")
        ax.set_title(title, fontsize=9)
        # The part of the colormap the scale uses (all of it: the colormap's own table).
        used = ListedColormap(matplotlib.colormaps[scale.colormap](
            np.linspace(scale.bottom, scale.bottom + scale.span, 256)))
        bar = ScalarMappable(Normalize(scale.low, scale.high), used)
        fig.colorbar(bar, ax=ax, fraction=0.046, pad=0.04, label="L2 stretch per face (1 = ideal)")
        fig.tight_layout()
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    finally:
        plt.close(fig)


def display(texture: np.ndarray) -> np.ndarray:
    """An atlas-space float texture as a display image (top row = v = 1), uint8."""
    return np.round(np.flipud(np.clip(texture, 0.0, 1.0)) * 255).astype(np.uint8)


@dataclass(frozen=True, eq=False)
class TexturedMaterial:
    """Phong shading modulated by a colour texture (indexed ``[y, x]``, y with v)."""

    texels: np.ndarray
    name: str = "textured"

    def apply(self, actor) -> None:
        PhongMaterial(Surface(color=(1.0, 1.0, 1.0), specular=0.1)).apply(actor)
        actor.SetTexture(texture_from_array(self.texels))


def render_views(mesh: Mesh, texture: np.ndarray | None, *, size: int,
                 azimuths: tuple[float, ...] = (30.0, 210.0), up: str = "y") -> list[np.ndarray]:
    """The mesh rendered off-screen from each azimuth about its ``up`` axis, textured when
    ``texture`` is given (plain Phong otherwise), (size, size, 3) uint8 each."""
    material = PhongMaterial() if texture is None else TexturedMaterial(texture)
    views = []
    for azimuth in azimuths:
        camera, light = framing(mesh.V, azimuth=azimuth, up=up)
        actor = make_actor(mesh, material)
        views.append(render_view([actor], camera, light, size=size, shadows=False, repeats=0).image)
    return views


def atlas_image(UV: np.ndarray, FUV: np.ndarray, chart: np.ndarray, res: int = 1024) -> np.ndarray:
    """The UV layout: charts in distinct colours with dark outlines, (res, res, 3) uint8,
    top row = v = 1 (as the map files)."""
    face_of = face_raster(UV, FUV, res)
    rgb, covered = chart_texture(face_of, chart)
    rgb[~covered] = 1.0
    chart_of = np.where(covered, chart[np.maximum(face_of, 0)], -1)
    rgb[chart_outline(chart_of)] = (0.15, 0.15, 0.2)
    return np.round(np.flipud(rgb) * 255).astype(np.uint8)
