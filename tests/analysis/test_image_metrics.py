"""Image metrics: FLIP and SSIM on the model's box equal the whole image's, PSNR by hand."""

import numpy as np
import pytest

from meshlab_vis.analysis.image_metrics import flip_map, psnr, ssim


def _views():
    """Two 'renders' on a white background: a shaded disc and the same disc faceted and
    shifted by two pixels, so the edges and the interior both differ."""
    h, w = 160, 200
    y, x = np.mgrid[0:h, 0:w]
    images, masks = [], []
    for shift, steps in ((0, None), (2, 6)):
        r = np.hypot(x - 90 - shift, y - 70)
        inside = r < 40
        shade = np.clip(1.0 - r / 45.0, 0, 1)
        if steps:
            shade = np.round(shade * steps) / steps
        img = np.full((h, w, 3), 255, np.uint8)
        img[inside] = (np.array([200, 150, 90]) * shade[inside, None]).astype(np.uint8)
        images.append(img)
        masks.append(inside)
    return images, masks


def test_flip_on_the_models_box_is_the_whole_images_flip():
    (a, b), (ma, mb) = _views()
    region = ma | mb
    whole, boxed = flip_map(a, b), flip_map(a, b, region)
    np.testing.assert_array_equal(whole, boxed)
    assert whole[region].mean() > 0.01
    assert (flip_map(a, a, ma) == 0).all()


def test_ssim_over_the_mask_reads_only_the_masks_box():
    from skimage.metrics import structural_similarity

    (a, b), (ma, mb) = _views()
    mask = ma | mb
    _, full = structural_similarity(a.astype(np.float32) / 255, b.astype(np.float32) / 255, channel_axis=2,
                                    data_range=1.0, full=True)
    assert ssim(a, b, mask) == pytest.approx(float(full.mean(axis=2)[mask].mean()), abs=1e-6)
    assert ssim(a, a, mask) == pytest.approx(1.0)


def test_psnr_by_hand():
    a = np.zeros((4, 4, 3), np.uint8)
    b = a.copy()
    b[0, 0] = 255  # one pixel of 16 off by the full range in every channel: mse 1/16
    assert psnr(a, b) == pytest.approx(10 * np.log10(16))
    assert psnr(a, a) == float("inf")
