"""Map images: gutter filling (dilation + pull-push), encoding and atomic PNG writes.

Maps are float arrays indexed ``[y, x]`` with y growing with v (see ``raster``); PNG
files have their first row at the top (v = 1), so writing flips rows and reading
flips them back.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def dilate(values: np.ndarray, filled: np.ndarray, texels: int) -> tuple[np.ndarray, np.ndarray]:
    """Grow filled regions by ``texels`` rings, each empty texel taking the mean of its
    filled 8-neighbours.

    values : (h, w, c) float, filled : (h, w) bool. Returns new (values, filled). Only
    the ring texels are computed (gathered by flat index), so the cost follows the
    charts' perimeter, not the image area.
    """
    h, w, c = values.shape
    # Pad by one texel so every ring texel has 8 neighbours in the flat arrays.
    vals = np.zeros((h + 2, w + 2, c), values.dtype)
    vals[1:-1, 1:-1] = values
    full = np.zeros((h + 2, w + 2), bool)
    full[1:-1, 1:-1] = filled
    flat_v = vals.reshape(-1, c)
    flat_f = full.reshape(-1)
    stride = w + 2
    offsets = np.array([-stride - 1, -stride, -stride + 1, -1, 1, stride - 1, stride, stride + 1])
    inner = np.zeros_like(full)
    inner[1:-1, 1:-1] = True
    for _ in range(texels):
        near = np.zeros_like(full)
        near[1:, :] |= full[:-1, :]
        near[:-1, :] |= full[1:, :]
        near[:, 1:] |= full[:, :-1]
        near[:, :-1] |= full[:, 1:]
        near[1:, 1:] |= full[:-1, :-1]
        near[1:, :-1] |= full[:-1, 1:]
        near[:-1, 1:] |= full[1:, :-1]
        near[:-1, :-1] |= full[1:, 1:]
        ring = np.flatnonzero(near & ~full & inner)
        if ring.size == 0:
            break
        nb = ring[:, None] + offsets
        weight = flat_f[nb].astype(values.dtype)
        acc = np.einsum("kn,knc->kc", weight, flat_v[nb])
        flat_v[ring] = acc / weight.sum(axis=1, keepdims=True)
        flat_f[ring] = True
    return vals[1:-1, 1:-1].copy(), full[1:-1, 1:-1].copy()


def _downsample(values: np.ndarray, weight: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One pull step: weight-averaged 2x2 reduction of (h, w, c) values and (h, w)
    weights (odd sizes padded with zero weight); the coarse weight is clipped to 1."""
    h, w = weight.shape
    if h % 2 or w % 2:
        values = np.pad(values, ((0, h % 2), (0, w % 2), (0, 0)))
        weight = np.pad(weight, ((0, h % 2), (0, w % 2)))
    wv = values * weight[..., None]
    rows = wv[0::2] + wv[1::2]
    s_wv = rows[:, 0::2] + rows[:, 1::2]
    w_rows = weight[0::2] + weight[1::2]
    s_w = w_rows[:, 0::2] + w_rows[:, 1::2]
    out = np.divide(s_wv, s_w[..., None], out=np.zeros_like(s_wv), where=s_w[..., None] > 0)
    return out, np.minimum(s_w, 1.0)


