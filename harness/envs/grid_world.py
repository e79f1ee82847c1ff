"""``harness/GridWorld-v0``: the paper's 10 x 10 motivating experiment for SAR.

A grid of free cells and walls from a ``grid`` map plugin (``toy-horizontal``,
``toy-vertical``, ``toy-diagonal``); each episode draws a new layout of the family
(``resample_layout=True``, the default) or keeps one, places the agent and the target on
distinct, connected free cells, and ends on the target (+1), on a wall or off the field
(-1) or after 50 steps. Each episode is one plan (``plan_ended`` is true on its last
step). The observation is the whole grid as a channel-first ``uint8`` image, so the same
CNN agents and SAR work on it. See docs/environments.md.

Positions and goals are ``(row, col)`` cells; row 0 is the top (north) row.
"""

from __future__ import annotations

import math
import operator
import random
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from harness.config import PluginConfig, build_config, hp
from harness.envs.render import render_grid_frame
from harness.envs.views import (
    GRID_AGENT,
    GRID_FREE,
    GRID_TARGET,
    GRID_WALL,
    discrete_action,
    reset_options,
)
from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap, MapSource

#: observation values
FREE, WALL, AGENT, TARGET = GRID_FREE, GRID_WALL, GRID_AGENT, GRID_TARGET

#: actions: up, down, left, right; (east, north) directions and (d_row, d_col) moves
ACTION_NAMES = ("up", "down", "left", "right")
ACTION_DIRECTIONS = np.array([(0, 1), (0, -1), (-1, 0), (1, 0)], dtype=np.float64)
_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))


#: render modes of the grid world
RENDER_MODES = ("rgb_array",)
#: the reward settings, in the order of ``GridWorldEnv.rewards``
REWARD_KEYS = ("reward_target", "reward_wall", "shaping", "reward_step")


@dataclass
class GridSettings(PluginConfig):
    """The scalar settings of ``harness/GridWorld-v0`` (:mod:`harness.config` style:
    documented fields, checked in ``__post_init__``; ``harness list --params GridWorld-v0``)."""

    resample_layout: bool = hp(True, "draw a new layout of the map's family every episode "
                                     "(False: keep the map's own layout)")
    max_steps: int = hp(50, "steps before an episode times out (>= 1)")
    reward_target: float = hp(1.0, "reward on reaching the target")
    reward_wall: float = hp(-1.0, "reward on hitting a wall or leaving the field")
    shaping: float = hp(0.1, "reward per cell of distance gained towards the target")
    reward_step: float = hp(0.0, "reward added to every step")
    render_mode: str | None = hp(None, "None or rgb_array")
    seed: int | None = hp(None, "default seed of the first reset (>= 0)")

    def __post_init__(self) -> None:
        if self.render_mode is not None and self.render_mode not in RENDER_MODES:
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {self.render_mode!r}")
        try:
            max_steps = operator.index(self.max_steps)
        except TypeError:
            raise ConfigError(f"max_steps must be an integer, got {self.max_steps!r}") from None
        if max_steps < 1:
            raise ConfigError(f"max_steps must be >= 1, got {self.max_steps}")
        self.max_steps = max_steps
        for k in REWARD_KEYS:
            v = getattr(self, k)
            try:
                fv = float(v)
            except (TypeError, ValueError):
                fv = math.nan
            if not math.isfinite(fv):
                raise ConfigError(f"{k} must be a finite number, got {v!r}")
            setattr(self, k, fv)
        seed = self.seed
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                                 or seed < 0):
            raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
        self.seed = None if seed is None else int(seed)

    @classmethod
    def check(cls, **settings: Any) -> GridSettings:
        """The settings checked as the env takes them (keyword names as its ``__init__``);
        :class:`ConfigError` naming the first bad one."""
        return build_config(cls, settings, "env", name_errors=False)


_DEFAULTS = GridSettings()


def _check_layout(layout: Any) -> np.ndarray:
    walls = np.asarray(layout)
    if walls.ndim != 2 or walls.shape[0] < 2 or walls.shape[1] < 2:
        raise ConfigError(f"a grid layout must be a 2-D array of at least 2 x 2 cells, got shape {walls.shape}")
    walls = walls.astype(bool)
    if (~walls).sum() < 2:
        raise ConfigError("a grid layout needs at least two free cells")
    return walls


