"""PNG files: maps and pictures written atomically (temp file, then rename), maps read back.

Maps are stored ``[y, x]`` with y growing with v; their PNG's top row is v = 1.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import IMAGE_OUTPUT


def quantize(img: np.ndarray, bits: int = 8) -> np.ndarray:
    """Float image in [0, 1] -> uint8 or uint16 (rounded); an image already of that type
    is returned as it is."""
    if bits not in (8, 16):
        raise ValueError("bits must be 8 or 16")
    if img.dtype == (np.uint8 if bits == 8 else np.uint16):
        return img
    top = (1 << bits) - 1
    return np.round(np.clip(img, 0.0, 1.0) * top).astype(np.uint8 if bits == 8 else np.uint16)


def _png16_bytes(image: np.ndarray) -> bytes:
    # Pillow (behind imageio) cannot write 16-bit colour PNGs; pypng can.
    import io

    import png

    h, w = image.shape[:2]
    planes = 1 if image.ndim == 2 else image.shape[2]
    writer = png.Writer(w, h, bitdepth=16, greyscale=planes == 1, alpha=planes in (2, 4))
    buffer = io.BytesIO()
    writer.write(buffer, np.ascontiguousarray(image).reshape(h, w * planes))
    return buffer.getvalue()


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temp file and rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_png_atomic(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write ``image`` (h, w[, c], uint8/uint16) to ``path`` via a temp file and rename."""
    write_bytes_atomic(path, _png16_bytes(image) if image.dtype == np.uint16 else png_bytes(image))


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
    """PNG encoding of an (h, w[, c]) uint8 image (row 0 at the top), at
    ``IMAGE_OUTPUT.png_compress_level``."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format="PNG",
                                                      compress_level=IMAGE_OUTPUT.png_compress_level)
    return buffer.getvalue()


def map_png(texels: np.ndarray) -> bytes:
    """PNG encoding of an 8-bit map stored ``[y, x]`` (v up; float in [0, 1] or uint8),
    top row = v = 1 (what :func:`save_map` writes)."""
    return png_bytes(quantize(np.flipud(texels)))


def png_has_alpha(data: bytes) -> bool:
    """Whether PNG ``data`` is an RGBA or grey + alpha image (its IHDR colour type)."""
    return len(data) > 25 and data[25] in (4, 6)


class ImageWriter:
    """Encodes and writes images on ``IMAGE_OUTPUT.threads`` threads while the
    caller goes on (PNG encoding releases the GIL). Use as a context manager: leaving it
    waits for every write and raises the first write's error.

    ``png(path, image)`` writes like :func:`write_png_atomic`; ``submit(fn, *args)`` runs
    any encoding and returns its ``concurrent.futures.Future``.
    """

    def __init__(self, threads: int = IMAGE_OUTPUT.threads):
        from concurrent.futures import ThreadPoolExecutor

        self._pool = ThreadPoolExecutor(max_workers=max(1, threads), thread_name_prefix="png")
        self._futures = []

    def submit(self, fn, *args):
        future = self._pool.submit(fn, *args)
        self._futures.append(future)
        return future

    def png(self, path: str | os.PathLike, image: np.ndarray) -> None:
        self.submit(write_png_atomic, path, image)

    def __enter__(self) -> "ImageWriter":
        return self

    def __exit__(self, *exc) -> None:
        try:
            for future in self._futures:
                future.result()  # the first error is raised here, after the rest finished
        finally:
            self._pool.shutdown(wait=True)
