"""Built-in planners plugins (import name `harness_plugins.planners`): the path planners
``floyd``, ``modified-floyd``, ``astar`` and the simplifiers ``rdp``, ``lardp``, ``none``.

The path planners are declared, not imported (:class:`harness.registry.LazyPlugin`): their
grid graph needs scipy, which commands that only list plugins should not load."""

from __future__ import annotations

from harness.hookspecs import hookimpl
from harness.registry import LazyPlugin

PLANNERS = [
    LazyPlugin("harness_plugins.planners.floyd:FloydPlanner", "floyd",
               "Shortest paths for all pairs of grid nodes, edge weight = segment length "
               "(paper: Floyd).", {"precompute": "all-pairs", "weights": "length"}),
    LazyPlugin("harness_plugins.planners.floyd:ModifiedFloydPlanner", "modified-floyd",
               "Floyd with edges near land penalised (paper: Modified Floyd), for paths with "
               "clearance.", {"precompute": "all-pairs", "weights": "land-penalised"}),
    LazyPlugin("harness_plugins.planners.astar:AStarPlanner", "astar",
               "A* on the same grid graph as floyd (octile heuristic): a single-query baseline.",
               {"precompute": "none", "weights": "length"}),
]


@hookimpl
def register_planners() -> list:
    return list(PLANNERS)


@hookimpl
def register_simplifiers() -> list[type]:
    from harness_plugins.planners.simplify import LardpSimplifier, NoSimplifier, RdpSimplifier

    return [RdpSimplifier, LardpSimplifier, NoSimplifier]
