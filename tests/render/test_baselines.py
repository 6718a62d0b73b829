"""Renders of a few materials against stored image baselines (after the numeric checks of
test_materials.py: these catch any change of look, not a wrong formula)."""

import numpy as np
import pytest
from baselines.materials import CASES, baseline_path, render_case

#: Mean absolute difference allowed over all pixels and channels, 8-bit levels.
BASELINE_MEAN_TOL = 1.0
#: A pixel is "off" when a channel differs by more than this many 8-bit levels...
BASELINE_OFF_LEVELS = 8
#: ...and at most this fraction of the pixels may be off (edge pixels, rounding).
BASELINE_MAX_OFF_FRACTION = 0.01


@pytest.mark.parametrize("case", CASES)
def test_render_matches_baseline(case):
    import imageio.v3 as iio

    path = baseline_path(case)
    assert path.is_file(), f"missing baseline {path.name}: run tests/render/baselines/materials.py and review it"
    expected = iio.imread(path)[..., :3].astype(int)
    image = render_case(case).astype(int)
    assert image.shape == expected.shape, (image.shape, expected.shape)
    diff = np.abs(image - expected)
    off = np.mean(diff.max(axis=2) > BASELINE_OFF_LEVELS)
    assert diff.mean() <= BASELINE_MEAN_TOL and off <= BASELINE_MAX_OFF_FRACTION, (diff.mean(), off)
