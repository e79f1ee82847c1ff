"""Conformance checks for plugin authors (public module ``harness.testing``).

Each ``check_*`` function exercises one plugin through the protocol the harness relies on
and raises :class:`AssertionError` naming the plugin and the property that failed;
it returns ``None`` when the plugin conforms. Use them in your package's tests::

    from harness.testing.agent import check_agent
    from harness.testing.geo import check_map, check_planner
    from my_package.agents import MyAgent

    def test_my_agent_conforms():
        check_agent(MyAgent)

Every check takes the plugin as a class, an instance (where the kind allows it) or a
registry name, plus the plugin's parameters as keywords. The checks build small synthetic
inputs themselves (:func:`synthetic_map`, :func:`make_check_env`), so they need no data files,
no network and run in seconds.

What is checked:

* :func:`check_agent` — metadata and capability flags; for every action type the agent
  claims: valid actions from ``act`` (explore on and off) on a real environment,
  ``begin_episode`` / ``observe`` / ``update`` / ``set_progress``, ``update`` metrics
  (learning agents learn once given data, non-learning ones return nothing), checkpoints
  (``save`` / ``load`` and ``state_dict`` / ``load_state_dict``) that restore the same
  greedy actions and load with ``torch.load(weights_only=True)``; for action types it does
  not claim, construction is refused with a :class:`~harness.errors.HarnessError`.
* :func:`check_map` — a :class:`~harness.maps.GeoMap` with a bool raster whose shape
  matches box and resolution, row 0 north / column 0 west (the box corners), water present,
  conversions that round-trip, ``is_land`` consistent with the raster (outside = land),
  the same raster on a second load (cache), and optional known land / water points.
* :func:`check_planner` — on a synthetic map with a wall, an island and an enclosed lake:
  paths start and end at start and goal, every segment stays in water, the path goes
  around land, the same query gives the same path, and unreachable queries (land, outside
  the map, a separate lake, non-finite points) give ``PlanResult(reachable=False)`` with a
  reason instead of raising.
* :func:`check_simplifier` — output is a subsequence of the input with the same first and
  last point, ``keep_indices`` agrees, 1- and 2-point paths work, the input is not
  modified; simplifiers with ``capabilities["needs_map"]`` keep in-water paths in water.
* :func:`check_augmentation` — on real episodes of every action type it claims: output
  transitions are well formed, the episode is not modified, and every output transition is
  an input transition, a goal relabelling consistent with the environment
  (``local_view`` / ``evaluate_transition``), or a symmetry image (rotation / reflection
  of state, next state *and* action, reward and termination unchanged) of one; the same
  for minibatches passed through ``sample_transform``.
* :func:`check_dynamics` — action spaces, finite and bounded moves, determinism, direction
  control's action directions, and a run inside ``harness/VesselNav-v0``.
* :func:`check_scenario` — :meth:`~harness.scenarios.ScenarioSet.build` gives checked
  scenarios with unique names, origins and goals on water, the same list twice; the first
  few run inside :class:`~harness.envs.nav.scenarios.ScenarioEnv` (``check_env``, one plan
  each within its time limit, collision-risk metrics).

The checks live in :mod:`harness.testing.agent`, :mod:`harness.testing.geo` (maps, planners,
simplifiers), :mod:`harness.testing.augment`, :mod:`harness.testing.dynamics` and
:mod:`harness.testing.scenarios`, on the helpers of :mod:`harness.testing.base`;
this module re-exports them.
"""

from __future__ import annotations

from typing import Any

from harness.testing.agent import check_agent
from harness.testing.augment import check_augmentation
from harness.testing.base import (
    SYNTHETIC_BBOX,
    SYNTHETIC_POINTS,
    SYNTHETIC_RESOLUTION,
    check_env,
    make_check_env,
    synthetic_map,
)
from harness.testing.dynamics import check_dynamics
from harness.testing.geo import check_map, check_planner, check_simplifier
from harness.testing.scenarios import check_scenario

__all__ = [
    "check_agent",
    "check_augmentation",
    "check_dynamics",
    "check_env",
    "make_check_env",
    "check_map",
    "check_planner",
    "check_scenario",
    "check_plugin",
    "check_simplifier",
    "synthetic_map",
    "SYNTHETIC_BBOX",
    "SYNTHETIC_POINTS",
    "SYNTHETIC_RESOLUTION",
]

#: the check function of each plugin kind, by the name in :data:`harness.kinds.PLUGIN_KINDS`
_CHECKS = {f.__name__: f for f in (check_agent, check_augmentation, check_dynamics, check_map,
                                   check_planner, check_scenario, check_simplifier)}


# -- any kind -----------------------------------------------------------------------------

def check_plugin(kind: str, plugin: Any, **params: Any) -> Any:
    """Run the conformance check of ``kind`` (a row of :data:`harness.kinds.PLUGIN_KINDS`) on
    ``plugin``."""
    from harness.kinds import PLUGIN_KINDS

    if kind not in PLUGIN_KINDS:
        raise ValueError(f"unknown plugin kind {kind!r}; kinds: {', '.join(PLUGIN_KINDS)}")
    return _CHECKS[PLUGIN_KINDS[kind].check](plugin, **params)

