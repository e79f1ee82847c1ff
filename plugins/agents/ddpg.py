"""``ddpg`` — CVN: Continuous Vessel Navigator, DDPG on the local view (the paper's model).

Actor: the paper CNN -> 2 tanh outputs (v_east, v_north) in [-1, 1]. Critic: a separate
paper CNN whose flattened features are joined with the action before the dense layers ->
Q. Exploration: Ornstein-Uhlenbeck noise (reset at each episode). Target networks: hard
copy every 200 updates as in the paper (``target_update="hard"``) or Polyak averaging with
``tau`` (``"soft"``). Optimisers (the paper is silent): Adam, actor 1e-4, critic 1e-3
(Lillicrap et al. 2016).

Actor update: the critic's conv trunk runs without autograd on the state (the action
joins after the trunk), so only the critic's dense head is differentiated for the policy
gradient — the same gradient at a fraction of the cost.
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
class DDPGConfig(AgentConfig):
    net: str = hp("auto", "network: 'paper', 'small' or 'auto' (paper if H, W >= 36)")
    gamma: float = hp(0.95, "discount factor (original code)")
    actor_lr: float = hp(1e-4, "Adam learning rate of the actor (Lillicrap et al.)")
    critic_lr: float = hp(1e-3, "Adam learning rate of the critic (Lillicrap et al.)")
    l2: float = hp(0.001, "L2 penalty on the dense-layer kernels of both networks")
    batch_size: int = hp(32, "minibatch size")
    buffer_size: int = hp(DEFAULT_CAPACITY, "replay capacity in transitions")
    learning_starts: int = hp(32, "transitions stored before the first update")
    target_update: str = hp("hard", "'hard' (copy every target_update_interval updates, the paper) or 'soft'")
    target_update_interval: int = hp(200, "updates between hard target copies")
    tau: float = hp(0.005, "Polyak factor for target_update='soft'")
    ou_theta: float = hp(0.15, "Ornstein-Uhlenbeck mean reversion")
    ou_sigma: float = hp(0.2, "Ornstein-Uhlenbeck volatility (in action units, actions in [-1, 1])")
    ou_dt: float = hp(1.0, "Ornstein-Uhlenbeck time step")
    noise_decay_fraction: float = hp(0.0, "fraction of training over which the noise scale decays to noise_final (0: constant)")
    noise_final: float = hp(1.0, "final noise scale (multiplies sigma) when decaying")
    max_grad_norm: float = hp(0.0, "clip gradient norms to this (0: no clipping)")
    centre_view: str = hp("auto", "re-centre views on the agent: 'auto' (when the view is not agent-centred, e.g. GridWorld), 'on', 'off'")
    flush_denormal: bool = hp(True, "flush denormal floats to zero (torch.set_flush_denormal, inside act/update): ~5x faster updates once training has run")
    precision: str = hp("fp32", "'fp32', 'bf16' (autocast) or 'auto'")

    def __post_init__(self) -> None:
        o = "agent 'ddpg'"
        check_choice(o, "net", self.net, NET_CHOICES)
        check_choice(o, "target_update", self.target_update, ("hard", "soft"))
        check_choice(o, "precision", self.precision, PRECISIONS)
        check_range(o, "gamma", self.gamma, 0.0, 1.0)
        check_range(o, "actor_lr", self.actor_lr, 0.0, lo_open=True)
        check_range(o, "critic_lr", self.critic_lr, 0.0, lo_open=True)
        check_range(o, "tau", self.tau, 0.0, 1.0, lo_open=True)
        check_range(o, "batch_size", self.batch_size, 1)
        check_range(o, "buffer_size", self.buffer_size, 1)
        check_range(o, "target_update_interval", self.target_update_interval, 1)
        check_range(o, "ou_sigma", self.ou_sigma, 0.0)
        check_range(o, "noise_decay_fraction", self.noise_decay_fraction, 0.0, 1.0)


class OUNoise:
    """Ornstein-Uhlenbeck process: x += theta (mu - x) dt + sigma sqrt(dt) N(0, 1)."""

    def __init__(self, size: int, theta: float, sigma: float, dt: float, rng: np.random.Generator):
        self.size, self.theta, self.sigma, self.dt, self.rng = size, theta, sigma, dt, rng
        self.x = np.zeros(size)

    def reset(self) -> None:
        self.x = np.zeros(self.size)

    def __call__(self, scale: float = 1.0) -> np.ndarray:
        self.x = self.x + self.theta * (-self.x) * self.dt + \
            scale * self.sigma * np.sqrt(self.dt) * self.rng.standard_normal(self.size)
        return self.x


class DDPG(FlushDenormals, BaseAgent):
    """CVN: DDPG with the original CNN for actor and critic, OU exploration noise."""

    name: ClassVar[str] = "ddpg"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"continuous"}, "learns": True}
    Config: ClassVar[type] = DDPGConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: DDPGConfig = self.config
        self.precision = resolve_precision(c.precision)
        centre = view_centre(self.env_spec, c.centre_view, self.owner)
        with seeded_torch(self.seed):
            self.actor = Actor(self.obs_shape, self.action_dim, c.net, centre)
            self.critic = Critic(self.obs_shape, self.action_dim, c.net, centre)
            self.actor_target = Actor(self.obs_shape, self.action_dim, c.net, centre)
            self.critic_target = Critic(self.obs_shape, self.action_dim, c.net, centre)
        hard_update(self.actor_target, self.actor)
        hard_update(self.critic_target, self.critic)
        self.actor_target.requires_grad_(False)
        self.critic_target.requires_grad_(False)
        self.actor_opt = adam(param_groups(self.actor, c.l2), c.actor_lr)
        self.critic_opt = adam(param_groups(self.critic, c.l2), c.critic_lr)
        self.critic_head_params = list(self.critic.head.parameters())
        self.replay = ReplayBuffer(c.buffer_size, self.obs_shape, (self.action_dim,),
                                   seed=self.seed + 1)
        self.noise = OUNoise(self.action_dim, c.ou_theta, c.ou_sigma, c.ou_dt, self.rng)
        self.updates = 0

    @property
    def noise_scale(self) -> float:
        c: DDPGConfig = self.config
        if c.noise_decay_fraction <= 0:
            return 1.0
        t = min(self.progress / c.noise_decay_fraction, 1.0)
        return 1.0 + t * (c.noise_final - 1.0)

    def begin_episode(self) -> None:
        self.noise.reset()

    def policy(self, obs: np.ndarray) -> np.ndarray:
        with torch.inference_mode(), autocast(self.precision):
            a = self.actor(torch.from_numpy(np.asarray(obs))[None]).float()
        return a[0].numpy()

    def _act(self, obs: np.ndarray, explore: bool = False) -> np.ndarray:
        a = self.policy(obs)
        if explore:
            a = a + self.noise(self.noise_scale)
        return np.clip(a, self.action_low, self.action_high).astype(np.float32)

    def observe(self, transitions) -> None:
        self.replay.extend(transitions)

    def _targets(self, next_obs: torch.Tensor, rewards: torch.Tensor,
                 not_done: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            next_a = self.actor_target(next_obs)
            next_q = self.critic_target(next_obs, next_a).float()
            return rewards + self.config.gamma * not_done * next_q

    def _update(self) -> dict[str, float]:
        c: DDPGConfig = self.config
        if len(self.replay) < max(c.learning_starts, 1):
            return {}
        b = self.replay.sample(c.batch_size)
        if self.sample_transform is not None:
            b = self.sample_transform(b, self.replay.rng)
        obs = torch.from_numpy(b.obs)
        actions = torch.from_numpy(b.actions)
        rewards = torch.from_numpy(b.rewards)
        not_done = 1.0 - torch.from_numpy(b.terminated)

        with autocast(self.precision):
            target = self._targets(torch.from_numpy(b.next_obs), rewards, not_done)
            q = self.critic(obs, actions).float()
        critic_loss = F.mse_loss(q, target)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        if c.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.critic.parameters(), c.max_grad_norm)
        self.critic_opt.step()

        actor_loss = self._actor_step(obs)
        self.updates += 1
        self._update_targets()
        return {"critic_loss": float(critic_loss.detach()), "actor_loss": actor_loss,
                "q": float(q.detach().mean())}

    def _actor_step(self, obs: torch.Tensor) -> float:
        """Maximise Q(s, pi(s)); only the actor's parameters get gradients."""
        c = self.config
        with autocast(self.precision):
            with torch.no_grad():
                feats = self.critic.trunk(obs)
            for p in self.critic_head_params:
                p.requires_grad_(False)
            try:
                actor_loss = -self.critic.q_from_features(feats, self.actor(obs)).float().mean()
            finally:
                for p in self.critic_head_params:
                    p.requires_grad_(True)
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        if c.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.actor.parameters(), c.max_grad_norm)
        self.actor_opt.step()
        return float(actor_loss.detach())

    def _update_targets(self) -> None:
        c = self.config
        if c.target_update == "soft":
            soft_update(self.actor_target, self.actor, c.tau)
            soft_update(self.critic_target, self.critic, c.tau)
        elif self.updates % c.target_update_interval == 0:
            hard_update(self.actor_target, self.actor)
            hard_update(self.critic_target, self.critic)

    def _state(self) -> dict[str, Any]:
        return {"actor": self.actor.state_dict(), "critic": self.critic.state_dict(),
                "actor_target": self.actor_target.state_dict(),
                "critic_target": self.critic_target.state_dict(),
                "actor_opt": self.actor_opt.state_dict(), "critic_opt": self.critic_opt.state_dict(),
                "updates": self.updates}

    def _load_state(self, state) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critic_target.load_state_dict(state["critic_target"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.updates = int(state["updates"])
