"""Stable-Baselines3 side by side with the built-in agents (the optional ``[sb3]`` extra).

* :class:`HarnessCNN` — the built-in agents' conv trunk (:class:`harness.agents.nets.ConvTrunk`,
  ``paper`` or ``small``) as an SB3 features extractor, so that with
  ``net_arch=list(PAPER_DENSE)`` an SB3 DQN/TD3 has exactly the built-in networks
  (:func:`policy_kwargs`).
* :class:`SB3Agent` — wraps a trained SB3 model in the :class:`harness.agents.Agent`
  protocol (``act`` = ``model.predict``), so :func:`harness.training.evaluate` evaluates it
  on the same plans as a built-in agent.
* :class:`TD3SplitLR` — SB3's TD3 with separate actor and critic learning rates (SB3 has
  one learning rate for both; the built-in ``td3``/``ddpg`` use 1e-4 / 1e-3).
* :func:`sb3_dqn`, :func:`sb3_td3` — SB3 models whose hyper-parameters are read from the
  built-in ``dqn`` / ``td3`` configs as a suite resolves them for the env (the ``default``
  preset's row for its map family unless ``preset=`` says otherwise: buffer, batch, gamma,
  learning rates, optimiser, updates per step, target updates, exploration, random
  warm-up), with the built-in networks by default.
* :class:`StepScheduled` — a built-in agent whose exploration schedule follows environment
  steps (as SB3's ``exploration_fraction``) instead of plans, for equal-budget runs.

What cannot be matched (SB3 has no hook for it) is listed by :func:`differences`.

Importing this module needs ``stable-baselines3`` (``pip install vessel-harness[sb3]``).
:mod:`harness.runner.sb3_compare` (``make compare-sb3``) runs the comparison.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import gymnasium
import numpy as np
import torch
from stable_baselines3 import DQN, TD3
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from harness.agents.base import AgentDefaults
from harness.agents.config import build_config, env_family, resolve_config, view_centre
from harness.agents.nets import PAPER_DENSE, SMALL_DENSE, ConvTrunk, resolve_net, trunk_input_shape
from harness.agents.spec import Agent, EnvSpec, action_type_of
from harness.augment import SampleTransform, Transition


class HarnessCNN(BaseFeaturesExtractor):
    """The built-in conv trunk as an SB3 features extractor.

    ``net``: paper/small/auto as the built-in agents; ``centre``: ``(agent_value,
    pad_value)`` to re-centre views that are not agent-centred (GridWorld), as the built-in
    agents do with ``centre_view="auto"``. SB3 hands it float observations already divided
    by 255 (``normalize_images``); the trunk divides only uint8 input, so the scaling is the
    built-in agents' exactly. Re-centring compares pixels with ``agent_value``, so it gets
    the observation back in uint8 units first.
    """

    def __init__(self, observation_space: gymnasium.spaces.Box, net: str = "auto",
                 centre: Sequence[int] | None = None):
        centre_t = None if centre is None else (int(centre[0]), int(centre[1]))
        kind = resolve_net(net, trunk_input_shape(observation_space.shape, centre_t))
        trunk = ConvTrunk(observation_space.shape, kind, centre_t)
        super().__init__(observation_space, features_dim=trunk.out_dim)
        self.kind = kind
        self.trunk = trunk

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        if self.trunk.centre is not None and observations.is_floating_point():
            observations = observations.mul(255.0).round_().to(torch.uint8)
        return self.trunk(observations)


def builtin_network(agent_name: str, env: Any, config: Any = None) -> tuple[str, tuple[int, int] | None]:
    """``(kind, centre)`` of the trunk the built-in agent ``agent_name`` builds for ``env``
    (with ``config``, or the one :func:`builtin_config` resolves for ``env``)."""
    cfg = config if config is not None else builtin_config(agent_name, env)
    centre = view_centre(EnvSpec.from_env(env), getattr(cfg, "centre_view", "off"))
    kind = resolve_net(cfg.net, trunk_input_shape(env.observation_space.shape, centre))
    return kind, centre


def policy_kwargs(observation_space: gymnasium.spaces.Box, net: str = "auto",
                  centre: Sequence[int] | None = None, **extra: Any) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` giving the built-in network (trunk + dense layers) for ``net``.

    ``net="nature"`` keeps SB3's default NatureCNN features extractor (with the built-in
    dense layers after it).
    """
    if net == "nature":
        kind = "paper"
        kw: dict[str, Any] = {}
    else:
        centre_t = None if centre is None else (int(centre[0]), int(centre[1]))
        kind = resolve_net(net, trunk_input_shape(observation_space.shape, centre_t))
        kw = {"features_extractor_class": HarnessCNN,
              "features_extractor_kwargs": {"net": kind, "centre": centre_t}}
    dense = list(PAPER_DENSE if kind == "paper" else SMALL_DENSE)
    return {**kw, "net_arch": dense, **extra}


