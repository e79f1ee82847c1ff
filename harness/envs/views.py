"""Local views: padded map rasters, disc stamps and the batched view cutter.

A *view raster* is a ``uint8`` copy of a land raster padded on every side by ``pad``
pixels of land, so that a ``size x size`` window centred on any pixel within ``pad -
size // 2`` pixels of the map is a plain slice (no bounds checks, no per-pixel loops).
Padded pixel ``(r, c)`` is map pixel ``(r - pad, c - pad)``.

Pixel values of the single-channel VesselNav view are the original environment's 0, 0.5,
0.3 and 1.0 scaled to ``uint8``: water 0, land (and outside the map) 128, obstacle 77,
goal 255.
"""

from __future__ import annotations

import functools
import math
import operator
from collections.abc import Mapping
from typing import Any

import numpy as np

from harness.maps import GeoMap

#: view pixel values (single-channel view)
WATER: int = 0
LAND: int = 128  # land and everything outside the map
OBSTACLE: int = 77
GOAL: int = 255
#: grid-world cell values (GridWorld-v0 observations; rendering draws them)
GRID_FREE: int = 0
GRID_WALL: int = 128
GRID_AGENT: int = 192
GRID_TARGET: int = 255

#: default view side (pixels) and half side
VIEW_SIZE = 51


def pad_raster(land: np.ndarray, pad: int, *, land_value: int = LAND,
               water_value: int = WATER) -> np.ndarray:
    """``uint8`` raster of ``land`` (bool) padded by ``pad`` pixels of land on each side."""
    land = np.asarray(land, dtype=bool)
    out = np.full((land.shape[0] + 2 * pad, land.shape[1] + 2 * pad), land_value, dtype=np.uint8)
    out[pad:pad + land.shape[0], pad:pad + land.shape[1]] = np.where(land, land_value, water_value)
    return out


