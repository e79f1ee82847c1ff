"""``theta-star``: Theta* (Nash et al. 2007), any-angle A* on the built-in planning graph.

The graph (water nodes on a regular grid, in-water 8-neighbour edges) and everything
around the search (connecting start and goal to the graph, unreachable results, the
lon/lat path) come from :class:`harness_plugins.planners.base.GraphPlanner`; this class
only implements :meth:`node_path`. When a node ``v`` is reached from ``u``, Theta* also
tries to link ``v`` directly to ``u``'s parent: where that segment stays in water
(:func:`harness.planning.segment_in_water`) the path cuts the corner. Paths are therefore
not confined to the 8 grid directions and are usually shorter than A*'s on the same graph,
with far fewer waypoints.
"""

from __future__ import annotations

import heapq
import math
from typing import Any, ClassVar

import numpy as np
from harness.planning import segment_in_water
from harness_plugins.planners.base import GraphPlanner
from harness_plugins.planners.graph import GridConfig


class ThetaStarPlanner(GraphPlanner):
    """Theta*: any-angle A* on the built-in grid graph (line-of-sight shortcuts in water)."""

    name: ClassVar[str] = "theta-star"
    capabilities: ClassVar[dict[str, Any]] = {"precompute": "none", "weights": "length",
                                              "any_angle": True}

    #: the grid's parameters (nodes_x, nodes_y, spacing_deg, connect_cells), documented and
    #: checked by the built-in GridConfig; no penalties (Theta* uses plain lengths)
    Config: ClassVar[type] = GridConfig

    def _prepare_search(self) -> None:
        g = self.graph
        m = g.matrix()
        self._indptr = m.indptr.tolist()
        self._indices = m.indices.tolist()
        self._data = m.data.tolist()
        self._xy = [tuple(p) for p in g.lonlat.tolist()]

    def _sight(self, a: int, b: int) -> bool:
        return segment_in_water(self.geomap, self._xy[a], self._xy[b])

    def node_path(self, source: int, target: int) -> np.ndarray | None:
        indptr, indices, data, xy = self._indptr, self._indices, self._data, self._xy
        tx, ty = xy[target]
        hypot = math.hypot
        gcost = {source: 0.0}
        parent = {source: source}
        closed: set[int] = set()
        heap = [(hypot(xy[source][0] - tx, xy[source][1] - ty), source)]
        while heap:
            _, u = heapq.heappop(heap)
            if u in closed:
                continue
            if u == target:
                out = [u]
                while parent[u] != u:
                    u = parent[u]
                    out.append(u)
                return np.asarray(out[::-1], dtype=np.int64)
            closed.add(u)
            pu = parent[u]
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                if v in closed:
                    continue
                if pu != u and self._sight(pu, v):
                    cand = gcost[pu] + hypot(xy[pu][0] - xy[v][0], xy[pu][1] - xy[v][1])
                    par = pu
                else:
                    cand = gcost[u] + data[e]
                    par = u
                if cand < gcost.get(v, math.inf):
                    gcost[v] = cand
                    parent[v] = par
                    heapq.heappush(heap, (cand + hypot(xy[v][0] - tx, xy[v][1] - ty), v))
        return None
