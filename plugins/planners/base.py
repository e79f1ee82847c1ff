"""What all grid-graph planners share: parameters, preparing the graph, connecting the
start and goal to it, and turning a node path into a lon/lat :class:`PlanResult`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import configure, hp
from harness.errors import HarnessError
from harness.maps import GeoMap
from harness.planning import PathPlanner, PlanResult, land_raster, segment_in_water
from harness_plugins.planners.graph import GridConfig, PlanningGraph, check_penalties


@dataclass
class GraphPlannerConfig(GridConfig):
    """The grid and edge weights of a grid-graph planner."""

    penalties: Sequence[float] = hp((), "edge-weight factors by the end node's distance to "
                                        "land in grid steps: [3, 1.5] gives the modified-floyd "
                                        "weights; [] plain lengths (each factor >= 1)")

    def __post_init__(self) -> None:
        super().__post_init__()
        self.penalties = check_penalties(self.penalties)


class GraphPlanner(PathPlanner):
    """Base of the grid-graph planners (see :mod:`harness_plugins.planners.graph`).

    Parameters (its ``Config``, :class:`GraphPlannerConfig`): ``nodes_x`` (100), ``nodes_y``
    (from the aspect ratio), ``spacing_deg`` (instead of both), ``connect_cells`` (2: the
    start and the goal connect to the nearest node with a clear straight segment within
    this many grid cells) and ``penalties``. A subclass sets its own ``Config`` (a
    :class:`GridConfig` subclass); without a ``penalties`` field it uses
    ``_default_penalties``.
    """

    Config: ClassVar[type] = GraphPlannerConfig
    _default_penalties: ClassVar[tuple[float, ...]] = ()

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "planner", args, params)
        c = self.config
        self.nodes_x = c.nodes_x
        self.nodes_y = c.nodes_y
        self.spacing_deg = c.spacing_deg
        self.connect_cells = c.connect_cells
        self.penalties = tuple(getattr(c, "penalties", self._default_penalties))
        self.graph: PlanningGraph | None = None
        self.geomap: GeoMap | None = None

    # -- subclass hooks --------------------------------------------------------------------
    def _prepare_search(self) -> None:
        """Build the search structures for ``self.graph`` (tables, adjacency)."""

    def node_path(self, source: int, target: int) -> np.ndarray | None:
        """Node ids of a shortest path ``source -> target`` (both included), or ``None``."""
        raise NotImplementedError

    # -- PathPlanner -------------------------------------------------------------------------
    def prepare(self, geomap: GeoMap) -> GraphPlanner:
        """Build the planning graph of ``geomap`` and the search structures (once per map)."""
        self.geomap = geomap
        self.graph = PlanningGraph.build(geomap, self.nodes_x, self.nodes_y, self.spacing_deg)
        if self.graph.n_nodes == 0:
            raise HarnessError(f"map {geomap.name!r}: no grid node of the {self.graph.nx} x "
                               f"{self.graph.ny} planning grid is in water; use more nodes")
        self._prepare_search()
        return self

    def _check_point(self, what: str, point: Any) -> tuple[float, float] | str:
        try:
            lon, lat = (float(v) for v in point)
        except (TypeError, ValueError):
            return f"{what} {point!r} is not a (lon, lat) pair"
        if not (math.isfinite(lon) and math.isfinite(lat)):
            return f"{what} ({lon}, {lat}) is not finite"
        raster = land_raster(self.geomap)
        r, c = raster.pixel(lon, lat)
        if not (0 <= r < raster.h and 0 <= c < raster.w):
            lo0, lo1, la0, la1 = self.geomap.bbox
            return (f"{what} ({lon:.5f}, {lat:.5f}) is outside the map {self.geomap.name!r} "
                    f"(lon {lo0}..{lo1}, lat {la0}..{la1})")
        if raster.buf[int(r) * raster.w + int(c)]:
            return f"{what} ({lon:.5f}, {lat:.5f}) is on land"
        return lon, lat

    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> PlanResult:
        """A shortest path on the graph from ``start`` to ``goal`` (lon/lat), or an
        unreachable result with the reason; never raises for bad points."""
        if self.graph is None:
            raise HarnessError(f"planner {self.name!r}: call prepare(geomap) before plan()")
        s = self._check_point("start", start)
        if isinstance(s, str):
            return PlanResult.unreachable(s)
        g = self._check_point("goal", goal)
        if isinstance(g, str):
            return PlanResult.unreachable(g)
        graph, cells, comp = self.graph, self.connect_cells, self.graph.components
        goals: list[int] = []
        goal_iter = graph.visible_nodes(g[0], g[1], cells)
        sn = gn = -1
        n_starts = 0
        for sn in graph.visible_nodes(s[0], s[1], cells):
            n_starts += 1
            c = comp[sn]
            gn = next((n for n in goals if comp[n] == c), -1)
            while gn < 0:  # check more goal candidates only as far as needed
                n = next(goal_iter, -1)
                if n < 0:
                    break
                goals.append(n)
                if comp[n] == c:
                    gn = n
            if gn >= 0:
                break
        if n_starts == 0:
            return PlanResult.unreachable(
                f"start ({s[0]:.5f}, {s[1]:.5f}) sees no water node of the planning graph "
                f"within {cells} grid cells (water too narrow for the grid)")
        if gn < 0:
            if not goals:
                return PlanResult.unreachable(
                    f"goal ({g[0]:.5f}, {g[1]:.5f}) sees no water node of the planning graph "
                    f"within {cells} grid cells (water too narrow for the grid)")
            return PlanResult.unreachable(
                "start and goal are in water bodies that the planning graph does not connect")
        if sn == gn and segment_in_water(self.geomap, s, g):
            nodes = np.zeros(0, dtype=np.int64)  # same node and in sight: go straight
        else:
            nodes = self.node_path(sn, gn)
            if nodes is None:
                return PlanResult.unreachable("no path between start and goal on the graph")
        return self._assemble(s, g, nodes)

    def _assemble(self, s: tuple[float, float], g: tuple[float, float],
                  nodes: np.ndarray) -> PlanResult:
        pts = np.empty((len(nodes) + 2, 2))
        pts[0] = s
        pts[1:-1] = self.graph.lonlat[nodes]
        pts[-1] = g
        # drop zero-length steps (a start or goal exactly on a node); keep >= 2 points
        steps = np.diff(pts, axis=0)
        seg = np.hypot(steps[:, 0], steps[:, 1])
        if (seg == 0).any():
            keep = np.concatenate([seg > 0, [True]])
            keep[0] = True
            pts = pts[keep]
            if len(pts) > 2 and np.array_equal(pts[0], pts[1]):
                pts = pts[1:]
        return PlanResult(pts, True, length_deg=float(seg.sum()),
                          meta={"planner": self.name, "nodes": nodes})

    def describe(self) -> dict[str, Any]:
        g = self.graph
        return {"planner": self.name, "grid": [g.nx, g.ny] if g else None,
                "nodes": g.n_nodes if g else None, "edges": g.n_edges if g else None,
                "penalties": list(self.penalties)}
