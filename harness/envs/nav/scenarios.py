"""A scenario set as one environment: each plan is the next scenario.

:class:`ScenarioEnv` holds one ``harness/VesselNav-v0`` per scenario (built when first
needed; same observation and action spaces) and hands plans out in turn: plan ``i`` is
scenario ``i mod n``. A plan starts at the scenario's origin with the goal as destination
along the scenario's ``path`` (``None``: the env's planner plans it), without static
obstacles, its target vessels replayed from step 0 of their
tracks, and ends as any plan does, or with outcome ``timeout`` when the scenario's time
limit is reached. ``unwrapped`` is the env of the scenario in progress (what agents,
``plan_risk`` and the evaluation read). :func:`harness.training.evaluate` with ``plans =
len(scenarios)`` runs each scenario once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np

from harness.envs.views import reset_options
from harness.scenarios import Scenario, scenario_time_step, target_tracks

__all__ = ["ScenarioEnv", "SCENARIO_FIXED", "scenario_env_kwargs", "scenario_problem"]

#: env settings that a scenario fixes (a suite's values for them are not used on scenarios)
SCENARIO_FIXED = ("map", "map_params", "d_max", "d_min", "obstacles", "ais", "traffic",
                  "traffic_ais", "traffic_vessels", "traffic_pattern", "traffic_duration",
                  "traffic_speed", "traffic_seed", "time_step", "plan_attempts", "seed")


def scenario_env_kwargs(scenario: Scenario, settings: dict[str, Any]) -> dict[str, Any]:
    """``harness/VesselNav-v0`` keyword arguments for ``scenario``: ``settings`` (the
    suite's env, planner and action settings) without :data:`SCENARIO_FIXED`, plus the
    scenario's map, traffic and time step."""
    kw = {k: v for k, v in settings.items() if k not in SCENARIO_FIXED}
    velocity = float(kw.get("velocity", 0.001))
    time_step = scenario_time_step(scenario, velocity)
    return {**kw, "map": scenario.map, "map_params": dict(scenario.map_params) or None,
            "obstacles": 0, "traffic": "ais", "traffic_ais": target_tracks(scenario, time_step),
            "time_step": time_step}


def scenario_problem(scenario: Scenario, settings: dict[str, Any]) -> str | None:
    """Why ``scenario`` cannot run with the env ``settings`` (``None`` when it can): a target
    that moves more than a quarter of the view per step (the env's traffic rule; the time
    step follows from the own speed, so only a larger view or a slower target helps)."""
    from harness.envs.nav.traffic import jump_limit_px, jump_px
    from harness.maps import load_map

    velocity = float(settings.get("velocity", 0.001))
    view = int(settings.get("view_size", 51))
    res = load_map(scenario.map, **scenario.map_params).resolution
    tracks = target_tracks(scenario, scenario_time_step(scenario, velocity))
    jump = jump_px(tracks, range(len(tracks)), res)
    if jump > jump_limit_px(view // 2):
        return (f"scenario {scenario.name!r}: a target moves up to {jump:.1f} px per step, "
                f"more than a quarter of the {view}-px view; use view_size >= "
                f"{2 * (math.floor(2 * jump) + 1) + 1}")
    return None


class ScenarioEnv(gymnasium.Env):
    """Round-robin over ``scenarios``, one plan each; see the module docstring.

    ``make_env(scenario)`` builds a scenario's env (default: ``harness/VesselNav-v0`` with
    :func:`scenario_env_kwargs` of ``settings``).
    """

    def __init__(self, scenarios: list[Scenario], settings: dict[str, Any] | None = None,
                 make_env: Callable[[Scenario], Any] | None = None):
        if not scenarios:
            raise ValueError("a scenario env needs at least one scenario")
        self.scenarios = list(scenarios)
        self._settings = dict(settings or {})
        self._make = make_env or self._default_make
        self._envs: dict[int, Any] = {}
        self._limits: dict[int, int] = {}
        first = self._env(0)
        self.observation_space = first.observation_space
        self.action_space = first.action_space
        self.metadata = getattr(first, "metadata", {})
        self.render_mode = getattr(first, "render_mode", None)
        self._active = 0
        self._started = False
        self._plan_over = True
        self._running = False
        self._plan_steps = 0
        self._seed: int | None = None

    def _default_make(self, scenario: Scenario) -> Any:
        from harness.envs import register_envs

        register_envs()

        return gymnasium.make("harness/VesselNav-v0", **scenario_env_kwargs(scenario, self._settings))

    def _env(self, i: int) -> Any:
        env = self._envs.get(i)
        if env is None:
            env = self._envs[i] = self._make(self.scenarios[i])
            if i and (env.observation_space != self._envs[0].observation_space
                      or env.action_space != self._envs[0].action_space):
                raise ValueError(f"scenario {self.scenarios[i].name!r} gives other observation or "
                                 "action spaces than the first scenario (same view and action "
                                 "settings needed)")
            self._limits[i] = max(1, int(math.ceil(
                self.scenarios[i].time_limit_s / env.unwrapped.time_step - 1e-9)))
        return env

    @property
    def unwrapped(self) -> Any:  # the env of the scenario in progress
        return self._env(self._active).unwrapped

    @property
    def scenario(self) -> Scenario:
        """The scenario of the plan in progress."""
        return self.scenarios[self._active]

    def step_limit(self, i: int) -> int:
        """Env steps scenario ``i`` may take (its time limit on its env's clock)."""
        self._env(i)
        return self._limits[i]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        options = reset_options(options)
        if seed is not None:
            self._seed, self._started = int(seed), False
        if not self._started:
            self._active, self._started, new = 0, True, True
        elif self._plan_over or self._running or options.pop("new_plan", False):
            self._active, new = (self._active + 1) % len(self.scenarios), True
        else:
            new = False
        env = self._env(self._active)
        if new:
            sc = self.scenarios[self._active]
            plan = {"origin": sc.origin, "destination": sc.goal, "obstacles": (),
                    "path": None if sc.path is None else np.asarray(sc.path, dtype=np.float64)}
            env_seed = None
            if self._seed is not None:
                env_seed = int(np.random.SeedSequence([self._seed, self._active]).generate_state(1)[0])
            obs, info = env.reset(seed=env_seed, options={"plan": plan, "traffic_start": 0})
            self._plan_steps = 0
        else:
            obs, info = env.reset()
        self._plan_over, self._running = False, True
        return obs, {**info, "scenario": self.scenario.name}

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self._env(self._active).step(action)
        self._plan_steps += 1
        info = {**info, "scenario": self.scenario.name}
        if not (terminated or truncated) and self._plan_steps >= self.step_limit(self._active):
            truncated = True
            info.update(outcome="timeout", plan_ended=True, plan_success=False)
        if terminated or truncated:
            self._running = False
            self._plan_over = bool(info.get("plan_ended", True))
        return obs, reward, terminated, truncated, info

    def render(self) -> Any:
        return self._env(self._active).render()

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
