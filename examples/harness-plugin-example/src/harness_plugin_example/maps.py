"""``sydney-harbour``: another real harbour from the built-in GSHHG source.

Reusing :class:`harness_plugins.maps.gshhs.Gshhs` gives the shoreline data, the exact
rasteriser and the on-disk cache; the subclass only fixes the bounding box.
"""

from __future__ import annotations

from typing import Any, ClassVar

from harness.maps import DEFAULT_MAX_PIXELS
from harness_plugins.maps.gshhs import DEFAULT_RESOLUTION, Gshhs

#: Port Jackson from Parramatta River's mouth to the Heads (lon_min, lon_max, lat_min, lat_max)
SYDNEY_BBOX = (151.15, 151.31, -33.88, -33.78)


class SydneyHarbour(Gshhs):
    """Sydney Harbour (Port Jackson, lon 151.15..151.31, lat -33.88..-33.78), GSHHG."""

    name: ClassVar[str] = "sydney-harbour"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def __init__(self, resolution: float = DEFAULT_RESOLUTION,
                 max_pixels: int = DEFAULT_MAX_PIXELS):
        super().__init__(SYDNEY_BBOX, resolution, max_pixels)
