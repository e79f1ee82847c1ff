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
    HyperparameterTable,
    OffPolicyAgent,
    OffPolicyConfig,
    linear_schedule,
    view_planes,
)
from harness.agents.nets import QNetwork, adam, param_groups, rmsprop
from harness.agents.replay import n_step_transitions
from harness.config import check_choice, check_range, hp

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
class DQNConfig(OffPolicyConfig):
    """The shared off-policy hyper-parameters (:class:`OffPolicyConfig`: net, gamma, batch,
    replay, target_update_interval, ...) and DQN's own."""

    n_step: int = hp(1, "n-step returns within each episode (1: one-step Q-learning, the paper)")
    optimizer: str = hp("rmsprop", "'rmsprop' (the original) or 'adam'")
    lr: float = hp(0.00025, "learning rate (original code, RMSprop)")
    rms_alpha: float = hp(0.95, "RMSprop smoothing constant rho (Keras rho / torch alpha)")
    rms_eps: float = hp(1e-7, "RMSprop epsilon (the Keras default)")
    l2: float = hp(0.001, "L2 penalty on the dense-layer kernels (Keras kernel_regularizer)")
    eps_start: float = hp(1.0, "initial epsilon")
    eps_end: float = hp(0.1, "final epsilon")
    eps_fraction: float = hp(0.5, "fraction of all training plans over which epsilon decays")
    double_dqn: bool = hp(False, "use Double DQN targets (online argmax, target value)")
    dueling: bool = hp(False, "dueling head: Q = V + A - mean(A) (Wang et al. 2016)")
    loss: str = hp("mse", "'mse' (the paper's squared TD error) or 'huber'")
    value_planes: bool = hp(False, "add binary input planes for the wall/land and the goal pixel values (one-hot inputs) beside the grey-level view")

    _agent: ClassVar[str] = "dqn"

    def __post_init__(self) -> None:
        super().__post_init__()
        o = self.owner
        check_choice(o, "loss", self.loss, ("mse", "huber"))
        check_choice(o, "optimizer", self.optimizer, ("rmsprop", "adam"))
        check_range(o, "lr", self.lr, 0.0, lo_open=True)
        check_range(o, "n_step", self.n_step, 1)
        check_range(o, "l2", self.l2, 0.0)
        for name in ("eps_start", "eps_end", "eps_fraction"):
            check_range(o, name, getattr(self, name), 0.0, 1.0)


class DQN(OffPolicyAgent):
    """VNPLV: DQN with the original CNN, RMSprop and a hard-copied target network."""

    name: ClassVar[str] = "dqn"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": True}
    Config: ClassVar[type] = DQNConfig
    hyperparameter_table: ClassVar[HyperparameterTable] = HYPERPARAMETERS

    # -- networks (OffPolicyAgent builds them, their target q_target and the replay) ------
    def _networks(self) -> dict[str, torch.nn.Module]:
        c: DQNConfig = self.config
        planes = view_planes(self.env_spec, c.value_planes, self.owner)
        return {"q": QNetwork(self.obs_shape, self.n_actions, c.net, self.centre, c.dueling, planes)}

    def _optimizers(self) -> dict[str, torch.optim.Optimizer]:
        c: DQNConfig = self.config
        groups = param_groups(self.q, c.l2)
        if c.optimizer == "adam":
            return {"optimizer": adam(groups, c.lr)}
        return {"optimizer": rmsprop(groups, c.lr, c.rms_alpha, c.rms_eps)}

    @property
    def replay_discounts(self) -> bool:
        return self.config.n_step > 1

    # -- acting ---------------------------------------------------------------------------
    @property
    def epsilon(self) -> float:
        c: DQNConfig = self.config
        return linear_schedule(c.eps_start, c.eps_end, c.eps_fraction, self.progress)

    def _act(self, obs: np.ndarray, explore: bool = False) -> int:
        if explore and self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.n_actions))
        with self.inference():
            q = self.q(self.views(np.asarray(obs)[None]))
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
            with self.inference():
                batch = np.asarray(obs) if len(rows) == len(obs) else np.asarray(obs)[rows]
                greedy = self.q(self.views(batch)).argmax(1).cpu().numpy()
            for i, g in zip(rows, greedy, strict=True):
                out[i] = int(g)
        return out

    def observe(self, transitions) -> None:
        c: DQNConfig = self.config
        if c.n_step > 1:
            self.replay.extend(*n_step_transitions(transitions, c.n_step, c.gamma))
        else:
            self.replay.extend(transitions)

    # -- learning ---------------------------------------------------------------------------
    def _update(self) -> dict[str, float]:
        c: DQNConfig = self.config
        b = self.sample()
        if b is None:
            return {}
        discount = c.gamma if b.discounts is None else b.discounts
        with self.autocast():
            with torch.no_grad():
                next_q = self.q_target(b.next_observations).float()
                if c.double_dqn:
                    best = self.q(b.next_observations).argmax(1, keepdim=True)
                    next_v = next_q.gather(1, best).squeeze(1)
                else:
                    next_v = next_q.max(1).values
                target = b.rewards + discount * b.not_done * next_v
            q = self.q(b.observations).float().gather(1, b.actions[:, None]).squeeze(1)
        loss = F.mse_loss(q, target) if c.loss == "mse" else F.smooth_l1_loss(q, target)
        self.gradient_step(self.optimizer, loss, self.q)
        self.updates += 1
        if self.updates % c.target_update_interval == 0:
            self.update_targets()
        return {"loss": float(loss.detach()), "q": float(q.detach().mean()), "epsilon": self.epsilon}
