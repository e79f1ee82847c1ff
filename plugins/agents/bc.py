"""``bc`` — behaviour cloning from an offline dataset (a Minari dataset id).

The agent imitates the actions of a dataset written by ``harness dataset export`` (e.g. 1,000
plans of ``avoid`` on Halifax): the paper CNN (``harness.agents.nets``; DQN's network for
discrete actions, the actor for continuous ones) maps a view to the dataset's action —
cross-entropy over the discrete actions, mean squared error on continuous ones — and acts
with the most likely (discrete) or the predicted (continuous) action.

With a dataset it learns from the dataset only: ``observe`` keeps nothing of what it sails. In
a suite the training plans pace its updates (one minibatch of ``batch_size`` dataset steps per
update, as many updates as any learner's) and its kept batch is chosen on test plans like any
learner's, so it sits on the same leaderboard. The dataset's observation and action spaces
must be the env's (the same map view, frames and action type). Without one it clones the
transitions it is given with ``observe`` (demonstrations fed from code); in a suite those are
its own actions, so it says so in a warning.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F

from harness.agents import OffPolicyAgent, OffPolicyConfig
from harness.agents.nets import Actor, QNetwork, adam, param_groups
from harness.config import check_range, hp
from harness.errors import ConfigError, warn

__all__ = ["BC", "BCConfig"]


@dataclass
class BCConfig(OffPolicyConfig):
    dataset: str = hp("", "the Minari dataset id to imitate (written by `harness dataset export`); empty: clone the transitions given to observe()")
    lr: float = hp(3e-4, "Adam learning rate")
    l2: float = hp(0.0, "L2 weight decay")
    batch_size: int = hp(64, "dataset steps per update")
    buffer_size: int = hp(10_000, "without a dataset: the transitions kept from observe()")
    learning_starts: int = hp(0, "without a dataset: transitions observed before the first update")

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range(self.owner, "lr", self.lr, 0.0, lo_open=True)
        check_range(self.owner, "l2", self.l2, 0.0)

    _agent: ClassVar[str] = "bc"


class BC(OffPolicyAgent):
    """behaviour cloning of an offline Minari dataset (harness dataset export)."""

    name: ClassVar[str] = "bc"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": True}
    Config: ClassVar[type] = BCConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: Any = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        from harness.integrations.minari import load_transitions

        c: BCConfig = self.config
        self.data_obs = self.data_actions = None
        self.data_rng = np.random.default_rng(self.seed + 2)
        if not c.dataset:
            warn("agent 'bc' has no dataset: it clones the transitions given to observe(), in a "
                 "suite its own actions; set params: {dataset: ID} (harness dataset export)")
            return
        obs, acts, obs_space, act_space = load_transitions(c.dataset)
        if obs_space != observation_space or act_space != action_space:
            raise ConfigError(f"agent 'bc': dataset {c.dataset!r} has observations {obs_space} and "
                              f"actions {act_space}, this env {observation_space} and "
                              f"{action_space}; export the dataset with the suite's env settings")
        self.data_obs, self.data_actions = obs, acts

    def _networks(self) -> dict[str, torch.nn.Module]:
        c: BCConfig = self.config
        if self.action_type == "discrete":
            return {"policy": QNetwork(self.obs_shape, self.n_actions, c.net, self.centre)}
        return {"policy": Actor(self.obs_shape, self.action_dim, c.net, self.centre)}

    def _optimizers(self) -> dict[str, torch.optim.Optimizer]:
        c: BCConfig = self.config
        return {"optimizer": adam(param_groups(self.policy, c.l2), c.lr)}

    def observe(self, transitions: Any) -> None:
        if self.data_obs is None:  # no dataset: the demonstrations it is given
            super().observe(transitions)

    def _act(self, obs: np.ndarray, explore: bool = False) -> Any:
        with self.inference():
            out = self.policy(self.views(np.asarray(obs)[None])).float()
        if self.action_type == "discrete":
            return int(out.argmax(1).item())
        return np.clip(out[0].cpu().numpy(), self.action_low, self.action_high)

    def _update(self) -> dict[str, float]:
        c: BCConfig = self.config
        if self.data_obs is not None:
            idx = self.data_rng.integers(len(self.data_obs), size=c.batch_size)
            obs, actions = self.views(self.data_obs[idx]), self.data_actions[idx]
        else:
            b = self.sample()
            if b is None:
                return {}
            obs, actions = b.observations, b.actions
        with self.autocast():
            out = self.policy(obs).float()
            if self.action_type == "discrete":
                target = torch.as_tensor(actions, dtype=torch.long, device=obs.device)
                loss = F.cross_entropy(out, target.reshape(-1))
            else:
                target = torch.as_tensor(actions, dtype=torch.float32, device=obs.device)
                loss = F.mse_loss(out, target)
        self.gradient_step(self.optimizer, loss, self.policy)
        self.updates += 1
        return {"loss": float(loss.item())}
