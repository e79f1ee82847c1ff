"""``ddpg`` — CVN: Continuous Vessel Navigator, DDPG on the local view (the paper's model).

Actor: the paper CNN -> 2 tanh outputs (v_east, v_north) in [-1, 1]. Critic: a separate
paper CNN whose flattened features are joined with the action before the dense layers ->
Q. Exploration: Ornstein-Uhlenbeck noise (reset at each episode). Target networks: hard
copy every 200 updates as in the paper (``target_update="hard"``) or Polyak averaging with
``tau`` (``"soft"``). Optimisers (the paper is silent): Adam, actor 1e-4, critic 1e-3
(Lillicrap et al. 2016). L2 0.001 on the dense kernels of both networks.

The algorithm is written once, in :mod:`harness_plugins.agents.td3` (as SB3 writes DDPG as
a configuration of TD3): DDPG is TD3 with **one critic** (``n_critics=1``), **no policy
delay** (``policy_delay=1``), **no target-policy smoothing** (``target_noise=0``; an option
here) and **OU exploration noise** with **hard target copies**. One update: the critic
regresses on r + gamma Q'(s', pi'(s')), then the actor maximises Q(s, pi(s)), then the
targets are copied every ``target_update_interval`` updates.

Presets (``harness list --hyperparameters ddpg``): ``paper`` is the ``Config`` defaults
below, the CVN paper's settings; ``default`` (what a suite gets) adds the fixes measured in
issue #12: no L2, a 32-step uniform-random warm-up, a small pre-tanh penalty and, on real
maps, two gradient steps per update call (docs/agents.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from harness.agents import HyperparameterTable, hp
from harness_plugins.agents.td3 import ACTOR_CRITIC_FIXES, NAV_ACTOR_CRITIC, TD3, OUNoise, TD3Config

__all__ = ["DDPG", "DDPGConfig", "HYPERPARAMETERS", "OUNoise"]

#: preset -> map family -> values over DDPGConfig's defaults (reviewed; see docs/agents.md)
HYPERPARAMETERS: HyperparameterTable = {
    "default": {"nav": dict(NAV_ACTOR_CRITIC), "grid": dict(ACTOR_CRITIC_FIXES)},
    "paper": {},  # the Config defaults: the paper's CVN
}


@dataclass
class DDPGConfig(TD3Config):
    """TD3Config with DDPG's defaults (the paper's CVN); every TD3 option stays available."""

    n_critics: int = hp(1, "critics (DDPG: 1; 2 takes the smaller target value, as TD3)")
    policy_delay: int = hp(1, "critic updates per actor update (DDPG: 1)")
    target_update: str = hp("hard", "'hard' (copy every target_update_interval updates, the paper) or 'soft'")
    target_noise: float = hp(0.0, "std of TD3's target-policy smoothing noise (0: none, DDPG)")
    noise: str = hp("ou", "exploration noise: 'ou' (Ornstein-Uhlenbeck, the paper) or 'gaussian'")

    _agent: ClassVar[str] = "ddpg"


class DDPG(TD3):
    """CVN: DDPG with the original CNN for actor and critic, OU exploration noise."""

    name: ClassVar[str] = "ddpg"
    Config: ClassVar[type] = DDPGConfig
    hyperparameter_table: ClassVar[HyperparameterTable] = HYPERPARAMETERS

    @property
    def critic(self):
        """The one critic (``critics[0]``)."""
        return self.critics[0]

    @property
    def critic_target(self):
        return self.critics_target[0]

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: Any = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        self.noise = self.ou  # the name DDPG code and notebooks use