def _upsample_into(coarse: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Nearest-neighbour 2x upsampling of (h2, w2, c) to ``shape`` (h, w) rows and
    columns, written by broadcasting (no repeated temporaries)."""
    h2, w2, c = coarse.shape
    up = np.empty((h2, 2, w2, 2, c), coarse.dtype)
    up[:] = coarse[:, None, :, None, :]
    return up.reshape(2 * h2, 2 * w2, c)[: shape[0], : shape[1]]


def pull_push(values: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Fill texels of zero weight smoothly from their surroundings (Gortler et al. 1996).

    Pull: a pyramid of weight-averaged 2x2 reductions; push: from the coarsest level
    down, each texel blends its own value with the coarser level's by (1 - weight).
    values : (h, w, c) float, weight : (h, w) float in [0, 1]. Returns (h, w, c) in the
    values' floating dtype (float32 stays float32). Texels of weight 1 are returned
    unchanged.
    """
    dtype = values.dtype if values.dtype.kind == "f" else np.float64
    levels = [(values.astype(dtype, copy=False), np.clip(weight, 0.0, 1.0).astype(dtype))]
    while max(levels[-1][1].shape) > 1:
        levels.append(_downsample(*levels[-1]))
    filled = levels[-1][0]
    for level, (vals, w) in reversed(list(enumerate(levels[:-1]))):
        up = _upsample_into(filled, w.shape)
        if level == 0 and weight.dtype == bool:
            np.copyto(up, vals, where=weight[..., None])  # weights 0 or 1: one pass
        else:
            # vals * w + up * (1 - w), in place on the upsampled copy
            up -= vals
            up *= (1.0 - w)[..., None]
            up += vals
        filled = up
    return filled


def fill_gutter(values: np.ndarray, filled: np.ndarray, dilate_texels: int = 2) -> np.ndarray:
    """Dilation by ``dilate_texels`` rings, then pull-push for all remaining empty texels
    (in the values' dtype)."""
    values, filled = dilate(values, filled, dilate_texels)
    if filled.all():
        return values
    if not filled.any():
        return values
    return pull_push(values, filled)


def encode_normals(n: np.ndarray, *, green: str = "opengl") -> np.ndarray:
    """Unit vectors (..., 3) in [-1, 1] -> colours (..., 3) in [0, 1] (rgb = n / 2 + 1/2).

    ``green="directx"`` flips Y (DirectX / Unreal convention); OpenGL (+Y, glTF) is the
    default.
    """
    n = np.asarray(n, dtype=np.float64)
    if green == "directx":
        n = n * np.array([1.0, -1.0, 1.0])
    elif green != "opengl":
        raise ValueError(f"green must be 'opengl' or 'directx', got {green!r}")
    return np.clip(n * 0.5 + 0.5, 0.0, 1.0)


def decode_normals(rgb: np.ndarray) -> np.ndarray:
    """Colours (..., 3) in [0, 1] -> unit vectors (2 rgb - 1, normalized)."""
    n = 2.0 * np.asarray(rgb, np.float64) - 1.0
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)


def quantize(img: np.ndarray, bits: int = 8) -> np.ndarray:
    """Float image in [0, 1] -> uint8 or uint16 (rounded)."""
    if bits not in (8, 16):
        raise ValueError("bits must be 8 or 16")
    top = (1 << bits) - 1
    return np.round(np.clip(img, 0.0, 1.0) * top).astype(np.uint8 if bits == 8 else np.uint16)


def _write_png16(path: Path, image: np.ndarray) -> None:
    # Pillow (behind imageio) cannot write 16-bit colour PNGs; pypng can.
    import png

    h, w = image.shape[:2]
    planes = 1 if image.ndim == 2 else image.shape[2]
    writer = png.Writer(w, h, bitdepth=16, greyscale=planes == 1, alpha=planes in (2, 4))
    with open(path, "wb") as fh:
        writer.write(fh, np.ascontiguousarray(image).reshape(h, w * planes))


def write_png_atomic(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write ``image`` (h, w[, c], uint8/uint16) to ``path`` via a temp file and rename."""
    import imageio.v3 as iio

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        if image.dtype == np.uint16:
            _write_png16(tmp, image)
        else:
            iio.imwrite(tmp, image, extension=".png")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def save_map(path: str | os.PathLike, texels: np.ndarray, bits: int = 8) -> None:
    """Save a map stored ``[y, x]`` (v up) as a PNG (top row = v = 1), atomically."""
    write_png_atomic(path, quantize(np.flipud(texels), bits))


def load_map(path: str | os.PathLike) -> np.ndarray:
    """Read a PNG map (8 or 16 bits) as float [0, 1] indexed ``[y, x]``, y growing with v."""
    import png

    w, h, rows, info = png.Reader(filename=str(path)).asDirect()
    planes = info["planes"]
    img = np.vstack([np.asarray(r, dtype=np.uint32) for r in rows]).reshape(h, w, planes)
    if planes == 1:
        img = img[..., 0]
    top = float((1 << info["bitdepth"]) - 1)
    return np.flipud(img.astype(np.float64) / top)
