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


#: Pixels beyond the model that FLIP's filters reach at its 67 pixels per degree (its
#: spatial filter about 9 px, its edge and point detectors 9 px), doubled.
FLIP_REACH = 32


def _grown_box(region: np.ndarray | None, reach: int) -> tuple[slice, slice]:
    """Rows and columns of ``region``'s bounding box grown by ``reach`` pixels (clipped
    to the image); the whole image when ``region`` is None or empty."""
    if region is None or not region.any():
        return slice(None), slice(None)
    ys, xs = np.nonzero(region.any(axis=1))[0], np.nonzero(region.any(axis=0))[0]
    h, w = region.shape
    return (slice(max(0, ys[0] - reach), min(h, ys[-1] + 1 + reach)),
            slice(max(0, xs[0] - reach), min(w, xs[-1] + 1 + reach)))


def flip_map(reference: np.ndarray, test: np.ndarray, region: np.ndarray | None = None) -> np.ndarray:
    """Per-pixel FLIP error in [0, 1], (h, w) float32 (sRGB LDR inputs).

    ``region``: (h, w) bool, the pixels where either image may differ from the other
    (views on a shared plain background: the union of their model masks). FLIP then runs
    on the region's bounding box grown by :data:`FLIP_REACH` only, and the map is 0
    elsewhere, as it is for equal pixels whose neighbours within the filters' reach are
    equal: the same map, computed on a fraction of the pixels."""
    import flip_evaluator

    rows, cols = _grown_box(region, FLIP_REACH)
    ref, tst = reference[rows, cols], test[rows, cols]
    err, _, _ = flip_evaluator.evaluate(
        _to_float(ref), _to_float(tst), "LDR", inputsRGB=True, applyMagma=False, computeMeanError=False
    )
    out = np.zeros(reference.shape[:2], np.float32)
    out[rows, cols] = np.asarray(err, dtype=np.float32).reshape(ref.shape[:2])
    return out


def flip(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean FLIP error over ``mask`` (0 = identical)."""
    mask = _check(reference, test, mask)
    return float(flip_map(reference, test)[mask].mean())


def ssim(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean SSIM over ``mask`` (1 = identical), 7x7 windows on RGB."""
    from skimage.metrics import structural_similarity

    mask = _check(reference, test, mask)
    # Only the mask's pixels are averaged, and each reads its 7x7 window: the SSIM map of
    # the mask's bounding box (grown past the window) holds the same values there.
    rows, cols = _grown_box(mask, 4)
    _, full = structural_similarity(
        _to_float(reference[rows, cols]), _to_float(test[rows, cols]), channel_axis=2, data_range=1.0, full=True
    )
    return float(full.mean(axis=2)[mask[rows, cols]].mean())


def psnr(reference: np.ndarray, test: np.ndarray, mask: np.ndarray | None = None) -> float:
    """PSNR in dB over ``mask`` (inf if identical)."""
    mask = _check(reference, test, mask)
    mse = float(np.mean((_to_float(reference) - _to_float(test))[mask] ** 2))
    return float("inf") if mse == 0 else float(10.0 * np.log10(1.0 / mse))
