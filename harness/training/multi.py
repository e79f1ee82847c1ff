"""Training and evaluation in ``harness/MultiVesselNav-v0`` with parameter sharing.

One agent (one network) acts for every controlled vessel: at each step it is asked for
each agent's action from that agent's own observation. Each vessel's steps are cut into
*episodes* as a single-agent env in the environment's episode mode would cut them
(``info["episode_ended"]``: an intermediate goal reached, or the plan ended); when one
ends, the augmentation gets that vessel's episode (with the vessel's own
:class:`~harness.envs.multi.env.AgentEnv` as the env, so goal relabelling sees the other
vessels where they were) and the agent makes ``updates_per_step x episode length``
gradient updates, as in :func:`harness.training.train`.

The signatures and result types mirror :mod:`harness.training` (:class:`TrainResult`,
:class:`EvalResult`), so the suite runner calls either. Plans are counted per **ego**
vessel: RATD = 100 x ego plans that reached their destination / ego plans ended
(learning AIS vessels, ``traffic_agents=True``, act and learn but are not counted).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Mapping
from typing import Any

import numpy as np

from harness.agents.spec import Agent
from harness.augment import Augmentation, Transition
from harness.errors import ConfigError
from harness.training.loop import (
    EvalResult,
    Progress,
    ProgressFn,
    TrainingRun,
    TrainResult,
    check_plans,
    seeded_agent_rng,
)

__all__ = ["train_multi", "evaluate_multi", "make_agent_multi"]


def _check_env(env: Any) -> Any:
    u = getattr(env, "unwrapped", env)
    if not hasattr(u, "agent_env") or not hasattr(u, "possible_agents"):
        raise ConfigError(f"{type(u).__name__} is not a harness MultiVesselNav environment "
                          "(use harness.envs.make_multi or multi_vessel_v0.parallel_env)")
    return u


def _act_all(agent: Agent, obs: Mapping[str, np.ndarray], names: list[str],
             explore: bool) -> dict[str, Any]:
    """One action per agent from the shared policy (``act_batch`` when the agent has it)."""
    batch = getattr(agent, "act_batch", None)
    if callable(batch) and names:
        acts = batch(np.stack([obs[a] for a in names]), explore=explore)
        return {a: (int(x) if np.ndim(x) == 0 else np.asarray(x, np.float32))
                for a, x in zip(names, acts)}
    return {a: agent.act(obs[a], explore=explore) for a in names}


def make_agent_multi(name: str, env: Any, seed: int = 0, **hyperparams: Any) -> Agent:
    """The registry's agent ``name`` built for one controlled vessel of ``env`` (they all
    share the spaces): the one network every vessel uses."""
    from harness.agents import make_agent

    u = _check_env(env)
    return make_agent(name, u.agent_env(), seed=seed, **hyperparams)


def train_multi(agent: Agent, env: Any, plans: int, augmentation: str | Augmentation | None = "none",
                *, seed: int | None = None, updates_per_step: float = 1.0, plan_offset: int = 0,
                total_plans: int | None = None,
                augmentation_params: Mapping[str, Any] | None = None,
                progress: ProgressFn | None = None, max_steps: int | None = None) -> TrainResult:
    """Train the shared ``agent`` on at least ``plans`` ego plans of the multi-vessel ``env``.

    Arguments as :func:`harness.training.train`. The call stops after the step in which
    the ``plans``-th ego plan ended (a few more may end in the same step: ``result.plans``
    counts them all). ``steps`` counts agent-steps (one per vessel per env step).
    """
    u = _check_env(env)
    run = TrainingRun(agent, u.agent_env(), plans, augmentation,
                      updates_per_step=updates_per_step, plan_offset=plan_offset,
                      total_plans=total_plans, augmentation_params=augmentation_params,
                      progress=progress)
    perf = time.perf_counter
    t0 = perf()
    obs, _ = env.reset(seed=seed) if seed is not None else env.reset()
    run.env_s += perf() - t0
    agent.begin_episode()
    buffers: dict[str, list[Transition]] = {a: [] for a in env.agents}
    while run.running:
        names = list(env.agents)
        t0 = perf()
        actions = _act_all(agent, obs, names, explore=True)
        t1 = perf()
        next_obs, rewards, _terms, _truncs, infos = env.step(actions)
        t2 = perf()
        run.act_s += t1 - t0
        run.env_s += t2 - t1
        for a in names:
            info = infos[a]
            run.steps += 1
            if run.learns:
                buffers.setdefault(a, []).append(Transition(
                    obs[a], actions[a], float(rewards[a]), next_obs[a],
                    bool(info["episode_terminated"]), bool(info["episode_truncated"]), info))
            if info["episode_ended"]:
                run.episode_ended(buffers.pop(a, []), u.agent_env(a), str(info["outcome"]))
            if info["plan_ended"] and info.get("role", "ego") == "ego":
                run.plan_ended(bool(info["plan_success"]), str(info["outcome"]))
        obs = next_obs
        if run.out_of_steps(max_steps):
            break
        if not env.agents and run.running:
            t0 = perf()
            obs, _ = env.reset()
            run.env_s += perf() - t0
            agent.begin_episode()
            buffers = {a: [] for a in env.agents}
    return run.result()


def evaluate_multi(agent: Agent, env: Any, plans: int, seed: int, *,
                   progress: ProgressFn | None = None, explore: bool = False) -> EvalResult:
    """RATD of the shared ``agent`` on exactly ``plans`` ego plans of ``seed``.

    Episodes are run from ``env.reset(seed=seed)`` on; ego ``k`` of episode ``e`` is plan
    ``e * ego + k`` of the evaluation, and only the first ``plans`` of them count (in the
    last episode the other egos still sail but are not counted), so every agent is
    evaluated on the same plans. ``plan_results`` lists them in that order; ``steps``
    counts agent-steps of the counted egos.
    """
    plans = check_plans(plans)
    u = _check_env(env)
    egos = [a for a in u.possible_agents if a.startswith("ego_")]
    if not egos:
        raise ConfigError("evaluate_multi needs ego vessels (ego >= 1)")
    t_start = time.perf_counter()
    steps = episodes = 0
    outcomes: Counter[str] = Counter()
    plan_outcomes: Counter[str] = Counter()
    results: list[bool] = []
    n_episodes = -(-plans // len(egos))
    with seeded_agent_rng(agent, seed):
        for e in range(n_episodes):
            obs, _ = env.reset(seed=int(seed)) if e == 0 else env.reset()
            agent.begin_episode()
            counted = set(egos[:min(len(egos), plans - e * len(egos))])
            ended: dict[str, bool] = {}
            while env.agents and len(ended) < len(counted):
                names = list(env.agents)
                actions = _act_all(agent, obs, names, explore=explore)
                obs, _r, _te, _tr, infos = env.step(actions)
                for a in names:
                    if a not in counted:
                        continue
                    info = infos[a]
                    steps += 1
                    if info["episode_ended"]:
                        episodes += 1
                        outcomes[str(info["outcome"])] += 1
                    if info["plan_ended"]:
                        ok = bool(info["plan_success"])
                        ended[a] = ok
                        plan_outcomes[str(info["outcome"])] += 1
                        if progress is not None:
                            progress(Progress("eval", len(results) + len(ended), plans, episodes,
                                              steps, 0, sum(results) + sum(ended.values()),
                                              str(info["outcome"]), ok,
                                              time.perf_counter() - t_start))
            results.extend(ended.get(a, False) for a in egos if a in counted)
    n = len(results)
    successes = int(sum(results))
    return EvalResult(100.0 * successes / n if n else 0.0, n, successes, dict(outcomes),
                      dict(plan_outcomes), episodes, steps, int(seed),
                      time.perf_counter() - t_start, results)
