"""Path simplifiers: ``rdp`` (Ramer–Douglas–Peucker), ``lardp`` (the paper's Land-Attended
RDP, Algorithm 2) and ``none``.

Both RDP variants are iterative and vectorised: all open sub-paths of one level of the
recursion are handled together in numpy (no Python recursion, so a 100,000-point path
cannot hit the recursion limit). The output is the same as the recursive algorithm's.
Distances are planar, in degrees, from a point to the chord *segment* (equal to the
classic point-to-line distance except where the projection falls outside the chord,
e.g. on paths that double back).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure, hp
from harness.errors import ConfigError
from harness.maps import GeoMap
from harness.planning import Simplifier, land_raster, ragged_ranges, segments_clear_px


def _check_path(path: Any) -> np.ndarray:
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ConfigError(f"a path must be an (N, 2) array of lon/lat points, got shape {p.shape}")
    if not np.isfinite(p).all():
        raise ConfigError("a path must contain only finite coordinates")
    return p


def check_tolerance(tolerance: Any) -> float:
    """A simplification tolerance: a finite number of degrees >= 0."""
    try:
        tol = float(tolerance)
    except (TypeError, ValueError):
        raise ConfigError(f"tolerance must be a number of degrees, got {tolerance!r}") from None
    if not (tol >= 0 and math.isfinite(tol)):
        raise ConfigError(f"tolerance must be >= 0 degrees, got {tolerance!r}")
    return tol


@dataclass
class ToleranceConfig(PluginConfig):
    """``rdp``'s and ``lardp``'s parameter."""

    tolerance: float = hp(0.001, "degrees: a point closer than this to the chord of its "
                                 "sub-path is dropped (>= 0)")

    def __post_init__(self) -> None:
        self.tolerance = check_tolerance(self.tolerance)


#: below this many points a plain-Python loop beats numpy's per-call overhead (the
#: environment simplifies a ~10-point path for every plan)
SMALL_PATH = 48


def _rdp_small(path: np.ndarray, tolerance: float, geomap: GeoMap | None) -> np.ndarray:
    """The same algorithm with an explicit stack in plain Python, for short paths."""
    n = len(path)
    xs, ys = path[:, 0].tolist(), path[:, 1].tolist()
    keep = [False] * n
    keep[0] = keep[-1] = True
    if geomap is not None:
        pr, pc = geomap.lonlat_to_pixel(path[:, 0], path[:, 1])
        raster = land_raster(geomap)
    stack = [(0, n - 1)]
    while stack:
        s, e = stack.pop()
        if e - s <= 1:
            continue
        ax, ay = xs[s], ys[s]
        abx, aby = xs[e] - ax, ys[e] - ay
        ab2 = abx * abx + aby * aby
        dmax, imax = -1.0, s + 1
        for i in range(s + 1, e):
            apx, apy = xs[i] - ax, ys[i] - ay
            t = (apx * abx + apy * aby) / ab2 if ab2 > 0 else 0.0
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            d = float(np.hypot(apx - t * abx, apy - t * aby))
            if d > dmax:
                dmax, imax = d, i
        split = dmax > tolerance
        if not split and geomap is not None:
            split = not bool(segments_clear_px(raster, pr[s:s + 1], pc[s:s + 1],
                                                pr[e:e + 1], pc[e:e + 1])[0])
        if split:
            keep[imax] = True
            stack.append((imax, e))
            stack.append((s, imax))
    return np.flatnonzero(keep)


def rdp_indices(path: np.ndarray, tolerance: float, geomap: GeoMap | None = None) -> np.ndarray:
    """Indices kept by RDP with ``tolerance`` (degrees); with ``geomap``, LARDP: a sub-path
    is also split when the chord between its ends does not stay in water."""
    n = len(path)
    if n <= 2:
        return np.arange(n)
    if n <= SMALL_PATH:
        return _rdp_small(path, tolerance, geomap)
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    if geomap is not None:
        pr, pc = geomap.lonlat_to_pixel(path[:, 0], path[:, 1])
    s = np.array([0], dtype=np.int64)
    e = np.array([n - 1], dtype=np.int64)
    while s.size:
        inner = e - s > 1
        s, e = s[inner], e[inner]
        if not s.size:
            break
        counts = e - s - 1
        owner, off = ragged_ranges(counts)
        idx = s[owner] + 1 + off
        a, b = path[s], path[e]
        ab = b - a
        ab2 = (ab * ab).sum(axis=1)
        ap = path[idx] - a[owner]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ab2[owner] > 0, (ap * ab[owner]).sum(axis=1) / ab2[owner], 0.0)
        t = np.clip(t, 0.0, 1.0)
        diff = ap - t[:, None] * ab[owner]
        d = np.hypot(diff[:, 0], diff[:, 1])
        first = np.cumsum(counts) - counts
        dmax = np.maximum.reduceat(d, first)
        pos = np.where(d == dmax[owner], np.arange(d.size), d.size)
        imax = idx[np.minimum.reduceat(pos, first)]
        split = dmax > tolerance
        if geomap is not None and not split.all():
            rest = np.flatnonzero(~split)
            clear = segments_clear_px(land_raster(geomap), pr[s[rest]], pc[s[rest]],
                                       pr[e[rest]], pc[e[rest]])
            split[rest[~clear]] = True
        s, e, imax = s[split], e[split], imax[split]
        keep[imax] = True
        s, e = np.concatenate([s, imax]), np.concatenate([imax, e])
    return np.flatnonzero(keep)


class RdpSimplifier(Simplifier):
    """Ramer–Douglas–Peucker: keep the points further than ``tolerance`` degrees (0.001)."""

    name: ClassVar[str] = "rdp"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": False}
    Config: ClassVar[type] = ToleranceConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "simplifier", args, params)
        self.tolerance = self.config.tolerance

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        return rdp_indices(_check_path(path), self.tolerance)


class LardpSimplifier(Simplifier):
    """Land-Attended RDP (paper, Algorithm 2): RDP that also keeps a point where a chord crosses land.

    A sub-path is split at its furthest point when that point is further than ``tolerance``
    degrees (default 0.001) from the chord *or* the chord between the sub-path's ends does
    not stay in water (:func:`harness.planning.segments_in_water`). So for a path whose
    segments stay in water, every output segment stays in water. Needs the map.
    """

    name: ClassVar[str] = "lardp"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": True}
    Config: ClassVar[type] = ToleranceConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "simplifier", args, params)
        self.tolerance = self.config.tolerance

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        if geomap is None:
            raise ConfigError("the lardp simplifier needs the map: call simplify(path, geomap)")
        return rdp_indices(_check_path(path), self.tolerance, geomap)


class NoSimplifier(Simplifier):
    """Keep every point of the planned path (no simplification)."""

    name: ClassVar[str] = "none"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": False}
    Config: ClassVar[type] = PluginConfig

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        return np.arange(len(_check_path(path)))
