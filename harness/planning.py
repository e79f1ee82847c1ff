"""Path-planning protocol: path planners, simplifiers and the intermediate-goal rule.

Coordinates are lon/lat degrees; paths are ``(N, 2)`` float arrays of ``[lon, lat]``.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig
from harness.maps import GeoMap


@dataclass(frozen=True)
class PlanResult:
    """The outcome of a path query. ``reachable=False`` is an ordinary result, not an error:
    callers (environments, the CLI) decide what to do, with ``reason`` saying why."""

    path: np.ndarray  # (N, 2) lon/lat, first = start, last = goal; empty when unreachable
    reachable: bool
    reason: str = ""
    length_deg: float = float("nan")
    meta: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def unreachable(cls, reason: str) -> PlanResult:
        return cls(np.zeros((0, 2)), False, reason)


class PathPlanner:
    """Base class of path-planner plugins.

    ``__init__`` takes the planner's parameters (keywords), declared as a ``Config``
    dataclass (:mod:`harness.config`). :meth:`prepare` builds what the planner needs for one
    map (graph, tables; may use the disk cache) and is called once per map; :meth:`plan`
    answers one query and must be cheap.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {}
    #: the parameters (none here); see :mod:`harness.config`
    Config: ClassVar[type] = PluginConfig

    def prepare(self, geomap: GeoMap) -> PathPlanner:
        raise NotImplementedError

    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> PlanResult:
        raise NotImplementedError


