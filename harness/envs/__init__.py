"""Gymnasium environments: ``harness/VesselNav-v0`` and ``harness/GridWorld-v0``; the
PettingZoo ParallelEnv ``harness/MultiVesselNav-v0`` (:func:`make_multi`, or
``harness.envs.multi_vessel_v0.parallel_env``).

The Gymnasium ones are registered when ``harness`` is imported (see :func:`register_envs`);
importing this package loads Gymnasium but not the environment modules.
"""

from __future__ import annotations

from typing import Any

#: Gymnasium id -> entry point
ENV_IDS: dict[str, str] = {
    "harness/VesselNav-v0": "harness.envs.nav.env:VesselNavEnv",
    "harness/GridWorld-v0": "harness.envs.grid_world:GridWorldEnv",
}

#: PettingZoo (ParallelEnv) id -> entry point, for :func:`make_multi`
MULTI_ENV_IDS: dict[str, str] = {
    "harness/MultiVesselNav-v0": "harness.envs.multi.env:MultiVesselNavEnv",
}

__all__ = ["ENV_IDS", "MULTI_ENV_IDS", "register_envs", "make_multi", "VesselNavEnv",
           "GridWorldEnv", "MultiVesselNavEnv"]


def make_multi(env_id: str = "harness/MultiVesselNav-v0", **kwargs: Any) -> Any:
    """Build a registered multi-agent (PettingZoo ParallelEnv) environment by id, e.g.
    ``make_multi("harness/MultiVesselNav-v0", map="halifax", ego=4, traffic="synthetic")``."""
    import importlib

    from harness.errors import ConfigError

    entry = MULTI_ENV_IDS.get(env_id)
    if entry is None:
        raise ConfigError(f"no multi-agent environment {env_id!r}; known: "
                          f"{', '.join(MULTI_ENV_IDS)}")
    module, _, cls = entry.partition(":")
    return getattr(importlib.import_module(module), cls)(**kwargs)


def register_envs() -> None:
    """Register the harness environments with Gymnasium (idempotent)."""
    import gymnasium

    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


def __getattr__(name: str) -> Any:
    if name == "VesselNavEnv":
        from harness.envs.nav.env import VesselNavEnv

        return VesselNavEnv
    if name == "GridWorldEnv":
        from harness.envs.grid_world import GridWorldEnv

        return GridWorldEnv
    if name == "MultiVesselNavEnv":
        from harness.envs.multi.env import MultiVesselNavEnv

        return MultiVesselNavEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
