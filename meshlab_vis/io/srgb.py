"""The sRGB transfer function (IEC 61966-2-1), the one conversion between the encoded
colours files store and the linear light that is filtered, averaged and lit.

Textures, vertex colours and baked base-colour maps are sRGB-encoded on disk and in a
:class:`~meshlab_vis.mesh.Mesh`; every average (texel means, bilinear lookups, mip levels,
the gutter's pull-push) runs on linear values, encoded again only when written. Alpha is
linear everywhere and passes through unchanged. (The renderer's GPU decodes sRGB textures
with the same formula, as OpenGL's sRGB formats define it.)
"""

from __future__ import annotations

import numpy as np

#: Below this encoded value the curve is linear (slope 1 / 12.92).
_ENCODED_KNEE = 0.04045
#: Below this linear value the curve is linear (0.04045 / 12.92).
_LINEAR_KNEE = 0.0031308


def srgb_to_linear(encoded) -> np.ndarray:
    """Encoded sRGB values in [0, 1] (any shape, float) -> linear light, float64 (or the
    input's float32)."""
    c = np.clip(np.asarray(encoded, dtype=np.result_type(encoded, np.float32)), 0.0, 1.0)
    return np.where(c <= _ENCODED_KNEE, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(linear) -> np.ndarray:
    """Linear light in [0, 1] (any shape, float) -> encoded sRGB values in [0, 1]."""
    c = np.clip(np.asarray(linear, dtype=np.result_type(linear, np.float32)), 0.0, 1.0)
    return np.where(c <= _LINEAR_KNEE, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


#: Linear value of each 8-bit sRGB code (a lookup is exact and 20x faster than the curve).
SRGB8_TO_LINEAR = srgb_to_linear(np.arange(256, dtype=np.float64) / 255.0).astype(np.float32)
#: The linear values half way (in sRGB) between consecutive 8-bit codes: a linear value's
#: rounded code is the number of these it reaches.
LINEAR_TO_SRGB8_THRESHOLDS = srgb_to_linear((np.arange(1, 256, dtype=np.float64) - 0.5) / 255.0).astype(np.float32)
#: Buckets of [0, 1] in linear light, narrower than the closest two thresholds (3.0e-4
#: apart, on the curve's linear segment), so each holds at most one threshold.
LINEAR_TO_SRGB8_BUCKETS = 4096
#: The rounded code of each bucket's lower end (``LINEAR_TO_SRGB8_BUCKETS`` + 1,) uint8: a
#: value's code is its bucket's, plus one if it reaches the next threshold.
LINEAR_TO_SRGB8_START = np.searchsorted(LINEAR_TO_SRGB8_THRESHOLDS,
                                        np.arange(LINEAR_TO_SRGB8_BUCKETS + 1, dtype=np.float32)
                                        / np.float32(LINEAR_TO_SRGB8_BUCKETS), side="right").astype(np.uint8)


def decode_rgba8(rgba: np.ndarray) -> np.ndarray:
    """(..., 4) uint8 sRGB RGBA (alpha linear) -> (..., 4) float32 linear RGBA in [0, 1]."""
    rgba = np.asarray(rgba)
    out = np.empty(rgba.shape, np.float32)
    out[..., :3] = SRGB8_TO_LINEAR[rgba[..., :3]]
    out[..., 3] = rgba[..., 3] / np.float32(255.0)
    return out


def decode_rgba(rgba: np.ndarray) -> np.ndarray:
    """(..., 4) float sRGB RGBA in [0, 1] (alpha linear) -> float32 linear RGBA."""
    rgba = np.asarray(rgba, np.float32)
    return np.concatenate([srgb_to_linear(rgba[..., :3]), rgba[..., 3:]], axis=-1).astype(np.float32)


def encode_rgba(rgba: np.ndarray) -> np.ndarray:
    """(..., 3 or 4) float linear RGB[A] -> encoded sRGB RGB[A] in [0, 1] (alpha as is)."""
    rgba = np.asarray(rgba, np.float32)
    return np.concatenate([linear_to_srgb(rgba[..., :3]), np.clip(rgba[..., 3:], 0.0, 1.0)],
                          axis=-1).astype(np.float32)
