"""``astar``: A* on the planning graph, one query at a time (no precomputation)."""

from __future__ import annotations

import heapq
import math
from typing import Any, ClassVar

import numpy as np

from harness_plugins.planners.base import GraphPlanner, GraphPlannerConfig


class AStarPlanner(GraphPlanner):
    """A* on the same grid graph as floyd (octile heuristic): a single-query baseline.

    Parameters (:class:`GraphPlannerConfig`): ``nodes_x``, ``nodes_y``, ``spacing_deg``,
    ``connect_cells`` as ``floyd``;
    ``penalties`` (default none: plain lengths, the same path lengths as ``floyd``; give
    ``[3, 1.5]`` for the ``modified-floyd`` weights). The heuristic is the octile distance
    on the node grid with the smallest column / row / diagonal spacing, a lower bound of
    every path (admissible and consistent, also with penalties >= 1).
    """

    name: ClassVar[str] = "astar"
    capabilities: ClassVar[dict[str, Any]] = {"precompute": "none", "weights": "length"}
    Config: ClassVar[type] = GraphPlannerConfig

    def _prepare_search(self) -> None:
        g = self.graph
        m = g.matrix(self.penalties)
        self._indptr = m.indptr.tolist()
        self._indices = m.indices.tolist()
        self._data = m.data.tolist()
        self._ix = g.node_ix.tolist()
        self._iy = g.node_iy.tolist()
        res = g.geomap.resolution
        dx = float(np.diff(g.grid_cols).min()) * res if g.nx > 1 else 0.0
        dy = float(np.diff(g.grid_rows).min()) * res if g.ny > 1 else 0.0
        self._hx, self._hy, self._hd = dx, dy, math.hypot(dx, dy)

    def heuristic(self, a: int, b: int) -> float:
        da, db = abs(self._ix[a] - self._ix[b]), abs(self._iy[a] - self._iy[b])
        m = min(da, db)
        return m * self._hd + (da - m) * self._hx + (db - m) * self._hy

    def node_path(self, source: int, target: int) -> np.ndarray | None:
        indptr, indices, data = self._indptr, self._indices, self._data
        ix, iy, hx, hy, hd = self._ix, self._iy, self._hx, self._hy, self._hd
        tx, ty = ix[target], iy[target]
        best = {source: 0.0}
        parent = {source: -1}
        closed = set()
        heap = [(0.0, 0.0, source)]
        while heap:
            _, gcost, u = heapq.heappop(heap)
            if u in closed:
                continue
            if u == target:
                out = [u]
                while parent[u] >= 0:
                    u = parent[u]
                    out.append(u)
                return np.asarray(out[::-1], dtype=np.int64)
            closed.add(u)
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                if v in closed:
                    continue
                ng = gcost + data[e]
                if ng < best.get(v, math.inf):
                    best[v] = ng
                    parent[v] = u
                    da, db = abs(ix[v] - tx), abs(iy[v] - ty)
                    m = da if da < db else db
                    heapq.heappush(heap, (ng + m * hd + (da - m) * hx + (db - m) * hy, ng, v))
        return None
