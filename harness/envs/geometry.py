"""Swept-segment collision geometry in continuous pixel coordinates ``(row, col)``.

Pixel ``(r, c)`` is the square ``[r, r + 1) x [c, c + 1)``. A move is the segment from
``p0`` to ``p1``; it *touches* every pixel its closed segment meets, including the two
side pixels when it passes exactly through a pixel corner (so a diagonal move cannot slip
between two diagonally adjacent land pixels).
"""

from __future__ import annotations

import math

import numpy as np

#: a coordinate this close to an integer lies on a pixel edge (same as harness.planning)
_EPS_PX = 1e-9
#: stretches shorter than this (in segment parameter t) are only their end points
_EPS_T = 1e-12


def _crossings(a0: float, a1: float) -> list[tuple[float, int]]:
    """``(t, k)`` for every integer ``k`` strictly between ``a0`` and ``a1``."""
    d = a1 - a0
    if d == 0.0:
        return []
    if d > 0:
        ks = range(math.floor(a0) + 1, math.ceil(a1))
    else:
        ks = range(math.ceil(a0) - 1, math.floor(a1), -1)
    return [((k - a0) / d, k) for k in ks]


def _touches(grid: np.ndarray, y: float, x: float) -> bool:
    """Whether any pixel touching the point ``(y, x)`` is true (1, 2 or 4 pixels: a point
    on a pixel edge touches both sides, a corner all four)."""
    ry, rx = round(y), round(x)
    rows = (ry - 1, ry) if abs(y - ry) <= _EPS_PX else (math.floor(y),)
    cols = (rx - 1, rx) if abs(x - rx) <= _EPS_PX else (math.floor(x),)
    for r in rows:
        for c in cols:
            if grid[r, c]:
                return True
    return False


def first_cell_hit(grid: np.ndarray, y0: float, x0: float, y1: float, x1: float) -> float | None:
    """Smallest ``t`` in ``[0, 1]`` at which the closed segment touches a true pixel of
    ``grid`` (exact traversal: every stretch between two pixel-edge crossings, and every
    crossing point with the pixels on both sides); ``None`` when it touches none. The
    segment must lie inside ``grid`` (pad it)."""
    if _touches(grid, y0, x0):
        return 0.0
    dy, dx = y1 - y0, x1 - x0
    ts = sorted([t for t, _ in _crossings(y0, y1)] + [t for t, _ in _crossings(x0, x1)])
    t_prev = 0.0
    for t in ts:
        if t - t_prev > _EPS_T:
            tm = 0.5 * (t_prev + t)
            if _touches(grid, y0 + tm * dy, x0 + tm * dx):
                return t_prev
        if _touches(grid, y0 + t * dy, x0 + t * dx):
            return t
        t_prev = t
    tm = 0.5 * (t_prev + 1.0)
    if _touches(grid, y0 + tm * dy, x0 + tm * dx):
        return t_prev
    if _touches(grid, y1, x1):
        return 1.0
    return None


def circle_contact(y0: float, x0: float, y1: float, x1: float,
                   cy: float, cx: float, radius: float) -> float | None:
    """First ``t`` in ``[0, 1]`` where the segment comes closer than ``radius`` to the
    centre ``(cy, cx)``; ``None`` if it never does (touching exactly is no contact)."""
    fy, fx = y0 - cy, x0 - cx
    c = fy * fy + fx * fx - radius * radius
    if c < 0.0:
        return 0.0
    dy, dx = y1 - y0, x1 - x0
    a = dy * dy + dx * dx
    if a == 0.0:
        return None
    b = fy * dy + fx * dx  # half of the usual b
    disc = b * b - a * c
    if disc <= 0.0:
        return None
    t = (-b - math.sqrt(disc)) / a
    return t if 0.0 <= t <= 1.0 else None


def circles_contact(y0: float, x0: float, y1: float, x1: float,
                    cy: np.ndarray, cx: np.ndarray, radius: float) -> float | None:
    """:func:`circle_contact` against many centres (same radius): the earliest ``t``."""
    if cy.size == 0:
        return None
    fy, fx = y0 - cy, x0 - cx
    c = fy * fy + fx * fx - radius * radius
    if (c < 0.0).any():
        return 0.0
    dy, dx = y1 - y0, x1 - x0
    a = dy * dy + dx * dx
    if a == 0.0:
        return None
    b = fy * dy + fx * dx
    disc = b * b - a * c
    ok = disc > 0.0
    if not ok.any():
        return None
    t = (-b[ok] - np.sqrt(disc[ok])) / a
    t = t[(t >= 0.0) & (t <= 1.0)]
    return float(t.min()) if t.size else None
