"""The plugin kinds: one table that the registry, ``harness.testing``, ``harness list`` and
``harness new-plugin`` all read. Adding a kind is one row here and one new module (its hook in
:mod:`harness.hookspecs`, its conformance check in :mod:`harness.testing`, its template under
``harness/templates/new_plugin/``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

ACTION_TYPES = frozenset({"discrete", "continuous"})
ENV_KINDS = frozenset({"nav", "grid"})


def _action_types_rule(caps: Mapping[str, Any]) -> str | None:
    types = caps.get("action_types")
    if not types or not set(types) <= ACTION_TYPES:
        return (f"capabilities['action_types'] must be a non-empty subset of "
                f"{sorted(ACTION_TYPES)}, got {types!r}")
    return None


def _env_kind_rule(caps: Mapping[str, Any]) -> str | None:
    if caps.get("env_kind") not in ENV_KINDS:
        return f"capabilities['env_kind'] must be one of {sorted(ENV_KINDS)}, got {caps.get('env_kind')!r}"
    return None


def _dynamics_rule(caps: Mapping[str, Any]) -> str | None:
    bad = _action_types_rule(caps)
    if bad:
        return bad
    if caps.get("control", "direction") not in ("direction", "rudder"):
        return f"capabilities['control'] must be 'direction' or 'rudder', got {caps.get('control')!r}"
    return None


@dataclass(frozen=True)
class PluginKind:
    """One kind of plugin and everything the harness knows about it."""

    name: str  #: "agent", "map", ...
    hook: str  #: the registry hook in harness.hookspecs that returns its classes
    base: str  #: the base class or protocol a plugin of this kind implements ("module:Name")
    check: str  #: the conformance check in harness.testing
    class_suffix: str  #: class-name suffix of the new-plugin skeleton
    capability_rule: Callable[[Mapping[str, Any]], str | None] | None = None

    def check_capabilities(self, caps: Mapping[str, Any]) -> str | None:
        """Why ``caps`` is not valid for this kind (``None`` when it is)."""
        return self.capability_rule(caps) if self.capability_rule else None


#: every plugin kind, in the order ``harness list`` shows them
PLUGIN_KINDS: dict[str, PluginKind] = {k.name: k for k in (
    PluginKind("agent", "register_agents", "harness.agents:Agent", "check_agent", "Agent",
               _action_types_rule),
    PluginKind("planner", "register_planners", "harness.planning:PathPlanner", "check_planner",
               "Planner"),
    PluginKind("simplifier", "register_simplifiers", "harness.planning:Simplifier",
               "check_simplifier", "Simplifier"),
    PluginKind("map", "register_maps", "harness.maps:MapSource", "check_map", "Map", _env_kind_rule),
    PluginKind("augmentation", "register_augmentations", "harness.augment:Augmentation",
               "check_augmentation", "Augmentation", _action_types_rule),
    PluginKind("dynamics", "register_dynamics", "harness.dynamics:Dynamics", "check_dynamics",
               "Dynamics", _dynamics_rule),
    PluginKind("scenario", "register_scenarios", "harness.scenarios:ScenarioSet",
               "check_scenario", "Scenarios", _env_kind_rule),
)}

#: plugin kind -> its registry hook name
KINDS: dict[str, str] = {k.name: k.hook for k in PLUGIN_KINDS.values()}
