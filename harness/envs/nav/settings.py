"""The navigation environments' scalar settings and their checks.

:class:`NavSettings` holds every scalar setting of ``harness/VesselNav-v0`` (and of the
vessels of ``harness/MultiVesselNav-v0``): action type, episode mode, view, radii, limits
and rewards. :meth:`NavSettings.check` validates the keyword arguments as the environments
take them and raises :class:`~harness.errors.ConfigError` naming the setting;
:func:`check_number` (the shared one of :mod:`harness.config`) and :func:`check_choice` are
the checks it is built from. Nothing here builds a map, a planner or a raster.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from harness.config import check_number
from harness.errors import ConfigError

__all__ = [
    "checked_action",
    "OUTCOMES", "PLAN_FAILURES", "EPISODE_MODES",
    "VIEW_CHANNELS", "RENDER_MODES", "MAX_OBSTACLES", "MAX_STEPS", "MAX_VIEW", "MAX_VELOCITY",
    "MAX_D_MAX", "MAX_STEP_PX", "MAX_TRAFFIC_VESSELS", "NavSettings",
    "check_choice", "check_step_pixels", "check_traffic_reports",
    "check_traffic_vessels", "documented_params",
]

OUTCOMES = ("arrive_target", "arrive_destination", "hit_land", "hit_obstacle",
            "vanish_target", "timeout", "normal", "hit_vessel")
#: outcomes that end the plan as a failure (``hit_vessel``: a moving traffic vessel)
PLAN_FAILURES = frozenset({"hit_land", "hit_obstacle", "hit_vessel", "vanish_target", "timeout"})

EPISODE_MODES = ("goal", "plan")
VIEW_CHANNELS = ("single", "layers")
RENDER_MODES = ("rgb_array",)
#: upper bounds on settings (README "Limits and errors"): beyond them a plan cannot be drawn or
#: stepped in bounded memory and time
MAX_OBSTACLES = 10_000
MAX_STEPS = 1_000_000
MAX_VIEW = 1_001
#: degrees per axis per step (the default is 0.001) and the largest origin-destination
#: distance of a plan (default 0.02); on a map, a step is also at most MAX_STEP_PX pixels (the
#: map raster is padded by one step on every side)
MAX_VELOCITY = 1.0
MAX_D_MAX = 10.0
MAX_STEP_PX = 1_000
#: moving traffic: vessels (synthetic, or AIS tracks kept); their speed bound is the AIS
#: package's (harness.ais.data.MAX_SPEED_KN)
MAX_TRAFFIC_VESSELS = 10_000
def check_traffic_vessels(name: str, value: Any) -> int | None:
    """``None`` or a vessel count in ``[0, MAX_TRAFFIC_VESSELS]``."""
    if value is None:
        return None
    n = check_number(name, value, low=0, strict=False, integer=True)
    if n > MAX_TRAFFIC_VESSELS:
        raise ConfigError(f"{name} must be at most {MAX_TRAFFIC_VESSELS:,} vessels, got {n:,}")
    return n


def check_traffic_reports(vessels: int, duration: float, time_step: float) -> None:
    """The track points ``vessels`` synthetic vessels make over ``duration`` seconds every
    ``time_step`` seconds stay within the resampling limit (checked at load, not after
    minutes of planning)."""
    from harness.ais.data import MAX_RESAMPLED_POINTS

    reports = vessels * (duration / time_step + 1)
    if reports > MAX_RESAMPLED_POINTS:
        raise ConfigError(f"{vessels:,} vessels for {duration:g} s every {time_step:g} s make "
                          f"{reports:,.0f} track points (limit {MAX_RESAMPLED_POINTS:,}); use fewer "
                          "vessels (traffic_vessels), a shorter traffic_duration or a longer time_step")


def check_step_pixels(velocity: float, resolution: float, map_name: str) -> None:
    """A step of ``velocity`` degrees is at most :data:`MAX_STEP_PX` pixels of a map of
    ``resolution`` degrees per pixel."""
    px = velocity * math.sqrt(2.0) / resolution
    if px > MAX_STEP_PX:
        raise ConfigError(f"velocity {velocity:g} moves {px:,.0f} pixels a step on map "
                          f"{map_name!r} ({resolution:g} degrees a pixel), more than "
                          f"{MAX_STEP_PX:,}; use at most {MAX_STEP_PX * resolution / math.sqrt(2):.3g}")


def check_choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    """``value`` if it is one of ``allowed``; :class:`ConfigError` naming ``name`` otherwise."""
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def check_render_mode(render_mode: Any) -> Any:
    """``None`` or ``"rgb_array"``; :class:`ConfigError` otherwise."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    return render_mode


