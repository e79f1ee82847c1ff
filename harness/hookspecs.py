"""Hook specifications: one registry-style hook per plugin kind.

A plugin module (or object) implements any of these hooks with ``@harness.hookimpl``
and returns a list of plugin classes. Each class carries a ``name`` (unique within its
kind), an optional ``description`` (else the first line of its docstring) and optional
``capabilities`` (a mapping of flags, see ``harness.kinds``). A plugin whose module is slow to
import (torch, scipy) may be returned as a :class:`harness.registry.LazyPlugin` declaration
(``"module:Class"``, name, description, capabilities) instead: commands that only list plugins
then never import it.

Hooks are always called with keyword arguments and currently pass none; arguments added
in later versions are only given to implementations that ask for them by name, so old
plugins keep working (pluggy's rule).

A package exposes its plugin module through the ``harness`` entry-point group::

    [project.entry-points.harness]
    my-plugins = "my_package.harness_plugins"
"""

from __future__ import annotations

import pluggy

hookspec = pluggy.HookspecMarker("harness")
hookimpl = pluggy.HookimplMarker("harness")


@hookspec
def register_agents() -> list[type]:
    """Return agent classes implementing ``harness.agents.Agent``.

    Capabilities: ``action_types`` — a subset of ``{"discrete", "continuous"}``.
    """


@hookspec
def register_planners() -> list[type]:
    """Return path-planner classes implementing ``harness.planning.PathPlanner``.

    A path planner turns a map, a start and a goal into a list of lon/lat waypoints.
    """


@hookspec
def register_simplifiers() -> list[type]:
    """Return path-simplifier classes implementing ``harness.planning.Simplifier``.

    A simplifier keeps a subsequence of a planned path (RDP, LARDP, ...).
    """


@hookspec
def register_maps() -> list[type]:
    """Return map classes implementing ``harness.maps.MapSource``.

    Capabilities: ``env_kind`` — ``"nav"`` (``harness/VesselNav-v0``) or ``"grid"``
    (``harness/GridWorld-v0``).
    """


@hookspec
def register_augmentations() -> list[type]:
    """Return replay-augmentation classes implementing ``harness.augment.Augmentation``.

    Capabilities: ``action_types`` — the action types it can transform.
    """


@hookspec
def register_dynamics() -> list[type]:
    """Return vessel-dynamics classes implementing ``harness.dynamics.Dynamics``.

    Capabilities: ``action_types``; ``control`` — ``"direction"`` (an action names a direction
    of travel) or ``"rudder"`` (an action is a rudder command).
    """


@hookspec
def register_scenarios() -> list[type]:
    """Return scenario-set classes implementing ``harness.scenarios.ScenarioSet``.

    A scenario set builds fixed test situations (own vessel's start, goal and speed; other
    vessels' initial states and behaviour; a time limit) that a suite's ``test_maps`` entry
    can name. Capabilities: ``env_kind`` — ``"nav"``.
    """
