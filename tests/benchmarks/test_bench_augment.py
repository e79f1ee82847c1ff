"""Replay augmentation and storage: ``pytest tests/benchmarks/test_bench_augment.py --benchmark-only``.

The hot paths between two episodes of training (paper Algorithm 1): augmenting one
finished episode (``sar``: 4 rotated copies per step; ``her``: up to k = 4 relabelled
goals per step, each redrawing two local views; ``sar+her``), storing the result in the
replay buffer, and the single local view that HER redraws. The episode is a whole plan
on Halifax (``episode="plan"``, 30 obstacles) steered by the ``greedy`` agent, so it is
as long as a successful plan. Replay sampling and the memory of a full buffer are in
test_bench_agents.py. ``extra_info["transitions_per_s"]``: stored transitions per second
from the median round.
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from _bench import record_rate, sized

import harness  # noqa: F401  (registers the envs)
from harness.agents import make_agent
from harness.agents.replay import DEFAULT_CAPACITY, ReplayBuffer
from harness.augment import Transition, make_augmentation


def _record(action_type: str):
    env = gymnasium.make("harness/VesselNav-v0", map="halifax", obstacles=30,
                         episode="plan", action_type=action_type)
    agent = make_agent("greedy", env, seed=0)
    # the first plan of a few seeds whose greedy episode is longest: a realistic, long episode
    best: list[Transition] = []
    best_seed = 0
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        episode = []
        while True:
            action = agent.act(obs)
            nxt, r, term, trunc, info = env.step(action)
            episode.append(Transition(obs, action, float(r), nxt, bool(term), bool(trunc), info))
            obs = nxt
            if term or trunc:
                break
        if len(episode) > len(best):
            best, best_seed = episode, seed
    # replay the chosen plan so the environment holds its obstacles (HER asks it for views)
    obs, _ = env.reset(seed=best_seed)
    for t in best:
        env.step(t.action)
    return env, best


@pytest.fixture(scope="module")
def discrete_episode():
    return _record("discrete")


@pytest.fixture(scope="module")
def continuous_episode():
    return _record("continuous")


def _bench_augment(benchmark, env, episode, spec):
    aug = make_augmentation(spec)
    aug.bind(env)
    out = benchmark(aug.augment, episode, env)
    benchmark.extra_info.update(episode_steps=len(episode), stored=len(out))
    record_rate(benchmark, "transitions_per_s", len(out), "median")
    return out


@pytest.mark.parametrize("spec", ["sar", "her", "sar+her"])
def test_bench_augment_episode_discrete(benchmark, discrete_episode, spec):
    env, episode = discrete_episode
    out = _bench_augment(benchmark, env, episode, spec)
    factor = {"sar": 4, "her": 1, "sar+her": 4}[spec]
    assert len(out) >= factor * len(episode)


@pytest.mark.parametrize("spec", ["sar", "her"])
def test_bench_augment_episode_continuous(benchmark, continuous_episode, spec):
    env, episode = continuous_episode
    out = _bench_augment(benchmark, env, episode, spec)
    assert len(out) >= len(episode)


def test_bench_replay_extend_augmented_episode(benchmark, discrete_episode):
    """Store one sar+her-augmented episode into a 100,000-transition ring buffer."""
    env, episode = discrete_episode
    aug = make_augmentation("sar+her")
    aug.bind(env)
    batch = aug.augment(episode, env)
    buf = ReplayBuffer(sized(benchmark, DEFAULT_CAPACITY, 4 * len(batch)), batch[0].obs.shape,
                       seed=0)
    benchmark(buf.extend, batch)
    benchmark.extra_info["stored"] = len(batch)
    record_rate(benchmark, "transitions_per_s", len(batch), "median")
    assert len(buf) > 0


def test_bench_single_local_view(benchmark, discrete_episode):
    """``env.unwrapped.local_view(position, goal)``: one view with a relabelled goal (HER)."""
    env, episode = discrete_episode
    u = env.unwrapped
    pairs = [(t.info["prev_position"], episode[-1].info["position"]) for t in episode]
    it = iter(range(10**12))

    def one():
        p, g = pairs[next(it) % len(pairs)]
        return u.local_view(p, g)

    view = benchmark(one)
    assert view.shape == episode[0].obs.shape and view.dtype == np.uint8
    record_rate(benchmark, "views_per_s", 1, "median")


def test_bench_dqn_update_steady_state(benchmark):
    """A DQN update after 200 steps of real training (GridWorld, small CNN).

    test_bench_agents.py times updates of fresh networks; this one times them once training
    has shaped the weights, which is where slow paths such as denormal floats show up
    (RMSprop with the L2 term drives the dense weights of dead units towards zero).
    ``extra_info["denormal_weights"]`` counts subnormal float32 weights.
    """
    import torch

    from harness.training.loop import train

    env = gymnasium.make("harness/GridWorld-v0")
    agent = make_agent("dqn", env, seed=0)
    train(agent, env, plans=10**6, seed=0, max_steps=sized(benchmark, 200, 40))
    benchmark.pedantic(agent.update, rounds=20, iterations=1, warmup_rounds=2)
    tiny = torch.finfo(torch.float32).tiny
    benchmark.extra_info["denormal_weights"] = int(sum(
        ((p.abs() < tiny) & (p != 0)).sum().item() for p in agent.q.parameters()))
    record_rate(benchmark, "updates_per_s", 1, "median", digits=1)
