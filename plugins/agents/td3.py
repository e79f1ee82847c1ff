"""``td3`` — Twin Delayed DDPG (Fujimoto et al. 2018) on the local view, and the code of ``ddpg``.

Networks: the paper CNN actor -> tanh actions in [-1, 1]; critics join the action to the
flattened conv features before their dense layers (``harness.agents.nets``). One update:

1. **critics** — regress Q(s, a) on r + gamma * (1 - terminated) * min_i Q'_i(s', a'), where
   a' = pi'(s') plus clipped Gaussian noise (target-policy smoothing, ``target_noise``);
2. every ``policy_delay`` critic updates, **actor** — maximise Q_1(s, pi(s)) (minus an
   optional pre-tanh penalty) — and **targets** — Polyak averaging with ``tau``, or a hard
   copy every ``target_update_interval`` updates.

Exploration: Gaussian (``noise="gaussian"``, TD3) or Ornstein-Uhlenbeck (``"ou"``, DDPG)
noise on the actor's action, after ``random_steps`` uniform-random actions (SB3's warm-up).

Residual policy (``prior="greedy"`` or ``"avoid"``, off by default; Silver et al. 2018,
"Residual Policy Learning"; Johannink et al. 2019): the action is
``clip(prior(s) + tanh(actor(s)), -1, 1)``, where ``prior(s)`` is the ``greedy`` agent's step
toward the goal in the view, or the classical ``avoid`` agent's (its default settings: the
heading nearest the goal that is free of hazards, vessels' motion included with stacked
frames) — zero when no goal is in view —, computed from the observation in every forward pass
(acting, the critic target, the actor loss), so replay augmentations that rotate or relabel
views stay consistent. The actor's last layer starts at zero: before learning, the agent is
its prior. ``greedy``'s prior is batched in torch; ``avoid``'s runs ``avoid`` per view (numpy,
~0.1 ms a view: slower updates).
:mod:`harness_plugins.agents.residual_td3` is td3 with this prior.

DDPG is this algorithm with one critic, no delay, no smoothing, OU noise and hard target
copies — :mod:`harness_plugins.agents.ddpg` is that configuration (as in SB3), so a fix
lands once. Per-family defaults: :data:`HYPERPARAMETERS` (``harness list --hyperparameters
td3``); ``preset: paper`` gives the ``Config`` defaults, the CVN paper's settings.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F

from harness.agents import EnvSpec, HyperparameterTable, OffPolicyAgent, OffPolicyConfig
from harness.agents.nets import Actor, Critic, adam, param_groups
from harness.config import check_choice, check_range, hp
from harness.errors import ConfigError

#: the fixes of issue #12 (docs/agents.md, "Learning with the defaults"): no L2 on either
#: network and 32 uniform-random warm-up steps (together, in the review, td3 on Halifax went
#: from 22/0/0 % to 52/70/86 % on seeds 0-2 over 1,500 steps; either alone did not), and a
#: small pre-tanh penalty: with the first two only, on the 2 x 100-plan suite budget, 8 of
#: 10 ddpg/td3 runs ended with the actor in a corner of the action square (|pre-tanh| 8-11,
#: one constant action), the others learned (71-72 %).
ACTOR_CRITIC_FIXES: dict[str, Any] = {"l2": 0.0, "actor_l2": 0.0, "random_steps": 32,
                                      "preact_penalty": 1e-3}
#: the nav row (real maps) adds two gradient steps per update call (SB3's gradient_steps=2):
#: on defaults-halifax's budget (2 x 100 plans, 1 update per step), 5 seeds, Halifax RATD
#: ddpg 76/79/75/78/83 % (IQM 77.7) against 76/72/29/1/70 % at one step; td3 70/76/50/76/85 %
#: (IQM 74.0) against 62/38/77/27/7 % (unpaired cells; docs/agents.md, "More gradient steps")
NAV_ACTOR_CRITIC: dict[str, Any] = {**ACTOR_CRITIC_FIXES, "update_ratio": 2.0}

#: td3's nav row also triples the actor's learning rate (1e-4 -> 3e-4; ddpg keeps the paper's
#: 1e-4). On defaults-halifax's budget and cells, 5 seeds, this AVX2 EPYC (2026-12-22):
#: Halifax RATD 90/81/84/75/79 % (IQM 81.3) against 82/75/79/71/24 % (IQM 75.0) at 1e-4, the
#: slow seed-4 run no longer below 40 %; 1e-3 gave 91/87/80/73/80 % (82.3), as good; 3e-4 is
#: the smaller step from the paper's (docs/agents.md, "td3's actor learning rate").
TD3_NAV: dict[str, Any] = {**NAV_ACTOR_CRITIC, "actor_lr": 3e-4}

#: preset -> map family -> values over TD3Config's defaults. Reviewed table: change it only
#: with a measurement over seeds (docs/agents.md). GridWorld has discrete actions only, so
#: td3 runs on the ``nav`` family (a VesselNav view smaller than 26 px would be ``grid``).
HYPERPARAMETERS: HyperparameterTable = {
    "default": {"nav": dict(TD3_NAV), "grid": dict(ACTOR_CRITIC_FIXES)},
    "paper": {},  # the Config defaults: the CVN paper's settings carried over to TD3
}


@dataclass
class TD3Config(OffPolicyConfig):
    """The shared off-policy hyper-parameters (:class:`OffPolicyConfig`: net, gamma, batch,
    replay, target_update_interval, ...) and TD3's own."""

    actor_lr: float = hp(1e-4, "Adam learning rate of the actor")
    critic_lr: float = hp(1e-3, "Adam learning rate of the critic(s)")
    l2: float = hp(0.001, "L2 penalty on the critics' dense-layer kernels (the paper's Keras kernel_regularizer)")
    actor_l2: float = hp(0.001, "L2 penalty on the actor's dense-layer kernels (the paper: 0.001; under Adam it shrinks the actor to a constant action, issue #12)")
    random_steps: int = hp(0, "first exploring steps that take uniform-random actions instead of the actor's (SB3's learning_starts warm-up; 0: none, the paper)")
    n_critics: int = hp(2, "critics; the target is the smallest of their values (TD3: 2, DDPG: 1)")
    policy_delay: int = hp(2, "critic updates per actor (and soft target) update (TD3: 2, DDPG: 1)")
    target_update: str = hp("soft", "'soft' (Polyak tau, TD3) or 'hard' (copy every target_update_interval)")
    tau: float = hp(0.005, "Polyak factor (TD3 paper)")
    target_noise: float = hp(0.2, "std of the target-policy smoothing noise (0: no smoothing)")
    target_noise_clip: float = hp(0.5, "clip of the target-policy smoothing noise")
    noise: str = hp("gaussian", "exploration noise: 'gaussian' (exploration_noise) or 'ou' (Ornstein-Uhlenbeck, ou_*)")
    exploration_noise: float = hp(0.1, "std of the Gaussian exploration noise (action units)")
    ou_theta: float = hp(0.15, "Ornstein-Uhlenbeck mean reversion (noise='ou')")
    ou_sigma: float = hp(0.2, "Ornstein-Uhlenbeck volatility in action units (noise='ou')")
    ou_dt: float = hp(1.0, "Ornstein-Uhlenbeck time step (noise='ou')")
    noise_decay_fraction: float = hp(0.0, "fraction of training over which the exploration noise scale decays to noise_final (0: constant)")
    noise_final: float = hp(1.0, "final exploration noise scale (multiplies the std / sigma) when decaying")
    preact_penalty: float = hp(0.0, "weight of mean(pre-tanh actor output ** 2) added to the actor loss: keeps tanh out of saturation (0: off)")
    prior: str = hp("none", "residual policy: 'none' (the actor's action), 'greedy' or 'avoid' (the actor's tanh output is added to that classical agent's action and clipped; the actor's last layer starts at zero)")
    critic_burn_in: int = hp(0, "updates that train only the critic(s) before the actor starts to learn (Silver et al. 2018's burn-in: an untrained critic's gradient would first pull a residual agent away from its prior; 0: off)")
    residual_scale: float = hp(1.0, "with a prior, the residual is residual_scale x the actor's tanh output, in (0, 1]: below 1 the residual cannot cancel the prior's larger component, so the step toward the goal never stops (1: the full action range)")

    def __post_init__(self) -> None:
        super().__post_init__()
        o = self.owner
        check_choice(o, "target_update", self.target_update, ("hard", "soft"))
        check_choice(o, "noise", self.noise, ("gaussian", "ou"))
        check_choice(o, "prior", self.prior, PRIORS)
        check_range(o, "residual_scale", self.residual_scale, 0.0, 1.0, lo_open=True)
        if self.prior == "none" and self.residual_scale != 1.0:
            raise ConfigError(f"{o}: residual_scale={self.residual_scale} scales the residual "
                              "of a prior, and prior is 'none'; set prior='greedy' or 'avoid' or drop "
                              "residual_scale")
        check_range(o, "actor_lr", self.actor_lr, 0.0, lo_open=True)
        check_range(o, "critic_lr", self.critic_lr, 0.0, lo_open=True)
        check_range(o, "tau", self.tau, 0.0, 1.0, lo_open=True)
        for name in ("l2", "actor_l2", "random_steps", "critic_burn_in", "exploration_noise", "target_noise",
                     "target_noise_clip", "ou_sigma", "preact_penalty"):
            check_range(o, name, getattr(self, name), 0.0)
        for name in ("n_critics", "policy_delay"):
            check_range(o, name, getattr(self, name), 1)
        check_range(o, "n_critics", self.n_critics, 1, 2)
        check_range(o, "noise_decay_fraction", self.noise_decay_fraction, 0.0, 1.0)

    _agent: ClassVar[str] = "td3"


