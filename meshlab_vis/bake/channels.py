"""Where each baked quantity lives in the baker's per-sample and per-texel arrays.

The baker keeps every quantity of a sample in one row of a (k, width) float32 array, so
that texel means and the gutter fill run once over all maps. :class:`ChannelLayout`
names those columns; code asks it for a channel's columns instead of counting offsets.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Every channel the baker can produce, in column order, with its width.
CHANNELS = (("normal_ts", 3), ("height", 1), ("normal_os", 3), ("ao", 1), ("light", 1), ("basecolor", 4))
#: Channels always baked (the others only on request).
REQUIRED = ("normal_ts", "height")


@dataclass(frozen=True)
class ChannelLayout:
    """Named channels of (k, width) arrays, in column order.

    names : the channels present, in the order of :data:`CHANNELS`; widths : their
    column counts. ``normal_ts`` (3): tangent-space normal; ``height`` (1): signed
    distance along N (model units); ``normal_os`` (3): object-space normal; ``ao`` (1):
    ambient occlusion; ``light`` (1): direct irradiance factor; ``basecolor`` (4): the
    high surface's colour, linear RGBA (``bake.colour``).
    """

    names: tuple[str, ...]
    widths: tuple[int, ...]

    @classmethod
    def for_bake(cls, *, object_space: bool, ao: bool, light: bool, basecolor: bool = False) -> ChannelLayout:
        """The layout of a bake: the required channels, then those asked for."""
        wanted = {"normal_os": object_space, "ao": ao, "light": light, "basecolor": basecolor}
        chosen = [(name, width) for name, width in CHANNELS if name in REQUIRED or wanted[name]]
        return cls(tuple(name for name, _ in chosen), tuple(width for _, width in chosen))

    @property
    def width(self) -> int:
        """Columns in all."""
        return sum(self.widths)

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def slice(self, name: str) -> slice:
        """The columns of channel ``name``; KeyError if it is not in the layout."""
        if name not in self.names:
            raise KeyError(f"no channel {name!r} in {self.names}")
        at = self.names.index(name)
        start = sum(self.widths[:at])
        return slice(start, start + self.widths[at])

    def column(self, name: str) -> int:
        """The column of one-column channel ``name``."""
        columns = self.slice(name)
        if columns.stop - columns.start != 1:
            raise ValueError(f"channel {name!r} has {columns.stop - columns.start} columns")
        return columns.start
