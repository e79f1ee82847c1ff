"""``bc`` — behaviour cloning from an offline dataset (a Minari dataset id).

The agent imitates the actions of a dataset written by ``harness dataset export`` (e.g. 1,000
plans of ``avoid`` on Halifax): the paper CNN (``harness.agents.nets``; DQN's network for
discrete actions, the actor for continuous ones) maps a view to the dataset's action —
cross-entropy over the discrete actions, mean squared error on continuous ones — and acts
with the most likely (discrete) or the predicted (continuous) action.

It learns from the dataset only: ``observe`` keeps nothing of what it sails. In a suite the
training plans pace its updates (one minibatch of ``batch_size`` dataset steps per update, as
many updates as any learner's) and its kept batch is chosen on test plans like any learner's,
so it sits on the same leaderboard. The dataset's observation and action spaces must be the
env's (the same map view, frames and action type).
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
from harness.errors import ConfigError

__all__ = ["BC", "BCConfig"]


@dataclass
class BCConfig(OffPolicyConfig):
    dataset: str = hp("", "the Minari dataset id to imitate (written by `harness dataset export`; required)")
    lr: float = hp(3e-4, "Adam learning rate")
    l2: float = hp(0.0, "L2 weight decay")
    batch_size: int = hp(64, "dataset steps per update")
    buffer_size: int = hp(1, "unused: bc learns from its dataset, not from what it sails")
    learning_starts: int = hp(0, "unused (the dataset is there from the start)")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.dataset:
            raise ConfigError("agent 'bc' needs a dataset: params: {dataset: harness/halifax-avoid-v0} "
                              "(write one with: harness dataset export ID --agent avoid)")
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
        obs, acts, obs_space, act_space = load_transitions(c.dataset)
        if obs_space != observation_space or act_space != action_space:
            raise ConfigError(f"agent 'bc': dataset {c.dataset!r} has observations {obs_space} and "
                              f"actions {act_space}, this env {observation_space} and "
                              f"{action_space}; export the dataset with the suite's env settings")
        self.data_obs, self.data_actions = obs, acts
        self.data_rng = np.random.default_rng(self.seed + 2)

    def _networks(self) -> dict[str, torch.nn.Module]:
        c: BCConfig = self.config
        if self.action_type == "discrete":
            return {"policy": QNetwork(self.obs_shape, self.n_actions, c.net, self.centre)}
        return {"policy": Actor(self.obs_shape, self.action_dim, c.net, self.centre)}

    def _optimizers(self) -> dict[str, torch.optim.Optimizer]:
        c: BCConfig = self.config
        return {"optimizer": adam(param_groups(self.policy, c.l2), c.lr)}

    def observe(self, transitions: Any) -> None:
        return None  # offline: the dataset is all it learns from

    def _act(self, obs: np.ndarray, explore: bool = False) -> Any:
        with self.inference():
            out = self.policy(self.views(np.asarray(obs)[None])).float()
        if self.action_type == "discrete":
            return int(out.argmax(1).item())
        return np.clip(out[0].cpu().numpy(), self.action_low, self.action_high)

    def _update(self) -> dict[str, float]:
        c: BCConfig = self.config
        idx = self.data_rng.integers(len(self.data_obs), size=c.batch_size)
        obs = self.views(self.data_obs[idx])
        with self.autocast():
            out = self.policy(obs).float()
            if self.action_type == "discrete":
                target = torch.as_tensor(self.data_actions[idx], dtype=torch.long, device=obs.device)
                loss = F.cross_entropy(out, target)
            else:
                target = torch.as_tensor(self.data_actions[idx], dtype=torch.float32,
                                         device=obs.device)
                loss = F.mse_loss(out, target)
        self.gradient_step(self.optimizer, loss, self.policy)
        self.updates += 1
        return {"loss": float(loss.item())}
