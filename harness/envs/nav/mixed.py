"""Several navigation environments behind one: training (or testing) on a mix of maps.

:class:`MixedMapEnv` holds one environment per map (same observation and action spaces)
and hands plans out in turn: plan ``i`` of the mix is drawn on map ``i mod n``, so every
map gets the same share and the sequence is fixed by the seed. A plan that spans several
episodes (``episode="goal"``) stays on its map until it ends; a plan abandoned by an early
reset counts as ended. ``unwrapped`` is the
environment of the plan in progress, so what agents and augmentations read from it
(``action_type``, ``local_view``, ...) belongs to the map the episode ran on.

A suite asks for it with the ``mix`` map: ``{name: mix, label: three-harbours, params:
{maps: [boston, rotterdam, sydney]}}`` (docs/maps.md).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from harness.envs.views import reset_options

__all__ = ["MixedMapEnv"]


class MixedMapEnv(gymnasium.Env):
    """Round-robin over ``envs`` by plan; see the module docstring."""

    def __init__(self, envs: list[Any], names: list[str] | None = None):
        if len(envs) < 2:
            raise ValueError("a map mix needs at least two environments")
        first = envs[0]
        for env in envs[1:]:
            if env.observation_space != first.observation_space or env.action_space != first.action_space:
                raise ValueError("the maps of a mix must give the same observation and action "
                                 "spaces (same view size, action type and env settings)")
        self.envs = list(envs)
        self.names = list(names) if names is not None else [str(i) for i in range(len(envs))]
        self.observation_space = first.observation_space
        self.action_space = first.action_space
        self.metadata = getattr(first, "metadata", {})
        self.render_mode = getattr(first, "render_mode", None)
        self._active = 0
        self._started = False  # a plan has been handed out since the last seed
        self._plan_over = True
        self._running = False  # an episode is in progress (a reset now abandons its plan)
        self._seeds: list[int | None] = [None] * len(envs)

    @property
    def unwrapped(self) -> Any:  # the env of the plan in progress
        return self.envs[self._active].unwrapped

    @property
    def active_map(self) -> str:
        return self.names[self._active]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        options = reset_options(options)
        if seed is not None:
            # one plan stream per map, each from its own seed derived from this one
            children = np.random.SeedSequence(int(seed)).generate_state(len(self.envs), dtype=np.uint32)
            self._seeds = [int(s) for s in children]
            self._started = False
            self._plan_over = True
        if not self._started:
            self._active, self._started = 0, True
        elif self._plan_over or self._running or options.get("new_plan"):
            self._active = (self._active + 1) % len(self.envs)
        options.pop("new_plan", None)
        env_seed, self._seeds[self._active] = self._seeds[self._active], None
        obs, info = self.envs[self._active].reset(seed=env_seed, options=options or None)
        self._plan_over, self._running = False, True
        return obs, {**info, "map": self.active_map}

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.envs[self._active].step(action)
        if terminated or truncated:
            self._running = False
            self._plan_over = bool(info.get("plan_ended", True))
        return obs, reward, terminated, truncated, {**info, "map": self.active_map}

    def render(self) -> Any:
        return self.envs[self._active].render()

    def close(self) -> None:
        for env in self.envs:
            env.close()