class GridWorldEnv(gym.Env):
    """The paper's 10 x 10 grid world with walls (``harness/GridWorld-v0``)."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(
        self,
        map: str | MapSource | GeoMap = "toy-horizontal",
        map_params: dict[str, Any] | None = None,
        layout: Any = None,
        resample_layout: bool = _DEFAULTS.resample_layout,
        max_steps: int = _DEFAULTS.max_steps,
        reward_target: float = _DEFAULTS.reward_target,
        reward_wall: float = _DEFAULTS.reward_wall,
        shaping: float = _DEFAULTS.shaping,
        reward_step: float = _DEFAULTS.reward_step,
        render_mode: str | None = _DEFAULTS.render_mode,
        seed: int | None = _DEFAULTS.seed,
    ):
        self.settings: GridSettings = GridSettings.check(
            resample_layout=resample_layout, max_steps=max_steps, reward_target=reward_target,
            reward_wall=reward_wall, shaping=shaping, reward_step=reward_step,
            render_mode=render_mode, seed=seed)
        cfg = self.settings
        self.render_mode = cfg.render_mode
        self.max_steps = cfg.max_steps
        self.rewards = {k: getattr(cfg, k) for k in REWARD_KEYS}
        self._default_seed = cfg.seed

        # -- layouts -----------------------------------------------------------------------
        self.map_name = ""
        self._generator: Any = None
        self._fixed: np.ndarray | None = None
        if layout is not None:
            self._fixed = _check_layout(layout)
            self.map_name = "layout"
        elif isinstance(map, GeoMap):
            self._fixed = _check_layout(map.land)
            self.map_name = map.name
        else:
            source = self._resolve_source(map, map_params)
            self.map_name = getattr(source, "name", "") or type(source).__name__
            gen = getattr(source, "generate", None)
            if cfg.resample_layout and callable(gen):
                self._generator = gen
            else:
                self._fixed = _check_layout(source.load().land)
        if self._fixed is not None:
            shape = self._fixed.shape
        else:
            shape = _check_layout(self._generator(np.random.default_rng(0))).shape
        self.shape = shape

        self.observation_space = spaces.Box(0, 255, (1, *shape), np.uint8)
        self.action_space = spaces.Discrete(4)
        self.action_type = "discrete"
        self.action_directions = ACTION_DIRECTIONS.copy()
        self._rot_table = self._rotation_table()

        self.layout = np.zeros(shape, dtype=bool)
        self._base = np.zeros(shape, dtype=np.uint8)
        self._pending: dict[str, Any] | None = None
        self._plan_seed = 0
        self._seeded = False
        self._episode = 0
        self._plan_id = -1
        self._pos = (0, 0)
        self._goal = (0, 0)
        self._step = 0
        self._over = True

    @staticmethod
    def _resolve_source(map: Any, map_params: dict[str, Any] | None) -> Any:
        if isinstance(map, MapSource):
            if map_params:
                raise ConfigError("map_params cannot be used with a MapSource object")
            return map
        if not isinstance(map, str):
            raise ConfigError(f"map must be a grid map plugin name, a MapSource or a GeoMap, got {map!r}")
        from harness.registry import get_registry

        reg = get_registry()
        try:
            info = reg.info("map", map)
            if info.capabilities.get("env_kind") != "grid":
                raise ConfigError(f"map {map!r} is not a grid map (env_kind="
                                  f"{info.capabilities.get('env_kind')!r}); use it with "
                                  "harness/VesselNav-v0, or pick one of "
                                  + ", ".join(n for n in reg.names("map")
                                              if reg.info("map", n).capabilities.get("env_kind") == "grid"))
            return reg.create("map", map, **(map_params or {}))
        except HarnessError as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(str(exc)) from exc

    def _rotation_table(self) -> np.ndarray:
        dirs = ACTION_DIRECTIONS
        table = np.zeros((4, 4), dtype=np.int64)
        for k in range(4):
            for i, (e, n) in enumerate(dirs):
                for _ in range(k):
                    e, n = -n, e
                table[k, i] = int(np.flatnonzero((dirs[:, 0] == e) & (dirs[:, 1] == n))[0])
        return table

    # -- geometry for augmentations ---------------------------------------------------------
    def rotate_action(self, action: Any, k: int) -> Any:
        """The action matching ``action`` on the grid turned ``k`` quarter turns
        counter-clockwise (``np.rot90(obs, k, axes=(-2, -1))``): up -> left -> down -> right."""
        out = self._rot_table[int(k) % 4][np.asarray(action, dtype=np.int64)]
        return int(out) if np.ndim(out) == 0 else out

    def _inside(self, p: tuple[int, int]) -> bool:
        return 0 <= p[0] < self.shape[0] and 0 <= p[1] < self.shape[1]

    def _blocked(self, p: tuple[int, int]) -> bool:
        return not self._inside(p) or bool(self.layout[p])

    def evaluate_transition(self, prev_position: Any, position: Any, goal: Any) -> tuple[float, bool, str]:
        """``(reward, terminated, outcome)`` of ``prev_position -> position`` had the target
        been ``goal`` (same layout; the step limit is not applied)."""
        prev = (int(prev_position[0]), int(prev_position[1]))
        pos = (int(position[0]), int(position[1]))
        g = (int(goal[0]), int(goal[1]))
        return self._evaluate(prev, pos, g)

    def _evaluate(self, prev: tuple[int, int], pos: tuple[int, int],
                  goal: tuple[int, int]) -> tuple[float, bool, str]:
        rw = self.rewards
        if self._blocked(pos):
            return rw["reward_wall"], True, "hit_land"
        if pos == goal:
            return rw["reward_target"], True, "arrive_destination"
        d0 = math.hypot(prev[0] - goal[0], prev[1] - goal[1])
        d1 = math.hypot(pos[0] - goal[0], pos[1] - goal[1])
        return rw["shaping"] * (d0 - d1) + rw["reward_step"], False, "normal"

    def local_view(self, position: Any, goal: Any) -> np.ndarray:
        """The observation with the agent at ``position`` and the target at ``goal``."""
        return self._render_obs((int(position[0]), int(position[1])), (int(goal[0]), int(goal[1])))

    def goal_in_view(self, position: Any, goal: Any) -> bool:
        """The whole grid is in view: whether ``goal`` is a cell of the grid."""
        return self._inside((int(goal[0]), int(goal[1])))

    def _render_obs(self, pos: tuple[int, int], goal: tuple[int, int]) -> np.ndarray:
        obs = self._base.copy()
        if self._inside(goal):
            obs[goal] = TARGET
        if self._inside(pos):
            obs[pos] = AGENT
        return obs[None]

    # -- episodes -------------------------------------------------------------------------
    def set_plan(self, agent: Any, target: Any, layout: Any = None) -> None:
        """Make the next :meth:`reset` use this agent cell, target cell and (optionally)
        layout instead of drawing them (``reset(options={"plan": {...}})`` does the same)."""
        walls = None if layout is None else _check_layout(layout)
        if walls is not None and walls.shape != self.shape:
            raise ConfigError(f"layout shape {walls.shape} differs from the env's {self.shape}")
        a = (int(agent[0]), int(agent[1]))
        t = (int(target[0]), int(target[1]))
        for what, p in (("agent", a), ("target", t)):
            if not self._inside(p) or (walls is not None and walls[p]):
                raise ConfigError(f"{what} cell {p} is outside the grid or on a wall")
        self._pending = {"agent": a, "target": t, "layout": walls}

    def _episode_rng(self, episode: int) -> random.Random:
        return random.Random((self._plan_seed << 64) | episode)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        options = reset_options(options)
        if seed is None and self._default_seed is not None and not self._seeded:
            seed = self._default_seed
        super().reset(seed=seed)
        if seed is not None or not self._seeded:
            self._plan_seed = int(self.np_random.integers(0, 2**63 - 1))
            self._seeded = True
            self._episode = 0
        if "plan" in options:
            p = dict(options["plan"])
            self.set_plan(p["agent"], p["target"], p.get("layout"))
        rng = self._episode_rng(self._episode)
        self._plan_id = self._episode
        self._episode += 1
        pending, self._pending = self._pending, None
        if pending is not None and pending["layout"] is not None:
            walls = pending["layout"]
        elif self._fixed is not None:
            walls = self._fixed
        else:
            walls = _check_layout(self._generator(np.random.default_rng(rng.getrandbits(64))))
            if walls.shape != self.shape:
                raise ConfigError(f"map {self.map_name!r} generated a {walls.shape} layout, "
                                  f"expected {self.shape}")
        self.layout = walls
        self._base = np.where(walls, WALL, FREE).astype(np.uint8)
        if pending is not None:
            self._pos, self._goal = pending["agent"], pending["target"]
            for what, p in (("agent", self._pos), ("target", self._goal)):
                if walls[p]:
                    raise ConfigError(f"{what} cell {p} is on a wall of the layout")
        else:
            self._pos, self._goal = self._draw_cells(rng, walls)
        self._step = 0
        self._over = False
        info = {"plan_id": self._plan_id, "position": self._pos, "goal": self._goal}
        return self._render_obs(self._pos, self._goal), info

    def _draw_cells(self, rng: random.Random, walls: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
        """Agent and target: distinct free cells joined by a path of free cells."""
        from scipy import ndimage

        labels, _ = ndimage.label(~walls)  # 4-connected free regions
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        cells = np.argwhere((labels > 0) & (sizes[labels] >= 2))
        if not len(cells):
            raise ConfigError(f"layout of {self.map_name!r} has no two connected free cells")
        a = tuple(int(v) for v in cells[int(rng.random() * len(cells))])
        same = np.argwhere(labels == labels[a])
        same = same[(same[:, 0] != a[0]) | (same[:, 1] != a[1])]
        t = tuple(int(v) for v in same[int(rng.random() * len(same))])
        return a, t  # type: ignore[return-value]

    def step(self, action: Any):
        if self._over:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        a = discrete_action(action, ACTION_NAMES)
        prev = self._pos
        dr, dc = _MOVES[a]
        pos = (prev[0] + dr, prev[1] + dc)
        reward, terminated, outcome = self._evaluate(prev, pos, self._goal)
        self._pos = pos
        self._step += 1
        truncated = False
        if not terminated and self._step >= self.max_steps:
            outcome, truncated = "timeout", True
        self._over = terminated or truncated
        info = {"outcome": outcome, "plan_id": self._plan_id, "plan_ended": self._over,
                "plan_success": outcome == "arrive_destination", "position": pos,
                "prev_position": prev, "goal": self._goal, "step_in_episode": self._step}
        return self._render_obs(pos, self._goal), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """``render_mode="rgb_array"``: the grid as an RGB image (20 px per cell)."""
        if self.render_mode != "rgb_array":
            return None
        return render_grid_frame(self)

    @property
    def position(self) -> tuple[int, int]:
        return self._pos

    @property
    def goal(self) -> tuple[int, int]:
        return self._goal
