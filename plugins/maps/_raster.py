"""Exact polygon rasterisation at pixel centres (shared by the map plugins).

A pixel is inside a polygon when its centre is (non-zero winding rule, with every ring
re-oriented to the sign it is given: +1 outer ring, -1 hole). Overlapping outer rings
are unioned and holes are cut out, whatever orientation the file stored. Fully
vectorised: each edge adds +-1 at the first pixel centre right of where it crosses a
pixel-centre row; a cumulative sum along the rows gives the winding number.

Why not ``cv2.fillPoly``: OpenCV also fills every pixel the outline touches (a polygon
exactly covering 10 x 10 pixels fills 11 x 11 even with sub-pixel ``shift``), i.e. land
grows by about half a pixel on every coast and lakes shrink; and its int32 fixed-point
input overflows for continent-sized polygons at fine resolutions.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np


def lonlat_to_xy(points: np.ndarray, bbox: Sequence[float], resolution: float) -> np.ndarray:
    """Lon/lat ``(N, 2)`` to continuous pixel ``(x, y)`` = ``(col, row)``; centres at ``i + 0.5``."""
    pts = np.asarray(points, dtype=np.float64)
    lon_min, _, _, lat_max = bbox
    return np.column_stack(((pts[:, 0] - lon_min) / resolution, (lat_max - pts[:, 1]) / resolution))


def signed_area(ring: np.ndarray) -> float:
    """Shoelace area of a ring of ``(x, y)`` points (closed or not)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def winding(rings: Iterable[tuple[np.ndarray, int]], shape: tuple[int, int]) -> np.ndarray:
    """Winding number (int32, ``shape``) at pixel centres of rings in pixel ``(x, y)`` coordinates.

    ``rings`` yields ``(xy, sign)``: each ring counts ``sign`` (+1 or -1) inside itself.
    """
    height, width = shape
    acc = np.zeros((height, width + 1), dtype=np.int32)
    pts, signs, lengths = [], [], []
    for ring, sign in rings:
        ring = np.asarray(ring, dtype=np.float64)
        if len(ring) >= 3:
            pts.append(ring[:, :2])
            signs.append(sign)
            lengths.append(len(ring))
    if not pts:
        return acc[:, :width]
    xy = np.concatenate(pts)
    n_pts = np.asarray(lengths)
    first = np.cumsum(n_pts) - n_pts
    # next point of each point within its ring (the last one closes the ring)
    nxt = np.arange(len(xy)) + 1
    nxt[first + n_pts - 1] = first
    x0, y0 = xy[:, 0], xy[:, 1]
    x1, y1 = x0[nxt], y0[nxt]
    area = 0.5 * np.add.reduceat(x0 * y1 - x1 * y0, first)
    # with dir = +1 for downward edges, a ring of positive shoelace area (y down) has winding -1
    orient = np.where(area > 0, -1, 1) * np.asarray(signs)
    orient[area == 0] = 0
    orient = np.repeat(orient, n_pts)
    ylo, yhi = np.minimum(y0, y1), np.maximum(y0, y1)
    # rows whose centre r + 0.5 lies in [ylo, yhi)
    r_first = np.maximum(np.ceil(ylo - 0.5), 0).astype(np.int64)
    r_end = np.minimum(np.ceil(yhi - 0.5), height).astype(np.int64)
    n = r_end - r_first
    keep = (n > 0) & (orient != 0)
    if not keep.any():
        return acc[:, :width]
    x0, y0, x1, y1 = x0[keep], y0[keep], x1[keep], y1[keep]
    r_first, n, orient = r_first[keep], n[keep], orient[keep]
    edge = np.repeat(np.arange(len(n)), n)
    starts = np.cumsum(n) - n
    rows = r_first[edge] + (np.arange(int(n.sum())) - starts[edge])
    t = (rows + 0.5 - y0[edge]) / (y1[edge] - y0[edge])
    xc = x0[edge] + t * (x1[edge] - x0[edge])
    # first pixel column whose centre c + 0.5 is strictly right of the crossing
    cols = np.clip(np.floor(xc - 0.5) + 1, 0, width).astype(np.int64)
    dirs = np.where(y1[edge] > y0[edge], orient[edge], -orient[edge]).astype(np.int32)
    np.add.at(acc, (rows, cols), dirs)
    np.cumsum(acc, axis=1, out=acc)
    return acc[:, :width]


def fill(rings: Iterable[tuple[np.ndarray, int]], shape: tuple[int, int]) -> np.ndarray:
    """Boolean mask of pixel centres with positive winding number (see :func:`winding`)."""
    return winding(rings, shape) > 0