@dataclass(frozen=True)
class NavSettings:
    """The checked scalar settings of a navigation environment (attribute names as the env
    exposes them: ``episode`` is :attr:`episode_mode`, ``obstacles`` :attr:`n_obstacles`,
    ``seed`` :attr:`default_seed`)."""

    action_type: str
    episode_mode: str
    view_channels: str
    render_mode: str | None
    velocity: float
    d_max: float
    agent_radius: float
    goal_radius: float
    obstacle_radius: float
    d_min: float
    n_obstacles: int
    view_size: int
    half: int
    goal_box: int
    max_steps: int
    max_episodes: int
    goal_draw_scale: float
    plan_attempts: int
    rewards: dict[str, float]
    default_seed: int | None

    @classmethod
    def check(cls, *, action_type: Any, episode: Any, view_channels: Any, render_mode: Any,
              velocity: Any, d_max: Any, agent_radius: Any, goal_radius: Any,
              obstacle_radius: Any, d_min: Any, obstacles: Any, view_size: Any,
              goal_box: Any, max_steps: Any, max_episodes: Any, goal_draw_scale: Any,
              plan_attempts: Any, reward_arrive: Any, reward_land: Any,
              reward_obstacle: Any, reward_vanish: Any, reward_goal_coef: Any,
              reward_land_coef: Any, reward_step: Any, seed: Any) -> NavSettings:
        """Check the settings (keyword names as ``harness/VesselNav-v0`` takes them);
        raises :class:`ConfigError` naming the first bad one."""
        action_type = check_choice("action_type", action_type, ("discrete", "continuous"))
        episode_mode = check_choice("episode", episode, EPISODE_MODES)
        view_channels = check_choice("view_channels", view_channels, VIEW_CHANNELS)
        render_mode = check_render_mode(render_mode)
        velocity = check_number("velocity", velocity, low=0.0)
        d_max = check_number("d_max", d_max, low=0.0)
        if velocity > MAX_VELOCITY:
            raise ConfigError(f"velocity must be at most {MAX_VELOCITY:g} degrees per step, got "
                              f"{velocity:g}")
        if d_max > MAX_D_MAX:
            raise ConfigError(f"d_max must be at most {MAX_D_MAX:g} degrees (plans are drawn "
                              f"within d_max of their origin), got {d_max:g}")
        agent_radius = check_number("agent_radius", agent_radius, low=0.0, strict=False)
        goal_radius = check_number("goal_radius", goal_radius, low=0.0)
        obstacle_radius = check_number("obstacle_radius", obstacle_radius, low=0.0, strict=False)
        d_min = (goal_radius + agent_radius if d_min is None
                 else check_number("d_min", d_min, low=0.0, strict=False))
        if d_min >= d_max:
            raise ConfigError(f"d_min ({d_min}) must be smaller than d_max ({d_max})")
        n_obstacles = check_number("obstacles", obstacles, low=0, strict=False, integer=True)
        n_view = check_number("view_size", view_size, low=0, integer=True)
        if n_view % 2 == 0:
            raise ConfigError(f"view_size must be odd (the vessel is the centre pixel), got {view_size}")
        half = n_view // 2
        n_box = check_number("goal_box", goal_box, low=0, integer=True)
        if n_box > half:
            raise ConfigError(f"goal_box ({goal_box} px) must be at most half the view ({half} px)")
        n_steps = check_number("max_steps", max_steps, low=0, integer=True)
        n_episodes = check_number("max_episodes", max_episodes, low=0, integer=True)
        draw_scale = check_number("goal_draw_scale", goal_draw_scale, low=0.0)
        attempts = check_number("plan_attempts", plan_attempts, low=0, integer=True)
        rewards = {k: float(check_number(k, v)) for k, v in dict(
            reward_arrive=reward_arrive, reward_land=reward_land, reward_obstacle=reward_obstacle,
            reward_vanish=reward_vanish, reward_goal_coef=reward_goal_coef,
            reward_land_coef=reward_land_coef, reward_step=reward_step).items()}
        default_seed = None if seed is None else check_number("seed", seed, low=0, strict=False,
                                                              integer=True)
        if n_obstacles > MAX_OBSTACLES:
            raise ConfigError(f"obstacles must be at most {MAX_OBSTACLES:,} per plan (each is "
                              f"drawn into the plan's raster and checked every step), got "
                              f"{n_obstacles:,}")
        if n_steps > MAX_STEPS or n_episodes > MAX_STEPS:
            raise ConfigError(f"max_steps and max_episodes must be at most {MAX_STEPS:,}")
        if n_view > MAX_VIEW:
            raise ConfigError(f"view_size must be at most {MAX_VIEW} px, got {n_view}")
        return cls(action_type=action_type, episode_mode=episode_mode,
                   view_channels=view_channels, render_mode=render_mode, velocity=velocity,
                   d_max=d_max, agent_radius=agent_radius, goal_radius=goal_radius,
                   obstacle_radius=obstacle_radius, d_min=d_min, n_obstacles=n_obstacles,
                   view_size=n_view, half=half, goal_box=n_box, max_steps=n_steps,
                   max_episodes=n_episodes, goal_draw_scale=draw_scale, plan_attempts=attempts,
                   rewards=rewards, default_seed=default_seed)


