"""The settings of ``harness/MultiVesselNav-v0``, checked without building a map.

:func:`check_multi_settings` is what the suite loader runs for every ``env: {kind: multi}``
cell (README "Limits and errors": settings that would fail at run time are refused at load)
and what the env runs first: unknown keys, the ego count, the traffic (its kind, vessel count,
speed, track points and AIS file) and every VesselNav setting the vessels take.
"""

from __future__ import annotations

import inspect
import os
from typing import Any

from harness.ais.data import check_speed_range
from harness.config import check_number
from harness.envs.nav.settings import check_choice, check_traffic_reports, check_traffic_vessels
from harness.errors import ConfigError

__all__ = ["MAX_EGO", "check_multi_settings"]

#: learning (ego) vessels per episode; each needs a clear origin, a plan and a view per step
MAX_EGO = 1_000


#: VesselNav parameters the multi-vessel env takes (they mean the same as there)
NAV_PARAMS = ("action_type", "velocity", "d_max", "d_min", "agent_radius", "goal_radius",
               "obstacle_radius", "view_size", "goal_box", "max_steps", "max_episodes",
               "view_channels", "goal_draw_scale", "reward_arrive", "reward_land",
               "reward_obstacle", "reward_vanish", "reward_goal_coef", "reward_land_coef",
               "reward_step", "plan_attempts")


def _defaults() -> dict[str, Any]:
    from harness.envs.multi.env import MultiVesselNavEnv

    sig = inspect.signature(MultiVesselNavEnv.__init__)
    return {k: p.default for k, p in sig.parameters.items()
            if k != "self" and p.kind is not p.VAR_KEYWORD}


def check_multi_settings(**params: Any) -> None:
    """:class:`ConfigError` naming the first setting of ``params`` (keyword arguments of
    ``harness/MultiVesselNav-v0`` other than the map, planner and simplifier) that cannot
    work."""
    from harness.envs.nav.env import VesselNavEnv

    defaults = _defaults()
    unknown = sorted(k for k in params if k not in defaults and k not in NAV_PARAMS)
    if unknown:
        raise ConfigError(f"MultiVesselNav has no parameter {', '.join(map(repr, unknown))}; "
                          "see docs/multi-vessel.md for the parameters")
    args = {**defaults, **params}
    ego = check_number("ego", args["ego"], low=0, strict=False, integer=True)
    if ego > MAX_EGO:
        raise ConfigError(f"ego must be at most {MAX_EGO:,} vessels, got {ego:,}")
    traffic = args["traffic"] or ("ais" if args["ais"] is not None else "synthetic")
    check_choice("traffic", traffic, ("synthetic", "ais", "none"))
    from harness.reactive import check_behaviour

    check_behaviour(args["traffic_behaviour"], args["traffic_behaviour_params"])
    vessels = check_traffic_vessels("traffic_vessels", args["traffic_vessels"])
    check_speed_range("traffic_speed", args["traffic_speed"])
    duration = check_number("traffic_duration", args["traffic_duration"], low=0.0)
    step = check_number("time_step", args["time_step"], low=0.0)
    for name in ("ais_max_gap", "ais_max_speed"):
        check_number(name, args[name], low=0.0)
    check_number("traffic_seed", args["traffic_seed"], low=0, strict=False, integer=True)
    if args["max_cycles"] is not None:
        check_number("max_cycles", args["max_cycles"], low=0, integer=True)
    if args["reward_vessel"] is not None:
        check_number("reward_vessel", args["reward_vessel"])
    if args["seed"] is not None:
        check_number("seed", args["seed"], low=0, strict=False, integer=True)
    if traffic == "synthetic":
        check_traffic_reports(20 if vessels is None else vessels, duration, step)
    if traffic == "ais" and isinstance(args["ais"], (str, os.PathLike)):
        from harness.ais.readers import check_ais_file

        check_ais_file(args["ais"])
    vessel_params = {k: v for k, v in params.items() if k in NAV_PARAMS}
    VesselNavEnv.make_settings(obstacles=args["obstacles"], episode="plan", **vessel_params)
