"""``td3`` — Twin Delayed DDPG (Fujimoto et al. 2018) on the local view (beyond the paper).

Same networks as ``ddpg`` (paper CNN actor; critics join the action after the conv
trunk) with TD3's three changes: two critics and the smaller of their target values,
target-policy smoothing (clipped Gaussian noise on the target action), and actor/target
updates every ``policy_delay`` critic updates. Exploration: Gaussian noise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F

from harness.agent import (
    PRECISIONS,
    AgentConfig,
    BaseAgent,
    EnvSpec,
    FlushDenormals,
    autocast,
    check_choice,
    check_range,
    hp,
    resolve_precision,
    seeded_torch,
    view_centre,
)
from harness.nets import (
    NET_CHOICES,
    Actor,
    Critic,
    adam,
    hard_update,
    param_groups,
    soft_update,
)
from harness.replay import DEFAULT_CAPACITY, ReplayBuffer


@dataclass
class TD3Config(AgentConfig):
    net: str = hp("auto", "network: 'paper', 'small' or 'auto' (paper if H, W >= 36)")
    gamma: float = hp(0.95, "discount factor (as dqn/ddpg)")
    actor_lr: float = hp(1e-4, "Adam learning rate of the actor")
    critic_lr: float = hp(1e-3, "Adam learning rate of both critics")
    l2: float = hp(0.001, "L2 penalty on the dense-layer kernels")
    batch_size: int = hp(32, "minibatch size")
    buffer_size: int = hp(DEFAULT_CAPACITY, "replay capacity in transitions")
    learning_starts: int = hp(32, "transitions stored before the first update")
    target_update: str = hp("soft", "'soft' (Polyak tau, TD3) or 'hard' (copy every target_update_interval)")
    target_update_interval: int = hp(200, "updates between hard target copies")
    tau: float = hp(0.005, "Polyak factor (TD3 paper)")
    policy_delay: int = hp(2, "critic updates per actor and target update")
    exploration_noise: float = hp(0.1, "std of the Gaussian exploration noise (action units)")
    target_noise: float = hp(0.2, "std of the target-policy smoothing noise")
    target_noise_clip: float = hp(0.5, "clip of the target-policy smoothing noise")
    max_grad_norm: float = hp(0.0, "clip gradient norms to this (0: no clipping)")
    centre_view: str = hp("auto", "re-centre views on the agent: 'auto' (when the view is not agent-centred, e.g. GridWorld), 'on', 'off'")
    flush_denormal: bool = hp(True, "flush denormal floats to zero (torch.set_flush_denormal, inside act/update): ~5x faster updates once training has run")
    precision: str = hp("fp32", "'fp32', 'bf16' (autocast) or 'auto'")

    def __post_init__(self) -> None:
        o = "agent 'td3'"
        check_choice(o, "net", self.net, NET_CHOICES)
        check_choice(o, "target_update", self.target_update, ("hard", "soft"))
        check_choice(o, "precision", self.precision, PRECISIONS)
        check_range(o, "gamma", self.gamma, 0.0, 1.0)
        check_range(o, "tau", self.tau, 0.0, 1.0, lo_open=True)
        check_range(o, "policy_delay", self.policy_delay, 1)
        check_range(o, "batch_size", self.batch_size, 1)
        check_range(o, "buffer_size", self.buffer_size, 1)
        check_range(o, "target_update_interval", self.target_update_interval, 1)
        for name in ("exploration_noise", "target_noise", "target_noise_clip"):
            check_range(o, name, getattr(self, name), 0.0)


class TD3(FlushDenormals, BaseAgent):
    """TD3: twin critics, delayed policy updates, target-policy smoothing."""

    name: ClassVar[str] = "td3"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"continuous"}, "learns": True}
    Config: ClassVar[type] = TD3Config

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: TD3Config = self.config
        self.precision = resolve_precision(c.precision)
        centre = view_centre(self.env_spec, c.centre_view, self.owner)
        shape, dim = self.obs_shape, self.action_dim
        with seeded_torch(self.seed):
            self.actor = Actor(shape, dim, c.net, centre)
            self.critics = torch.nn.ModuleList([Critic(shape, dim, c.net, centre), Critic(shape, dim, c.net, centre)])
            self.actor_target = Actor(shape, dim, c.net, centre)
            self.critics_target = torch.nn.ModuleList([Critic(shape, dim, c.net, centre),
                                                       Critic(shape, dim, c.net, centre)])
        hard_update(self.actor_target, self.actor)
        hard_update(self.critics_target, self.critics)
        self.actor_target.requires_grad_(False)
        self.critics_target.requires_grad_(False)
        self.actor_opt = adam(param_groups(self.actor, c.l2), c.actor_lr)
        self.critic_opt = adam(param_groups(self.critics, c.l2), c.critic_lr)
        self.critic0_head = list(self.critics[0].head.parameters())
        self.replay = ReplayBuffer(c.buffer_size, shape, (dim,), seed=self.seed + 1)
        self.torch_gen = torch.Generator().manual_seed(self.seed + 2)
        self.updates = 0

    def _act(self, obs: np.ndarray, explore: bool = False) -> np.ndarray:
        with torch.inference_mode(), autocast(self.precision):
            a = self.actor(torch.from_numpy(np.asarray(obs))[None]).float()[0].numpy()
        if explore:
            a = a + self.config.exploration_noise * self.rng.standard_normal(self.action_dim)
        return np.clip(a, self.action_low, self.action_high).astype(np.float32)

    def observe(self, transitions) -> None:
        self.replay.extend(transitions)

    def _update(self) -> dict[str, float]:
        c: TD3Config = self.config
        if len(self.replay) < max(c.learning_starts, 1):
            return {}
        b = self.replay.sample(c.batch_size)
        if self.sample_transform is not None:
            b = self.sample_transform(b, self.replay.rng)
        obs = torch.from_numpy(b.obs)
        next_obs = torch.from_numpy(b.next_obs)
        actions = torch.from_numpy(b.actions)
        rewards = torch.from_numpy(b.rewards)
        not_done = 1.0 - torch.from_numpy(b.terminated)

        with autocast(self.precision):
            with torch.no_grad():
                noise = (torch.randn(actions.shape, generator=self.torch_gen) * c.target_noise
                         ).clamp(-c.target_noise_clip, c.target_noise_clip)
                next_a = (self.actor_target(next_obs).float() + noise).clamp(-1.0, 1.0)
                next_q = torch.min(self.critics_target[0](next_obs, next_a).float(),
                                   self.critics_target[1](next_obs, next_a).float())
                target = rewards + c.gamma * not_done * next_q
            q1 = self.critics[0](obs, actions).float()
            q2 = self.critics[1](obs, actions).float()
        critic_loss = F.mse_loss(q1, target) + F.mse_loss(q2, target)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        if c.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.critics.parameters(), c.max_grad_norm)
        self.critic_opt.step()
        self.updates += 1
        metrics = {"critic_loss": float(critic_loss.detach()), "q": float(q1.detach().mean())}

        if self.updates % c.policy_delay == 0:
            metrics["actor_loss"] = self._actor_step(obs)
            if c.target_update == "soft":
                soft_update(self.actor_target, self.actor, c.tau)
                soft_update(self.critics_target, self.critics, c.tau)
        if c.target_update == "hard" and self.updates % c.target_update_interval == 0:
            hard_update(self.actor_target, self.actor)
            hard_update(self.critics_target, self.critics)
        return metrics

    def _actor_step(self, obs: torch.Tensor) -> float:
        """Maximise Q1(s, pi(s)); the critic trunk runs without autograd."""
        c = self.config
        critic = self.critics[0]
        with autocast(self.precision):
            with torch.no_grad():
                feats = critic.trunk(obs)
            for p in self.critic0_head:
                p.requires_grad_(False)
            try:
                loss = -critic.q_from_features(feats, self.actor(obs)).float().mean()
            finally:
                for p in self.critic0_head:
                    p.requires_grad_(True)
        self.actor_opt.zero_grad(set_to_none=True)
        loss.backward()
        if c.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.actor.parameters(), c.max_grad_norm)
        self.actor_opt.step()
        return float(loss.detach())

    def _state(self) -> dict[str, Any]:
        return {"actor": self.actor.state_dict(), "critics": self.critics.state_dict(),
                "actor_target": self.actor_target.state_dict(),
                "critics_target": self.critics_target.state_dict(),
                "actor_opt": self.actor_opt.state_dict(), "critic_opt": self.critic_opt.state_dict(),
                "updates": self.updates, "torch_gen": self.torch_gen.get_state()}

    def _load_state(self, state) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critics.load_state_dict(state["critics"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critics_target.load_state_dict(state["critics_target"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.updates = int(state["updates"])
        self.torch_gen.set_state(state["torch_gen"])
