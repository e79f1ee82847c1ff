"""Gymnasium environments: ``harness/VesselNav-v0`` and ``harness/GridWorld-v0``.

Both are registered when ``harness`` is imported (see :func:`register_envs`); importing
this package loads Gymnasium but not the environment modules.
"""

from __future__ import annotations

from typing import Any

#: Gymnasium id -> entry point
ENV_IDS: dict[str, str] = {
    "harness/VesselNav-v0": "harness.envs.vessel_nav:VesselNavEnv",
    "harness/GridWorld-v0": "harness.envs.grid_world:GridWorldEnv",
}

__all__ = ["ENV_IDS", "register_envs", "VesselNavEnv", "GridWorldEnv"]


def register_envs() -> None:
    """Register the harness environments with Gymnasium (idempotent)."""
    import gymnasium

    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


def __getattr__(name: str) -> Any:
    if name == "VesselNavEnv":
        from harness.envs.vessel_nav import VesselNavEnv

        return VesselNavEnv
    if name == "GridWorldEnv":
        from harness.envs.grid_world import GridWorldEnv

        return GridWorldEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
