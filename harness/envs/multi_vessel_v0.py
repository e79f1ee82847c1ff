"""PettingZoo-style entry points of ``harness/MultiVesselNav-v0``::

    from harness.envs import multi_vessel_v0
    env = multi_vessel_v0.parallel_env(map="halifax", ego=4, traffic="synthetic")
    aec = multi_vessel_v0.env(map="halifax", ego=4)  # the AEC (turn-by-turn) wrapper

See docs/multi-vessel.md.
"""

from __future__ import annotations

from typing import Any

from harness.envs.multi.env import MultiVesselNavEnv


def parallel_env(**kwargs: Any) -> MultiVesselNavEnv:
    """The ParallelEnv (every agent acts at once)."""
    return MultiVesselNavEnv(**kwargs)


raw_env = parallel_env


def env(**kwargs: Any) -> Any:
    """The AEC version (``pettingzoo.utils.parallel_to_aec``)."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(MultiVesselNavEnv(**kwargs))
