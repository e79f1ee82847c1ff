"""Training with ``n_envs`` environments stepped together (issue #19, "vectorised acting").

:func:`train_vectorised` is :func:`harness.training.train` with ``n`` copies of the training
environment: every step, one batched forward pass chooses the actions of all ``n`` envs
(:meth:`act_batch`, a batched override in ``dqn``/``ddpg``/``td3``; any other agent falls
back to ``act`` per env), each env steps, and an env whose episode ended hands it to the
augmentation and the agent, then makes ``updates_per_step x its length`` gradient updates
(:class:`harness.training.EpisodeLearner`, fractions carried over) — so the update-to-data
ratio is explicit and the same as with one env. The paper's one-env protocol
(:func:`harness.training.train`) stays the default: a suite asks for this with
``train: {n_envs: 8}``.

Determinism: env ``i`` starts its plan stream from ``seed + i`` (``seed`` from the caller,
as for ``train``); the agent's exploration draws come from its own RNG in env order, so a
seed and ``n_envs`` give the same run on one machine. The plans differ from ``n_envs = 1``'s
(``n`` streams instead of one); evaluation is untouched (one env, fixed plans).

The envs are stepped in this process, in order (a synchronous vector of the harness's own
envs rather than ``gymnasium.vector``: augmentations such as HER need each env and its
per-step ``info``, which a vector env folds into arrays). Stepping VesselNav costs ~40 µs;
the batched forward pass is where the time goes, and that is what this saves.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from harness.agents.spec import Agent
from harness.augment import Augmentation, Transition
from harness.errors import ConfigError
from harness.training.limits import MAX_N_ENVS
from harness.training.loop import ProgressFn, TrainingRun, TrainResult, outcome_of


def act_batch(agent: Agent, obs: np.ndarray, explore: bool) -> list[Any]:
    """The agent's actions for a batch of observations: its own ``act_batch`` when it has one
    (one forward pass), else ``act`` per observation."""
    batched = getattr(agent, "act_batch", None)
    if callable(batched):
        return list(batched(obs, explore=explore))
    return [agent.act(o, explore=explore) for o in obs]


def train_vectorised(agent: Agent, envs: Sequence[Any], plans: int,
                     augmentation: str | Augmentation | None = "none", *, seed: int | None = None,
                     updates_per_step: float = 1.0, plan_offset: int = 0,
                     total_plans: int | None = None,
                     augmentation_params: Mapping[str, Any] | None = None,
                     progress: ProgressFn | None = None,
                     max_steps: int | None = None) -> TrainResult:
    """Train ``agent`` on ``plans`` plans spread over ``envs`` (see the module docstring).

    ``plans`` counts finished plans over all envs; when it is reached the episodes still in
    flight are dropped (not stored), so exactly ``plans`` plans are learned from, as with
    :func:`harness.training.train`. ``max_steps`` counts environment steps over all envs.
    """
    envs = list(envs)
    if not 1 <= len(envs) <= MAX_N_ENVS:
        raise ConfigError(f"n_envs must be between 1 and {MAX_N_ENVS}, got {len(envs)}")
    run = TrainingRun(agent, envs[0], plans, augmentation, updates_per_step=updates_per_step,
                      plan_offset=plan_offset, total_plans=total_plans,
                      augmentation_params=augmentation_params, progress=progress)
    perf = time.perf_counter
    obs = []
    for i, env in enumerate(envs):
        o, _info = env.reset(seed=None if seed is None else int(seed) + i)
        obs.append(o)
    episodes_in_flight: list[list[Transition]] = [[] for _ in envs]
    begin = getattr(agent, "begin_episode_at", None)
    for i in range(len(envs)):
        begin(i) if callable(begin) else agent.begin_episode()
    while run.running:
        t0 = perf()
        actions = act_batch(agent, np.stack(obs), explore=True)
        run.act_s += perf() - t0
        for i, env in enumerate(envs):
            t1 = perf()
            next_obs, reward, terminated, truncated, info = env.step(actions[i])
            run.env_s += perf() - t1
            run.steps += 1
            if run.learns:
                episodes_in_flight[i].append(Transition(obs[i], actions[i], float(reward), next_obs,
                                                        bool(terminated), bool(truncated), info))
            obs[i] = next_obs
            if not (terminated or truncated):
                continue
            run.episode_ended(episodes_in_flight[i], env, outcome_of(info))
            episodes_in_flight[i] = []
            if info.get("plan_ended", True):
                run.plan_ended(bool(info.get("plan_success", False)), outcome_of(info))
                if not run.running:
                    break
            t1 = perf()
            obs[i], _info = env.reset()
            run.env_s += perf() - t1
            begin(i) if callable(begin) else agent.begin_episode()
        if run.out_of_steps(max_steps):
            break
    return run.result()


def make_envs(build: Callable[[], Any], n_envs: int) -> list[Any]:
    """``n_envs`` independent copies of an environment (``build()`` each)."""
    if not 1 <= int(n_envs) <= MAX_N_ENVS:
        raise ConfigError(f"n_envs must be between 1 and {MAX_N_ENVS}, got {n_envs}")
    return [build() for _ in range(int(n_envs))]
