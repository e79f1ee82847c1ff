"""Example vessel-harness plugins: one of every kind.

The ``harness`` entry point of this distribution names this module; the harness calls the
``register_*`` hooks below (marked with ``harness.hookimpl``) and registers the classes they
return. Imports happen inside the hooks so that ``harness list`` stays fast and a problem
in one module is reported as a broken plugin instead of breaking the others.
"""

from __future__ import annotations

from harness import hookimpl

__version__ = "0.1.0"


@hookimpl
def register_agents() -> list[type]:
    from harness_plugin_example.agents import WallFollower

    return [WallFollower]


@hookimpl
def register_maps() -> list[type]:
    from harness_plugin_example.maps import SydneyHarbour

    return [SydneyHarbour]


@hookimpl
def register_planners() -> list[type]:
    from harness_plugin_example.planners import ThetaStarPlanner

    return [ThetaStarPlanner]


@hookimpl
def register_simplifiers() -> list[type]:
    from harness_plugin_example.simplifiers import VisvalingamWhyatt

    return [VisvalingamWhyatt]


@hookimpl
def register_augmentations() -> list[type]:
    from harness_plugin_example.augmentations import Mirror

    return [Mirror]


@hookimpl
def register_dynamics() -> list[type]:
    from harness_plugin_example.dynamics import TidalDrift

    return [TidalDrift]


@hookimpl
def register_scenarios() -> list[type]:
    from harness_plugin_example.scenarios import NearHeadOn

    return [NearHeadOn]
