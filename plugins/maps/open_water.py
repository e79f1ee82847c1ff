"""``open-water``: a box of sea without land (encounter scenarios away from any coast).

The raster is all water; the env's padding around it (land, half a view wide) is the only
land, so a vessel that sails out of the box hits it. ``bbox`` defaults to a 0.08-degree
square south of Halifax's approach (open Atlantic), the area the built-in ``imazu``
scenarios use unless told otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure, hp
from harness.maps import DEFAULT_MAX_PIXELS, GeoMap, MapSource, check_bbox, raster_shape

#: the default box: open sea south of Halifax's approach (lon -63.54 .. -63.46, lat 44.26 .. 44.34)
DEFAULT_BBOX = (-63.54, -63.46, 44.26, 44.34)


@dataclass
class OpenWaterConfig(PluginConfig):
    """``open-water``'s parameters: the box and the raster."""

    bbox: Any = hp(list(DEFAULT_BBOX), "lon_min,lon_max,lat_min,lat_max of the sea box")
    resolution: float = hp(0.0002, "degrees per pixel (> 0; the GSHHG maps' default)")
    max_pixels: int = hp(DEFAULT_MAX_PIXELS, "largest raster, in pixels")

    def __post_init__(self) -> None:
        self.bbox = check_bbox(self.bbox)
        self.resolution = float(self.resolution)
        raster_shape(self.bbox, self.resolution, int(self.max_pixels))


class OpenWater(MapSource):
    """A box of open sea without land (for encounter scenarios such as imazu)."""

    name: ClassVar[str] = "open-water"
    #: land False: no land at all (the registry-wide map tests expect some otherwise)
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav", "land": False}
    Config: ClassVar[type] = OpenWaterConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "map", args, params)

    def build(self) -> GeoMap:
        c = self.config
        shape = raster_shape(c.bbox, c.resolution, int(c.max_pixels))
        return GeoMap(np.zeros(shape, bool), c.bbox, c.resolution, self.name)
