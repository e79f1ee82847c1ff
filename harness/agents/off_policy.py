"""The base class of the built-in off-policy learners: ``dqn`` and ``td3`` (so ``ddpg`` and
``residual-td3``), as Stable-Baselines3's ``OffPolicyAlgorithm`` carries its DQN and TD3.

:class:`OffPolicyAgent` holds what they share: the device and precision, the online and
target networks (built under a seeded torch RNG on the CPU, then moved), the replay buffer,
the learning-starts check, minibatch sampling (through ``sample_transform``) onto the
device as :class:`ReplayBufferSamples`, gradient steps, target copies and the checkpointed
networks, optimisers and counters. A subclass is then its algorithm: config, networks,
``_act`` and ``_update``. Import it from :mod:`harness.agents` (loaded on first use: torch
is imported here).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np
import torch

from harness.agents.base import BaseAgent
from harness.agents.config import AgentConfig, view_centre
from harness.agents.nets import NET_CHOICES, hard_update, soft_update
from harness.agents.replay import DEFAULT_CAPACITY, MAX_CAPACITY, ReplayBuffer
from harness.agents.torch_settings import (
    PRECISIONS,
    FlushDenormals,
    autocast,
    check_device,
    resolve_device,
    resolve_precision,
    seeded_torch,
    store_target_in,
    to_device,
)
from harness.augment import Transition
from harness.config import check_choice, check_range, hp


@dataclass
class OffPolicyConfig(AgentConfig):
    """The hyper-parameters every off-policy agent has (SB3's ``OffPolicyAlgorithm``
    arguments); a subclass adds its algorithm's, sets ``_agent`` (the name errors give) and
    extends ``__post_init__`` (calling ``super()``)."""

    net: str = hp("auto", "network: 'paper' (the original CNN), 'small' (tiny grids), 'small-s1' (small with a stride-1 first conv) or 'auto' (paper if H, W >= 36)")
    gamma: float = hp(0.95, "discount factor (the original code's)")
    batch_size: int = hp(32, "minibatch size")
    buffer_size: int = hp(DEFAULT_CAPACITY, "replay capacity in transitions")
    learning_starts: int = hp(32, "transitions stored before the first update")
    update_ratio: float = hp(1.0, "gradient steps per update() call of the training loop, in (0, 16]: 0.5 steps every other call, 2 makes two (updates per env step = the suite's updates_per_step x this)")
    target_update_interval: int = hp(200, "updates between hard copies to the target networks")
    max_grad_norm: float = hp(0.0, "clip the gradient norm to this (0: no clipping)")
    centre_view: str = hp("auto", "re-centre views on the agent: 'auto' (when the view is not agent-centred, e.g. GridWorld), 'on', 'off'")
    flush_denormal: bool = hp(True, "flush denormal floats to zero (torch.set_flush_denormal, inside act/update): ~5x faster updates once training has run")
    precision: str = hp("fp32", "'fp32', 'bf16' (autocast; fast on AMX/AVX512-BF16 CPUs) or 'auto'")
    device: str = hp("auto", "where the networks train: 'auto' (CUDA when torch sees a GPU, else the CPU), 'cpu', 'cuda' or 'cuda:N'; the replay stays uint8 in host memory, minibatches move through pinned memory")

    _agent: ClassVar[str] = "off-policy"

    @property
    def owner(self) -> str:
        return f"agent {self._agent!r}"

    def __post_init__(self) -> None:
        o = self.owner
        check_choice(o, "net", self.net, NET_CHOICES)
        check_choice(o, "precision", self.precision, PRECISIONS)
        check_device(o, self.device)
        check_range(o, "gamma", self.gamma, 0.0, 1.0)
        check_range(o, "batch_size", self.batch_size, 1)
        check_range(o, "buffer_size", self.buffer_size, 1, MAX_CAPACITY)
        check_range(o, "update_ratio", self.update_ratio, 0.0, 16.0, lo_open=True)
        check_range(o, "target_update_interval", self.target_update_interval, 1)


class ReplayBufferSamples(NamedTuple):
    """A replay minibatch on the agent's device (SB3's ``ReplayBufferSamples``), after the
    augmentation's ``sample_transform``; views stay uint8 (the networks scale them)."""

    observations: torch.Tensor  # (B, C, H, W) uint8
    actions: torch.Tensor  # (B,) int64 or (B, A) float32
    next_observations: torch.Tensor  # (B, C, H, W) uint8
    rewards: torch.Tensor  # (B,) float32
    not_done: torch.Tensor  # (B,) float32: 1 - terminated
    discounts: torch.Tensor | None  # (B,) float32 n-step bootstrap discounts, or None


