"""``sydney-harbour``: another real harbour from the built-in GSHHG source.

Reusing :class:`harness_plugins.maps.gshhs.FixedBoxMap` gives the shoreline data, the exact
rasteriser, the on-disk cache and the parameters (``resolution``, ``max_pixels``: its
``Config``, see :mod:`harness.config`); the subclass only fixes the bounding box.
"""

from __future__ import annotations

from typing import Any, ClassVar

from harness_plugins.maps.gshhs import FixedBoxMap

#: Port Jackson from Parramatta River's mouth to the Heads (lon_min, lon_max, lat_min, lat_max)
SYDNEY_BBOX = (151.15, 151.31, -33.88, -33.78)


class SydneyHarbour(FixedBoxMap):
    """Sydney Harbour (Port Jackson, lon 151.15..151.31, lat -33.88..-33.78), GSHHG."""

    name: ClassVar[str] = "sydney-harbour"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    default_bbox = SYDNEY_BBOX
