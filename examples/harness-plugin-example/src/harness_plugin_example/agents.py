"""``wall-follower``: a bug-style heuristic on the local view; learns nothing.

Each step it looks along every move direction in the local view (the vessel is the centre
pixel; land, the map edge and obstacles block) and measures the free distance up to
``lookahead`` pixels. While the move best aligned with the goal is free it takes it
(*go-to-goal*). When that move is blocked it *follows the wall*: it picks a side once
(the side whose nearest free direction is closer to the goal direction), then turns away
from the goal direction on that side until a direction is free, and keeps that side until
the goal direction is free again. No goal in view: it keeps its last heading when free,
else the freest direction.

Observations: single-channel views (water 0, land 128, obstacle 77, goal 255) or the
three-layer views (land, obstacle, goal), as ``harness/VesselNav-v0`` makes them. Discrete
actions use the environment's ``action_directions`` (``EnvSpec``; without one, an
8-action space is taken to be VesselNav's compass N, NE, ... NW); continuous actions
are unit-speed ``(v_east, v_north)`` headings from 16 candidate directions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from harness.agents import AgentConfig, BaseAgent, EnvSpec, check_range, hp
from harness.errors import ConfigError

LAND, OBSTACLE = 128, 77


@dataclass
class WallFollowerConfig(AgentConfig):
    lookahead: float = hp(8.0, "free distance (view pixels) a direction needs to count as open")
    epsilon: float = hp(0.0, "probability of a random action when exploring (act(explore=True))")
    continuous_directions: int = hp(16, "candidate headings for continuous actions")

    def __post_init__(self) -> None:
        check_range("agent 'wall-follower'", "lookahead", self.lookahead, 0.0, None, lo_open=True)
        check_range("agent 'wall-follower'", "epsilon", self.epsilon, 0.0, 1.0)
        check_range("agent 'wall-follower'", "continuous_directions",
                    self.continuous_directions, 4, 360)


class WallFollower(BaseAgent):
    """Steer at the goal; follow the edge of land or obstacles in the way (bug heuristic)."""

    name: ClassVar[str] = "wall-follower"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False}
    Config: ClassVar[type] = WallFollowerConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: WallFollowerConfig = self.config
        if self.action_type == "discrete":
            dirs = self.env_spec.action_directions
            if dirs is None:
                if self.n_actions != 8:
                    raise ConfigError("agent 'wall-follower' needs the action directions of a "
                                      f"{self.n_actions}-action environment; build it with "
                                      "harness.agents.make_agent(name, env)")
                from harness.dynamics import ACTION_DIRECTIONS as dirs
            dirs = np.asarray(dirs, dtype=float)
        else:
            ang = np.arange(c.continuous_directions) * (2 * math.pi / c.continuous_directions)
            dirs = np.column_stack([np.sin(ang), np.cos(ang)])  # clockwise from north
        norms = np.linalg.norm(dirs, axis=1, keepdims=True)
        self.unit = np.divide(dirs, norms, out=np.zeros_like(dirs), where=norms > 0)
        self.angles = np.arctan2(self.unit[:, 0], self.unit[:, 1])  # compass angle, radians
        # ray sample offsets (rows, cols) along every direction, every half pixel
        steps = np.arange(1, int(math.ceil(2 * c.lookahead)) + 1) / 2.0
        self._ray_rows = -np.outer(self.unit[:, 1], steps)  # north is row - 1
        self._ray_cols = np.outer(self.unit[:, 0], steps)
        self._ray_dist = steps
        self.side = 0  # 0: go to goal; +1 / -1: following a wall, turning clockwise / counter-
        self.heading = -1  # index of the last direction taken

    # -- perception --------------------------------------------------------------------
    def _layers(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        o = np.asarray(obs)
        if o.ndim == 3 and o.shape[0] >= 3:
            return (o[0] > 0) | (o[1] > 0), o[2] == 255
        img = o[0] if o.ndim == 3 else o
        return (img == LAND) | (img == OBSTACLE), img == self.env_spec.goal_value

    def _centre(self, img: np.ndarray) -> tuple[float, float] | None:
        if self.env_spec.agent_value is None:
            return (img.shape[0] - 1) / 2.0, (img.shape[1] - 1) / 2.0
        rows, cols = np.nonzero(img == self.env_spec.agent_value)
        return (float(rows.mean()), float(cols.mean())) if rows.size else None

    def clearance(self, blocked: np.ndarray, centre: tuple[float, float]) -> np.ndarray:
        """Free distance (pixels, up to ``lookahead``) along every action direction."""
        h, w = blocked.shape
        r = np.floor(centre[0] + 0.5 + self._ray_rows).astype(int)
        c = np.floor(centre[1] + 0.5 + self._ray_cols).astype(int)
        outside = (r < 0) | (r >= h) | (c < 0) | (c >= w)
        hit = outside.copy()
        hit[~outside] = blocked[r[~outside], c[~outside]]
        first = np.where(hit.any(axis=1), hit.argmax(axis=1), hit.shape[1])
        return np.where(first < hit.shape[1], self._ray_dist[np.minimum(first, hit.shape[1] - 1)]
                        - 0.5, self.config.lookahead)

    # -- acting -------------------------------------------------------------------------
    def _choose(self, obs: np.ndarray) -> int:
        blocked, goal = self._layers(obs)
        img = np.asarray(obs)[0]
        centre = self._centre(img)
        if centre is None:
            return int(self.rng.integers(len(self.unit)))
        free = self.clearance(blocked, centre) >= self.config.lookahead - 1e-9
        rows, cols = np.nonzero(goal)
        if rows.size == 0:  # no goal in view: keep going, else the freest direction
            if self.heading >= 0 and free[self.heading]:
                return self.heading
            return int(np.argmax(self.clearance(blocked, centre)))
        v_east, v_north = cols.mean() - centre[1], centre[0] - rows.mean()
        if v_east == 0 and v_north == 0:
            return self.heading if self.heading >= 0 else 0
        goal_angle = math.atan2(v_east, v_north)
        # signed turn from the goal direction to each action direction, in (-pi, pi]
        turn = (self.angles - goal_angle + math.pi) % (2 * math.pi) - math.pi
        best = int(np.argmin(np.abs(turn)))
        if free[best]:
            self.side = 0
            return best
        if not free.any():
            return int(np.argmax(self.clearance(blocked, centre)))
        if self.side == 0:  # start following: the side with the smaller detour
            cw = np.where(free & (turn >= 0), turn, np.inf).min()
            ccw = np.where(free & (turn <= 0), -turn, np.inf).min()
            self.side = 1 if cw <= ccw else -1
        # turn on our side: clockwise (+) or counter-clockwise (-) from the goal direction
        sweep = (self.side * turn) % (2 * math.pi)
        return int(np.argmin(np.where(free, sweep, np.inf)))

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        if explore and self.config.epsilon > 0 and self.rng.random() < self.config.epsilon:
            return self.random_action()
        i = self._choose(obs)
        self.heading = i
        if self.action_type == "discrete":
            return i
        return np.clip(self.unit[i], self.action_low, self.action_high).astype(np.float32)

    def begin_episode(self) -> None:
        self.side = 0
        self.heading = -1

    # -- checkpoints: the little state there is ------------------------------------------------
    def _state(self) -> dict[str, Any]:
        return {"side": self.side, "heading": self.heading}

    def _load_state(self, state: Mapping[str, Any]) -> None:
        self.side = int(state["side"])
        self.heading = int(state["heading"])
