"""Pictures for reports and the viewer: the baked maps as images (normal, height, bake
coverage), a row of labelled images, a heat map, a box-filtered thumbnail. All (h, w, 3)
uint8 with row 0 at the top (v = 1 for maps, like the files the reports write)."""

from __future__ import annotations

import numpy as np

from meshlab_vis.analysis.uv_figures import ColourScale, distortion_image
from meshlab_vis.bake.images import encode_normals, height_to_unit
from meshlab_vis.geometry.uv_metrics import face_distortion
from meshlab_vis.io.images import quantize

#: Per-face L2 stretch mapped to the colour scale's top (1 = no stretch at the bottom).
STRETCH_TOP = 2.0


def uv_distortion_image(mesh, res: int = 512, *, top: float = STRETCH_TOP) -> np.ndarray:
    """The UV layout with every face coloured by its L2 stretch (dark = none, bright =
    ``top`` or more; :func:`meshlab_vis.analysis.uv_figures.distortion_image`), face
    outlines dark, white outside the charts."""
    stretch = face_distortion(mesh.V, mesh.F, mesh.UV, mesh.FUV)["l2_stretch"]
    scale = ColourScale("magma", top, bottom=0.15, span=0.8)
    image = distortion_image(mesh.UV, mesh.FUV, stretch, res, scale, border=(40, 40, 50), border_inside=True)
    return np.ascontiguousarray(np.flipud(image))


def normal_map_image(normal_ts: np.ndarray) -> np.ndarray:
    """The tangent-space normal map as stored in the exported PNG."""
    return np.ascontiguousarray(np.flipud(quantize(encode_normals(normal_ts))))


def height_map_image(height: np.ndarray) -> np.ndarray:
    """The height map, grey: mid grey = on the LOD surface, symmetric range."""
    grey = np.round(height_to_unit(height, symmetric=True) * 255).astype(np.uint8)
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


def resize_box(image: np.ndarray, size: int) -> np.ndarray:
    """``image`` (h, w, c) uint8 box-filtered (Pillow's BOX) to (size, size, c); as is
    when it has that size already."""
    from PIL import Image

    if image.shape[:2] == (size, size):
        return image
    return np.asarray(Image.fromarray(image).resize((size, size), Image.Resampling.BOX))


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


def _caption_font_size(h: int) -> int:
    return max(14, h // 36)


def caption_height(h: int, sublabels: bool) -> int:
    """Pixels of the caption strip :func:`labelled_row` puts under images ``h`` pixels
    high (one line of labels, or two with sublabels)."""
    return int(_caption_font_size(h) * (3.4 if sublabels else 2.0))


def labelled_row(images, labels, sublabels=None) -> np.ndarray:
    """Images (each (h, w, 3) uint8, same h) side by side with a caption strip under each."""
    from PIL import Image, ImageDraw

    h = images[0].shape[0]
    size = _caption_font_size(h)
    strip = caption_height(h, bool(sublabels))
    width = sum(im.shape[1] for im in images)
    canvas = Image.new("RGB", (width, h + strip), (255, 255, 255))
    draw = ImageDraw.Draw(canvas)
    font, small = _font(size), _font(int(size * 0.8))
    x = 0
    for i, im in enumerate(images):
        canvas.paste(Image.fromarray(np.ascontiguousarray(im[..., :3])), (x, 0))
        w = im.shape[1]
        text = labels[i]
        tw = draw.textlength(text, font=font)
        draw.text((x + (w - tw) / 2, h + size * 0.4), text, fill=(20, 20, 20), font=font)
        if sublabels:
            tw = draw.textlength(sublabels[i], font=small)
            draw.text((x + (w - tw) / 2, h + size * 1.8), sublabels[i], fill=(90, 90, 90), font=small)
        if i:
            draw.line([(x, 0), (x, h)], fill=(200, 200, 200), width=2)
        x += w
    return np.asarray(canvas)


def heatmap(values: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """A magma-coloured image of values in [0, 1], white outside ``mask``; (h, w, 3) uint8."""
    from matplotlib import colormaps

    rgb = colormaps["magma"](np.clip(values, 0.0, 1.0))[..., :3]
    if mask is not None:
        rgb[~mask] = 1.0
    return np.round(rgb * 255).astype(np.uint8)
