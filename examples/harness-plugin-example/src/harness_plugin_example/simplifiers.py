"""``visvalingam``: Visvalingam–Whyatt line simplification (Visvalingam & Whyatt 1993).

Points are removed one at a time, always the one whose triangle with its two current
neighbours has the smallest area (its *effective area*), until every remaining point's
effective area is at least ``tolerance² / 2`` square degrees (a triangle of base and height
``tolerance``). Unlike RDP it removes small wiggles evenly along the path instead of keeping
the furthest points. With the map (``simplify(path, geomap)``) and ``land_aware=True`` a point
is kept when removing it would make the new chord between its neighbours cross land, so a
path that stays in water stays in water.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from harness.config import PluginConfig, check_number, configure, hp
from harness.errors import ConfigError
from harness.maps import GeoMap
from harness.planning import Simplifier, segment_in_water


def _area(p: np.ndarray, a: int, b: int, c: int) -> float:
    (x0, y0), (x1, y1), (x2, y2) = p[a], p[b], p[c]
    return 0.5 * abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))


@dataclass
class VisvalingamConfig(PluginConfig):
    """``visvalingam``'s parameters (``harness list --params visvalingam`` shows them)."""

    tolerance: float = hp(0.001, "degrees: points whose effective area is below "
                                 "tolerance^2 / 2 are removed (>= 0)")
    land_aware: bool = hp(True, "with the map, keep a point whose removal makes a chord cross land")

    def __post_init__(self) -> None:
        self.tolerance = check_number("tolerance", self.tolerance, low=0.0, strict=False)


class VisvalingamWhyatt(Simplifier):
    """Visvalingam–Whyatt: drop the points of smallest effective area (land-aware with a map)."""

    name: ClassVar[str] = "visvalingam"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": False}
    Config: ClassVar[type] = VisvalingamConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        c = self.config = configure(self, "simplifier", args, params)
        self.tolerance = c.tolerance
        self.min_area = 0.5 * c.tolerance * c.tolerance
        self.land_aware = c.land_aware

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        p = np.asarray(path, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
            raise ConfigError(f"a path must be an (N, 2) array of finite lon/lat, got {p.shape}")
        n = len(p)
        if n <= 2:
            return np.arange(n)
        check = geomap if self.land_aware else None
        prev = list(range(-1, n - 1))
        nxt = list(range(1, n + 1))
        area = [math.inf] * n
        version = [0] * n
        heap: list[tuple[float, int, int]] = []
        for i in range(1, n - 1):
            area[i] = _area(p, i - 1, i, i + 1)
            heap.append((area[i], i, 0))
        heapq.heapify(heap)
        removed = [False] * n
        pinned: set[int] = set()
        while heap:
            a, i, ver = heapq.heappop(heap)
            if removed[i] or ver != version[i]:
                continue
            if a >= self.min_area:
                break
            lo, hi = prev[i], nxt[i]
            if check is not None and not segment_in_water(check, p[lo], p[hi]):
                pinned.add(i)  # kept until a neighbour changes
                continue
            removed[i] = True
            nxt[lo], prev[hi] = hi, lo
            for j in (lo, hi):
                if 0 < j < n - 1:
                    # effective area never decreases (the original algorithm's rule)
                    area[j] = max(_area(p, prev[j], j, nxt[j]), a)
                    version[j] += 1
                    pinned.discard(j)
                    heapq.heappush(heap, (area[j], j, version[j]))
        return np.flatnonzero(~np.asarray(removed))
