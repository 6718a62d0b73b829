"""Images of an LOD's atlas and baked maps for display: UV layout coloured by distortion,
the normal and height maps, bake coverage. All (h, w, 3) uint8 with row 0 at the top
(v = 1), like the files the report writes."""

from __future__ import annotations

import numpy as np

#: Per-face L2 stretch mapped to the colour scale's top (1 = no stretch at the bottom).
STRETCH_TOP = 2.0


def uv_distortion_image(mesh, res: int = 512, *, top: float = STRETCH_TOP) -> np.ndarray:
    """The UV layout with every face coloured by its L2 stretch (dark = none, bright =
    ``top`` or more), chart outlines dark, white outside the charts."""
    from meshlab_vis.bake.raster import rasterize_uv
    from meshlab_vis.geometry.uv_metrics import face_distortion
    from meshlab_vis.report import heatmap

    stretch = face_distortion(mesh.V, mesh.F, mesh.UV, mesh.FUV)["l2_stretch"]
    level = np.where(np.isfinite(stretch), (stretch - 1.0) / (top - 1.0), 1.0)
    samples = rasterize_uv(mesh.UV, mesh.FUV, res, 1)
    face_of = np.full(res * res, -1, np.int64)
    face_of[samples.texel] = samples.face
    face_of = face_of.reshape(res, res)
    inside = face_of >= 0
    values = np.zeros((res, res))
    values[inside] = 0.15 + 0.8 * np.clip(level[face_of[inside]], 0.0, 1.0)
    rgb = heatmap(values, inside)
    edge = np.zeros((res, res), bool)
    edge[:, :-1] |= face_of[:, :-1] != face_of[:, 1:]
    edge[:-1, :] |= face_of[:-1, :] != face_of[1:, :]
    rgb[edge & inside] = (40, 40, 50)
    return np.ascontiguousarray(np.flipud(rgb))


def normal_map_image(normal_ts: np.ndarray) -> np.ndarray:
    """The tangent-space normal map as stored in the exported PNG."""
    from meshlab_vis.bake.images import encode_normals, quantize

    return np.ascontiguousarray(np.flipud(quantize(encode_normals(normal_ts))))


def height_map_image(height: np.ndarray) -> np.ndarray:
    """The height map, grey: mid grey = on the LOD surface, symmetric range."""
    span = float(np.max(np.abs(height))) or 1.0
    grey = np.round((0.5 + 0.5 * height / span) * 255).astype(np.uint8)
    return np.ascontiguousarray(np.repeat(np.flipud(grey)[..., None], 3, axis=2))


def coverage_image(coverage: np.ndarray, miss: np.ndarray) -> np.ndarray:
    """Chart coverage in grey, texels with missed rays in red."""
    grey = np.round(np.clip(coverage, 0, 1) * 255).astype(np.uint8)
    rgb = np.repeat(grey[..., None], 3, axis=2)
    rgb[miss] = (220, 30, 30)
    return np.ascontiguousarray(np.flipud(rgb))


def downsample(image: np.ndarray, max_side: int) -> np.ndarray:
    """``image`` shrunk by an integer factor (box filter) to at most ``max_side``."""
    k = int(np.ceil(max(image.shape[:2]) / max_side))
    if k <= 1:
        return image
    h, w = (image.shape[0] // k) * k, (image.shape[1] // k) * k
    blocks = image[:h, :w].reshape(h // k, k, w // k, k, -1).astype(np.float64)
    return np.round(blocks.mean(axis=(1, 3))).astype(np.uint8)
