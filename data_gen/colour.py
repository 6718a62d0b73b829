"""Coloured shapes whose colour is known in closed form (linear light), for the
``basecolor`` bake's ground truth.

:func:`colour_field` is an RGB function of the plane's (x, y): smooth waves of three
frequencies and a checker whose edges ramp over ``edge`` model units (a checker with
mathematically sharp edges has no finite texel average that 4 samples estimate well;
the ramp stands for the anti-aliased edges real textures have). :func:`coloured_plane`
carries it on :func:`~data_gen.analytic.displaced_plane` as vertex colours or as a
texture; :func:`texel_truth` is each texel's area average in linear light on the unit
square's atlas, by dense supersampling.
"""

from __future__ import annotations

import numpy as np

from data_gen.analytic import displaced_plane
from meshlab_vis.io.srgb import linear_to_srgb
from meshlab_vis.mesh import Mesh, as_material, as_mesh


def colour_field(xy: np.ndarray, *, half: float = 1.0, checks: int = 6, edge: float = 0.01) -> np.ndarray:
    """Linear RGB in [0.02, 0.98] at points (k, 2) of [-half, half]^2, (k, 3) float64."""
    x, y = xy[:, 0] / half, xy[:, 1] / half
    # A checker of `checks` squares per side, each edge a linear ramp `edge` wide.
    period = 2.0 / checks
    ramp = lambda t: np.clip(0.5 + (np.abs((t / period) % 2.0 - 1.0) - 0.5) * period / (edge / half), 0.0, 1.0)  # noqa: E731
    checker = np.abs(ramp(x) - ramp(y))
    r = 0.5 + 0.35 * np.sin(2.1 * np.pi * x + 0.3) * np.cos(1.3 * np.pi * y)
    g = 0.45 + 0.3 * np.sin(3.7 * np.pi * (x + y) + 1.1)
    b = 0.5 + 0.3 * np.cos(2.9 * np.pi * y - 0.7)
    rgb = np.column_stack([r, g, b]) * (0.35 + 0.65 * checker[:, None])
    return np.clip(rgb, 0.02, 0.98)


def coloured_plane(n: int = 512, *, source: str = "vertex", texture_res: int = 1024, amplitude: float = 0.03,
                   half: float = 1.0) -> Mesh:
    """:func:`~data_gen.analytic.displaced_plane` (n x n quads) with :func:`colour_field`
    as sRGB vertex colours (``source="vertex"``) or as an sRGB texture of
    ``texture_res``^2 texels, each the field at its centre, on the plane's UVs
    (``source="texture"``)."""
    mesh, _ = displaced_plane(n=n, half=half, amplitude=amplitude)
    if source == "vertex":
        return mesh.replace(colors=linear_to_srgb(colour_field(mesh.V[:, :2], half=half)))
    if source != "texture":
        raise ValueError(f"source must be 'vertex' or 'texture', got {source!r}")
    t = (np.arange(texture_res) + 0.5) / texture_res
    u, v = np.meshgrid(t, t[::-1], indexing="xy")  # row 0 at the top (v = 1)
    xy = np.column_stack([u.ravel(), v.ravel()]) * 2 * half - half
    texels = linear_to_srgb(colour_field(xy, half=half)).reshape(texture_res, texture_res, 3)
    return mesh.replace(materials=(as_material("field", texture=texels, texture_source="colour_field"),))


def texel_truth(res: int, *, per_side: int = 8, half: float = 1.0) -> np.ndarray:
    """Area average of :func:`colour_field` over every texel of a ``res``^2 map on the
    unit square [0, 1]^2 -> [-half, half]^2 (the flat LOD's atlas), linear RGB
    (res, res, 3) indexed ``[y, x]`` with y growing with v; ``per_side``^2 points per
    texel."""
    t = (np.arange(res * per_side) + 0.5) / (res * per_side)
    out = np.empty((res, res, 3))
    for row in range(res):  # one texel row at a time: bounded memory
        ty = t[row * per_side:(row + 1) * per_side]
        x, y = np.meshgrid(t, ty, indexing="xy")
        rgb = colour_field(np.column_stack([x.ravel(), y.ravel()]) * 2 * half - half, half=half)
        out[row] = rgb.reshape(per_side, res, per_side, 3).mean(axis=(0, 2))
    return out


def brick_sphere(n_around: int = 256, n_along: int = 128, *, depth: float = 0.04, texture_res: int = 512,
                 tiles: tuple[int, int] = (4, 2)) -> Mesh:
    """A sphere of radius 1 built as a textured asset: a latitude-longitude grid whose
    seam column is split in UV, displaced outward by ``depth`` times the brick wall's
    height (``textures.bricks``, tiled ``tiles`` times around and along) and textured
    with the wall's colour (sRGB) on one atlas; (2 n_around (n_along - 1)) triangles
    (the poles are fans)."""
    from data_gen.textures import bricks

    height, albedo = bricks(texture_res)
    lon = np.linspace(0.0, 1.0, n_around + 1)
    lat = np.linspace(0.0, 1.0, n_along + 1)
    u, v = np.meshgrid(lon, lat, indexing="xy")  # (n_along + 1, n_around + 1)
    theta, phi = 2 * np.pi * u, np.pi * v
    d = np.stack([np.sin(phi) * np.cos(theta), -np.cos(phi), np.sin(phi) * np.sin(theta)], axis=-1)
    # The wall's height at each vertex (texture rows: v grows with the row index here).
    tu = (u * tiles[0] * texture_res).astype(int) % texture_res
    tv = (v * tiles[1] * texture_res).astype(int) % texture_res
    V = (d * (1.0 + depth * height[tv, tu])[..., None]).reshape(-1, 3)
    UV = np.column_stack([u.ravel(), v.ravel()])
    w = n_around + 1
    i, j = np.meshgrid(np.arange(n_around), np.arange(n_along), indexing="xy")
    a = (j * w + i).ravel()
    b, c, e = a + 1, a + w, a + w + 1
    F = np.concatenate([np.column_stack([a, e, b]), np.column_stack([a, c, e])])
    # Drop the zero-area triangles at the poles.
    keep = np.ones(len(F), bool)
    keep[: n_around] = False  # (a, e, b) of the first row has b and a at the south pole
    keep[len(F) // 2 + n_around * (n_along - 1):] = False  # (a, c, e) of the last row
    F = F[keep]
    # Merge the positions of the seam (u = 1 equals u = 0) and the poles; UVs stay split.
    key = np.round(V, 9)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    texels = np.tile(np.flipud(linear_to_srgb(albedo)), (tiles[1], tiles[0], 1))  # row 0 at the top (v = 1)
    mesh = as_mesh(V[first], inverse.ravel()[F], UV=UV, FUV=F,
                   materials=(as_material("bricks", texture=texels, texture_source="bricks"),))
    return mesh
