"""Conformance check of dynamics plugins (:func:`check_dynamics`, :mod:`harness.testing`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.testing.base import Failer, check_metadata, instantiate, plugin_name, resolve_plugin


def check_dynamics(dynamics: Any, *, steps: int = 30, seed: int = 0, **params: Any) -> None:
    """Check a dynamics class (or registry name, or instance) against
    :class:`harness.dynamics.Dynamics` for every action type it claims: its action space,
    finite moves no longer than physics allows at the env's speed scale, the same moves from
    the same reset and actions (determinism), ``action_directions`` for direction control,
    and that it runs inside ``harness/VesselNav-v0`` (Gymnasium's ``check_env``)."""
    from gymnasium import spaces

    obj = resolve_plugin("dynamics", dynamics)
    fail = Failer("dynamics", plugin_name(obj))
    caps = check_metadata("dynamics", obj, fail)
    control = caps.get("control", "direction")
    fail.check(control in ("direction", "rudder"), "capabilities",
               f"control must be 'direction' or 'rudder', got {control!r}")
    for action_type in sorted(caps["action_types"]):
        runs = []
        for _ in range(2):
            inst = instantiate("dynamics", obj, params, fail)
            for meth in ("bind", "action_space", "reset", "step", "state"):
                fail.check(callable(getattr(inst, meth, None)), "protocol",
                           f"method {meth}() is missing (see harness.dynamics.Dynamics)")
            inst.bind(action_type=action_type, velocity=0.001, time_step=20.0, latitude=44.6)
            space = inst.action_space()
            want = spaces.Discrete if action_type == "discrete" else spaces.Box
            fail.check(isinstance(space, want), "action space",
                       f"{action_type} actions need a {want.__name__} space, got {space!r}")
            dirs = inst.action_directions()
            if control == "direction" and action_type == "discrete":
                fail.check(dirs is not None and len(dirs) == space.n, "action directions",
                           "direction control with discrete actions must give one (east, "
                           "north) direction per action")
            space.seed(seed)
            inst.reset(90.0)
            moves = []
            for _ in range(steps):
                d = inst.step(space.sample())
                fail.check(len(d) == 2 and all(math.isfinite(float(v)) for v in d), "finite moves",
                           f"step() must return (dlon, dlat) finite degrees, got {d!r}")
                # no faster than 3x the kinematic diagonal (0.001 deg per axis per step)
                fail.check(math.hypot(*d) <= 3 * math.sqrt(2) * 0.001, "speed",
                           f"a move of {math.hypot(*d):.3g} degrees in one 20-s step is faster "
                           "than 3x the env's kinematic speed")
                moves.append((float(d[0]), float(d[1])))
            runs.append(moves)
        fail.check(runs[0] == runs[1], "determinism",
                   "the same reset and actions gave different moves")
    # inside the env (the first action type claimed)
    from gymnasium.utils.env_checker import check_env

    from harness.testing.base import make_check_env

    env = make_check_env(sorted(caps["action_types"])[0], dynamics=obj, dynamics_params=params)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=seed)
    fail.check(env.observation_space.contains(obs), "observation", "reset() gave an "
               "observation outside the observation space")
    np.asarray(env.step(env.action_space.sample())[0])
