"""Conformance check of scenario-set plugins (:func:`check_scenario`, :mod:`harness.testing`)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from harness.testing.base import Failer, check_metadata, instantiate, plugin_name, resolve_plugin


def check_scenario(scenario_set: Any, *, max_scenarios: int = 3, seed: int = 0,
                   **params: Any) -> list[Any]:
    """Check a scenario-set class (or registry name, or instance) against
    :class:`harness.scenarios.ScenarioSet`; returns its scenarios.

    Checked: metadata (``env_kind`` ``"nav"``); :meth:`build` returns a non-empty list of
    :class:`harness.scenarios.Scenario` with unique names that pass their own checks, on
    water of their maps, the same list from a second instance (determinism); the first
    ``max_scenarios`` run inside :class:`harness.envs.nav.scenarios.ScenarioEnv` (Gymnasium's
    ``check_env``, then one plan each with random actions that ends within the time limit
    and gives collision-risk metrics).
    """
    from gymnasium.utils.env_checker import check_env

    from harness.envs.nav.scenarios import ScenarioEnv
    from harness.errors import HarnessError
    from harness.maps import load_map
    from harness.scenarios import Scenario, target_tracks

    obj = resolve_plugin("scenario", scenario_set)
    fail = Failer("scenario", plugin_name(obj))
    caps = check_metadata("scenario", obj, fail)
    fail.check(caps.get("env_kind") == "nav", "capabilities",
               "scenarios run in harness/VesselNav-v0: capabilities['env_kind'] must be 'nav'")
    runs = []
    for _ in range(2 if isinstance(obj, type) else 1):
        inst = instantiate("scenario", obj, params, fail)
        fail.check(callable(getattr(inst, "build", None)), "protocol",
                   "build() is missing; subclass harness.scenarios.ScenarioSet")
        out = inst.build()
        fail.check(isinstance(out, list) and out, "build", "build() must return a non-empty list "
                   f"of Scenario, got {type(out).__name__} {out!r:.80}")
        runs.append(out)
    scenarios = runs[0]
    for sc in scenarios:
        fail.check(isinstance(sc, Scenario), "build",
                   f"build() returned a {type(sc).__name__}, not a harness.scenarios.Scenario")
        try:
            sc.check()
        except HarnessError as exc:
            raise fail("scenario", str(exc)) from None
    names = [s.name for s in scenarios]
    fail.check(len(set(names)) == len(names), "names", f"scenario names repeat: {names}")
    if len(runs) == 2:
        same = [a.summary() == b.summary() and np.array_equal(
            target_tracks(a, 20.0).lonlat, target_tracks(b, 20.0).lonlat)
            for a, b in zip(runs[0], runs[1])]
        fail.check(len(runs[0]) == len(runs[1]) and all(same), "determinism",
                   "two instances with the same parameters built different scenarios")
    for sc in scenarios:
        m = load_map(sc.map, **sc.map_params)
        for what, (lon, lat) in (("origin", sc.origin), ("goal", sc.goal)):
            inside = bool(m.contains(lon, lat))
            fail.check(inside and not bool(m.is_land(lon, lat)), "on water",
                       f"scenario {sc.name!r}: its {what} ({lon}, {lat}) is "
                       f"{'on land' if inside else 'off the map'} of {sc.map!r}")
    some = scenarios[:max_scenarios]
    env = ScenarioEnv(some, {"action_type": "discrete", "frames": 2})
    with warnings.catch_warnings():  # unwrapped is the scenario's own env, by design
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env, skip_render_check=True)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    for i, sc in enumerate(some):
        if i:
            env.reset()
        limit = env.step_limit(i)
        info: dict[str, Any] = {}
        for _ in range(limit):
            _obs, _r, term, trunc, info = env.step(env.action_space.sample())
            if term or trunc:
                if info.get("plan_ended", True):
                    break
                env.reset()
        fail.check(bool(info.get("plan_ended")), "time limit",
                   f"scenario {sc.name!r}: the plan did not end within its {limit} steps")
        risk = env.unwrapped.plan_risk()
        fail.check(risk is not None and "min_distance_m" in risk, "risk",
                   f"scenario {sc.name!r}: no collision-risk metrics after the plan")
    env.close()
    return scenarios
