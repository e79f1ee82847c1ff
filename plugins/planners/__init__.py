"""Built-in planners plugins (import name `harness_plugins.planners`): the path planners
``floyd``, ``modified-floyd``, ``astar`` and the simplifiers ``rdp``, ``lardp``, ``none``."""

from __future__ import annotations

from harness.hookspecs import hookimpl


@hookimpl
def register_planners() -> list[type]:
    from harness_plugins.planners.astar import AStarPlanner
    from harness_plugins.planners.floyd import FloydPlanner, ModifiedFloydPlanner

    return [FloydPlanner, ModifiedFloydPlanner, AStarPlanner]


@hookimpl
def register_simplifiers() -> list[type]:
    from harness_plugins.planners.simplify import LardpSimplifier, NoSimplifier, RdpSimplifier

    return [RdpSimplifier, LardpSimplifier, NoSimplifier]