def documented_params(env_cls: type) -> list[dict[str, Any]]:
    """Name, default, type and doc of every keyword of ``env_cls.__init__``, the docs read from
    the class docstring's reference (``name`` (default ``X``) then an indented description:
    Gymnasium's convention, which ``harness/VesselNav-v0`` follows), in the shape of
    :func:`harness.config.config_params` (``harness list --params VesselNav-v0``)."""
    import inspect
    import re

    doc = inspect.getdoc(env_cls) or ""
    entries: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in doc.splitlines():
        m = re.match(r"^``(\w+)`` \(default ``.*``\)\s*$", line)
        if m:
            current = entries.setdefault(m.group(1), [])
        elif current is not None and line.startswith("    ") and line.strip():
            current.append(line.strip())
        elif current is not None and not line.strip():
            continue
        else:
            current = None
    out = []
    for name, p in inspect.signature(env_cls.__init__).parameters.items():
        if name == "self" or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        default = None if p.default is inspect.Parameter.empty else p.default
        out.append({"name": name, "default": default, "type": str(p.annotation),
                    "doc": " ".join(entries.get(name, []))})
    return out


def checked_action(space: Any, action: Any) -> Any:
    """``action`` when it is valid for the dynamics' action space; ValueError otherwise."""
    import gymnasium as gym
    import numpy as np

    from harness.envs.views import real_array

    if isinstance(space, gym.spaces.Discrete):
        try:
            a = int(action)
        except (TypeError, ValueError):
            raise ValueError(f"invalid action {action!r}: expected an integer in "
                             f"[0, {space.n})") from None
        if not 0 <= a < space.n or a != action:
            raise ValueError(f"invalid action {action!r}: expected an integer in [0, {space.n})")
        return a
    arr = real_array(action).reshape(-1)  # a complex action is refused, not cut to its real part
    if arr.shape != space.shape or not np.isfinite(arr).all() or np.abs(arr).max() > 1.0 + 1e-6:
        raise ValueError(f"invalid action {arr.tolist()}: expected {space.shape[0]} finite "
                         "numbers in [-1, 1]")
    return arr
