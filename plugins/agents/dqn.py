"""``dqn`` — VNPLV: deep Q-learning on the local view (Etemad et al. 2020; the paper's baseline).

Defaults follow the original code: the paper CNN (``harness.agents.nets``), target network copied
every 200 updates, minibatch 32, gamma 0.95, RMSprop lr 0.00025 rho 0.95, L2 0.001 on the
dense kernels, replay 100,000, epsilon 1.0 -> 0.1 over the first half of the training plans.
Double DQN (van Hasselt et al. 2016) and a dueling head (Wang et al. 2016) are options.

These ``Config`` defaults are the paper's (``preset: paper``). What a suite gets without
``params`` is the ``default`` preset: :data:`HYPERPARAMETERS`, one row per map family
(``harness list --hyperparameters dqn``), overridden by ``params``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F

from harness.agents import (
    PRECISIONS,
    AgentConfig,
    BaseAgent,
    EnvSpec,
    FlushDenormals,
    HyperparameterTable,
    autocast,
    check_choice,
    check_device,
    check_range,
    hp,
    linear_schedule,
    resolve_device,
    resolve_precision,
    seeded_torch,
    store_target_in,
    to_device,
    view_centre,
    view_planes,
)
from harness.agents.nets import NET_CHOICES, QNetwork, adam, hard_update, param_groups, rmsprop
from harness.agents.replay import DEFAULT_CAPACITY, MAX_CAPACITY, ReplayBuffer, n_step_transitions

#: preset -> map family -> values over DQNConfig's defaults (the paper's). Reviewed table:
#: change it only with a measurement over seeds (docs/agents.md, "Defaults per map family").
HYPERPARAMETERS: HyperparameterTable = {
    "default": {
        # GridWorld-v0 (10 x 10 toy maps): the settings that learned the grid (docs/agents.md,
        # "Measured"). Binary wall/goal input planes (2026-12-21): on resampled layouts,
        # 2 x 400 plans, seeds 0-2, horizontal RATD 70.5/66/67 % against 9.5/5/20.5 % (the grey
        # levels alone: the policy did not see the target); epsilon over 0.3 of the run with
        # them 73.5/79.5/69 % (3 unpaired seeds: a little ahead, not decided; over half the run
        # had helped without them: 32/45/44.5 against 13.5/27/28 % at 0.2, 2026-12-15).
        # gamma 0.85 (the paper's 0.95 elsewhere; 2026-12-21): 5 seeds 86.5/79/79/82/86 %
        # (IQM 82.3) against 72.5/74.5/66/59/68 (68.8) at 0.95; 0.99 gave 25/30.5/0
        # (docs/agents.md, "The grid row's discount factor").
        "grid": dict(optimizer="adam", lr=2e-3, l2=0.0, batch_size=64, dueling=True,
                     double_dqn=True, target_update_interval=50, eps_fraction=0.3,
                     eps_end=0.05, update_ratio=0.5, value_planes=True, gamma=0.85),
        # VesselNav-v0 on real maps (51 x 51 local view). Adam + no L2 + dueling/double +
        # epsilon over 0.2 of the run came from a short search on Halifax, 2 x 100 plans,
        # 1 update per step (docs/agents.md, "Defaults per map family"). lr 1e-3 (was 1e-4)
        # from 5-seed runs on Halifax, 2026-12-21: at 0.25 updates per step (the paper
        # suites' VNPLV budget, 3 x 100 plans) 89.5/88/75.5/81.5/81 % against 1e-4's
        # 69/7.5/11.5/3.5/52.5; at 1 update per step (2 x 100 plans) 82/89/81/76/79 %
        # against 27/35/51/68/65 (lr 5e-4: 86/89/88/49/84.5 and 53/68).
        "nav": dict(optimizer="adam", lr=1e-3, l2=0.0, dueling=True, double_dqn=True,
                    eps_fraction=0.2, eps_end=0.05),
    },
    "paper": {},  # the Config defaults: VNPLV as published
}


@dataclass
class DQNConfig(AgentConfig):
    net: str = hp("auto", "network: 'paper' (original CNN), 'small' (tiny grids), 'small-s1' (small with a stride-1 first conv), 'auto' (paper if H, W >= 36)")
    gamma: float = hp(0.95, "discount factor (original code)")
    n_step: int = hp(1, "n-step returns within each episode (1: one-step Q-learning, the paper)")
    optimizer: str = hp("rmsprop", "'rmsprop' (the original) or 'adam'")
    lr: float = hp(0.00025, "learning rate (original code, RMSprop)")
    rms_alpha: float = hp(0.95, "RMSprop smoothing constant rho (Keras rho / torch alpha)")
    rms_eps: float = hp(1e-7, "RMSprop epsilon (the Keras default)")
    l2: float = hp(0.001, "L2 penalty on the dense-layer kernels (Keras kernel_regularizer)")
    batch_size: int = hp(32, "minibatch size")
    buffer_size: int = hp(DEFAULT_CAPACITY, "replay capacity in transitions")
    learning_starts: int = hp(32, "transitions stored before the first update")
    update_ratio: float = hp(1.0, "gradient steps per update() call of the training loop, in (0, 16]: 0.5 steps every other call, 2 makes two (updates per env step = the suite's updates_per_step x this)")
    target_update_interval: int = hp(200, "updates between hard copies to the target network")
    eps_start: float = hp(1.0, "initial epsilon")
    eps_end: float = hp(0.1, "final epsilon")
    eps_fraction: float = hp(0.5, "fraction of all training plans over which epsilon decays")
    double_dqn: bool = hp(False, "use Double DQN targets (online argmax, target value)")
    dueling: bool = hp(False, "dueling head: Q = V + A - mean(A) (Wang et al. 2016)")
    loss: str = hp("mse", "'mse' (the paper's squared TD error) or 'huber'")
    max_grad_norm: float = hp(0.0, "clip the gradient norm to this (0: no clipping)")
    value_planes: bool = hp(False, "add binary input planes for the wall/land and the goal pixel values (one-hot inputs) beside the grey-level view")
    centre_view: str = hp("auto", "re-centre views on the agent: 'auto' (when the view is not agent-centred, e.g. GridWorld), 'on', 'off'")
    flush_denormal: bool = hp(True, "flush denormal floats to zero (torch.set_flush_denormal, inside act/update): ~5x faster updates once training has run")
    precision: str = hp("fp32", "'fp32', 'bf16' (autocast; fast on AMX/AVX512-BF16 CPUs) or 'auto'")
    device: str = hp("auto", "where the networks train: 'auto' (CUDA when torch sees a GPU, else the CPU), 'cpu', 'cuda' or 'cuda:N'; the replay stays uint8 in host memory, minibatches move through pinned memory")

    def __post_init__(self) -> None:
        o = "agent 'dqn'"
        check_choice(o, "net", self.net, NET_CHOICES)
        check_choice(o, "loss", self.loss, ("mse", "huber"))
        check_choice(o, "optimizer", self.optimizer, ("rmsprop", "adam"))
        check_choice(o, "precision", self.precision, PRECISIONS)
        check_device(o, self.device)
        check_range(o, "gamma", self.gamma, 0.0, 1.0)
        check_range(o, "lr", self.lr, 0.0, lo_open=True)
        check_range(o, "batch_size", self.batch_size, 1)
        check_range(o, "n_step", self.n_step, 1)
        check_range(o, "buffer_size", self.buffer_size, 1, MAX_CAPACITY)
        check_range(o, "target_update_interval", self.target_update_interval, 1)
        check_range(o, "update_ratio", self.update_ratio, 0.0, 16.0, lo_open=True)
        check_range(o, "l2", self.l2, 0.0)
        for name in ("eps_start", "eps_end", "eps_fraction"):
            check_range(o, name, getattr(self, name), 0.0, 1.0)


class DQN(FlushDenormals, BaseAgent):
    """VNPLV: DQN with the original CNN, RMSprop and a hard-copied target network."""

    name: ClassVar[str] = "dqn"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": True}
    Config: ClassVar[type] = DQNConfig
    hyperparameter_table: ClassVar[HyperparameterTable] = HYPERPARAMETERS

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: DQNConfig = self.config
        self.device = resolve_device(c.device, self.owner)
        self.precision = resolve_precision(c.precision, self.device.type)
        centre = view_centre(self.env_spec, c.centre_view, self.owner)
        planes = view_planes(self.env_spec, c.value_planes, self.owner)
        with seeded_torch(self.seed):  # built on the CPU: the same initial weights on any device
            self.q = QNetwork(self.obs_shape, self.n_actions, c.net, centre, c.dueling, planes)
            self.q_target = QNetwork(self.obs_shape, self.n_actions, c.net, centre, c.dueling, planes)
        self.q.to(self.device)
        self.q_target.to(self.device)
        hard_update(self.q_target, self.q)
        self.q_target.requires_grad_(False)
        store_target_in(self.precision, self.q_target)
        groups = param_groups(self.q, c.l2)
        if c.optimizer == "adam":
            self.optimizer = adam(groups, c.lr)
        else:
            self.optimizer = rmsprop(groups, c.lr, c.rms_alpha, c.rms_eps)
        self.replay = ReplayBuffer(c.buffer_size, self.obs_shape, (), seed=self.seed + 1,
                                   discounts=c.n_step > 1)
        self.updates = 0

    @property
    def epsilon(self) -> float:
        c: DQNConfig = self.config
        return linear_schedule(c.eps_start, c.eps_end, c.eps_fraction, self.progress)

    def _act(self, obs: np.ndarray, explore: bool = False) -> int:
        if explore and self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.n_actions))
        with torch.inference_mode(), autocast(self.precision, self.device.type):
            q = self.q(to_device(np.asarray(obs)[None], self.device))
        return int(q.argmax(1).item())

    def _act_batch(self, obs: np.ndarray, explore: bool = False) -> list[int]:
        """One forward pass for the rows that act greedily; epsilon drawn per row in order,
        as ``_act`` does (the same random numbers), and no forward pass at all when every row
        explores (early training, where epsilon is near 1)."""
        out: list[int] = [0] * len(obs)
        rows = []
        for i in range(len(obs)):
            if explore and self.rng.random() < self.epsilon:
                out[i] = int(self.rng.integers(self.n_actions))
            else:
                rows.append(i)
        if rows:
            with torch.inference_mode(), autocast(self.precision, self.device.type):
                batch = np.asarray(obs) if len(rows) == len(obs) else np.asarray(obs)[rows]
                greedy = self.q(to_device(batch, self.device)).argmax(1).cpu().numpy()
            for i, g in zip(rows, greedy, strict=True):
                out[i] = int(g)
        return out

    def observe(self, transitions) -> None:
        c: DQNConfig = self.config
        if c.n_step > 1:
            self.replay.extend(*n_step_transitions(transitions, c.n_step, c.gamma))
        else:
            self.replay.extend(transitions)

    def _update(self) -> dict[str, float]:
        c: DQNConfig = self.config
        if len(self.replay) < max(c.learning_starts, 1):
            return {}
        b = self.replay.sample(c.batch_size)
        if self.sample_transform is not None:
            b = self.sample_transform(b, self.replay.rng)
        dev = self.device
        obs, next_obs = to_device(b.obs, dev), to_device(b.next_obs, dev)
        actions, rewards = to_device(b.actions, dev), to_device(b.rewards, dev)
        not_done = 1.0 - to_device(b.terminated, dev)
        discount = c.gamma if b.discounts is None else to_device(b.discounts, dev)

        with autocast(self.precision, dev.type):
            with torch.no_grad():
                next_q = self.q_target(next_obs).float()
                if c.double_dqn:
                    best = self.q(next_obs).argmax(1, keepdim=True)
                    next_v = next_q.gather(1, best).squeeze(1)
                else:
                    next_v = next_q.max(1).values
                target = rewards + discount * not_done * next_v
            q = self.q(obs).float().gather(1, actions[:, None]).squeeze(1)
        loss = F.mse_loss(q, target) if c.loss == "mse" else F.smooth_l1_loss(q, target)

        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if c.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.q.parameters(), c.max_grad_norm)
        self.optimizer.step()
        self.updates += 1
        if self.updates % c.target_update_interval == 0:
            hard_update(self.q_target, self.q)
        return {"loss": float(loss.detach()), "q": float(q.detach().mean()), "epsilon": self.epsilon}

    def _state(self) -> dict[str, Any]:
        return {"q": self.q.state_dict(), "q_target": self.q_target.state_dict(),
                "optimizer": self.optimizer.state_dict(), "updates": self.updates}

    def _load_state(self, state) -> None:
        self.q.load_state_dict(state["q"])
        self.q_target.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.updates = int(state["updates"])
