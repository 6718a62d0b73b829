"""Base-colour texture images referenced by mesh files (MTL ``map_Kd``, glTF images, a
PLY's ``TextureFile`` comment).

A texture that cannot be used is left out with a :class:`~meshlab_vis.errors.MeshWarning`
naming it: the mesh still loads, without that texture.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MAX_FILE_BYTES, MAX_TEXTURE_RES
from meshlab_vis.errors import MeshWarning


def decode_texture(data: bytes, source: str) -> np.ndarray | None:
    """Decode PNG / JPEG / ... bytes into an (h, w, 4) uint8 sRGB image, row 0 at the top.

    Images larger than ``MAX_TEXTURE_RES`` on a side are refused before their pixels are
    decoded. Returns None (after a warning naming ``source``) when the image is unusable.
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # Pillow warns about huge images and odd chunks; the size check below says it.
            warnings.simplefilter("ignore")
            with Image.open(io.BytesIO(data)) as img:
                w, h = img.size
                if max(w, h) > MAX_TEXTURE_RES or min(w, h) < 1:
                    warnings.warn(f"texture {source}: {w} x {h} pixels is outside 1..{MAX_TEXTURE_RES} "
                                  "per side; loading the mesh without it", MeshWarning, stacklevel=2)
                    return None
                if img.mode in ("I;16", "I;16B", "I;16L", "I", "F"):
                    grey = np.asarray(img, np.float64)
                    top = 65535.0 if img.mode.startswith("I") else 1.0
                    grey = np.round(np.clip(grey / top, 0.0, 1.0) * 255).astype(np.uint8)
                    return np.ascontiguousarray(np.dstack([grey] * 3 + [np.full_like(grey, 255)]))
                return np.ascontiguousarray(np.asarray(img.convert("RGBA"), np.uint8))
    except MeshWarning:
        raise
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError, Image.DecompressionBombError) as exc:
        warnings.warn(f"texture {source} cannot be decoded ({exc}); loading the mesh without it",
                      MeshWarning, stacklevel=2)
        return None


def find_texture(base_dir: Path | None, name: str) -> Path | None:
    """The file a texture reference names, relative to ``base_dir``: as written, with
    Windows separators turned around, or by its base name next to the referring file."""
    if base_dir is None or not name:
        return None
    candidates = [name, name.replace("\\", "/")]
    candidates.append(candidates[-1].rsplit("/", 1)[-1])
    for candidate in candidates:
        path = Path(candidate)
        path = path if path.is_absolute() else base_dir / path
        try:
            if path.is_file():
                return path
        except OSError:  # a name too long or otherwise invalid for this system
            continue
    return None


def load_texture_file(base_dir: Path | None, name: str, referrer: str) -> np.ndarray | None:
    """Find and decode the texture ``name`` that ``referrer`` (e.g. "MTL material 'skin'")
    refers to; None after a warning when it is missing or unreadable."""
    path = find_texture(base_dir, name)
    if path is None:
        where = f" (looked in {base_dir})" if base_dir is not None else ""
        warnings.warn(f"texture file '{name}' of {referrer} not found{where}; loading the mesh without it",
                      MeshWarning, stacklevel=2)
        return None
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise OSError(27, "file too large")
        data = path.read_bytes()
    except OSError as exc:
        warnings.warn(f"texture file '{path}' of {referrer} cannot be read ({exc.strerror}); "
                      "loading the mesh without it", MeshWarning, stacklevel=2)
        return None
    return decode_texture(data, str(path))