class Simplifier:
    """Base class of path-simplifier plugins: keep a subsequence of a path. Parameters: a
    ``Config`` dataclass, as for planners (:mod:`harness.config`)."""

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {}
    #: the parameters (none here); see :mod:`harness.config`
    Config: ClassVar[type] = PluginConfig

    def simplify(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        """Return the kept points (a subsequence of ``path``, same first and last)."""
        return path[self.keep_indices(path, geomap)]

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        raise NotImplementedError


# -- segment-in-water checks (shared by planners, simplifiers and environments) ------------
#
# A segment is "in water" when no land pixel (and no pixel outside the map) touches the
# closed segment on the raster. The check is exact, not sampled: it visits every pixel
# the segment passes through, and where the segment crosses a pixel edge or corner exactly
# it takes the pixels on both sides. So a segment can never slip between two diagonally
# adjacent land pixels (a rasterised thin coastline is only 8-connected).

_EPS = 1e-9
#: segments with more pixel-edge crossings than this go to the vectorised checker
_SCALAR_MAX_CROSSINGS = 48


class LandRaster:
    """A map's land raster as bytes for fast scalar look-ups (one per :class:`GeoMap`)."""

    __slots__ = ("land", "buf", "h", "w", "lon_min", "lat_max", "res", "sat", "sat_mv",
                 "__weakref__")

    def __init__(self, geomap: GeoMap) -> None:
        self.land = geomap.land
        self.buf = geomap.land.tobytes()
        self.h, self.w = geomap.shape
        self.lon_min, _, _, self.lat_max = geomap.bbox
        self.res = geomap.resolution
        # summed-area table of land: the land count of any pixel box in O(1)
        sat = np.zeros((self.h + 1, self.w + 1), dtype=np.int32)
        np.cumsum(np.cumsum(geomap.land, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
        self.sat = sat
        self.sat_mv = memoryview(sat.reshape(-1))

    def box_free(self, r0: float, c0: float, r1: float, c1: float) -> bool:
        """True when the pixel box around a segment (with the edge tolerance) is inside
        the map and holds no land: then the segment is surely clear."""
        rlo, rhi = (r0, r1) if r0 <= r1 else (r1, r0)
        clo, chi = (c0, c1) if c0 <= c1 else (c1, c0)
        a, b = math.floor(rlo - _EPS), math.floor(rhi + _EPS) + 1
        c, d = math.floor(clo - _EPS), math.floor(chi + _EPS) + 1
        if a < 0 or c < 0 or b > self.h or d > self.w:
            return False
        sat, w1 = self.sat_mv, self.w + 1
        return sat[b * w1 + d] - sat[a * w1 + d] - sat[b * w1 + c] + sat[a * w1 + c] == 0

    def pixel(self, lon: float, lat: float) -> tuple[float, float]:
        return (self.lat_max - lat) / self.res, (lon - self.lon_min) / self.res

    def point_clear(self, r: float, c: float) -> bool:
        """Whether every pixel touching the point (continuous pixel coordinates) is water."""
        h, w, buf = self.h, self.w, self.buf
        rk = round(r)
        rows = (rk - 1, rk) if abs(r - rk) <= _EPS else (math.floor(r),)
        ck = round(c)
        cols = (ck - 1, ck) if abs(c - ck) <= _EPS else (math.floor(c),)
        for ri in rows:
            if ri < 0 or ri >= h:
                return False
            for ci in cols:
                if ci < 0 or ci >= w or buf[ri * w + ci]:
                    return False
        return True

    def segment_clear(self, r0: float, c0: float, r1: float, c1: float) -> bool:
        """Pure-Python exact check of one segment (continuous pixel coordinates); fast for
        the short segments of path queries, same answer as :func:`segments_clear_px`."""
        if self.box_free(r0, c0, r1, c1):
            return True
        if not (self.point_clear(r0, c0) and self.point_clear(r1, c1)):
            return False
        h, w, buf = self.h, self.w, self.buf
        floor, eps = math.floor, _EPS
        dr, dc = r1 - r0, c1 - c0
        lo, hi = (c0, c1) if c0 <= c1 else (c1, c0)
        for k in range(floor(lo) + 1, math.ceil(hi)):  # column lines c = k
            if k < 1 or k >= w:
                return False
            r = r0 + (k - c0) / dc * dr
            rk = round(r)
            if abs(r - rk) <= eps:
                if rk < 1 or rk >= h:
                    return False
                b = (rk - 1) * w + k
                if buf[b - 1] or buf[b] or buf[b + w - 1] or buf[b + w]:
                    return False
            else:
                ri = floor(r)
                if ri < 0 or ri >= h:
                    return False
                b = ri * w + k
                if buf[b - 1] or buf[b]:
                    return False
        lo, hi = (r0, r1) if r0 <= r1 else (r1, r0)
        for k in range(floor(lo) + 1, math.ceil(hi)):  # row lines r = k
            if k < 1 or k >= h:
                return False
            c = c0 + (k - r0) / dr * dc
            ck = round(c)
            if abs(c - ck) <= eps:
                if ck < 1 or ck >= w:
                    return False
                b = (k - 1) * w + ck
                if buf[b - 1] or buf[b] or buf[b + w - 1] or buf[b + w]:
                    return False
            else:
                ci = floor(c)
                if ci < 0 or ci >= w:
                    return False
                b = k * w + ci
                if buf[b - w] or buf[b]:
                    return False
        return True


_RASTERS: weakref.WeakKeyDictionary[GeoMap, LandRaster] = weakref.WeakKeyDictionary()


def land_raster(geomap: GeoMap) -> LandRaster:
    """The (cached) :class:`LandRaster` of ``geomap``: exact point and segment-in-water tests in
    pixel coordinates, for planners and simplifiers (built-in or third-party)."""
    r = _RASTERS.get(geomap)
    if r is None:
        r = _RASTERS[geomap] = LandRaster(geomap)
    return r


def segments_clear_px(raster: LandRaster, r0: Any, c0: Any, r1: Any, c1: Any,
                       chunk_points: int = 2_000_000) -> np.ndarray:
    """Vectorised exact check of many segments (continuous pixel coordinates); same answer
    as :meth:`LandRaster.segment_clear`. Segments whose pixel box holds no land pass at once."""
    r0, c0, r1, c1 = (np.asarray(a, dtype=float).ravel() for a in (r0, c0, r1, c1))
    n = r0.size
    if not (np.isfinite(r0).all() and np.isfinite(c0).all() and np.isfinite(r1).all()
            and np.isfinite(c1).all()):
        raise ValueError("segment coordinates must be finite")
    h, w = raster.h, raster.w
    out = np.ones(n, dtype=bool)
    if n == 0:
        return out
    a = np.floor(np.minimum(r0, r1) - _EPS).astype(np.int64)
    b = np.floor(np.maximum(r0, r1) + _EPS).astype(np.int64) + 1
    c = np.floor(np.minimum(c0, c1) - _EPS).astype(np.int64)
    d = np.floor(np.maximum(c0, c1) + _EPS).astype(np.int64) + 1
    inside = (a >= 0) & (c >= 0) & (b <= h) & (d <= w)
    free = np.zeros(n, dtype=bool)
    sat = raster.sat
    ai, bi, ci, di = a[inside], b[inside], c[inside], d[inside]
    free[inside] = (sat[bi, di] - sat[ai, di] - sat[bi, ci] + sat[ai, ci]) == 0
    todo = np.flatnonzero(~free)
    if not todo.size:
        return out
    r0, c0, r1, c1 = r0[todo], c0[todo], r1[todo], c1[todo]
    ncol = np.maximum(np.ceil(np.maximum(c0, c1)) - np.floor(np.minimum(c0, c1)) - 1, 0)
    nrow = np.maximum(np.ceil(np.maximum(r0, r1)) - np.floor(np.minimum(r0, r1)) - 1, 0)
    per = (ncol + nrow + 2).astype(np.int64)
    ends = np.cumsum(per)  # chunk by the number of evaluation points: bounded memory
    res = np.ones(todo.size, dtype=bool)
    start = 0
    while start < todo.size:
        base = ends[start - 1] if start else 0
        stop = max(int(np.searchsorted(ends, base + chunk_points, side="right")), start + 1)
        sl = slice(start, stop)
        res[sl] = segments_clear_chunk(raster.land, h, w, r0[sl], c0[sl], r1[sl], c1[sl],
                                        ncol[sl].astype(np.int64), nrow[sl].astype(np.int64))
        start = stop
    out[todo] = res
    return out


def ragged_ranges(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner, 0..count-1) for a ragged list given per-item counts."""
    owner = np.repeat(np.arange(counts.size), counts)
    offs = np.cumsum(counts) - counts
    return owner, np.arange(owner.size) - offs[owner]


def segments_clear_chunk(land, h, w, r0, c0, r1, c1, ncol, nrow) -> np.ndarray:
    """The kernel of :func:`segments_clear_px` on a bool ``land`` array (``h`` x ``w``) for
    segments that cross ``ncol`` column and ``nrow`` row lines each (callers with their own
    rasters, e.g. moving vessels, use it directly)."""
    dr, dc = r1 - r0, c1 - c0
    n = r0.size
    # column-line crossings
    oc, kc = ragged_ranges(ncol)
    kcol = np.floor(np.minimum(c0, c1))[oc] + 1 + kc
    with np.errstate(divide="ignore", invalid="ignore"):
        rc = r0[oc] + (kcol - c0[oc]) / dc[oc] * dr[oc]
    orow, kr = ragged_ranges(nrow)
    krow = np.floor(np.minimum(r0, r1))[orow] + 1 + kr
    with np.errstate(divide="ignore", invalid="ignore"):
        cr = c0[orow] + (krow - r0[orow]) / dr[orow] * dc[orow]
    idx = np.arange(n)
    owner = np.concatenate([idx, idx, oc, orow])
    rr = np.concatenate([r0, r1, rc, krow])
    cc = np.concatenate([c0, c1, kcol, cr])
    rk, ck = np.round(rr), np.round(cc)
    r_on = np.abs(rr - rk) <= _EPS
    c_on = np.abs(cc - ck) <= _EPS
    r_lo = np.where(r_on, rk - 1, np.floor(rr)).astype(np.int64)
    r_hi = np.where(r_on, rk, r_lo).astype(np.int64)
    c_lo = np.where(c_on, ck - 1, np.floor(cc)).astype(np.int64)
    c_hi = np.where(c_on, ck, c_lo).astype(np.int64)
    bad = np.zeros(owner.size, dtype=bool)
    for ri in (r_lo, r_hi):
        for ci in (c_lo, c_hi):
            inside = (ri >= 0) & (ri < h) & (ci >= 0) & (ci < w)
            hit = ~inside
            hit[inside] = land[ri[inside], ci[inside]]
            bad |= hit
    return np.bincount(owner[bad], minlength=n) == 0


def segments_in_water(geomap: GeoMap, starts: Any, ends: Any) -> np.ndarray:
    """For ``(N, 2)`` lon/lat arrays of segment ends, whether each straight segment stays
    in water on the raster (exact pixel traversal; the map edge counts as land)."""
    a = np.asarray(starts, dtype=float).reshape(-1, 2)
    b = np.asarray(ends, dtype=float).reshape(-1, 2)
    if a.shape != b.shape:
        raise ValueError(f"starts {a.shape} and ends {b.shape} differ in shape")
    r0, c0 = geomap.lonlat_to_pixel(a[:, 0], a[:, 1])
    r1, c1 = geomap.lonlat_to_pixel(b[:, 0], b[:, 1])
    return segments_clear_px(land_raster(geomap), r0, c0, r1, c1)


def segment_in_water(geomap: GeoMap, start: Any, end: Any) -> bool:
    """Whether the straight segment ``start -> end`` (lon/lat) stays in water."""
    (lon0, lat0), (lon1, lat1) = start, end
    r0, c0 = geomap.lonlat_to_pixel(lon0, lat0)
    r1, c1 = geomap.lonlat_to_pixel(lon1, lat1)
    r0, c0, r1, c1 = float(r0), float(c0), float(r1), float(c1)
    if not all(map(math.isfinite, (r0, c0, r1, c1))):
        raise ValueError("segment coordinates must be finite")
    if abs(r1 - r0) + abs(c1 - c0) <= _SCALAR_MAX_CROSSINGS:
        return land_raster(geomap).segment_clear(r0, c0, r1, c1)
    return bool(segments_clear_px(land_raster(geomap), r0, c0, r1, c1)[0])


def path_in_water(geomap: GeoMap, path: Any) -> bool:
    """Whether every segment of a lon/lat path stays in water (a single point: its pixel)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return False
    if len(p) == 1:
        return not bool(geomap.is_land(p[0, 0], p[0, 1]))
    return bool(segments_in_water(geomap, p[:-1], p[1:]).all())


def land_distance_px(geomap: GeoMap) -> np.ndarray:
    """Per pixel, the Euclidean distance (pixels) from the pixel centre to the nearest land
    pixel's centre (0 on land); the map edge does not count as land."""
    import cv2

    water = geomap.water.astype(np.uint8)
    if water.all():
        return np.full(geomap.shape, np.inf, dtype=np.float32)
    return cv2.distanceTransform(water, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def path_clearance_deg(geomap: GeoMap, path: Any, step_px: float = 0.5,
                       distance_px: np.ndarray | None = None) -> float:
    """Minimum clearance to land (degrees) along a lon/lat path, sampled every ``step_px``
    pixels along its segments (points outside the map are skipped)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return float("nan")
    dist = land_distance_px(geomap) if distance_px is None else distance_px
    r, c = geomap.lonlat_to_pixel(p[:, 0], p[:, 1])
    rs, cs = [r[:1]], [c[:1]]
    for i in range(len(p) - 1):
        n = max(1, math.ceil(math.hypot(r[i + 1] - r[i], c[i + 1] - c[i]) / step_px))
        t = np.arange(1, n + 1) / n
        rs.append(r[i] + t * (r[i + 1] - r[i]))
        cs.append(c[i] + t * (c[i + 1] - c[i]))
    ri = np.floor(np.concatenate(rs)).astype(np.int64)
    ci = np.floor(np.concatenate(cs)).astype(np.int64)
    ok = (ri >= 0) & (ri < geomap.height) & (ci >= 0) & (ci < geomap.width)
    if not ok.any():
        return float("nan")
    return float(dist[ri[ok], ci[ok]].min() * geomap.resolution)


# -- intermediate goals (the paper's rule) ------------------------------------------------

#: the original environment's box: 24 px of its 51 x 51 view around the agent
VIEW_HALF_BOX_PX = 24


def view_half_box_deg(resolution: float, pixels: int = VIEW_HALF_BOX_PX) -> float:
    """Half-width (degrees) of the intermediate-goal box: ``pixels * resolution``."""
    return float(pixels) * float(resolution)


@dataclass(frozen=True)
class IntermediateGoal:
    """The goal of one episode.

    ``index`` is the position in ``remaining_points`` of the path point chosen as the goal,
    or ``-1`` when no point is in the box and the goal is where the line to
    ``remaining_points[0]`` leaves it. Once the agent reaches the goal, the caller drops
    ``remaining_points[:index + 1]`` (:attr:`n_reached` points; none in the ``-1`` case).
    """

    point: np.ndarray  # (2,) lon/lat
    index: int
    inside: bool  # True: a path point inside the box; False: the box crossing
    final: bool = False  # the chosen point is the last remaining point (the plan's goal)

    @property
    def n_reached(self) -> int:
        """How many leading points of ``remaining_points`` are passed once it is reached."""
        return self.index + 1


def intermediate_goal(position: Any, remaining_points: Any, half_box_deg: float, *,
                      contiguous: bool = False) -> IntermediateGoal:
    """The paper's intermediate-goal rule.

    Among ``remaining_points`` (``(N, 2)`` lon/lat, the simplified path's points not yet
    reached, in path order), take the one furthest along the path inside the square box of
    half-width ``half_box_deg`` around ``position`` (``|dlon| <= h and |dlat| <= h``). If none
    is inside, the goal is the point where the straight line from ``position`` towards
    ``remaining_points[0]`` leaves the box. ``contiguous=True`` only considers the leading run
    of points inside the box (a path that leaves the box and comes back is not cut short).
    Use :func:`view_half_box_deg` for the original's 24 px box.
    """
    pos = np.asarray(position, dtype=float).reshape(2)
    pts = np.asarray(remaining_points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        raise ValueError("intermediate_goal: no remaining path points")
    h = float(half_box_deg)
    if not h > 0:
        raise ValueError(f"intermediate_goal: half_box_deg must be > 0, got {half_box_deg}")
    d = pts - pos
    inside = np.abs(d).max(axis=1) <= h
    if contiguous and not inside.all():
        inside[int(np.argmin(inside)):] = False  # keep only the leading run
    if inside.any():
        idx = int(np.flatnonzero(inside)[-1])
        return IntermediateGoal(pts[idx].copy(), idx, True, idx == len(pts) - 1)
    step = d[0] * (h / np.abs(d[0]).max())
    return IntermediateGoal(pos + step, -1, False, False)