class TD3SplitLR(TD3):
    """SB3 TD3 with ``actor_lr`` and ``critic_lr`` (constant) instead of one learning rate."""

    def __init__(self, *args: Any, actor_lr: float = 1e-4, critic_lr: float = 1e-3, **kwargs: Any):
        self.actor_lr = float(actor_lr)
        self.critic_lr = float(critic_lr)
        kwargs.setdefault("learning_rate", self.critic_lr)
        super().__init__(*args, **kwargs)

    def _update_learning_rate(self, optimizers: Any) -> None:
        self.logger.record("train/learning_rate", self.critic_lr)
        for opt, lr in ((self.actor.optimizer, self.actor_lr), (self.critic.optimizer, self.critic_lr)):
            for group in opt.param_groups:
                group["lr"] = lr


class SB3Agent(AgentDefaults):
    """A trained SB3 model behind the :class:`~harness.agents.Agent` protocol (evaluation only).

    ``act(obs, explore=False)`` is ``model.predict(obs, deterministic=not explore)``;
    continuous actions come back as float32 arrays, discrete ones as ``int``. It does not
    learn through the protocol (``capabilities["learns"]`` is False; ``begin_episode``,
    ``observe``, ``update`` and ``set_progress`` are :class:`~harness.agents.AgentDefaults`'):
    train the model with ``model.learn``.
    """

    name: ClassVar[str] = "sb3"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False}

    def __init__(self, model: Any):
        self.model = model
        self.action_type = action_type_of(model.action_space)
        self.sample_transform: SampleTransform | None = None
        self.progress = 0.0

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        action, _ = self.model.predict(np.asarray(obs), deterministic=not explore)
        if self.action_type == "discrete":
            return int(np.asarray(action).reshape(()))
        return np.asarray(action, dtype=np.float32).reshape(self.model.action_space.shape)

    def state_dict(self) -> dict[str, Any]:
        return {"policy": self.model.policy.state_dict()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.model.policy.load_state_dict(state["policy"])

    def save(self, path: str | Path) -> None:
        self.model.save(str(path))

    def load(self, path: str | Path) -> None:
        self.model.set_parameters(str(path))


def builtin_config(agent_name: str, env: Any = None, preset: str = "default",
                   **overrides: Any) -> Any:
    """The built-in agent's resolved config for ``env``, as :func:`harness.agents.make_agent`
    resolves it: ``Config`` defaults < ``preset``'s row for the env's map family <
    ``overrides``. Without ``env``: the ``Config`` defaults (the ``paper`` preset)."""
    from harness.registry import get_registry

    cls = get_registry().get("agent", agent_name)
    if env is None:
        return build_config(cls.Config, overrides, f"agent {agent_name!r}")
    family = env_family(env.observation_space.shape, EnvSpec.from_env(env))
    return resolve_config(cls, family, {**overrides, "preset": preset}, f"agent {agent_name!r}")[1]


def differences(agent_name: str, config: Any) -> list[str]:
    """What an SB3 model of :func:`sb3_dqn` / :func:`sb3_td3` cannot match of ``config``."""
    c = config
    out: list[str] = []
    if agent_name == "dqn":
        if c.loss != "huber":
            out.append("SB3 DQN's loss is the Huber loss (fixed); the built-in dqn uses the squared TD error")
        if c.double_dqn:
            out.append("the built-in dqn uses Double DQN targets; SB3 DQN has none")
        if c.dueling:
            out.append("the built-in dqn has a dueling head; SB3 DQN has none")
        if c.n_step > 1:
            out.append("the built-in dqn uses n-step returns; SB3 DQN is one-step")
        if getattr(c, "value_planes", False):
            out.append("the built-in dqn reads binary wall / goal input planes (value_planes); "
                       "the SB3 model here gets the grey-level view only")
        out.append("SB3 acts uniformly at random for its first learning_starts steps (epsilon is 1 there anyway)")
    else:
        out.append("SB3's twin critics share one conv trunk (ContinuousCritic); the built-in td3 gives "
                   "each critic its own trunk (3 trunks updated per step instead of 2)")
        if getattr(c, "preact_penalty", 0.0) > 0:
            out.append(f"the built-in pre-tanh penalty {c.preact_penalty:g} on the actor has no SB3 "
                       "equivalent (SB3: none)")
        if getattr(c, "noise", "gaussian") != "gaussian":
            out.append("the built-in exploration noise is Ornstein-Uhlenbeck; SB3 here: Gaussian")
        if getattr(c, "random_steps", 0) != c.learning_starts:
            out.append(f"SB3 acts uniformly at random for its first learning_starts = "
                       f"{max(c.learning_starts, c.random_steps)} steps; the built-in td3 for "
                       f"random_steps = {c.random_steps}")
    sched = _schedule(c.update_ratio)
    if sched["gradient_steps"] / sched["train_freq"] != c.update_ratio:
        out.append(f"the built-in update_ratio {c.update_ratio:g} becomes SB3's "
                   f"{sched['gradient_steps']} step(s) every {sched['train_freq']} env step(s)")
    if c.l2 > 0 or getattr(c, "actor_l2", 0.0) > 0:
        out.append("the built-in L2 penalty on the dense kernels has no SB3 equivalent (SB3: none)")
    return out


def _schedule(update_ratio: float) -> dict[str, Any]:
    """SB3 ``train_freq``/``gradient_steps`` for the built-in ``update_ratio`` (updates per step)."""
    if update_ratio >= 1.0:
        return {"train_freq": 1, "gradient_steps": int(round(update_ratio))}
    return {"train_freq": int(round(1.0 / update_ratio)), "gradient_steps": 1}


def _net(net: str, agent_name: str, env: Any, config: Any) -> tuple[str, tuple[int, int] | None]:
    """``net="builtin"``: exactly the built-in agent's trunk for ``env`` (kind and centring)."""
    return builtin_network(agent_name, env, config) if net == "builtin" else (net, None)


def sb3_dqn(env: Any, seed: int = 0, net: str = "builtin", preset: str = "default",
            hyperparams: Mapping[str, Any] | None = None, **overrides: Any) -> DQN:
    """An SB3 DQN with the hyper-parameters the built-in ``dqn`` gets on ``env``
    (:func:`builtin_config`: ``preset`` and ``hyperparams`` resolved as a suite resolves
    them): its optimiser (Adam or RMSprop with rho, eps) and learning rate, buffer, batch,
    gamma, learning_starts, updates per step (``update_ratio`` as ``train_freq`` /
    ``gradient_steps``), target copy every ``target_update_interval`` updates, epsilon
    schedule (over ``total_timesteps``), gradient clipping, and the network the built-in
    ``dqn`` builds for ``env`` (``net="builtin"``; ``"paper"``/``"small"``/``"auto"``
    without re-centring; ``"nature"`` for SB3's NatureCNN). What SB3 cannot match:
    :func:`differences`. ``overrides`` go to SB3's ``DQN`` as they are."""
    c = builtin_config("dqn", env, preset, **dict(hyperparams or {}))
    sched = _schedule(c.update_ratio)
    if c.optimizer == "adam":
        opt = {"optimizer_class": torch.optim.Adam}
    else:
        opt = {"optimizer_class": torch.optim.RMSprop,
               "optimizer_kwargs": {"alpha": c.rms_alpha, "eps": c.rms_eps}}
    kw: dict[str, Any] = dict(
        learning_rate=c.lr, buffer_size=c.buffer_size, learning_starts=c.learning_starts,
        batch_size=c.batch_size, gamma=c.gamma, **sched,
        # SB3 counts the interval in environment steps; the built-in dqn in updates
        target_update_interval=max(1, int(round(c.target_update_interval
                                                * sched["train_freq"] / sched["gradient_steps"]))),
        exploration_fraction=c.eps_fraction,
        exploration_initial_eps=c.eps_start, exploration_final_eps=c.eps_end,
        max_grad_norm=c.max_grad_norm if c.max_grad_norm > 0 else float("inf"),
        policy_kwargs=policy_kwargs(env.observation_space, *_net(net, "dqn", env, c), **opt),
        seed=seed, verbose=0, device="cpu")
    kw.update(overrides)
    return DQN("CnnPolicy", env, **kw)


def sb3_td3(env: Any, seed: int = 0, net: str = "builtin", preset: str = "default",
            hyperparams: Mapping[str, Any] | None = None, **overrides: Any) -> TD3SplitLR:
    """An SB3 TD3 with the hyper-parameters the built-in ``td3`` gets on ``env``
    (:func:`builtin_config`): Adam actor/critic learning rates, buffer, batch, gamma,
    learning_starts (and the uniform-random warm-up: SB3 acts at random until
    learning_starts, so it gets ``max(learning_starts, random_steps)``), updates per step,
    Polyak tau, policy delay, target smoothing noise and clip, Gaussian exploration noise,
    and the built-in ``td3``'s networks (``net`` as for :func:`sb3_dqn`)."""
    c = builtin_config("td3", env, preset, **dict(hyperparams or {}))
    dim = int(np.prod(env.action_space.shape))
    kw: dict[str, Any] = dict(
        actor_lr=c.actor_lr, critic_lr=c.critic_lr, buffer_size=c.buffer_size,
        learning_starts=max(c.learning_starts, c.random_steps), batch_size=c.batch_size,
        gamma=c.gamma, tau=c.tau, **_schedule(c.update_ratio), policy_delay=c.policy_delay,
        target_policy_noise=c.target_noise, target_noise_clip=c.target_noise_clip,
        action_noise=NormalActionNoise(np.zeros(dim), np.full(dim, c.exploration_noise)),
        policy_kwargs=policy_kwargs(env.observation_space, *_net(net, "td3", env, c)),
        seed=seed, verbose=0, device="cpu")
    kw.update(overrides)
    return TD3SplitLR("CnnPolicy", env, **kw)


class StepScheduled:
    """A built-in agent whose ``set_progress`` follows environment steps, not plans.

    :func:`harness.training.train` tells an agent the fraction of *plans* done (epsilon
    decays over the first half of the plans); SB3 schedules over *steps*. Wrapped, the
    agent sees ``steps / total_steps`` at every exploring ``act`` and the plan fraction is
    ignored, so with ``train(..., max_steps=total_steps)`` both follow the same schedule.
    Everything else is forwarded.
    """

    def __init__(self, agent: Agent, total_steps: int):
        self.agent = agent
        self.total_steps = max(int(total_steps), 1)
        self.steps = 0
        self.name = agent.name
        self.capabilities = agent.capabilities
        agent.set_progress(0.0)

    @property
    def sample_transform(self) -> SampleTransform | None:
        return self.agent.sample_transform

    @sample_transform.setter
    def sample_transform(self, value: SampleTransform | None) -> None:
        self.agent.sample_transform = value

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        if explore:
            self.agent.set_progress(self.steps / self.total_steps)
            self.steps += 1
        return self.agent.act(obs, explore)

    def set_progress(self, fraction: float) -> None:
        return None

    def begin_episode(self) -> None:
        self.agent.begin_episode()

    def observe(self, transitions: Sequence[Transition]) -> None:
        self.agent.observe(transitions)

    def update(self) -> dict[str, float]:
        return self.agent.update()

    def state_dict(self) -> dict[str, Any]:
        return self.agent.state_dict()

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.agent.load_state_dict(state)

    def save(self, path: str | Path) -> None:
        self.agent.save(path)

    def load(self, path: str | Path) -> None:
        self.agent.load(path)
