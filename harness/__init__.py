"""vessel-harness: benchmark harness for deep-RL autonomous-vessel navigation agents.

``import harness`` registers the Gymnasium ids ``harness/VesselNav-v0`` and
``harness/GridWorld-v0`` (it imports Gymnasium to do so: ~0.15 s, measured, which an earlier
import hook saved at the price of patching Gymnasium's loader; plain registration is what a
reader expects). ``gymnasium.make("harness:harness/VesselNav-v0")`` imports and registers in one
call, Gymnasium's own convention for environments of other packages.
"""

from __future__ import annotations

from harness.hookspecs import hookimpl

__version__ = "0.1.0"
__all__ = ["__version__", "hookimpl"]


def _register_gymnasium_envs() -> None:
    from harness.envs import register_envs

    register_envs()


_register_gymnasium_envs()