#: residual-policy priors (``TD3Config.prior``)
PRIORS = ("none", "greedy", "avoid")
AVOID_MEMO_SIZE = 1 << 17  # views whose avoid action is remembered (~30 MB)


def greedy_prior(obs: torch.Tensor, goal_channel: int, goal_value: int) -> torch.Tensor:
    """``greedy``'s continuous action for a batch of agent-centred views, (B, 2) float32.

    The (east, north) vector from the centre pixel to the goal pixels' centroid, scaled so
    that its larger component is 1 (as ``greedy`` with ``speed=1``); zero where no goal is
    in view (``greedy`` would act at random there)."""
    img = obs[:, goal_channel]
    mask = (img == goal_value).float()
    h, w = img.shape[-2:]
    count = mask.sum(dim=(1, 2))
    rows = torch.arange(h, dtype=torch.float32, device=obs.device)
    cols = torch.arange(w, dtype=torch.float32, device=obs.device)
    safe = count.clamp(min=1.0)
    row_mean = (mask.sum(dim=2) @ rows) / safe
    col_mean = (mask.sum(dim=1) @ cols) / safe
    v = torch.stack([col_mean - (w - 1) / 2.0, (h - 1) / 2.0 - row_mean], dim=1)
    peak = v.abs().amax(dim=1, keepdim=True)
    ok = (count > 0).unsqueeze(1) & (peak > 0)
    return torch.where(ok, v / peak.clamp(min=1e-6), torch.zeros_like(v))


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


