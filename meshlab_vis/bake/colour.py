"""The high mesh's surface colour, looked up at ray hits: what the ``basecolor`` channel
bakes.

At a hit (face, barycentrics) the colour is the product, in linear light, of the face's
material ``base_color``, its base-colour texture at the interpolated per-corner UV, and
the interpolated vertex colour (glTF's rule: ``baseColorFactor * baseColorTexture *
COLOR_0``); a factor that is absent counts as 1. Textures are decoded to linear light
once and kept as a mip pyramid of 2 x 2 box means; each lookup is trilinear (bilinear
in the two levels around the sample's footprint, repeat wrap as glTF and OBJ default to).
The levels are stored as sRGB RGBA8, as GPUs store them (a quarter of float RGBA's memory:
the lookups stay in cache), and decoded per texel through a 256-entry table before they
are blended: the filtering is in linear light. A texture's pyramid is built once, by the
first bake or lookup that reads it, and kept while the texture lives
(:func:`texture_levels`); the baker looks colours up in the same compiled pass that
interpolates the hit normals (``kernels.shade_hits``).
The footprint of a sample is one texel of the bake divided among its samples, carried
from the low face to the hit face by the ratio of their UV densities: a texture much
finer than the bake is averaged, not aliased. All values are linear RGBA; the texel
means of the baker then average them in linear light, and the writers encode sRGB.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.geometry.uv_metrics import signed_uv_areas
from meshlab_vis.io.srgb import (LINEAR_TO_SRGB8_START, LINEAR_TO_SRGB8_THRESHOLDS, SRGB8_TO_LINEAR, decode_rgba,
                                 encode_rgba)
from meshlab_vis.mesh import Mesh, face_areas


def mip_pyramid(linear: np.ndarray) -> list[np.ndarray]:
    """Levels of 2 x 2 box means of a (h, w, 4) float32 linear image, down to 1 x 1
    (odd sizes repeat their last row or column), finest first, float32 linear."""
    levels = [np.ascontiguousarray(linear, np.float32)]
    while max(levels[-1].shape[:2]) > 1:
        a = levels[-1]
        if a.shape[0] % 2:
            a = np.concatenate([a, a[-1:]], axis=0)
        if a.shape[1] % 2:
            a = np.concatenate([a, a[:, -1:]], axis=1)
        levels.append(np.ascontiguousarray(0.25 * (a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2])))
    return levels


def srgb8_pyramid(texture: np.ndarray) -> list[np.ndarray]:
    """The mip levels of an sRGB RGBA8 texture (h, w, 4), each averaged in linear light
    from the level above and stored as sRGB RGBA8 (rounded), finest (the texture) first."""
    h, w = texture.shape[:2]
    if max(h, w) == 1:
        return [texture]
    half = np.empty(((h + 1) // 2, (w + 1) // 2, 4), np.float32)
    kernels.halve_srgb8(texture, SRGB8_TO_LINEAR, half)
    levels = [texture]
    for level in mip_pyramid(half):
        code = np.empty(level.shape, np.uint8)
        kernels.encode_srgb8(level.reshape(-1, 4), LINEAR_TO_SRGB8_THRESHOLDS, LINEAR_TO_SRGB8_START,
                             code.reshape(-1, 4))
        levels.append(code)
    return levels


@dataclass(frozen=True)
class TextureLevels:
    """A texture's mip pyramid as the compiled lookup reads it: ``texels`` (T,) uint32
    one sRGB RGBA8 texel each (red in the low byte) of all levels, finest first, rows
    from the top; ``sizes`` (L, 3) int64 each level's first texel, width and height;
    ``has_alpha`` whether some texel has alpha below 255."""

    texels: np.ndarray
    sizes: np.ndarray
    has_alpha: bool


#: The levels of every texture in use, by the id of its array (dropped with the array):
#: a texture is read-only once in a Material, so its pyramid is built once however
#: often it is baked or looked up.
_LEVELS: dict[int, TextureLevels] = {}


def texture_levels(texture: np.ndarray) -> TextureLevels:
    """The :class:`TextureLevels` of an sRGB RGBA8 texture (h, w, 4), built on first use
    (``srgb8_pyramid``) and kept while the array lives."""
    key = id(texture)
    levels = _LEVELS.get(key)
    if levels is None:
        pyramid = srgb8_pyramid(texture)
        sizes, offset = [], 0
        for level in pyramid:
            sizes.append((offset, level.shape[1], level.shape[0]))
            offset += level.shape[0] * level.shape[1]
        # Little-endian words whatever the machine's byte order: red is the low byte.
        texels = np.concatenate([np.ascontiguousarray(level).reshape(-1).view("<u4") for level in pyramid])
        levels = TextureLevels(texels.astype(np.uint32, copy=False), np.array(sizes, np.int64),
                               bool((texture[..., 3] < 255).any()))
        _LEVELS[key] = levels
        weakref.finalize(texture, _LEVELS.pop, key, None)
    return levels


class ColourSource:
    """The surface colour of ``high`` in the arrays the compiled lookup reads.

    Attributes
    ----------
    face_data : (M, 8) float32 per face: its corners' UVs (6; zero without a texture),
        log2 of its material's level-0 texels per world area (the texture's density) and
        its material (0 when there are none), one cache line per face
    corner_col : (M, 3, 4) float32 linear vertex colours per corner ((0, 3, 4) without)
    factor : (n_mat, 4) float32 linear base colour of each material (white if none)
    mat_levels : (n_mat, 2) int64 first level and level count of each material's
        texture (count 0: no texture)
    levels : (L, 3) int64 texel offset, width and height of every mip level
    texels : (T,) uint32 sRGB RGBA8 texels of all levels (``TextureLevels``)
    decode : (256,) float32 linear value of each sRGB code
    has_alpha : bool, some colour has alpha below 1
    """

    def __init__(self, high: Mesh):
        M = high.n_faces
        materials = high.materials or ()
        textured = high.has_texture
        self.face_data = np.zeros((M, 8), np.float32)
        if high.face_material is not None:
            self.face_data[:, 7] = high.face_material
        self.factor = np.array([m.base_color for m in materials] or [np.ones(4)], np.float32).reshape(-1, 4)
        alpha_low = bool((self.factor[:, 3] < 1).any())
        table, sizes, chunks, offset, log_texels = [], [], [], 0, []
        for m in materials or (None,):
            if textured and m.texture is not None:
                tex = texture_levels(m.texture)
                alpha_low |= tex.has_alpha
                table.append((len(sizes), len(tex.sizes)))
                sizes.extend((offset + first, w, h) for first, w, h in tex.sizes.tolist())
                chunks.append(tex.texels)
                offset += tex.texels.size
                log_texels.append(np.log2(float(m.texture.shape[0] * m.texture.shape[1])))
            else:
                table.append((len(sizes), 0))
                log_texels.append(0.0)
        self.mat_levels = np.array(table, np.int64).reshape(-1, 2)
        self.levels = np.array(sizes or [(0, 0, 0)], np.int64).reshape(-1, 3)
        # One texture (the common case) is read in place; several are laid end to end.
        self.texels = (chunks[0] if len(chunks) == 1 else np.concatenate(chunks) if chunks
                       else np.zeros(1, np.uint32))
        self.decode = SRGB8_TO_LINEAR
        if textured:
            kernels.face_uv_density(high.V, high.F, high.UV, high.FUV, np.array(log_texels, np.float32),
                                    self.face_data)
        if high.colors is not None:
            alpha_low |= bool((high.colors[:, 3] < 1).any())
            self.corner_col = np.ascontiguousarray(decode_rgba(high.colors)[high.F], np.float32)
        else:
            self.corner_col = np.zeros((0, 3, 4), np.float32)
        self.has_alpha = alpha_low

    @property
    def arrays(self) -> tuple:
        """(face_data, corner_col, factor, mat_levels, levels, texels, decode): the
        ``source`` the compiled lookup (``kernels.shade_hits``) reads."""
        return (self.face_data, self.corner_col, self.factor, self.mat_levels, self.levels, self.texels,
                self.decode)

    def lookup(self, face: np.ndarray, u: np.ndarray, v: np.ndarray, footprint: np.ndarray,
               out: np.ndarray) -> None:
        """Linear RGBA at hits (face (k,), -1: none, read as face 0; barycentrics u, v
        (k,) float32 of corners 1 and 2), written into ``out`` (k, 4) float32.
        ``footprint`` (k,) float32: world area one sample stands for (it picks the mip
        level)."""
        self.lookup_at(face, u, v, np.arange(face.shape[0], dtype=np.int32), log2_footprint(footprint), out)

    def lookup_at(self, face: np.ndarray, u: np.ndarray, v: np.ndarray, at: np.ndarray, log_footprint: np.ndarray,
                  out: np.ndarray) -> None:
        """:meth:`lookup` with the footprints as ``log2_footprint`` values, hit i's
        being ``log_footprint[at[i]]`` (at (k,) int32: e.g. the low face of each sample,
        with one footprint per low face)."""
        kernels.shade_hits(_NO_NORMALS, face, u, v, _NO_ROWS, _NO_ROWS, _NO_ROWS, _NO_ROWS, _NO_ROWS,
                           np.asarray(at, np.int32), log_footprint, self.arrays, out)


#: The normal inputs and outputs of a colour-only ``kernels.shade_hits`` pass: no rows.
_NO_NORMALS, _NO_ROWS = np.zeros((0, 3, 3), np.float32), np.zeros((0, 3), np.float32)


def log2_footprint(footprint: np.ndarray) -> np.ndarray:
    """log2 of world areas per sample (any shape), float32 (-inf where 0): the form the
    compiled lookups add to each face's log2 texel density to pick a mip level."""
    with np.errstate(divide="ignore"):
        return np.log2(np.asarray(footprint, np.float32))


