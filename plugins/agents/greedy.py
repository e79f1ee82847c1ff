"""``greedy`` — steer straight at the goal seen in the local view; no learning.

With the planner's intermediate goals this is the "planner only" reference: the RATD the
planner and local view give without any learned avoidance of land or obstacles.

The goal is the set of pixels equal to the environment's goal value (``EnvSpec.goal_value``)
in its goal channel (``EnvSpec.goal_channel``); the agent is the centre pixel, or the pixels equal to
``EnvSpec.agent_value`` in views that are not agent-centred (GridWorld). Discrete: the
action whose (east, north) direction is closest in angle to the goal. Continuous: the
goal direction scaled so its larger component is ``speed``. No goal in view: a random action.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.agents import AgentConfig, BaseAgent, EnvSpec, check_range, hp
from harness.errors import ConfigError


@dataclass
class GreedyConfig(AgentConfig):
    goal_value: int = hp(-1, "pixel value of the goal (-1: the environment's)")
    speed: float = hp(1.0, "continuous actions: the larger component of the action, in (0, 1]")

    def __post_init__(self) -> None:
        check_range("agent 'greedy'", "speed", self.speed, 0.0, 1.0, lo_open=True)
        check_range("agent 'greedy'", "goal_value", self.goal_value, -1, 255)


class Greedy(BaseAgent):
    """Steer straight at the goal in the local view (planner-only reference)."""

    name: ClassVar[str] = "greedy"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False, "controls": {"direction"}}
    Config: ClassVar[type] = GreedyConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: GreedyConfig = self.config
        self.goal_value = c.goal_value if c.goal_value >= 0 else self.env_spec.goal_value
        if self.action_type == "discrete":
            dirs = self.env_spec.action_directions
            if dirs is None:
                raise ConfigError("agent 'greedy' needs the action directions of a discrete "
                                  "environment; build it with harness.agents.make_agent(name, env)")
            dirs = np.asarray(dirs, dtype=float)
            norms = np.linalg.norm(dirs, axis=1, keepdims=True)
            self.unit_dirs = np.divide(dirs, norms, out=np.zeros_like(dirs), where=norms > 0)

    def goal_vector(self, obs: np.ndarray) -> np.ndarray | None:
        """(east, north) in pixels from the agent to the goal's centroid, or None."""
        img = np.asarray(obs)[self.env_spec.goal_channel]
        rows, cols = np.nonzero(img == self.goal_value)
        if rows.size == 0:
            return None
        if self.env_spec.agent_value is None:
            ar, ac = (img.shape[0] - 1) / 2.0, (img.shape[1] - 1) / 2.0
        else:
            arows, acols = np.nonzero(np.asarray(obs)[0] == self.env_spec.agent_value)
            if arows.size == 0:
                return None
            ar, ac = arows.mean(), acols.mean()
        v = np.array([cols.mean() - ac, ar - rows.mean()])
        return v if np.any(v) else None

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        v = self.goal_vector(obs)
        if v is None:
            return self.random_action()
        if self.action_type == "discrete":
            return int(np.argmax(self.unit_dirs @ (v / np.linalg.norm(v))))
        a = v / np.abs(v).max() * self.config.speed
        return np.clip(a, self.action_low, self.action_high).astype(np.float32)