class TD3(OffPolicyAgent):
    """TD3: twin critics, delayed policy updates, target-policy smoothing."""

    name: ClassVar[str] = "td3"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"continuous"}, "learns": True}
    Config: ClassVar[type] = TD3Config
    hyperparameter_table: ClassVar[HyperparameterTable] = HYPERPARAMETERS

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: TD3Config = self.config
        self.critic0_head = list(self.critics[0].head.parameters())
        self.torch_gen = torch.Generator().manual_seed(self.seed + 2)
        self.ou = OUNoise(self.action_dim, c.ou_theta, c.ou_sigma, c.ou_dt, self.rng)
        self.ou_by_env: dict[int, OUNoise] = {}  # envs 1.. of a vectorised loop (begin_episode_at)
        self.explore_steps = 0  # exploring act() calls so far (the random warm-up counts them)

    # -- networks (OffPolicyAgent builds them, their targets <name>_target and the replay) --
    def _check_spec(self) -> None:
        if self.config.prior != "none" and self.env_spec.agent_value is not None:
            raise ConfigError(f"{self.owner}: prior={self.config.prior!r} needs an agent-centred "
                              "view (VesselNav); this environment's view is not; use prior='none'")

    def _networks(self) -> dict[str, torch.nn.Module]:
        c: TD3Config = self.config
        shape, dim = self.obs_shape, self.action_dim
        actor = Actor(shape, dim, c.net, self.centre)
        critics = torch.nn.ModuleList([Critic(shape, dim, c.net, self.centre)
                                       for _ in range(c.n_critics)])
        if c.prior != "none":  # the residual starts at zero: the untrained agent is the prior
            last = actor.head[-1]
            with torch.no_grad():
                last.weight.zero_()
                last.bias.zero_()
        return {"actor": actor, "critics": critics}

    def _optimizers(self) -> dict[str, torch.optim.Optimizer]:
        c: TD3Config = self.config
        return {"actor_opt": adam(param_groups(self.actor, c.actor_l2), c.actor_lr),
                "critic_opt": adam(param_groups(self.critics, c.l2), c.critic_lr)}

    @property
    def hard_targets(self) -> bool:
        return self.config.target_update == "hard"

    # -- acting ---------------------------------------------------------------------------
    @property
    def noise_scale(self) -> float:
        c: TD3Config = self.config
        if c.noise_decay_fraction <= 0:
            return 1.0
        t = min(self.progress / c.noise_decay_fraction, 1.0)
        return 1.0 + t * (c.noise_final - 1.0)

    def begin_episode(self) -> None:
        self.ou.reset()

    def with_prior(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """``residual_scale`` x the actor's tanh ``action`` plus the residual prior of ``obs``,
        clipped to [-1, 1] (``action`` itself when ``prior='none'``)."""
        c: TD3Config = self.config
        if c.prior == "none":
            return action
        if c.prior == "avoid":
            prior = self._avoid_prior(obs)
        else:
            prior = greedy_prior(obs, self.env_spec.goal_channel, self.env_spec.goal_value)
        return (c.residual_scale * action.float() + prior).clamp(-1.0, 1.0)  # 1.0 * x is x exactly

    def _avoid_prior(self, obs: torch.Tensor) -> torch.Tensor:
        """``avoid``'s continuous action (default settings) for each view of a batch, (B, 2)
        float32; zero where no goal is in view (``avoid`` would act at random there)."""
        if getattr(self, "_avoid", None) is None:
            from harness_plugins.agents.avoid import Avoid

            self._avoid = Avoid(self.observation_space, self.action_space, 0, self.env_spec)
            self._avoid_memo: dict[bytes, np.ndarray] = {}
        av, memo = self._avoid, self._avoid_memo
        views = np.ascontiguousarray(obs.detach().cpu().numpy())
        out = np.zeros((len(views), 2), np.float32)
        for i, v in enumerate(views):
            # A replayed view is sampled many times: avoid's action (a function of the view
            # alone) is computed once and then looked up by the view's digest.
            key = hashlib.blake2b(v.data, digest_size=16).digest()
            a = memo.get(key)
            if a is None:
                a = av.act(v) if av.goal_vector(v) is not None else np.zeros(2, np.float32)
                if len(memo) >= AVOID_MEMO_SIZE:
                    del memo[next(iter(memo))]  # the oldest entry
                memo[key] = a
            out[i] = a
        return torch.from_numpy(out).to(obs.device)

    def policy(self, obs: np.ndarray) -> np.ndarray:
        """The agent's action for one observation, without noise."""
        with self.inference():
            obs_t = self.views(np.asarray(obs)[None])
            out = self.with_prior(obs_t, self.actor(obs_t).float())[0]
            return out.cpu().numpy()

    def _act(self, obs: np.ndarray, explore: bool = False) -> np.ndarray:
        c: TD3Config = self.config
        if explore:
            self.explore_steps += 1
            if self.explore_steps <= c.random_steps:
                return self.random_action()
        a = self.policy(obs)
        if explore:
            if c.noise == "ou":
                a = a + self.ou(self.noise_scale)
            else:
                a = a + self.noise_scale * c.exploration_noise * self.rng.standard_normal(self.action_dim)
        return np.clip(a, self.action_low, self.action_high).astype(np.float32)

    def begin_episode_at(self, index: int) -> None:
        """Env ``index`` of a vectorised loop starts an episode: its own OU noise restarts."""
        c: TD3Config = self.config
        if index == 0:
            self.ou.reset()
            return
        noise = self.ou_by_env.get(index)
        if noise is None:
            noise = self.ou_by_env[index] = OUNoise(self.action_dim, c.ou_theta, c.ou_sigma,
                                                    c.ou_dt, self.rng)
        noise.reset()

    def _act_batch(self, obs: np.ndarray, explore: bool = False) -> list[np.ndarray]:
        """One forward pass for all ``obs``; warm-up and noise per row in order, as ``_act``."""
        c: TD3Config = self.config
        n = len(obs)
        out = np.empty((n, self.action_dim), dtype=np.float32)
        rows = []
        for i in range(n):
            if explore:
                self.explore_steps += 1
                if self.explore_steps <= c.random_steps:
                    out[i] = self.random_action()
                    continue
            rows.append(i)
        if rows:
            with self.inference():
                obs_t = self.views(np.asarray(obs)[rows])
                acts = self.with_prior(obs_t, self.actor(obs_t).float()).cpu().numpy()
            for a, i in zip(acts, rows, strict=True):
                if explore:
                    if c.noise == "ou":
                        a = a + (self.ou if i == 0 else self.ou_by_env[i])(self.noise_scale)
                    else:
                        a = a + (self.noise_scale * c.exploration_noise
                                 * self.rng.standard_normal(self.action_dim))
                out[i] = np.clip(a, self.action_low, self.action_high)
        return list(out)

    # -- learning ---------------------------------------------------------------------------
    def _target(self, next_obs: torch.Tensor, rewards: torch.Tensor,
                not_done: torch.Tensor) -> torch.Tensor:
        """r + gamma (1 - terminated) min_i Q'_i(s', pi'(s') + clipped noise)."""
        c: TD3Config = self.config
        with torch.no_grad():
            next_a = self.with_prior(next_obs, self.actor_target(next_obs).float())
            if c.target_noise > 0:  # target-policy smoothing
                noise = (torch.randn(next_a.shape, generator=self.torch_gen) * c.target_noise
                         ).clamp(-c.target_noise_clip, c.target_noise_clip).to(next_a.device)
                next_a = (next_a + noise).clamp(-1.0, 1.0)
            next_q = self.critics_target[0](next_obs, next_a).float()
            for critic in self.critics_target[1:]:
                next_q = torch.min(next_q, critic(next_obs, next_a).float())
            return rewards + c.gamma * not_done * next_q

    def _update(self) -> dict[str, float]:
        c: TD3Config = self.config
        b = self.sample()
        if b is None:
            return {}
        with self.autocast():
            target = self._target(b.next_observations, b.rewards, b.not_done)
            qs = [critic(b.observations, b.actions).float() for critic in self.critics]
        critic_loss = sum(F.mse_loss(q, target) for q in qs)
        self.gradient_step(self.critic_opt, critic_loss, self.critics)
        self.updates += 1
        metrics = {"critic_loss": float(critic_loss.detach()), "q": float(qs[0].detach().mean())}

        if self.updates % c.policy_delay == 0:
            if self.updates > c.critic_burn_in:
                metrics.update(self._actor_step(b.observations))
            if c.target_update == "soft":
                self.update_targets(c.tau)
        if c.target_update == "hard" and self.updates % c.target_update_interval == 0:
            self.update_targets()
        return metrics

    def _actor_step(self, obs: torch.Tensor) -> dict[str, float]:
        """Maximise Q_1(s, pi(s)) (- preact_penalty * mean(pre-tanh^2)); only the actor learns.

        The critic's conv trunk runs without autograd on the state (the action joins after
        it), so only its dense head is differentiated: the same gradient for less work."""
        c: TD3Config = self.config
        critic = self.critics[0]
        with self.autocast():
            with torch.no_grad():
                feats = critic.trunk(obs)
            for p in self.critic0_head:
                p.requires_grad_(False)
            try:
                pre = self.actor.preactivation(obs).float()
                action = self.with_prior(obs, torch.tanh(pre))
                q_loss = -critic.q_from_features(feats, action).float().mean()
            finally:
                for p in self.critic0_head:
                    p.requires_grad_(True)
        loss = q_loss + c.preact_penalty * pre.pow(2).mean() if c.preact_penalty > 0 else q_loss
        self.gradient_step(self.actor_opt, loss, self.actor)
        return {"actor_loss": float(q_loss.detach()),
                "preact_abs": float(pre.detach().abs().mean())}

    # -- checkpoints (OffPolicyAgent: networks, targets, optimisers, updates) -------------
    def _state(self) -> dict[str, Any]:
        return {**super()._state(), "explore_steps": self.explore_steps,
                "torch_gen": self.torch_gen.get_state()}

    def _load_state(self, state) -> None:
        super()._load_state(state)
        self.explore_steps = int(state.get("explore_steps", 0))
        self.torch_gen.set_state(state["torch_gen"])
