"""The channel layout of the baker's per-sample arrays (bake.channels)."""

import numpy as np
import pytest

from meshlab_vis.bake.channels import CHANNELS, ChannelLayout


@pytest.mark.parametrize("object_space", [False, True])
@pytest.mark.parametrize("ao", [False, True])
@pytest.mark.parametrize("light", [False, True])
def test_channels_tile_the_columns_in_order(object_space, ao, light):
    layout = ChannelLayout.for_bake(object_space=object_space, ao=ao, light=light)
    wanted = {"normal_ts", "height"} | {name for name, on in
                                         (("normal_os", object_space), ("ao", ao), ("light", light)) if on}
    assert set(layout.names) == wanted
    assert list(layout.names) == [name for name, _ in CHANNELS if name in wanted]
    # The slices cover 0 .. width - 1 once each, in column order, with each channel's width.
    columns = np.concatenate([np.arange(layout.width)[layout.slice(name)] for name in layout.names])
    np.testing.assert_array_equal(columns, np.arange(layout.width))
    assert layout.width == 4 + 3 * object_space + ao + light
    assert {name: layout.slice(name).stop - layout.slice(name).start for name in layout.names} == \
        {name: width for name, width in CHANNELS if name in wanted}


def test_full_layout_matches_the_documented_columns():
    layout = ChannelLayout.for_bake(object_space=True, ao=True, light=True)
    assert layout.slice("normal_ts") == slice(0, 3) and layout.column("height") == 3
    assert layout.slice("normal_os") == slice(4, 7) and layout.column("ao") == 7 and layout.column("light") == 8


def test_missing_channels_and_wide_columns_are_refused():
    layout = ChannelLayout.for_bake(object_space=False, ao=False, light=True)
    assert "ao" not in layout and "light" in layout
    assert layout.column("light") == 4
    with pytest.raises(KeyError, match="ao"):
        layout.slice("ao")
    with pytest.raises(ValueError, match="3 columns"):
        layout.column("normal_ts")
