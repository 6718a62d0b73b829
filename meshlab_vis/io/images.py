"""PNG files: maps and pictures written atomically (temp file, then rename), maps read back.

Maps are stored ``[y, x]`` with y growing with v; their PNG's top row is v = 1.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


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


def png_bytes(image: np.ndarray) -> bytes:
    """PNG encoding of an (h, w, c) uint8 image (row 0 at the top)."""
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", np.ascontiguousarray(image), extension=".png")
