"""``floyd`` and ``modified-floyd``: all-pairs shortest paths with a next-hop table.

The table is what Floyd–Warshall produces (for every ordered pair, the length of a shortest
path and the next node to go to), but by default it is computed as all-pairs Dijkstra
(``scipy.sparse.csgraph.dijkstra`` from every node): on the sparse 8-neighbour grid graph
this gives the same lengths far faster than Floyd–Warshall's O(n³).
``method="floyd-warshall"`` computes it with scipy's Floyd–Warshall instead (same lengths).

When the ``n x n`` tables would exceed ``max_table_mb``, the planner falls back to a
single-source Dijkstra from each queried goal on the reversed graph, kept in an LRU cache
of ``goal_cache`` goals: the same paths (that is row ``goal`` of the all-pairs run), computed
on demand.

Tables are cached on disk per map raster and grid (``harness.cache``), keyed by the map's
content hash, the grid, the weights and the method, and validated on load (a corrupt or
mismatched file is rebuilt).
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.sparse.csgraph import dijkstra, floyd_warshall

from harness import cache
from harness.config import check_choice, hp
from harness.errors import CacheError, ConfigError
from harness_plugins.planners.base import GraphPlanner
from harness_plugins.planners.graph import (
    GRAPH_VERSION,
    GridConfig,
    check_penalties,
    int_param,
    map_digest,
)

log = logging.getLogger(__name__)

_METHODS = ("dijkstra", "floyd-warshall")
#: bytes per node pair held in memory: next-hop int32 + length float64
_BYTES_PER_PAIR = 12
_NO_NODE = -9999  # scipy's "no predecessor"


@dataclass
class FloydConfig(GridConfig):
    """``floyd``'s parameters: the grid, how the table is computed and where it is kept."""

    method: str = hp("dijkstra", "how the all-pairs table is computed: dijkstra or "
                                 "floyd-warshall (the same lengths)")
    max_table_mb: float = hp(1024, "largest all-pairs table in MB; above it: single-source "
                                   "Dijkstra from each queried goal (the same paths), cached")
    goal_cache: int = hp(256, "goals whose single-source rows are kept (LRU) above max_table_mb")
    cache: bool = hp(True, "keep the all-pairs tables on disk (harness.cache)")

    def __post_init__(self) -> None:
        super().__post_init__()
        check_choice(None, "method", self.method, _METHODS)
        try:
            self.max_table_mb = float(self.max_table_mb)
        except (TypeError, ValueError):
            raise ConfigError(f"max_table_mb must be a number, got {self.max_table_mb!r}") from None
        self.goal_cache = int_param("goal_cache", self.goal_cache)
        self.cache = bool(self.cache)


@dataclass
class ModifiedFloydConfig(FloydConfig):
    """``modified-floyd``'s parameters: ``floyd``'s and the land penalties."""

    penalties: Sequence[float] = hp((3.0, 1.5), "edge-weight factors by the end node's distance "
                                                "to land in grid steps (each >= 1)")

    def __post_init__(self) -> None:
        super().__post_init__()
        self.penalties = check_penalties(self.penalties)


