"""Synthetic maps and independent reference checks for the planner / simplifier tests."""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import gaussian_filter

from harness.maps import GeoMap


def blob_map(seed: int = 0, shape: tuple[int, int] = (200, 300), land_fraction: float = 0.35,
             resolution: float = 0.001, sigma: float = 6.0) -> GeoMap:
    """A random map of smooth land blobs (bbox starting at lon 0, lat 0)."""
    rng = np.random.default_rng(seed)
    noise = gaussian_filter(rng.normal(size=shape), sigma)
    land = noise > np.quantile(noise, 1 - land_fraction)
    h, w = shape
    return GeoMap(land, (0.0, w * resolution, 0.0, h * resolution), resolution, f"blobs{seed}")


def water_points(geomap: GeoMap, n: int, seed: int = 0) -> np.ndarray:
    """``n`` random lon/lat points at the centres of water pixels."""
    rng = np.random.default_rng(seed)
    r, c = np.nonzero(geomap.water)
    i = rng.integers(0, r.size, n)
    lon, lat = geomap.index_to_lonlat(r[i], c[i])
    return np.column_stack([lon, lat])


def _point_box_d2(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return dx * dx + dy * dy


def _point_seg_d2(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    vx, vy = bx - ax, by - ay
    L = vx * vx + vy * vy
    t = 0.0 if L == 0 else min(1.0, max(0.0, ((px - ax) * vx + (py - ay) * vy) / L))
    qx, qy = ax + t * vx - px, ay + t * vy - py
    return qx * qx + qy * qy


def _segment_hits_box(ax, ay, bx, by, x0, y0, x1, y1) -> bool:
    """Liang–Barsky: does the closed segment meet the closed box?"""
    t0, t1 = 0.0, 1.0
    for p, q in ((-(bx - ax), ax - x0), (bx - ax, x1 - ax), (-(by - ay), ay - y0), (by - ay, y1 - ay)):
        if p == 0:
            if q < 0:
                return False
        else:
            t = q / p
            if p < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return False
    return True


def reference_segment_clear(land: np.ndarray, r0: float, c0: float, r1: float, c1: float,
                            tol: float = 1e-7) -> bool:
    """Slow independent reference: no land pixel square (or pixel outside the raster)
    lies within ``tol`` of the closed segment (continuous pixel coordinates)."""
    h, w = land.shape
    rlo, rhi = min(r0, r1), max(r0, r1)
    clo, chi = min(c0, c1), max(c0, c1)
    for r in range(math.floor(rlo) - 1, math.floor(rhi) + 2):
        for c in range(math.floor(clo) - 1, math.floor(chi) + 2):
            is_land = not (0 <= r < h and 0 <= c < w) or bool(land[r, c])
            if not is_land:
                continue
            if _segment_hits_box(c0, r0, c1, r1, c, r, c + 1, r + 1):
                return False
            d2 = min(_point_box_d2(c0, r0, c, r, c + 1, r + 1), _point_box_d2(c1, r1, c, r, c + 1, r + 1),
                     *(_point_seg_d2(x, y, c0, r0, c1, r1) for x in (c, c + 1) for y in (r, r + 1)))
            if d2 <= tol * tol:
                return False
    return True
