"""Maps: the :class:`GeoMap` value type and the :class:`MapSource` plugin base.

Raster convention: ``land[row, col]`` is ``True`` on land; row 0 is the north edge and
column 0 the west edge. Pixel ``(r, c)`` covers longitudes
``[lon_min + c·res, lon_min + (c+1)·res)`` and latitudes
``(lat_max - (r+1)·res, lat_max - r·res]``. Continuous pixel coordinates put the centre of
pixel ``(r, c)`` at ``(r + 0.5, c + 0.5)``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness import cache
from harness.config import PluginConfig
from harness.errors import CacheError, ConfigError, MapError

log = logging.getLogger(__name__)

#: largest raster a map plugin builds unless its ``max_pixels`` parameter says otherwise
DEFAULT_MAX_PIXELS = 64_000_000


@dataclass(frozen=True, eq=False)
class GeoMap:
    """A boolean land raster over a lon/lat bounding box."""

    land: np.ndarray
    bbox: tuple[float, float, float, float]  # lon_min, lon_max, lat_min, lat_max
    resolution: float  # degrees per pixel
    name: str = ""

    def __post_init__(self) -> None:
        land = np.ascontiguousarray(self.land, dtype=bool)
        if land.ndim != 2 or land.size == 0:
            raise MapError(f"map {self.name!r}: land raster must be a non-empty 2-D array")
        object.__setattr__(self, "land", land)
        object.__setattr__(self, "bbox", tuple(float(v) for v in self.bbox))
        lon_min, lon_max, lat_min, lat_max = self.bbox
        if not (lon_max > lon_min and lat_max > lat_min):
            raise MapError(f"map {self.name!r}: bounding box {self.bbox} is empty or inverted")
        if not self.resolution > 0:
            raise MapError(f"map {self.name!r}: resolution must be > 0")

    @property
    def shape(self) -> tuple[int, int]:
        return self.land.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return self.land.shape[0]

    @property
    def width(self) -> int:
        return self.land.shape[1]

    @property
    def water_fraction(self) -> float:
        return float(1.0 - self.land.mean())

    @property
    def water(self) -> np.ndarray:
        return ~self.land

    # -- conversions (vectorised) ------------------------------------------------------
    def lonlat_to_pixel(self, lon: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
        """Continuous ``(row, col)`` of lon/lat (pixel centres at ``i + 0.5``)."""
        lon_min, _, _, lat_max = self.bbox
        row = (lat_max - np.asarray(lat, dtype=float)) / self.resolution
        col = (np.asarray(lon, dtype=float) - lon_min) / self.resolution
        return row, col

    def pixel_to_lonlat(self, row: Any, col: Any) -> tuple[np.ndarray, np.ndarray]:
        """Lon/lat of continuous pixel coordinates (inverse of :meth:`lonlat_to_pixel`)."""
        lon_min, _, _, lat_max = self.bbox
        lon = lon_min + np.asarray(col, dtype=float) * self.resolution
        lat = lat_max - np.asarray(row, dtype=float) * self.resolution
        return lon, lat

    def lonlat_to_index(self, lon: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
        """Integer ``(row, col)`` of the pixel containing lon/lat (may be outside the raster)."""
        row, col = self.lonlat_to_pixel(lon, lat)
        return np.floor(row).astype(np.int64), np.floor(col).astype(np.int64)

    def index_to_lonlat(self, row: Any, col: Any) -> tuple[np.ndarray, np.ndarray]:
        """Lon/lat of the centre of pixel ``(row, col)``."""
        return self.pixel_to_lonlat(np.asarray(row) + 0.5, np.asarray(col) + 0.5)

    def contains(self, lon: Any, lat: Any) -> np.ndarray:
        row, col = self.lonlat_to_index(lon, lat)
        return (row >= 0) & (row < self.height) & (col >= 0) & (col < self.width)

    def is_land(self, lon: Any, lat: Any) -> np.ndarray:
        """True on land and outside the map (the map edge counts as land)."""
        row, col = self.lonlat_to_index(lon, lat)
        inside = (row >= 0) & (row < self.height) & (col >= 0) & (col < self.width)
        out = np.ones(np.shape(row), dtype=bool)
        out[inside] = self.land[row[inside], col[inside]]
        return out

    def rot90(self, k: int = 1) -> GeoMap:
        """The raster rotated by ``k`` quarter turns counter-clockwise (as ``np.rot90``).

        The result keeps the resolution and is anchored at the same north-west corner.
        """
        land = np.rot90(self.land, k)
        lon_min, _, _, lat_max = self.bbox
        h, w = land.shape
        bbox = (lon_min, lon_min + w * self.resolution, lat_max - h * self.resolution, lat_max)
        return GeoMap(land.copy(), bbox, self.resolution, f"{self.name}@rot{k % 4 * 90}")

    def require_water(self) -> GeoMap:
        if not self.water.any():
            raise MapError(f"map {self.name!r} has no water in {self.bbox}; "
                           "choose a bounding box that contains sea, a lake or a river")
        return self


def check_bbox(bbox: Any, *, geographic: bool = True) -> tuple[float, float, float, float]:
    """Parse ``lon_min,lon_max,lat_min,lat_max`` (string or sequence) and validate it."""
    if isinstance(bbox, str):
        parts = [p for p in bbox.replace(" ", "").split(",") if p]
    else:
        parts = list(bbox)
    try:
        vals = tuple(float(v) for v in parts)
    except (TypeError, ValueError):
        raise ConfigError(f"bounding box {bbox!r} is not four numbers "
                          "lon_min,lon_max,lat_min,lat_max") from None
    if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
        raise ConfigError(f"bounding box {bbox!r} must be four finite numbers "
                          "lon_min,lon_max,lat_min,lat_max")
    lon_min, lon_max, lat_min, lat_max = vals
    if lon_min >= lon_max or lat_min >= lat_max:
        raise ConfigError(f"bounding box {vals} is inverted or empty: need lon_min < lon_max "
                          "and lat_min < lat_max")
    if geographic and not (-180 <= lon_min and lon_max <= 180 and -90 <= lat_min and lat_max <= 90):
        raise ConfigError(f"bounding box {vals} is out of range: longitudes in [-180, 180], "
                          "latitudes in [-90, 90]")
    return vals  # type: ignore[return-value]


def raster_shape(bbox: tuple[float, float, float, float], resolution: float,
                 max_pixels: int = DEFAULT_MAX_PIXELS) -> tuple[int, int]:
    """``(height, width)`` of a raster over ``bbox``; refuses resolution ≤ 0 or huge rasters."""
    try:
        resolution = float(resolution)
    except (TypeError, ValueError):
        raise ConfigError(f"resolution {resolution!r} is not a number") from None
    if not (resolution > 0 and math.isfinite(resolution)):
        raise ConfigError(f"resolution must be a positive number of degrees per pixel, got {resolution}")
    lon_min, lon_max, lat_min, lat_max = bbox
    width = max(1, round((lon_max - lon_min) / resolution))
    height = max(1, round((lat_max - lat_min) / resolution))
    if width * height > max_pixels:
        raise ConfigError(f"a {width} x {height} raster exceeds the limit of {max_pixels:,} pixels; "
                          "use a coarser resolution or a smaller bounding box")
    return height, width


class MapSource:
    """Base class of map plugins.

    Subclasses set ``name``, ``capabilities = {"env_kind": "nav" | "grid"}``, declare their
    parameters as a ``Config`` dataclass (:mod:`harness.config`: ``hp()`` fields,
    ``__post_init__`` checks), build it in ``__init__`` with
    ``configure(self, "map", args, params)`` and implement :meth:`build`.
    :meth:`load` adds the on-disk cache when :meth:`cache_key` returns a key.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    #: the parameters (none here); see :mod:`harness.config`
    Config: ClassVar[type] = PluginConfig

    def build(self) -> GeoMap:
        raise NotImplementedError

    def cache_key(self) -> dict[str, Any] | None:
        """What determines the raster (source, version, parameters); ``None``: no cache."""
        return None

    def components(self) -> list[tuple[str, dict[str, Any]]] | None:
        """A composite map's parts as ``(map name, parameters)`` (the ``mix`` map); ``None``
        for a map with a raster of its own (every other map)."""
        return None

    def load(self) -> GeoMap:
        """The map, from the cache when a valid entry exists, else built (and cached)."""
        key = self.cache_key()
        if key is None:
            return self.build().require_water()
        key = {"map": self.name, **key}
        path = cache.cache_dir("maps") / f"{self.name}-{cache.key_digest(key)}.npz"
        if path.exists():
            try:
                arrays, meta = cache.load_arrays(path, expect_meta=key)
                return GeoMap(arrays["land"].astype(bool), tuple(arrays["bbox"]),
                              float(arrays["resolution"]), self.name).require_water()
            except CacheError as exc:
                log.warning("rebuilding map cache: %s", exc)
        geomap = self.build().require_water()
        cache.save_arrays(path, meta=key, land=geomap.land, bbox=np.asarray(geomap.bbox),
                          resolution=np.asarray(geomap.resolution))
        return geomap


def map_components(name: str, params: dict[str, Any]) -> list[tuple[str, dict[str, Any]]] | None:
    """The parts of a composite map plugin (``mix``), or ``None`` for an ordinary map."""
    from harness.registry import get_registry

    reg = get_registry()
    if not reg.info("map", name).capabilities.get("composite"):
        return None
    return reg.create("map", name, **params).components()


def load_map(name: str, **params: Any) -> GeoMap:
    """Build (or load from cache) the map plugin ``name`` with ``params``."""
    from harness.registry import get_registry

    return get_registry().create("map", name, **params).load()