class OffPolicyAgent(FlushDenormals, BaseAgent):
    """An agent that learns from a replay buffer with target networks.

    Construction: :class:`BaseAgent` resolves the config; then ``device`` and ``precision``
    (the config's ``device`` / ``precision``), ``centre`` (re-centring of views, the
    config's ``centre_view``), the networks, their targets, the optimisers and ``replay``.

    A subclass implements:

    * :meth:`_networks` — the online networks by attribute name (``{"q": ...}``); each
      gets a target ``<name>_target``, hard-copied from it, frozen, and kept in bf16 under
      bf16 precision when :attr:`hard_targets`;
    * :meth:`_optimizers` — the optimisers over them by attribute name;
    * ``_act(obs, explore)`` (and optionally ``_act_batch``) and ``_update()``: one gradient
      step, typically :meth:`sample`, the losses, :meth:`gradient_step`, ``updates += 1``
      and :meth:`update_targets` (:class:`FlushDenormals` wraps them as ``act`` / ``update``).

    and may override :meth:`_check_spec` (refuse an environment before anything is built),
    :attr:`hard_targets`, :attr:`replay_discounts`, :meth:`observe`, and extend
    :meth:`_state` / :meth:`_load_state` with its own counters (calling ``super()``).
    Its ``Config`` is an :class:`OffPolicyConfig`.
    """

    Config: ClassVar[type] = OffPolicyConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: Any = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: OffPolicyConfig = self.config
        self._check_spec()
        self.device: torch.device = resolve_device(c.device, self.owner)
        self.precision: str = resolve_precision(c.precision, self.device.type)
        #: ``(agent_value, pad_value)`` when views are re-centred on the agent, else None
        self.centre = view_centre(self.env_spec, c.centre_view, self.owner)
        with seeded_torch(self.seed):  # built on the CPU: the same initial weights on any device
            online = self._networks()
            targets = self._networks()  # overwritten by the hard copy below
        #: attribute names of the online networks (their targets: ``<name>_target``)
        self.network_names: tuple[str, ...] = tuple(online)
        for name in self.network_names:
            setattr(self, name, online[name].to(self.device))
            setattr(self, f"{name}_target", targets[name].to(self.device))
        for net, target in self._pairs():
            hard_update(target, net)
            target.requires_grad_(False)
        if self.hard_targets:
            store_target_in(self.precision, *(target for _, target in self._pairs()))
        optimizers = self._optimizers()
        #: attribute names of the optimisers
        self.optimizer_names: tuple[str, ...] = tuple(optimizers)
        for name, optimizer in optimizers.items():
            setattr(self, name, optimizer)
        action_shape = () if self.action_type == "discrete" else (self.action_dim,)
        self.replay = ReplayBuffer(c.buffer_size, self.obs_shape, action_shape,
                                   seed=self.seed + 1, discounts=self.replay_discounts)
        self.updates = 0  # gradient steps made

    # -- what a subclass implements ------------------------------------------------------
    def _networks(self) -> dict[str, torch.nn.Module]:
        """The online networks by attribute name, built on the CPU. Called twice under the
        seeded torch RNG: for the online networks, then for their targets."""
        raise NotImplementedError

    def _optimizers(self) -> dict[str, torch.optim.Optimizer]:
        """The optimisers by attribute name (the online networks are attributes by now)."""
        raise NotImplementedError

    def _check_spec(self) -> None:
        """Refuse an environment the config cannot take (``ConfigError``), before anything
        is built."""
        return None

    @property
    def hard_targets(self) -> bool:
        """Whether the targets are only ever hard-copied (then stored in bf16 under bf16
        precision, :func:`store_target_in`); False for Polyak-averaged targets."""
        return True

    @property
    def replay_discounts(self) -> bool:
        """Whether the replay stores a bootstrap discount per transition (n-step returns)."""
        return False

    # -- shared machinery ----------------------------------------------------------------
    def _pairs(self) -> Iterator[tuple[torch.nn.Module, torch.nn.Module]]:
        for name in self.network_names:
            yield getattr(self, name), getattr(self, f"{name}_target")

    def observe(self, transitions: Sequence[Transition]) -> None:
        self.replay.extend(transitions)

    @contextlib.contextmanager
    def inference(self) -> Iterator[None]:
        """No autograd, and bf16 autocast under bf16 precision: for acting."""
        with torch.inference_mode(), autocast(self.precision, self.device.type):
            yield

    def autocast(self) -> contextlib.AbstractContextManager:
        """bf16 autocast on the agent's device under bf16 precision (nothing under fp32)."""
        return autocast(self.precision, self.device.type)

    def views(self, obs: Any) -> torch.Tensor:
        """A batch of uint8 views as a tensor on the device."""
        return to_device(np.asarray(obs), self.device)

    def sample(self) -> ReplayBufferSamples | None:
        """A minibatch of ``batch_size`` transitions (through ``sample_transform``) on the
        device; None until ``learning_starts`` transitions are stored."""
        c: OffPolicyConfig = self.config
        if len(self.replay) < max(c.learning_starts, 1):
            return None
        b = self.replay.sample(c.batch_size)
        if self.sample_transform is not None:
            b = self.sample_transform(b, self.replay.rng)
        dev = self.device
        return ReplayBufferSamples(
            to_device(b.obs, dev), to_device(b.actions, dev), to_device(b.next_obs, dev),
            to_device(b.rewards, dev), 1.0 - to_device(b.terminated, dev),
            None if b.discounts is None else to_device(b.discounts, dev))

    def gradient_step(self, optimizer: torch.optim.Optimizer, loss: torch.Tensor,
                      module: torch.nn.Module) -> None:
        """Back-propagate ``loss``, clip ``module``'s gradient norm to ``max_grad_norm``
        (when > 0) and step ``optimizer``."""
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if self.config.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(module.parameters(), self.config.max_grad_norm)
        optimizer.step()

    def update_targets(self, tau: float | None = None) -> None:
        """Every target from its online network: a hard copy, or Polyak averaging with
        ``tau``."""
        for net, target in self._pairs():
            if tau is None:
                hard_update(target, net)
            else:
                soft_update(target, net, tau)

    # -- checkpoints ---------------------------------------------------------------------
    def _checkpointed(self) -> tuple[str, ...]:
        """Attribute names of what :meth:`_state` holds: networks, targets, optimisers."""
        return (*self.network_names, *(f"{n}_target" for n in self.network_names),
                *self.optimizer_names)

    def _state(self) -> dict[str, Any]:
        """The networks', targets' and optimisers' state dicts and ``updates``."""
        return {**{n: getattr(self, n).state_dict() for n in self._checkpointed()},
                "updates": self.updates}

    def _load_state(self, state: Mapping[str, Any]) -> None:
        for name in self._checkpointed():
            getattr(self, name).load_state_dict(state[name])
        self.updates = int(state["updates"])