def disc_pixels_many(rows: Any, cols: Any, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixels whose square overlaps the open disc of ``radius`` (pixels) around each centre.

    Centres are continuous pixel coordinates. Returns ``(rows, cols, owner)`` (``owner[i]``:
    index of the centre that pixel ``i`` belongs to). The rule is symmetric under quarter
    turns, so a rotated map gives rotated stamps; a disc smaller than a pixel still covers
    the pixel holding its centre.
    """
    ys = np.asarray(rows, dtype=float).reshape(-1)
    xs = np.asarray(cols, dtype=float).reshape(-1)
    k = max(math.ceil(radius), 1)
    off = np.arange(-k, k + 1, dtype=float)
    fy, fx = np.floor(ys), np.floor(xs)
    # distance from the centre to the nearest point of the pixel at offset o:
    # max(0, o - f, f - o - 1) with f the centre's fraction inside its own pixel
    f = (ys - fy)[:, None]
    dy = np.maximum(np.maximum(off - f, f - off - 1.0), 0.0)
    f = (xs - fx)[:, None]
    dx = np.maximum(np.maximum(off - f, f - off - 1.0), 0.0)
    inside = (dy * dy)[:, :, None] + (dx * dx)[:, None, :] < radius * radius
    inside[:, k, k] = True
    owner, i, j = np.nonzero(inside)
    return ((fy[owner] + off[i]).astype(np.intp), (fx[owner] + off[j]).astype(np.intp), owner)


def disc_pixels(row: float, col: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`disc_pixels_many` for one centre: ``(rows, cols)``."""
    r, c, _ = disc_pixels_many([row], [col], radius)
    return r, c


#: sub-pixel bins of :func:`disc_stamp` (odd, so a centre at a pixel centre is a bin centre)
STAMP_BINS = 255


@functools.lru_cache(maxsize=65536)
def _stamp(radius: float, qy: int, qx: int) -> tuple[np.ndarray, np.ndarray]:
    y = (qy + 0.5) / STAMP_BINS
    x = (qx + 0.5) / STAMP_BINS
    r, c, _ = disc_pixels_many([y], [x], radius)
    return r, c


def disc_stamp(row: float, col: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`disc_pixels` with the centre snapped to the middle of one of
    ``STAMP_BINS x STAMP_BINS`` sub-pixel bins (at most 1/510 px off; the snap is symmetric
    under quarter turns), from a cache: cheap enough to call per episode."""
    r0, c0 = math.floor(row), math.floor(col)
    qy = min(int((row - r0) * STAMP_BINS), STAMP_BINS - 1)
    qx = min(int((col - c0) * STAMP_BINS), STAMP_BINS - 1)
    dr, dc = _stamp(float(radius), qy, qx)
    return dr + r0, dc + c0


@functools.lru_cache(maxsize=65536)
def _stamp_flat(radius: float, qy: int, qx: int, width: int) -> np.ndarray:
    dr, dc = _stamp(radius, qy, qx)
    return dr * width + dc


def disc_stamp_flat(row: float, col: float, radius: float, width: int) -> np.ndarray:
    """:func:`disc_stamp` as flat indices into a raster of ``width`` columns (the disc must
    lie inside the raster)."""
    r0, c0 = math.floor(row), math.floor(col)
    qy = min(int((row - r0) * STAMP_BINS), STAMP_BINS - 1)
    qx = min(int((col - c0) * STAMP_BINS), STAMP_BINS - 1)
    return _stamp_flat(float(radius), qy, qx, width) + (r0 * width + c0)


def window_view(raster: np.ndarray, size: int = VIEW_SIZE) -> np.ndarray:
    """Read-only ``(H - size + 1, W - size + 1, size, size)`` window view of ``raster``."""
    return np.lib.stride_tricks.sliding_window_view(raster, (size, size))


def local_views(raster: np.ndarray, rows: Any, cols: Any, size: int = VIEW_SIZE,
                *, windows: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """``N`` views centred on padded pixels ``(rows[i], cols[i])`` in one call.

    Returns an ``(N, size, size)`` array (a copy). ``windows`` is :func:`window_view` of
    ``raster`` (pass it to save the few microseconds of building it each call).
    Centres must lie at least ``size // 2`` pixels inside ``raster`` (pad the raster).
    """
    half = size // 2
    rows = np.asarray(rows, dtype=np.intp) - half
    cols = np.asarray(cols, dtype=np.intp) - half
    if windows is None:
        windows = window_view(raster, size)
    if rows.size and (rows.min() < 0 or cols.min() < 0 or rows.max() >= windows.shape[0]
                      or cols.max() >= windows.shape[1]):
        raise ValueError("a view centre is too close to the raster edge; pad the raster by "
                         f"at least {half} pixels")
    if out is None:
        return windows[rows, cols]
    out[...] = windows[rows, cols]
    return out


class ViewMaker:
    """Views of one map: the padded land raster and lon/lat -> padded pixel conversion.

    ``pad`` defaults to ``size // 2 + 1``; pass more when centres may lie outside the map
    (a vessel that has just sailed off the edge).
    """

    def __init__(self, geomap: GeoMap, size: int = VIEW_SIZE, pad: int | None = None):
        if size < 1 or size % 2 == 0:
            raise ValueError(f"view size must be a positive odd number, got {size}")
        self.geomap = geomap
        self.size = size
        self.half = size // 2
        self.pad = self.half + 1 if pad is None else int(pad)
        if self.pad < self.half:
            raise ValueError(f"pad {self.pad} is smaller than the view's half side {self.half}")
        self.raster = pad_raster(geomap.land, self.pad)
        self.windows = window_view(self.raster, size)
        lon_min, _, _, lat_max = geomap.bbox
        self._lon_min, self._lat_max, self._res = lon_min, lat_max, geomap.resolution

    def pixel(self, lon: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
        """Integer padded-pixel ``(row, col)`` of lon/lat (vectorised)."""
        row = np.floor((self._lat_max - np.asarray(lat, dtype=float)) / self._res).astype(np.intp)
        col = np.floor((np.asarray(lon, dtype=float) - self._lon_min) / self._res).astype(np.intp)
        return row + self.pad, col + self.pad

    def views(self, lon: Any, lat: Any, raster: np.ndarray | None = None) -> np.ndarray:
        """``(N, size, size)`` views at lon/lat arrays (of ``raster``, default: land only)."""
        rows, cols = self.pixel(np.atleast_1d(lon), np.atleast_1d(lat))
        if raster is None:
            return local_views(self.raster, rows, cols, self.size, windows=self.windows)
        return local_views(raster, rows, cols, self.size)


def real_array(action: Any, what: str = "action") -> np.ndarray:
    """``action`` as a float64 array, or ValueError: complex numbers are refused (numpy would
    keep their real part and drop the rest silently), so are strings and other non-numbers."""
    try:
        arr = np.asarray(action)
        if arr.dtype.kind == "c":
            raise ValueError
        return np.asarray(arr, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"invalid {what} {action!r}: expected real numbers") from None


def reset_options(options: Any, keys: tuple[str, ...] = ()) -> dict[str, Any]:
    """``reset(options=...)`` as a new dict: ``None`` or a mapping with string keys (gymnasium's
    ``options: dict[str, Any] | None``); a ``"plan"`` entry must be a mapping too. A list or
    other value is a ValueError saying so, not an AttributeError deep in ``reset``."""
    if options is None:
        return {}
    if not isinstance(options, Mapping) or not all(isinstance(k, str) for k in options):
        raise ValueError(f"reset(options=...) must be None or a dict with string keys "
                         f"(e.g. {{'plan': {{...}}}}), got {type(options).__name__} {str(options)[:60]}")
    for key in ("plan", *keys):
        if key in options and not isinstance(options[key], Mapping):
            raise ValueError(f"reset(options={{'{key}': ...}}) must be a dict, got "
                             f"{type(options[key]).__name__}")
    return dict(options)


def discrete_action(action: Any, names: tuple[str, ...]) -> int:
    """``action`` as an index into ``names`` (the env's discrete actions), or ValueError
    saying what a ``Discrete(len(names))`` action space expects. Shared by the environments."""
    n = len(names)
    if isinstance(action, (bool, np.bool_)):
        raise ValueError(f"invalid action {action!r} for Discrete({n}): expected an integer")
    try:
        a = operator.index(action)
    except TypeError:
        raise ValueError(f"invalid action {action!r} for Discrete({n}): expected an integer "
                         f"0..{n - 1} ({', '.join(names)})") from None
    if not 0 <= a < n:
        raise ValueError(f"invalid action {a} for Discrete({n}): expected 0..{n - 1} "
                         f"({', '.join(names)})")
    return a