def sample_footprint(low: Mesh, res: int, samples: int) -> np.ndarray:
    """World area per texel sample on every face of ``low`` at a bake of ``res`` texels
    with ``samples`` per texel, (m,) float32 (0 on faces without UV area)."""
    area_uv = np.abs(signed_uv_areas(low.UV, low.FUV))
    world = face_areas(low.V, low.F)
    per_texel = np.where(area_uv > 0, world / np.maximum(area_uv, 1e-300), 0.0) / float(res * res)
    return (per_texel / samples).astype(np.float32)


def vertex_colours_of(high: Mesh, low: Mesh, scene) -> np.ndarray:
    """The colour a simplifier keeps at each of ``low``'s vertices: ``high``'s surface
    colour where the vertex's normal line meets it (the nearest hit along +-N; the
    closest hit in any direction where that line meets nothing), averaged over the
    vertex's share of the surface (a third of its faces' area picks the mip level).

    low : with vertex normals ``N``; scene : a ``geometry.rays.RayScene`` over ``high``.
    Returns (n, 4) float32 sRGB-encoded RGBA (``Mesh.colors``'s encoding).
    """
    from meshlab_vis.bake.nearest import nearest_any_direction, nearest_surface

    p = np.ascontiguousarray(low.V, np.float32)
    n = np.ascontiguousarray(low.N if low.N is not None else np.zeros_like(low.V), np.float32)
    near = nearest_surface(scene, p, n, np.inf)
    face, u, v = near.face.copy(), near.u.copy(), near.v.copy()
    lost = np.flatnonzero(face < 0)
    if lost.size:
        hits, _ = nearest_any_direction(scene, p[lost])
        face[lost], u[lost], v[lost] = hits.face, hits.u, hits.v
    share = np.zeros(low.n_vertices)
    np.add.at(share, low.F.ravel(), np.repeat(face_areas(low.V, low.F) / 3.0, 3))
    out = np.empty((low.n_vertices, 4), np.float32)
    ColourSource(high).lookup(face, u, v, share.astype(np.float32), out)
    return encode_rgba(out)