class FloydPlanner(GraphPlanner):
    """Shortest paths for all pairs of grid nodes, edge weight = segment length (paper: Floyd).

    Parameters (:class:`FloydConfig`): ``nodes_x`` (100), ``nodes_y`` (aspect ratio),
    ``spacing_deg``, ``connect_cells`` (2), ``method`` ("dijkstra" | "floyd-warshall"),
    ``max_table_mb`` (1024; above it: single-source from the goal, cached), ``goal_cache``
    (256 goals), ``cache`` (True: keep tables on disk).
    """

    name: ClassVar[str] = "floyd"
    capabilities: ClassVar[dict[str, Any]] = {"precompute": "all-pairs", "weights": "length"}
    Config: ClassVar[type] = FloydConfig
    _default_penalties: ClassVar[tuple[float, ...]] = ()

    def __init__(self, *args: Any, **params: Any) -> None:
        super().__init__(*args, **params)
        c = self.config
        self.max_table_mb = c.max_table_mb
        self.method = c.method
        self.goal_cache = max(1, c.goal_cache)
        self.use_cache = c.cache
        self.mode = ""  # "all-pairs" or "single-source" after prepare()
        self.next_hop: np.ndarray | None = None  # [goal, node] -> next node towards goal
        self.dist_to: np.ndarray | None = None  # [goal, node] -> path length node -> goal
        self._rows: OrderedDict[int, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self.cache_path = None
        self.loaded_from_cache = False

    # -- building ----------------------------------------------------------------------------
    def cache_key(self) -> dict[str, Any]:
        g = self.graph
        return {"table": "next-hop", "planner": self.name, "graph_version": GRAPH_VERSION,
                "map": map_digest(self.geomap), "grid": [g.ny, g.nx],
                "nodes": g.n_nodes, "edges": g.n_edges, "penalties": list(self.penalties),
                "method": self.method}

    def table_mb(self) -> float:
        n = self.graph.n_nodes
        return n * n * _BYTES_PER_PAIR / 2**20

    def _prepare_search(self) -> None:
        self._rows.clear()
        self.next_hop = self.dist_to = None
        self.loaded_from_cache = False
        # Dijkstra on the reversed graph from each goal g: the predecessor of node i there
        # is the node after i on the shortest path i -> g (weights depend on the end node).
        self._reversed = self.graph.matrix(self.penalties, transpose=True)
        if self.table_mb() > self.max_table_mb:
            self.mode = "single-source"
            log.info("%s: %d nodes need %.0f MB > max_table_mb=%g; single-source mode",
                     self.name, self.graph.n_nodes, self.table_mb(), self.max_table_mb)
            return
        self.mode = "all-pairs"
        key = self.cache_key()
        if self.use_cache:
            self.cache_path = cache.cache_dir("planners") / f"{self.name}-{cache.key_digest(key)}.npz"
            if self.cache_path.exists():
                try:
                    arrays, _ = cache.load_arrays(self.cache_path, expect_meta=key)
                    self._set_tables(arrays.get("next_hop"), arrays.get("dist_to"))
                    self.loaded_from_cache = True
                    return
                except CacheError as exc:
                    log.warning("rebuilding planner table: %s", exc)
        nxt, dist = self.compute_tables()
        self._set_tables(nxt, dist)
        if self.use_cache:
            cache.save_arrays(self.cache_path, meta=key, next_hop=nxt, dist_to=dist)

    def compute_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """``(next_hop, dist_to)``, both ``[goal, node]``, for every pair."""
        if self.method == "floyd-warshall":
            dist, pred = floyd_warshall(self._reversed, directed=True, return_predecessors=True)
        else:
            dist, pred = dijkstra(self._reversed, directed=True, return_predecessors=True)
        return pred.astype(np.int32, copy=False), dist

    def _set_tables(self, nxt: Any, dist: Any) -> None:
        n = self.graph.n_nodes
        if not (isinstance(nxt, np.ndarray) and isinstance(dist, np.ndarray)):
            raise CacheError("planner table lacks next_hop / dist_to")
        if nxt.shape != (n, n) or dist.shape != (n, n) or nxt.dtype != np.int32:
            raise CacheError(f"planner table has shape {nxt.shape}, expected {(n, n)}")
        if n and (nxt.max() >= n or ((nxt < 0) & (nxt != _NO_NODE)).any()):
            raise CacheError("planner table has next-hop entries outside the graph")
        self.next_hop, self.dist_to = nxt, dist

    # -- queries -----------------------------------------------------------------------------
    def goal_row(self, goal: int) -> tuple[np.ndarray, np.ndarray]:
        """``(next_hop, dist_to)`` rows of ``goal``: from the table or a cached Dijkstra."""
        if self.next_hop is not None:
            return self.next_hop[goal], self.dist_to[goal]
        row = self._rows.get(goal)
        if row is None:
            dist, pred = dijkstra(self._reversed, directed=True, indices=goal,
                                  return_predecessors=True)
            row = (pred.astype(np.int32), dist)
            self._rows[goal] = row
            if len(self._rows) > self.goal_cache:
                self._rows.popitem(last=False)
        else:
            self._rows.move_to_end(goal)
        return row

    def node_path(self, source: int, target: int) -> np.ndarray | None:
        nxt, dist = self.goal_row(target)
        if not dist[source] < np.inf:
            return None
        row = memoryview(nxt)  # Python ints, no numpy scalar per hop
        out = [source]
        k = source
        while k != target:
            k = row[k]
            out.append(k)
        return np.array(out, dtype=np.int64)

    def distance(self, source: int, target: int) -> float:
        """Weighted length of the shortest path between two nodes (inf if none)."""
        return float(self.goal_row(target)[1][source])


class ModifiedFloydPlanner(FloydPlanner):
    """Floyd with edges near land penalised (paper: Modified Floyd), for paths with clearance.

    Weight of edge ``a -> b`` = ``length(a, b) * f(b)``, with ``f(b) = penalties[k - 1]`` when
    the nearest land grid point is ``k`` grid steps from ``b`` (Chebyshev distance on the node
    grid; a grid point outside the map counts as land) and ``f(b) = 1`` beyond
    ``len(penalties)`` steps. Default ``penalties = [3, 1.5]``: x3 when land is among ``b``'s
    8 neighbours (the paper's ``l > 0``), x1.5 when land is first found among the neighbours'
    neighbours (``l = 0, lan > 0``), as in the authors' code. Other parameters as ``floyd``.
    """

    name: ClassVar[str] = "modified-floyd"
    capabilities: ClassVar[dict[str, Any]] = {"precompute": "all-pairs", "weights": "land-penalised"}
    Config: ClassVar[type] = ModifiedFloydConfig
    _default_penalties: ClassVar[tuple[float, ...]] = (3.0, 1.5)
