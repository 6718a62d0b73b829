"""Image error of a rendered view against a reference view.

FLIP (NVIDIA's perceptual difference, the ``flip-evaluator`` package, LDR mode at its
default 67 pixels per degree) and SSIM (scikit-image), both averaged over a mask: the
union of the pixels where either view shows the model, so the background that both
share does not dilute the numbers.
"""

from __future__ import annotations

import numpy as np


def _to_float(img: np.ndarray) -> np.ndarray:
    img = np.asarray(img)
    if img.dtype == np.uint8:
        return img[..., :3].astype(np.float32) / 255.0
    return np.clip(img[..., :3].astype(np.float32), 0.0, 1.0)


def _check(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    if reference.shape[:2] != test.shape[:2]:
        raise ValueError(f"image sizes differ: {reference.shape[:2]} vs {test.shape[:2]}")
    if mask is None:
        return np.ones(reference.shape[:2], bool)
    if mask.shape != reference.shape[:2] or not mask.any():
        raise ValueError("the mask must match the images and select at least one pixel")
    return mask


def flip_map(reference: np.ndarray, test: np.ndarray) -> np.ndarray:
    """Per-pixel FLIP error in [0, 1], (h, w) float32 (sRGB LDR inputs)."""
    import flip_evaluator

    err, _, _ = flip_evaluator.evaluate(
        _to_float(reference), _to_float(test), "LDR", inputsRGB=True, applyMagma=False, computeMeanError=False
    )
    return np.asarray(err, dtype=np.float32).reshape(reference.shape[:2])


def flip(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean FLIP error over ``mask`` (0 = identical)."""
    mask = _check(reference, test, mask)
    return float(flip_map(reference, test)[mask].mean())


def ssim(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean SSIM over ``mask`` (1 = identical), 7x7 windows on RGB."""
    from skimage.metrics import structural_similarity

    mask = _check(reference, test, mask)
    _, full = structural_similarity(
        _to_float(reference), _to_float(test), channel_axis=2, data_range=1.0, full=True
    )
    return float(full.mean(axis=2)[mask].mean())


def psnr(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """PSNR in dB over ``mask`` (inf if identical)."""
    mask = _check(reference, test, mask)
    mse = float(np.mean((_to_float(reference) - _to_float(test))[mask] ** 2))
    return float("inf") if mse == 0 else float(10.0 * np.log10(1.0 / mse))
